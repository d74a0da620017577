// The take-off's transitions (FlightLogic::takeoff): arm → ascend → hover → hand-back. Arm waits
// for control (the FC in our mode) and the FC's arming over a pad fix (the arm command itself
// goes out in step()); ascend ramps the height target up at ascent_rate to h1, tracking the pad
// above track_height — on ArduPilot after its own NAV_TAKEOFF (sent entering ascend, repeated
// while its land detector still says on-ground), with the setpoints withheld until airborne;
// hover holds for hover_dwell before the hand-back, whose wait is failsafes.cpp's.
// Ascend and hover abort (climb_failed) when the FC is not armed any more, when the vehicle has
// not risen climb_min by the local position within climb_timeout, or, in hover, when the FC
// says it is on the ground: a take-off that did not happen is never reported complete.
#include "vtolpilot/flight/flight_logic.hpp"

#include <algorithm>

#include "flight_tick.hpp"

namespace vtol {

bool FlightLogic::climb_failed(Tick& k) {
  const FlightInput& in = k.in;
  const TakeoffOptions& to = options_.takeoff;
  if (!in.fc.armed) {
    enter(FlightState::kAbort, k, "disarmed by the flight controller", kSeverityWarning);
    return true;
  }
  const double risen_m = climb_start_z_ned_m_ - in.local->p_ned_m.z();
  if (risen_m >= to.climb_min_m) climbed_ = true;
  if (!climbed_ && state_ == FlightState::kAscend && k.in_state_us >= to.climb_timeout_us) {
    enter(FlightState::kAbort, k, "no climb within " + flight_text::seconds(to.climb_timeout_us),
          kSeverityWarning);
    return true;
  }
  if (state_ == FlightState::kHover && in.fc.landed == LandedState::kOnGround) {
    enter(FlightState::kAbort, k, "on the ground in hover", kSeverityWarning);
    return true;
  }
  return false;
}

void FlightLogic::takeoff(Tick& k) {
  const FlightInput& in = k.in;
  const LandingOptions& lo = options_.landing;
  switch (state_) {
    case FlightState::kArm:
      if (in.fc.armed && control_requested_ && in.fc.guided) {
        enter(FlightState::kAscend, k, "armed");
      } else if (!in.fc.armed && !k.pad.valid) {
        enter(FlightState::kAbort, k, "no pad fix, not arming", kSeverityWarning);
      } else if (k.in_state_us >= options_.takeoff.arm_timeout_us) {
        enter(FlightState::kAbort, k, "not armed", kSeverityWarning);
      }
      break;

    case FlightState::kAscend:
      if (climb_failed(k)) break;
      if (in.fc.stack == FcStack::kArduPilot && !climbed_ &&
          in.fc.landed == LandedState::kOnGround && k.retry_due) {
        k.out.takeoff_altitude_m = start_.h1_m;
        command(k, FlightCommand::kTakeoff);  // not off yet: again (it is idempotent there)
      }
      height_target_m_ =
          std::min(start_.h1_m, height_target_m_ + options_.takeoff.ascent_rate_m_s * k.dt_s);
      if (climbed_ && k.h && *k.h >= start_.h1_m - lo.height_tolerance_m) {
        enter(FlightState::kHover, k, "at h1");
      } else if (!k.pad.valid && k.h && *k.h >= options_.takeoff.track_height_m) {
        resume_ = FlightState::kAscend;
        enter(FlightState::kLost, k, "pad lost", kSeverityWarning);
      }
      break;

    case FlightState::kHover:
      if (climb_failed(k)) break;
      if (k.in_state_us >= options_.takeoff.hover_dwell_us) {
        if (mission_ == Mission::kFollow) {
          enter(FlightState::kFollow, k, "take-off complete, following the terrain");
        } else {
          enter(FlightState::kHandBack, k, "take-off complete");
        }
      }
      break;

    default:
      break;  // not a state of this part
  }
}

}  // namespace vtol
