#include "vtolpilot/loop/supervisor.hpp"

#include "vtolpilot/link/mavlink.hpp"

namespace vtol {

const char* to_string(SupervisorState state) {
  switch (state) {
    case SupervisorState::kInitialising:
      return "initialising";
    case SupervisorState::kStandby:
      return "standby";
    case SupervisorState::kDegraded:
      return "degraded";
    case SupervisorState::kFault:
      return "fault";
  }
  return "unknown";
}

std::string Supervisor::problems(const SupervisorInput& in, bool include_link) {
  std::string out;
  auto add = [&out](const std::string& what) { out += (out.empty() ? "" : ", ") + what; };
  if (in.camera != DeviceStatus::kOk) add(std::string("camera ") + to_string(in.camera));
  if (in.adc != DeviceStatus::kOk) add(std::string("adc ") + to_string(in.adc));
  if (in.serial == DeviceStatus::kFailed || in.serial == DeviceStatus::kNotOpened) {
    add(std::string("serial ") + to_string(in.serial));
  }
  if (include_link && !in.fc_link_alive) add("no flight controller heartbeat");
  return out;
}

SupervisorOutput Supervisor::step(const SupervisorInput& in) {
  if (!started_) {
    started_ = true;
    start_us_ = in.now_us;
  }
  SupervisorOutput out;
  const SupervisorState before = state_;

  switch (state_) {
    case SupervisorState::kInitialising: {
      if (!in.devices_opened) {
        fault_reason_ = "init failed: " + in.open_failure;
        state_ = SupervisorState::kFault;
        break;
      }
      const std::string device_problems = problems(in, false);
      if (device_problems.empty() && in.fc_link_alive) {
        state_ = SupervisorState::kStandby;
      } else if (!device_problems.empty() && in.now_us - start_us_ > options_.init_timeout_us) {
        // The flight controller may boot after us, so only our own devices fail initialisation.
        fault_reason_ = "init failed: " + device_problems;
        state_ = SupervisorState::kFault;
      }
      break;
    }
    case SupervisorState::kStandby:
    case SupervisorState::kDegraded: {
      const std::string now_problems = problems(in, true);
      if (now_problems.empty()) {
        state_ = SupervisorState::kStandby;
      } else if (state_ == SupervisorState::kStandby || now_problems != degraded_reason_) {
        if (state_ == SupervisorState::kDegraded) {
          out.messages.push_back({kSeverityWarning, "vtolpilot degraded: " + now_problems});
        }
        state_ = SupervisorState::kDegraded;
      }
      degraded_reason_ = now_problems;
      break;
    }
    case SupervisorState::kFault:
      break;  // sticky: a failed start never engages
  }

  out.changed = state_ != before;
  if (out.changed) {
    switch (state_) {
      case SupervisorState::kStandby:
        out.messages.push_back({kSeverityInfo, "vtolpilot ready"});
        break;
      case SupervisorState::kDegraded:
        out.messages.push_back({kSeverityWarning, "vtolpilot degraded: " + degraded_reason_});
        break;
      case SupervisorState::kFault:
        out.messages.push_back({kSeverityCritical, "vtolpilot " + fault_reason_});
        last_fault_announce_us_ = in.now_us;
        break;
      case SupervisorState::kInitialising:
        break;
    }
  } else if (state_ == SupervisorState::kFault &&
             in.now_us - last_fault_announce_us_ >= options_.fault_repeat_us) {
    out.messages.push_back({kSeverityCritical, "vtolpilot " + fault_reason_});
    last_fault_announce_us_ = in.now_us;
  }

  out.state = state_;
  switch (state_) {
    case SupervisorState::kInitialising:
      out.light = LightPattern::kBooting;
      out.mav_state = mavlink::kMavStateBoot;
      break;
    case SupervisorState::kStandby:
      out.light = LightPattern::kReady;
      out.mav_state = mavlink::kMavStateStandby;
      break;
    case SupervisorState::kDegraded:
      out.light = LightPattern::kFault;
      out.mav_state = mavlink::kMavStateCritical;
      break;
    case SupervisorState::kFault:
      out.light = LightPattern::kFault;
      out.mav_state = mavlink::kMavStateCritical;
      break;
  }
  return out;
}

}  // namespace vtol

namespace vtol {

void describe(config::Schema& s, SupervisorOptions& o) {
  s.duration("init_timeout", o.init_timeout_us, 500'000, 120 * kUsPerSecond,
             "Camera and ADC must be healthy this soon after start, or the daemon stays in fault");
  s.duration("fault_repeat", o.fault_repeat_us, kUsPerSecond, 600 * kUsPerSecond,
             "How often a fault is re-sent as STATUSTEXT, for ground stations that connect late");
}

}  // namespace vtol
