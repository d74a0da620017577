// The top-level state machine of the daemon: is it fit to engage? Pure: device and link health
// in, a state, the light pattern and state-change messages out. The landing and take-off
// state machines run beneath it and may engage only in kStandby.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/severity.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/hal/device.hpp"
#include "vtolpilot/hal/status_light.hpp"

namespace vtol {

enum class SupervisorState {
  kInitialising,  // devices opening and delivering their first data
  kStandby,       // every device healthy and the flight controller heard: may engage
  kDegraded,      // was ready; a device or the link is unhealthy now: must not engage
  kFault,         // initialisation failed: never engages (sticky until restart)
};
const char* to_string(SupervisorState state);

struct SupervisorOptions {
  TimeUs init_timeout_us = 5 * kUsPerSecond;   // every device must be healthy by then
  TimeUs fault_repeat_us = 10 * kUsPerSecond;  // re-announce a fault for late listeners
};

struct SupervisorInput {
  TimeUs now_us = 0;
  bool devices_opened = false;  // every device's open() succeeded
  std::string open_failure;     // why not, when not
  DeviceStatus camera = DeviceStatus::kNotOpened;
  DeviceStatus adc = DeviceStatus::kNotOpened;
  DeviceStatus serial = DeviceStatus::kNotOpened;
  bool fc_link_alive = false;
};

struct SupervisorMessage {
  Severity severity;
  std::string text;
};

struct SupervisorOutput {
  SupervisorState state = SupervisorState::kInitialising;
  LightPattern light = LightPattern::kBooting;
  std::uint8_t mav_state = 0;  // MAV_STATE for our HEARTBEAT
  bool changed = false;
  std::vector<SupervisorMessage> messages;  // to log and send as STATUSTEXT
};

class Supervisor {
 public:
  explicit Supervisor(SupervisorOptions options = {}) : options_(options) {}
  SupervisorOutput step(const SupervisorInput& in);
  SupervisorState state() const { return state_; }

 private:
  // Empty when all is well; otherwise what is wrong, for the operator.
  static std::string problems(const SupervisorInput& in, bool include_link);

  SupervisorOptions options_;
  SupervisorState state_ = SupervisorState::kInitialising;
  bool started_ = false;
  TimeUs start_us_ = 0;
  TimeUs last_fault_announce_us_ = 0;
  std::string fault_reason_;
  std::string degraded_reason_;
};

}  // namespace vtol

namespace vtol {
void describe(config::Schema& s, SupervisorOptions& o);
}  // namespace vtol
