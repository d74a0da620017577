// What the flight controller says of itself, as the flight logic needs it: link, which flight
// stack it is, arming, the mode that takes our setpoints or its land mode, its land detector and
// its answers to the commands we sent. The FC link (link/fc_link.hpp) fills it from HEARTBEAT,
// EXTENDED_SYS_STATE and COMMAND_ACK.
#pragma once

#include <cstdint>
#include <optional>

#include "vtolpilot/core/time.hpp"

namespace vtol {

// EXTENDED_SYS_STATE.landed_state (MAV_LANDED_STATE).
enum class LandedState { kUnknown = 0, kOnGround = 1, kInAir = 2, kTakingOff = 3, kLanding = 4 };

// The flight stack, from HEARTBEAT.autopilot: where the two differ (how a take-off starts, how a
// landing ends) the flight logic does what each expects; unknown is treated like PX4.
enum class FcStack { kUnknown, kPx4, kArduPilot };

// The commands the flight logic sends, as the refusals name them.
enum class FcCommand { kNone, kMode, kArm, kDisarm, kTakeoff };

struct FcState {
  bool link_alive = false;
  bool armed = false;
  LandedState landed = LandedState::kUnknown;
  // The flight controller is in the mode that takes our setpoints (OFFBOARD/GUIDED). Once seen,
  // leaving it means the pilot took over (or, after a hand-back, that it took).
  bool guided = false;
  // Any other sign that the pilot took over (an RC override, a mode change the loop saw).
  bool pilot_override = false;
  // The flight controller refused one of our commands (a COMMAND_ACK addressed to us, for a
  // command we sent and still awaited, not accepted) since the last state; which, and its result.
  bool command_denied = false;
  FcStack stack = FcStack::kUnknown;
  bool land_mode = false;  // in its own land mode (PX4 AUTO.LAND, ArduPilot LAND)
  // Heartbeats whose mode differed from the one before, since the link started: a change
  // before we have control is the pilot's or the ground station's.
  std::uint64_t mode_changes = 0;
  // When the newest HEARTBEAT arrived (our clock): control is asked for only on one newer than
  // the engagement, so that a mode the pilot chose meanwhile is seen first.
  std::optional<TimeUs> heartbeat_us = std::nullopt;
  FcCommand denied_command = FcCommand::kNone;
  std::uint8_t denied_result = 0;  // MAV_RESULT
};

}  // namespace vtol
