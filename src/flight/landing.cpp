// The landing's transitions (FlightLogic::landing): search → align → descend → touchdown →
// landed → disarm → standby. Search flies the box path at h1 until min_fixes fixes in a row;
// align holds over the pad until centred for align_dwell; descend ramps h1 → h2 at descent_rate,
// pausing while the error exceeds pause_error; touchdown ramps below h2 on the sonar height to
// touchdown_push under landed_height and needs landed_dwell of stillness (or the FC's on-ground);
// then disarm_delay before the disarm. The disarm finishes the way each stack expects
// (disarm()): DISARM only while the FC's land detector says on-ground (PX4 refuses it before,
// "temporarily rejected", and disarms by itself after COM_DISARM_LAND); the FC's land mode at
// once on ArduPilot (GUIDED never detects a landing with the setpoint below the ground; LAND
// lands and disarms), on the others when still armed after land_mode_delay; disarmed → hand-back;
// still armed after disarm_timeout → standby in the land mode with a critical warning, never a
// hand-back. Pad lost → lost (failsafes.cpp); the path done without a pad → retry or abort.
#include "vtolpilot/flight/flight_logic.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "flight_tick.hpp"

namespace vtol {

using flight_text::metres;
using flight_text::retry_text;

void FlightLogic::landing(Tick& k) {
  const FlightInput& in = k.in;
  const LandingOptions& lo = options_.landing;
  const FailsafeOptions& fo = options_.failsafe;
  switch (state_) {
    case FlightState::kSearch: {
      if (pad_found(k)) {
        enter(FlightState::kAlign, k, "pad found");
        break;
      }
      const Eigen::Vector2d carrot = search_->point(search_s_m_);
      // The point waits for the vehicle rather than run away from it.
      if ((carrot - k.p_xy()).norm() < options_.controller.max_correction_m()) {
        search_s_m_ += lo.search.speed_m_s * k.dt_s;
      }
      if (search_s_m_ >= search_->length_m()) {
        ++retries_;
        if (retries_ > fo.max_retries) {
          enter(FlightState::kAbort, k, "pad not found", kSeverityWarning);
        } else {
          enter(FlightState::kSearch, k,
                "pad not found, retry " + retry_text(retries_, fo.max_retries), kSeverityWarning);
        }
      }
      break;
    }

    case FlightState::kAlign:
      if (!k.pad.valid) {
        resume_ = FlightState::kAlign;
        enter(FlightState::kLost, k, "pad lost", kSeverityWarning);
      } else if (k.error_m && *k.error_m <= lo.align_tolerance_m) {
        if (!since_us_) since_us_ = in.t_us;
        if (in.t_us - *since_us_ >= lo.align_dwell_us) enter(FlightState::kDescend, k, "centred");
      } else {
        since_us_.reset();
      }
      break;

    case FlightState::kDescend: {
      if (!k.pad.valid) {
        resume_ = FlightState::kDescend;
        enter(FlightState::kLost, k, "pad lost", kSeverityWarning);
        break;
      }
      if (!paused_ && k.error_m && *k.error_m > lo.pause_error_m) {
        paused_ = true;
        k.out.events.push_back(
            {kSeverityInfo, "flight descent paused: error " + metres(*k.error_m)});
      } else if (paused_ && k.error_m && *k.error_m <= lo.align_tolerance_m) {
        paused_ = false;
        k.out.events.push_back({kSeverityInfo, "flight descent resumed"});
      }
      if (!paused_) {
        height_target_m_ = std::max(start_.h2_m, height_target_m_ - lo.descent_rate_m_s * k.dt_s);
      }
      if (k.h_valid && k.h && *k.h <= start_.h2_m + lo.height_tolerance_m) {
        contact_us_.reset();
        land_mode_wait_since_us_.reset();
        v_down_lp_m_s_ = 0.0;
        enter(FlightState::kTouchdown, k, "below h2");
      } else if (!k.h_valid && height_target_m_ <= start_.h2_m) {
        if (!since_us_) since_us_ = in.t_us;
        if (in.t_us - *since_us_ >= fo.height_timeout_us) {
          enter(FlightState::kAbort, k, "no valid height at h2", kSeverityWarning);
        }
      } else {
        since_us_.reset();
      }
      break;
    }

    case FlightState::kTouchdown: {
      if (!k.h_valid && !blind_touchdown(k)) {
        enter(FlightState::kDescend, k, "height lost below h2, back to h2", kSeverityWarning);
        break;
      }
      // On the ground (contact) there is no correcting sideways any more: no pause.
      if (!contact_us_ && !paused_ && k.pad.valid && k.error_m && *k.error_m > lo.pause_error_m) {
        paused_ = true;
        k.out.events.push_back(
            {kSeverityInfo, "flight touchdown paused: error " + metres(*k.error_m)});
      } else if (paused_ && (contact_us_ || !k.pad.valid ||
                             (k.error_m && *k.error_m <= lo.align_tolerance_m))) {
        paused_ = false;
        k.out.events.push_back({kSeverityInfo, "flight touchdown resumed"});
      }
      // The land mode takes over centred (within land_mode_error) on a measured pad, or when
      // land_mode_wait ran out: a vehicle wandering around its setpoint (PX4 SITL's position
      // hold) is handed over as it passes over the pad, not wherever it is — and not while the
      // pad is unseen (PX4 SITL slid 1 m in 3 s with the pad out of sight: it waits to see it).
      bool wait_centring = false;
      if (!land_mode_requested_ && lo.land_mode_height_m > 0 && k.h &&
          *k.h <= lo.land_mode_height_m) {
        if (!land_mode_wait_since_us_) land_mode_wait_since_us_ = in.t_us;
        // Centred on a fix of this tick, not on an estimate coasting through a dropout.
        const bool measured = k.pad.valid && (k.pad.last_update == PadUpdate::kFused ||
                                              k.pad.last_update == PadUpdate::kInitialised);
        const bool centred = measured && k.error_m && *k.error_m <= lo.land_mode_error_m;
        const bool waited = in.t_us - *land_mode_wait_since_us_ >= lo.land_mode_wait_us;
        if (centred || waited) {
          land_mode(k);
          const std::string error = k.error_m ? "error " + metres(*k.error_m) : "";
          k.out.events.push_back(
              {kSeverityInfo,
               "flight touchdown: the last " + metres(*k.h) + " in the FC's land mode, " +
                   (k.pad.valid ? error
                                : "pad not seen" + (error.empty() ? "" : ", last " + error))});
        } else {
          wait_centring = true;
        }
      }
      const double floor_m = lo.landed_height_m - lo.touchdown_push_m;
      if (wait_centring) {
        height_target_m_ = std::max(height_target_m_, lo.land_mode_height_m);
      } else if (!paused_) {
        height_target_m_ = std::max(floor_m, height_target_m_ - lo.touchdown_rate_m_s * k.dt_s);
      }
      const double v_down = in.local->v_ned_m_s.z();
      // τ = 0.3 s: the FC's vertical speed at rest is noisy; a descent is not.
      v_down_lp_m_s_ += std::min(1.0, k.dt_s / 0.3) * (v_down - v_down_lp_m_s_);
      const bool still = std::abs(v_down_lp_m_s_) <= lo.landed_speed_m_s;
      const bool pushed =
          controller_.hold().p_ned_m.z() - in.local->p_ned_m.z() >= 0.5 * lo.touchdown_push_m;
      // Contact: stopped at the landed height, or stopped with the setpoint below while the
      // sonars are blind (closer than their minimum). Not the FC's local z: it drifts by tens of
      // centimetres on the ground (PX4 SITL), which read as a climb would abort the landing.
      const bool blind = !k.h_valid && blind_touchdown(k);
      if (!contact_us_ && still &&
          ((k.h_valid && k.h && *k.h <= lo.landed_height_m) || (blind && pushed))) {
        contact_us_ = in.t_us;
      }
      if (k.h_valid && k.h && *k.h > lo.blind_height_m) contact_us_.reset();  // bounced up
      const bool touching = in.fc.landed == LandedState::kOnGround || (contact_us_ && still) ||
                            (k.h_valid && k.h && still && *k.h <= lo.landed_height_m);
      if (!touching) {
        since_us_.reset();
      } else {
        if (!since_us_) since_us_ = in.t_us;
        if (in.t_us - *since_us_ >= lo.landed_dwell_us) enter(FlightState::kLanded, k, "touchdown");
      }
      break;
    }

    case FlightState::kLanded:
      if (k.in_state_us >= lo.disarm_delay_us) enter(FlightState::kDisarm, k);
      break;

    case FlightState::kDisarm:
      disarm(k);
      break;

    default:
      break;  // not a state of this part
  }
}

void FlightLogic::disarm(Tick& k) {
  const FlightInput& in = k.in;
  const LandingOptions& lo = options_.landing;
  if (!in.fc.armed) {
    hand_back(k);  // disarmed: the pilot's mode again
    enter(FlightState::kStandby, k, "landed and disarmed");
    return;
  }
  if (k.in_state_us >= lo.disarm_timeout_us) {
    // Never a hold armed on the ground: the land mode keeps at it (both stacks disarm in it once
    // their land detector decides); the pilot must know.
    if (!land_mode_requested_ || !in.fc.land_mode) land_mode(k);
    enter(FlightState::kStandby, k,
          "still armed on the ground after " + flight_text::seconds(lo.disarm_timeout_us) +
              (in.fc.land_mode ? ", left in land mode" : ", land mode not confirmed") +
              (in.fc.landed == LandedState::kOnGround ? "" : ", FC land detector undecided") +
              ": disarm it",
          kSeverityCritical);
    left_armed_us_ = in.t_us;
    return;
  }
  const bool stack_lands_itself = in.fc.stack == FcStack::kArduPilot;
  const bool on_ground = in.fc.landed == LandedState::kOnGround;
  // PX4 decided on the ground: our DISARM (or its COM_DISARM_LAND) ends it; undecided after
  // land_mode_delay (in OFFBOARD its detector can take 10 s and more): its own land mode.
  if (!land_mode_requested_ &&
      (stack_lands_itself || (!on_ground && k.in_state_us >= lo.land_mode_delay_us))) {
    land_mode(k);
  } else if (k.retry_due) {
    if (on_ground && !in.fc.land_mode) {
      // PX4: accepted once its land detector decided (a refusal before is "not yet").
      command(k, FlightCommand::kDisarm);
    } else if (land_mode_requested_ && !in.fc.land_mode) {
      land_mode(k);
    }
  }
}

}  // namespace vtol
