#include "vtolpilot/loop/service.hpp"

#include <signal.h>
#include <sys/signalfd.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cstdint>

namespace vtol {

SystemdNotifier::SystemdNotifier() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_interval_us_ = static_cast<TimeUs>(usec);
}

void SystemdNotifier::ready() {
  sd_notify(0, "READY=1");
}

void SystemdNotifier::watchdog(TimeUs now_us) {
  if (watchdog_interval_us_ == 0) return;
  // A quarter of the interval between pets: prompt enough, and not a datagram every tick.
  if (petted_ && now_us - last_pet_us_ < watchdog_interval_us_ / 4) return;
  sd_notify(0, "WATCHDOG=1");
  last_pet_us_ = now_us;
  petted_ = true;
}

void SystemdNotifier::status(const std::string& text) {
  sd_notifyf(0, "STATUS=%s", text.c_str());
}

void SystemdNotifier::stopping() {
  sd_notify(0, "STOPPING=1");
}

SignalStop::SignalStop() {
  sigset_t mask;
  sigemptyset(&mask);
  sigaddset(&mask, SIGINT);
  sigaddset(&mask, SIGTERM);
  // Blocked in every thread started after this, so the signals queue on the fd.
  pthread_sigmask(SIG_BLOCK, &mask, nullptr);
  fd_ = signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
}

SignalStop::~SignalStop() {
  if (fd_ >= 0) close(fd_);
}

bool SignalStop::stop_requested() {
  if (stopped_ || fd_ < 0) return stopped_;
  signalfd_siginfo info{};
  if (read(fd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
    stopped_ = true;
    last_signal_ = static_cast<int>(info.ssi_signo);
  }
  return stopped_;
}

}  // namespace vtol
