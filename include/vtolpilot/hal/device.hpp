// The health logic every device shares, written once (ArduPilot AP_RangeFinder style): backends
// report each success or failure; the base turns that into a status with timeouts and counts.
#pragma once

#include <cstdint>
#include <string>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

enum class DeviceStatus {
  kNotOpened,  // open() has not succeeded yet
  kOk,         // recent successful reads
  kNoData,     // opened, nothing good read yet
  kTimeout,    // last success older than the timeout
  kFailed,     // too many consecutive failures, or open failed
};

const char* to_string(DeviceStatus status);

struct HealthOptions {
  TimeUs timeout_us = 1 * kUsPerSecond;  // no success for this long → kTimeout
  int max_consecutive_failures = 5;      // this many failures in a row → kFailed
};

class DeviceHealth {
 public:
  explicit DeviceHealth(HealthOptions options = {}) : options_(options) {}

  void on_opened(TimeUs now_us);
  void on_open_failed(const Error& error);
  void on_success(TimeUs now_us);
  void on_failure(TimeUs now_us, const Error& error);

  DeviceStatus status(TimeUs now_us) const;
  bool healthy(TimeUs now_us) const { return status(now_us) == DeviceStatus::kOk; }

  std::uint64_t valid_count() const { return valid_count_; }
  std::uint64_t failure_count() const { return failure_count_; }
  int consecutive_failures() const { return consecutive_failures_; }
  TimeUs last_success_us() const { return last_success_us_; }
  const std::string& last_error() const { return last_error_; }
  const HealthOptions& options() const { return options_; }

 private:
  HealthOptions options_;
  bool opened_ = false;
  bool open_failed_ = false;
  TimeUs opened_us_ = 0;
  TimeUs last_success_us_ = 0;
  bool any_success_ = false;
  std::uint64_t valid_count_ = 0;
  std::uint64_t failure_count_ = 0;
  int consecutive_failures_ = 0;
  std::string last_error_;
};

// Base of every device interface: a name for messages and the shared health record.
class Device {
 public:
  Device(std::string name, HealthOptions health) : name_(std::move(name)), health_(health) {}
  virtual ~Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  const std::string& name() const { return name_; }
  const DeviceHealth& health() const { return health_; }

  // Opens the device; on failure the health record says why. Idempotent after success.
  Status open(TimeUs now_us);
  // A recorded device (file/replay backends) with nothing left to give at now_us: a replay ends
  // at the end of its shortest stream. Live devices never end.
  virtual bool recording_ended(TimeUs /*now_us*/) const { return false; }

 protected:
  virtual Status do_open() = 0;
  DeviceHealth& mutable_health() { return health_; }

 private:
  std::string name_;
  DeviceHealth health_;
  bool is_open_ = false;
};

}  // namespace vtol
