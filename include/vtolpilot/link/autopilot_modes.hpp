// Flight modes of the two autopilots we fly with, as HEARTBEAT.custom_mode and
// MAV_CMD_DO_SET_MODE parameters. One definition for the daemon (is the FC in the mode that takes
// our setpoints? how do we ask for it, how do we hand back?) and the simulated flight controller.
//
// PX4: custom_mode = main_mode << 16 | sub_mode << 24 (px4_custom_mode.h); DO_SET_MODE takes
//      param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 = main mode, param3 = sub mode.
// ArduPilot copter: custom_mode = the mode number; DO_SET_MODE param2 = that number.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "vtolpilot/link/mavlink.hpp"

namespace vtol::mavlink {

enum class Autopilot { kUnknown, kPx4, kArduPilot };
const char* to_string(Autopilot autopilot);
// From HEARTBEAT.autopilot (MAV_AUTOPILOT_PX4, MAV_AUTOPILOT_ARDUPILOTMEGA).
Autopilot autopilot_of(const Heartbeat& heartbeat);

// What a mode means to us; every other mode is kOther.
enum class FlightMode {
  kOther,
  kPosition,  // PX4 POSCTL, ArduPilot LOITER: the pilot's position hold
  kHold,      // PX4 AUTO.LOITER, ArduPilot BRAKE: hold where it is
  kGuided,    // PX4 OFFBOARD, ArduPilot GUIDED: follows our setpoints
  kLand,      // PX4 AUTO.LAND, ArduPilot LAND
};
const char* to_string(FlightMode mode);

std::uint32_t px4_custom_mode(int main_mode, int sub_mode);
// kOther for a mode we do not name; kUnknown autopilot: kOther.
FlightMode flight_mode_of(Autopilot autopilot, std::uint32_t custom_mode);
// The custom_mode of a named mode (kOther: 0).
std::uint32_t custom_mode_of(Autopilot autopilot, FlightMode mode);
// MAV_CMD_DO_SET_MODE parameters that switch to custom_mode.
std::array<float, 7> set_mode_params(Autopilot autopilot, std::uint32_t custom_mode);
// The custom_mode those parameters ask for (set_mode_params' inverse); nullopt without
// MAV_MODE_FLAG_CUSTOM_MODE_ENABLED or with a mode number outside a byte (no mode, and it must
// not alias one).
std::optional<std::uint32_t> custom_mode_of_set_mode(Autopilot autopilot,
                                                     const std::array<float, 7>& params);

inline bool armed(const Heartbeat& heartbeat) {
  return (heartbeat.base_mode & kMavModeFlagSafetyArmed) != 0;
}

}  // namespace vtol::mavlink
