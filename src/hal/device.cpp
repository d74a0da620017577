#include "vtolpilot/hal/device.hpp"

namespace vtol {

const char* to_string(DeviceStatus status) {
  switch (status) {
    case DeviceStatus::kNotOpened:
      return "not-opened";
    case DeviceStatus::kOk:
      return "ok";
    case DeviceStatus::kNoData:
      return "no-data";
    case DeviceStatus::kTimeout:
      return "timeout";
    case DeviceStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

void DeviceHealth::on_opened(TimeUs now_us) {
  opened_ = true;
  open_failed_ = false;
  opened_us_ = now_us;
}

void DeviceHealth::on_open_failed(const Error& error) {
  open_failed_ = true;
  last_error_ = error.message;
}

void DeviceHealth::on_success(TimeUs now_us) {
  any_success_ = true;
  last_success_us_ = now_us;
  ++valid_count_;
  consecutive_failures_ = 0;
}

void DeviceHealth::on_failure(TimeUs /*now_us*/, const Error& error) {
  ++failure_count_;
  ++consecutive_failures_;
  last_error_ = error.message;
}

DeviceStatus DeviceHealth::status(TimeUs now_us) const {
  if (open_failed_) return DeviceStatus::kFailed;
  if (!opened_) return DeviceStatus::kNotOpened;
  if (consecutive_failures_ >= options_.max_consecutive_failures) return DeviceStatus::kFailed;
  // A device that never delivered is "no data" until the timeout has passed since opening.
  const TimeUs reference_us = any_success_ ? last_success_us_ : opened_us_;
  if (now_us - reference_us > options_.timeout_us) return DeviceStatus::kTimeout;
  return any_success_ ? DeviceStatus::kOk : DeviceStatus::kNoData;
}

Status Device::open(TimeUs now_us) {
  if (is_open_) return ok_status();
  Status status = do_open();
  if (!status) {
    health_.on_open_failed(status.error());
    return status;
  }
  is_open_ = true;
  health_.on_opened(now_us);
  return ok_status();
}

}  // namespace vtol
