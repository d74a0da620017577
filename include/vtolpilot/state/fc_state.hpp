// What the flight controller says of itself, as the flight logic needs it: link, arming, the
// mode that takes our setpoints, its land detector and its answer to our last command. The FC
// link (link/fc_link.hpp) fills it from HEARTBEAT, EXTENDED_SYS_STATE and COMMAND_ACK.
#pragma once

namespace vtol {

// EXTENDED_SYS_STATE.landed_state (MAV_LANDED_STATE).
enum class LandedState { kUnknown = 0, kOnGround = 1, kInAir = 2, kTakingOff = 3, kLanding = 4 };

struct FcState {
  bool link_alive = false;
  bool armed = false;
  LandedState landed = LandedState::kUnknown;
  // The flight controller is in the mode that takes our setpoints (OFFBOARD/GUIDED). Once seen,
  // leaving it means the pilot took over (or, after a hand-back, that it took).
  bool guided = false;
  // Any other sign that the pilot took over (an RC override, a mode change the loop saw).
  bool pilot_override = false;
  // The flight controller refused our last command (COMMAND_ACK not accepted).
  bool command_denied = false;
};

}  // namespace vtol
