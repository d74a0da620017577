// The failsafes. global_failsafes(), before any transition of an engaged state: link lost or the
// pilot taking over → standby at once; abort requested, no local position for position_timeout
// (a shorter gap holds: no transition, the setpoint brakes), a refused command,
// no control given within control_timeout, or a stalled camera in a state that needs it → abort.
// FlightLogic::failsafe(), the failsafe states' transitions: lost holds the position until
// min_fixes fixes in a row resume the state that lost the pad, or lost_timeout sends it back to
// the start (return, at most max_retries times, then abort); return climbs to h1 over the start
// point and searches again (landing) or hovers (take-off); abort and the take-off's hand-back
// first brake to rest (hand_back_max_speed, at most hand_back_brake_time: the FC's own hold
// would stop a moving vehicle as hard as it can), then wait for the FC to leave the mode that
// takes our setpoints, repeating the hand-back (the land mode instead while armed on the
// ground).
#include "vtolpilot/flight/flight_logic.hpp"

#include <cmath>
#include <string>

#include "flight_tick.hpp"

namespace vtol {

using flight_text::retry_text;

namespace {

// "arm (result 4)": which of our commands the FC refused, and how.
std::string refused_text(const FcState& fc) {
  const char* what = "command";
  switch (fc.denied_command) {
    case FcCommand::kMode:
      what = "mode";
      break;
    case FcCommand::kArm:
      what = "arm";
      break;
    case FcCommand::kDisarm:
      what = "disarm";
      break;
    case FcCommand::kTakeoff:
      what = "take-off";
      break;
    case FcCommand::kNone:
      break;
  }
  return std::string(what) + " (result " + std::to_string(fc.denied_result) + ")";
}

}  // namespace

bool FlightLogic::global_failsafes(Tick& k) {
  const FlightInput& in = k.in;
  if (!in.fc.link_alive) {
    enter(FlightState::kStandby, k, "link lost", kSeverityWarning);
    return true;
  }
  const bool returning = state_ == FlightState::kHandBack || state_ == FlightState::kAbort;
  // Our own switch to the land mode at the end of a landing is no takeover.
  const bool landing_itself = land_mode_requested_ && in.fc.land_mode && !returning;
  // A mode change before we had control is the pilot's (or the ground station's): theirs to
  // keep, not ours to override with OFFBOARD / GUIDED a moment later.
  const bool changed_before_control =
      !guided_seen_ && !in.fc.guided && in.fc.mode_changes != mode_changes_at_engage_;
  if (in.fc.pilot_override || changed_before_control ||
      (guided_seen_ && !in.fc.guided && !landing_itself)) {
    if (returning) {
      enter(FlightState::kStandby, k, "control handed back");
    } else {
      enter(FlightState::kStandby, k, "pilot took over", kSeverityWarning);
    }
    return true;
  }
  if (returning) return false;
  if (in.request == FlightRequest::kAbort) {
    enter(FlightState::kAbort, k, "abort requested", kSeverityWarning);
    return true;
  }
  if (in.request != FlightRequest::kNone) {
    k.out.events.push_back(
        {kSeverityInfo, std::string("flight busy: ") + to_string(in.request) + " ignored"});
  }
  if (!in.local) {
    // A gap: hold (the setpoint brakes, no state acts on a position it does not have).
    if (local_seen_us_ && in.t_us - *local_seen_us_ < options_.failsafe.position_timeout_us)
      return true;
    enter(FlightState::kAbort, k, "no local position", kSeverityWarning);
    return true;
  }
  if (in.fc.command_denied && state_ != FlightState::kDisarm) {
    enter(FlightState::kAbort, k, "command refused: " + refused_text(in.fc), kSeverityWarning);
    return true;
  }
  if (control_requested_ && !guided_seen_ &&
      in.t_us - control_request_us_ > options_.failsafe.control_timeout_us) {
    enter(FlightState::kAbort, k, "no control given", kSeverityWarning);
    return true;
  }
  if (camera_stalled(k)) {
    bool needs_camera = false;
    switch (state_) {
      case FlightState::kSearch:
      case FlightState::kAlign:
      case FlightState::kDescend:
      case FlightState::kLost:
      case FlightState::kReturn:
      case FlightState::kArm:
      case FlightState::kHover:
        needs_camera = true;
        break;
      case FlightState::kAscend:
        needs_camera = k.h && *k.h >= options_.takeoff.track_height_m;
        break;
      default:
        break;
    }
    if (needs_camera) {
      enter(FlightState::kAbort, k, "camera stalled", kSeverityWarning);
      return true;
    }
  }
  return false;
}

void FlightLogic::failsafe(Tick& k) {
  const FailsafeOptions& fo = options_.failsafe;
  switch (state_) {
    case FlightState::kHandBack:
    case FlightState::kAbort:
      if (!guided_seen_) {
        // We never had control: the flight controller is in the pilot's mode already.
        enter(FlightState::kStandby, k, "control with the flight controller");
      } else if (!hand_back_us_) {
        if (braked(k)) hand_back(k);  // still braking otherwise: the freeze demand's setpoints
      } else if (k.in.t_us - *hand_back_us_ >= fo.hand_back_timeout_us) {
        enter(FlightState::kStandby, k, "hand-back not confirmed", kSeverityWarning);
      } else if (k.retry_due) {
        hand_back(k);
      }
      break;

    case FlightState::kLost:
      // Back only on min_fixes fixes in a row: after the loss the filter restarts from any fix,
      // and one false detection must not resume a descent.
      if (pad_found(k)) {
        enter(resume_, k, "pad found again");
      } else if (k.in_state_us >= fo.lost_timeout_us) {
        ++retries_;
        if (retries_ > fo.max_retries) {
          enter(FlightState::kAbort, k,
                "pad lost, " + std::to_string(fo.max_retries) + " retries done", kSeverityWarning);
        } else {
          enter(FlightState::kReturn, k, "retry " + retry_text(retries_, fo.max_retries),
                kSeverityWarning);
        }
      }
      break;

    case FlightState::kReturn: {
      if (mission_ == Mission::kLanding && pad_found(k)) {
        enter(FlightState::kAlign, k, "pad found");
        break;
      }
      const bool over = (k.p_xy() - start_xy_).norm() <= fo.return_tolerance_m;
      const bool at_h1 = k.h && std::abs(*k.h - start_.h1_m) <= fo.return_tolerance_m;
      if (over && at_h1) {
        if (mission_ == Mission::kLanding) {
          enter(FlightState::kSearch, k, "search again");
        } else {
          enter(FlightState::kHover, k, "over the start point");
        }
      }
      break;
    }
    default:
      break;  // not a failsafe state
  }
}

}  // namespace vtol
