// The take-off's transitions (FlightLogic::takeoff): arm → ascend → hover → hand-back. Arm waits
// for control and the FC's arming over a pad fix (the arm command itself goes out in step());
// ascend ramps the height target up at ascent_rate to h1, tracking the pad above track_height;
// hover holds for hover_dwell before the hand-back, whose wait is failsafes.cpp's.
#include "vtolpilot/flight/flight_logic.hpp"

#include <algorithm>

#include "flight_tick.hpp"

namespace vtol {

void FlightLogic::takeoff(Tick& k) {
  const FlightInput& in = k.in;
  const LandingOptions& lo = options_.landing;
  switch (state_) {
    case FlightState::kArm:
      if (in.fc.armed && control_requested_) {
        enter(FlightState::kAscend, k, "armed");
      } else if (!in.fc.armed && !k.pad.valid) {
        enter(FlightState::kAbort, k, "no pad fix, not arming", kSeverityWarning);
      } else if (k.in_state_us >= options_.takeoff.arm_timeout_us) {
        enter(FlightState::kAbort, k, "not armed", kSeverityWarning);
      }
      break;

    case FlightState::kAscend:
      height_target_m_ =
          std::min(start_.h1_m, height_target_m_ + options_.takeoff.ascent_rate_m_s * k.dt_s);
      if (k.h && *k.h >= start_.h1_m - lo.height_tolerance_m) {
        enter(FlightState::kHover, k, "at h1");
      } else if (!k.pad.valid && k.h && *k.h >= options_.takeoff.track_height_m) {
        resume_ = FlightState::kAscend;
        enter(FlightState::kLost, k, "pad lost", kSeverityWarning);
      }
      break;

    case FlightState::kHover:
      if (k.in_state_us >= options_.takeoff.hover_dwell_us) {
        enter(FlightState::kHandBack, k, "take-off complete");
      }
      break;

    default:
      break;  // not a state of this part
  }
}

}  // namespace vtol
