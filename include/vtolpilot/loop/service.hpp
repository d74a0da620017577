// The loop's contact with its supervisor: systemd readiness and watchdog, and stop requests
// (SIGINT/SIGTERM through a signalfd, so no global flag is needed).
#pragma once

#include <string>

#include "vtolpilot/core/time.hpp"

namespace vtol {

class ServiceNotifier {
 public:
  virtual ~ServiceNotifier() = default;
  virtual void ready() = 0;
  // Called from the loop thread once per completed tick; a stalled loop stops calling it.
  virtual void watchdog(TimeUs now_us) = 0;
  virtual void status(const std::string& text) = 0;
  virtual void stopping() = 0;
};

// sd_notify(3). Outside systemd (no NOTIFY_SOCKET) every call is a cheap no-op.
class SystemdNotifier final : public ServiceNotifier {
 public:
  SystemdNotifier();
  void ready() override;
  void watchdog(TimeUs now_us) override;
  void status(const std::string& text) override;
  void stopping() override;
  TimeUs watchdog_interval_us() const { return watchdog_interval_us_; }

 private:
  TimeUs watchdog_interval_us_ = 0;  // 0: the service manager wants no pets
  TimeUs last_pet_us_ = 0;
  bool petted_ = false;
};

class NullNotifier final : public ServiceNotifier {
 public:
  void ready() override {}
  void watchdog(TimeUs) override {}
  void status(const std::string&) override {}
  void stopping() override {}
};

class StopSource {
 public:
  virtual ~StopSource() = default;
  virtual bool stop_requested() = 0;
};

// Blocks SIGINT and SIGTERM for the process and reads them from a signalfd without blocking.
class SignalStop final : public StopSource {
 public:
  SignalStop();
  ~SignalStop() override;
  SignalStop(const SignalStop&) = delete;
  SignalStop& operator=(const SignalStop&) = delete;
  bool stop_requested() override;
  int last_signal() const { return last_signal_; }

 private:
  int fd_ = -1;
  bool stopped_ = false;
  int last_signal_ = 0;
};

class NeverStop final : public StopSource {
 public:
  bool stop_requested() override { return false; }
};

}  // namespace vtol
