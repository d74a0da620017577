#include "vtolpilot/flight/flight_logic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "flight_tick.hpp"

namespace vtol {

const char* to_string(FlightState state) {
  switch (state) {
    case FlightState::kStandby:
      return "standby";
    case FlightState::kSearch:
      return "search";
    case FlightState::kAlign:
      return "align";
    case FlightState::kDescend:
      return "descend";
    case FlightState::kTouchdown:
      return "touchdown";
    case FlightState::kLanded:
      return "landed";
    case FlightState::kDisarm:
      return "disarm";
    case FlightState::kArm:
      return "arm";
    case FlightState::kAscend:
      return "ascend";
    case FlightState::kHover:
      return "hover";
    case FlightState::kHandBack:
      return "hand-back";
    case FlightState::kLost:
      return "lost";
    case FlightState::kReturn:
      return "return";
    case FlightState::kAbort:
      return "abort";
    case FlightState::kFollow:
      return "follow";
  }
  return "unknown";
}

const char* to_string(FlightRequest request) {
  switch (request) {
    case FlightRequest::kNone:
      return "none";
    case FlightRequest::kLand:
      return "land";
    case FlightRequest::kTakeoff:
      return "takeoff";
    case FlightRequest::kAbort:
      return "abort";
    case FlightRequest::kFollow:
      return "follow";
  }
  return "unknown";
}

const char* to_string(FlightCommand command) {
  switch (command) {
    case FlightCommand::kRequestControl:
      return "request-control";
    case FlightCommand::kArm:
      return "arm";
    case FlightCommand::kDisarm:
      return "disarm";
    case FlightCommand::kHandBack:
      return "hand-back";
    case FlightCommand::kLandMode:
      return "land-mode";
    case FlightCommand::kTakeoff:
      return "takeoff";
  }
  return "unknown";
}

FlightStart default_start(const LandingOptions& options, const Eigen::Vector3d& p_ned_m) {
  FlightStart s;
  s.p_ned_m = p_ned_m;
  s.h1_m = options.h1_m;
  s.h2_m = options.h2_m;
  return s;
}

namespace flight_text {

std::string metres(double value_m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", value_m);
  return buf;
}

std::string seconds(TimeUs t_us) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f s", us_to_s(t_us));
  return buf;
}

std::string retry_text(int retries, int max_retries) {
  return std::to_string(retries) + "/" + std::to_string(max_retries);
}

}  // namespace flight_text

FlightLogic::FlightLogic(const FlightOptions& options)
    : options_(options),
      pad_filter_(options.pad_filter),
      fc_bias_(options.fc_bias),
      controller_(options.controller),
      height_switch_(options.terrain.sources),
      terrain_pid_(options.terrain.pid) {}

void FlightLogic::command(Tick& k, FlightCommand c) {
  k.out.commands.push_back(c);
  if (c != FlightCommand::kRequestControl) last_command_us_ = k.in.t_us;
}

void FlightLogic::enter(FlightState next, Tick& k, const std::string& reason, Severity severity) {
  const FlightState from = state_;
  state_ = next;
  entered_us_ = k.in.t_us;
  since_us_.reset();
  last_command_us_.reset();
  k.out.changed = true;
  left_armed_us_.reset();
  k.out.events.push_back(
      {severity, std::string("flight ") + to_string(next) + (reason.empty() ? "" : ": " + reason)});
  const bool have_local = k.in.local.has_value();
  switch (next) {
    case FlightState::kStandby:
      controller_.stop();
      mission_ = Mission::kNone;
      control_requested_ = false;
      guided_seen_ = false;
      land_mode_requested_ = false;
      withheld_ = false;
      paused_ = false;
      break;
    case FlightState::kSearch:
      search_.emplace(have_local ? k.p_xy() : start_xy_, start_xy_, options_.landing.search);
      search_s_m_ = 0.0;
      height_target_m_ = start_.h1_m;
      break;
    case FlightState::kAlign:
      break;
    case FlightState::kDescend:
      paused_ = false;
      break;
    case FlightState::kTouchdown:
      paused_ = false;
      if (k.h) height_target_m_ = std::min(height_target_m_, *k.h);
      break;
    case FlightState::kLanded:
      break;
    case FlightState::kDisarm:
      break;  // disarm() decides on the next tick what this stack needs
    case FlightState::kArm:
      break;
    case FlightState::kAscend:
      height_target_m_ = k.h ? *k.h : 0.0;
      if (from != FlightState::kArm) break;  // resumed after a lost pad: in the air already
      climb_start_z_ned_m_ = have_local ? k.in.local->p_ned_m.z() : 0.0;
      climbed_ = false;
      if (k.in.fc.stack == FcStack::kArduPilot) {
        // GUIDED ignores position targets while landed: its own take-off first.
        k.out.takeoff_altitude_m = start_.h1_m;
        command(k, FlightCommand::kTakeoff);
      }
      break;
    case FlightState::kHover:
      height_target_m_ = start_.h1_m;
      break;
    case FlightState::kHandBack:
    case FlightState::kAbort:
      hand_back_us_.reset();
      if (braked(k)) {
        hand_back(k);
      } else {
        k.out.events.push_back(
            {kSeverityInfo, "flight braking before the hand-back: " +
                                flight_text::metres(k.in.local->v_ned_m_s.head<2>().norm()) +
                                "/s"});
      }
      break;
    case FlightState::kLost:
      if (have_local) hold_xy_ = k.p_xy();
      if (k.h) height_target_m_ = *k.h;
      break;
    case FlightState::kReturn:
      height_target_m_ = start_.h1_m;
      break;
    case FlightState::kFollow:
      start_follow(k);
      break;
  }
}

bool FlightLogic::pad_found(const Tick& k) const {
  return k.pad.valid && k.pad.fixes_in_row >= options_.landing.min_fixes;
}

bool FlightLogic::camera_stalled(const Tick& k) const {
  return !k.in.last_frame_us ||
         k.in.t_us - *k.in.last_frame_us > options_.failsafe.camera_timeout_us;
}

bool FlightLogic::blind_touchdown(const Tick& k) const {
  if (state_ == FlightState::kLanded || state_ == FlightState::kDisarm) return true;
  // The sonars went blind near the ground (their minimum range), not dead higher up: the last
  // valid height was at most a tick's descent (height_tolerance) above blind_height.
  return state_ == FlightState::kTouchdown && !k.h_valid &&
         (contact_us_ || (last_valid_height_m_ &&
                          *last_valid_height_m_ <= options_.landing.blind_height_m +
                                                       options_.landing.height_tolerance_m));
}

bool FlightLogic::armed_on_ground(const Tick& k) const {
  if (!k.in.fc.armed) return false;
  return k.in.fc.landed == LandedState::kOnGround ||
         (k.h && *k.h <= options_.landing.landed_height_m);
}

bool FlightLogic::braked(const Tick& k) const {
  const FailsafeOptions& fo = options_.failsafe;
  if (!k.in.local || !guided_seen_ || armed_on_ground(k)) return true;
  if (k.in.t_us - entered_us_ >= fo.hand_back_brake_time_us) return true;
  // The setpoint at rest too: the vehicle would otherwise follow it on into the FC's hold.
  return k.in.local->v_ned_m_s.head<2>().norm() <= fo.hand_back_max_speed_m_s &&
         controller_.setpoint_velocity().norm() <= fo.hand_back_max_speed_m_s;
}

void FlightLogic::hand_back(Tick& k) {
  if (!hand_back_us_) hand_back_us_ = k.in.t_us;
  if (armed_on_ground(k)) {
    land_mode(k);  // a hold armed on the ground could sit there armed: the land mode disarms
  } else {
    command(k, FlightCommand::kHandBack);
  }
}

void FlightLogic::land_mode(Tick& k) {
  land_mode_requested_ = true;
  command(k, FlightCommand::kLandMode);
}

bool FlightLogic::withhold_setpoints(const Tick& k) const {
  if (k.in.fc.stack != FcStack::kArduPilot || mission_ != Mission::kTakeoff) return false;
  if (state_ != FlightState::kArm && state_ != FlightState::kAscend) return false;
  const LandedState l = k.in.fc.landed;
  const bool airborne = climbed_ || l == LandedState::kInAir || l == LandedState::kTakingOff;
  return state_ == FlightState::kArm || !airborne;
}

void FlightLogic::handle_request(Tick& k) {
  const FlightInput& in = k.in;
  if (in.request == FlightRequest::kNone) return;
  if (in.request == FlightRequest::kAbort) {
    k.out.events.push_back({kSeverityInfo, "flight abort: not engaged"});
    return;
  }
  const bool land = in.request == FlightRequest::kLand;
  const bool follow = in.request == FlightRequest::kFollow;
  // Terrain following starts where the vehicle is when it flies, else with a take-off.
  const bool airborne =
      in.fc.armed && (in.fc.landed == LandedState::kInAir ||
                      (in.fc.landed == LandedState::kUnknown && k.h &&
                       *k.h > options_.landing.landed_height_m + options_.landing.blind_height_m));
  const bool follow_in_air = follow && airborne;
  const std::string what = land     ? "land refused: "
                           : follow ? "terrain following refused: "
                                    : "take-off refused: ";
  std::string why;
  if (!in.may_engage) {
    why = in.engage_blocker.empty() ? "vtolpilot not ready" : in.engage_blocker;
  } else if (!in.fc.link_alive) {
    why = "no flight controller link";
  } else if (!in.local) {
    why = "no local position";
  } else if (!in.attitude) {
    why = "no attitude";
  } else if (camera_stalled(k)) {
    why = "camera stalled";
  } else if (follow && options_.terrain.mission.pattern == "file" && in.mission.empty()) {
    why = "no mission waypoints";
  } else if (follow_in_air && !(terrain_choice_ && terrain_choice_->valid)) {
    why = "no height above the terrain";
  } else if (follow_in_air) {
    // flying, with a height: nothing of the take-off's to check
  } else if (land && (!in.fc.armed || in.fc.landed == LandedState::kOnGround)) {
    why = "not flying";
  } else if (!land &&
             (in.fc.landed == LandedState::kInAir || in.fc.landed == LandedState::kTakingOff ||
              in.fc.landed == LandedState::kLanding)) {
    why = "not on the ground";
  } else if (!land && !pad_found(k)) {
    why = "no pad fix";
  } else if (!(in.start.h1_m > in.start.h2_m && in.start.h2_m > options_.landing.landed_height_m)) {
    why = "need h1 > h2 > landed_height";
  }
  if (!why.empty()) {
    k.out.events.push_back({kSeverityWarning, what + why});
    return;
  }
  mission_ = land ? Mission::kLanding : follow ? Mission::kFollow : Mission::kTakeoff;
  follow_waypoints_ = in.mission;
  start_ = in.start;
  start_xy_ = land ? Eigen::Vector2d(in.start.p_ned_m.head<2>()) : k.pad.p_ned_m;
  if (land) {
    // A pad tracked before the request was picked without knowing where to look (a decoy as
    // likely as the pad): the landing's pad is found anew, nearest the request's point.
    pad_filter_.forget();
    k.pad = pad_filter_.estimate(in.t_us);
  }
  retries_ = 0;
  engaged_us_ = in.t_us;
  control_requested_ = false;
  guided_seen_ = in.fc.guided;
  mode_changes_at_engage_ = in.fc.mode_changes;
  if (!in.height.valid) {
    ground_z_ned_m_ = in.start.p_ned_m.z();
    k.h = *ground_z_ned_m_ - in.local->p_ned_m.z();
  }
  controller_.start(in.t_us, *in.local, in.attitude->yaw_rad);
  if (follow_in_air) {
    enter(FlightState::kFollow, k, "terrain following engaged");
  } else if (follow) {
    enter(FlightState::kArm, k, "terrain following engaged: take-off first");
  } else {
    enter(land ? FlightState::kSearch : FlightState::kArm, k,
          land ? "landing engaged" : "take-off engaged");
  }
}

void FlightLogic::transition(Tick& k) {
  k.in_state_us = k.in.t_us - entered_us_;
  k.retry_due =
      !last_command_us_ || k.in.t_us - *last_command_us_ >= options_.failsafe.command_retry_us;
  switch (state_) {
    case FlightState::kStandby:
      break;
    case FlightState::kSearch:
    case FlightState::kAlign:
    case FlightState::kDescend:
    case FlightState::kTouchdown:
    case FlightState::kLanded:
    case FlightState::kDisarm:
      landing(k);  // landing.cpp
      break;
    case FlightState::kArm:
    case FlightState::kAscend:
    case FlightState::kHover:
      takeoff(k);  // takeoff.cpp
      break;
    case FlightState::kHandBack:  // the take-off's end waits for the FC as an abort does
    case FlightState::kAbort:
    case FlightState::kLost:
    case FlightState::kReturn:
      failsafe(k);  // failsafes.cpp
      break;
    case FlightState::kFollow:
      follow(k);  // follow.cpp
      break;
  }
}

namespace {
constexpr TimeUs kBlindHoldAfterUs = 300'000;  // no fix for this long: hold, not extrapolate
}  // namespace

Demand FlightLogic::demand(Tick& k) {
  Demand d;
  const TakeoffOptions& to = options_.takeoff;
  auto pad = [&d, &k] {
    d.horizontal = Demand::Horizontal::kPad;
    d.xy_ned_m = k.pad.p_ned_m;
    d.pad_velocity_ned_m_s = k.pad.v_ned_m_s;
  };
  auto stand = [&d, &k] {  // on the ground: the vehicle's own position, nothing to correct
    d.horizontal = Demand::Horizontal::kPoint;
    d.xy_ned_m = k.p_xy();
    d.correct_bias = false;
  };
  auto point = [&d](const Eigen::Vector2d& xy) {
    d.horizontal = Demand::Horizontal::kPoint;
    d.xy_ned_m = xy;
  };
  auto height = [&d, &k](double target_m) {
    if (!k.h) return;
    d.vertical = Demand::Vertical::kHeight;
    d.height_target_m = target_m;
    d.height_m = *k.h;
  };
  switch (state_) {
    case FlightState::kSearch:
      point(search_->point(search_s_m_));
      height(height_target_m_);
      break;
    case FlightState::kAlign:
    case FlightState::kDescend:
      pad();
      height(height_target_m_);
      break;
    case FlightState::kTouchdown:
      if (contact_us_ && k.in.local) {
        // On the ground: nowhere to go sideways (a horizontal setpoint there tilts the vehicle
        // against its legs), keep pushing down.
        stand();
      } else if (k.pad.initialised && k.pad.fix_age_us && *k.pad.fix_age_us > kBlindHoldAfterUs &&
                 !k.in.flow) {
        // Blind in the last half metre (the pad overfills the view) with no flow to measure the
        // drift: where the pad was last seen. Extrapolating the drift rate the filter last had
        // walked the setpoint 0.3-0.5 m in the 2-5 s to contact against PX4 SITL, whose
        // estimate's rate changes within seconds.
        point(k.pad.p_ned_m - k.pad.v_ned_m_s * us_to_s(*k.pad.fix_age_us));
      } else if (k.pad.initialised) {
        // The pad fills the view close to the ground: its prediction (drift from flow) carries on.
        pad();
      }
      if ((contact_us_ || (!k.h_valid && blind_touchdown(k))) && k.in.local) {
        // Blind or down: the height from the FC's local z is not to be trusted there (it drifts
        // by tens of centimetres standing still, PX4 SITL); push touchdown_push below where the
        // vehicle is, whatever that estimate says, never towards a z it may think is below it.
        d.vertical = Demand::Vertical::kZ;
        d.z_ned_m = k.in.local->p_ned_m.z() + options_.landing.touchdown_push_m;
      } else {
        height(height_target_m_);
      }
      break;
    case FlightState::kAscend:
      if (!climbed_ && k.in.local) {
        // Still on its legs: never a sideways setpoint (a position loop tilts a vehicle standing
        // on the ground against it: 15-17° in PX4 SITL with its 0.1-0.3 m estimate drift); the
        // pad from climb_min up.
        stand();
      } else if (k.pad.valid || (k.pad.initialised && k.h && *k.h < to.track_height_m)) {
        pad();
      } else {
        point(start_xy_);
      }
      height(height_target_m_);
      break;
    case FlightState::kHover:
      if (k.pad.valid) {
        pad();
      } else {
        point(start_xy_);
      }
      height(height_target_m_);
      break;
    case FlightState::kLost:
      point(hold_xy_);
      height(height_target_m_);
      break;
    case FlightState::kReturn:
      point(start_xy_);
      height(height_target_m_);
      break;
    case FlightState::kLanded:
    case FlightState::kDisarm:
      if (k.in.local) stand();
      break;
    case FlightState::kFollow:
      follow_demand(k, d);  // follow.cpp
      break;
    case FlightState::kStandby:
    case FlightState::kArm:
    case FlightState::kHandBack:
    case FlightState::kAbort:
      break;  // freeze: hold the setpoint where it is
  }
  // Never below h2 without a valid height (except the final metres the sonars cannot see).
  // Terrain following has its own sources (the ground's z under it changes as it flies).
  if (!k.h_valid && ground_z_ned_m_ && !blind_touchdown(k) && state_ != FlightState::kFollow) {
    d.max_z_ned_m = *ground_z_ned_m_ - start_.h2_m;
  }
  d.fc_velocity_bias_m_s = k.fc_bias;
  return d;
}

void FlightLogic::shift_frame(Tick& k, const Eigen::Vector3d& d_ned_m) {
  // The world did not move, its coordinates did: everything held in the FC's local frame is
  // re-expressed, so the vehicle is asked to stay where it is, not to fly the jump.
  const Eigen::Vector2d d_ne = d_ned_m.head<2>();
  pad_filter_.shift(d_ne);
  controller_.shift(d_ned_m);
  start_.p_ned_m += d_ned_m;
  start_xy_ += d_ne;
  hold_xy_ += d_ne;
  if (search_) search_->shift(d_ne);
  if (ground_z_ned_m_) *ground_z_ned_m_ += d_ned_m.z();
  climb_start_z_ned_m_ += d_ned_m.z();
  for (MissionWaypoint& w : follow_waypoints_) w.ne_m += d_ne;
  mission_tracker_.shift(d_ne);
  if (state_ != FlightState::kStandby) {
    k.out.events.push_back({kSeverityWarning, "flight controller's local position jumped " +
                                                  flight_text::metres(d_ned_m.norm()) +
                                                  ": setpoints and pad moved with it"});
  }
}

FlightOutput FlightLogic::step(const FlightInput& in) {
  FlightOutput out;
  Tick k(in, out);
  k.dt_s = prev_t_us_ && in.t_us > *prev_t_us_ ? us_to_s(in.t_us - *prev_t_us_) : 0.0;
  if (in.local_frame_shift_ned_m) shift_frame(k, *in.local_frame_shift_ned_m);
  k.pad = pad_filter_.step(in.t_us, in.pad, in.flow);
  k.fc_bias = fc_bias_.step(in.t_us, in.flow);
  k.h_valid = in.height.valid;
  if (in.height.valid && in.local) {
    ground_z_ned_m_ = in.local->p_ned_m.z() + in.height.height_m;
    last_valid_height_m_ = in.height.height_m;
  }
  if (in.height.valid) {
    k.h = in.height.height_m;
  } else if (ground_z_ned_m_ && in.local) {
    k.h = *ground_z_ned_m_ - in.local->p_ned_m.z();
  }
  if (k.pad.initialised && in.local) k.error_m = (k.pad.p_ned_m - k.p_xy()).norm();
  terrain_choice_ = height_switch_.step(in.t_us, in.terrain_heights);
  if (state_ != FlightState::kStandby && in.fc.guided) guided_seen_ = true;
  if (in.local) local_seen_us_ = in.t_us;

  if (state_ == FlightState::kStandby && left_armed_us_ && !in.fc.armed) {
    // The warning's end: PX4's land detector can take seconds more than disarm_timeout.
    out.events.push_back({kSeverityInfo, "flight standby: landed and disarmed, " +
                                             flight_text::seconds(in.t_us - *left_armed_us_) +
                                             " after the warning"});
    left_armed_us_.reset();
  }
  if (state_ == FlightState::kStandby) {
    handle_request(k);
  } else if (!global_failsafes(k)) {
    transition(k);
  }
  if (state_ != FlightState::kStandby && in.fc.guided) guided_seen_ = true;

  const bool engaged = state_ != FlightState::kStandby;
  // Control only once the FC has told its mode since we engaged (a pilot's switch meanwhile is
  // then seen and kept, not overridden).
  const bool mode_told = !in.fc.heartbeat_us || *in.fc.heartbeat_us > engaged_us_;
  const bool may_ask = engaged && state_ != FlightState::kAbort && state_ != FlightState::kHandBack;
  if (may_ask && !control_requested_ && mode_told &&
      in.t_us - engaged_us_ >= options_.failsafe.control_request_delay_us) {
    command(k, FlightCommand::kRequestControl);
    control_requested_ = true;
    control_request_us_ = control_attempt_us_ = in.t_us;
  } else if (may_ask && control_requested_ && !guided_seen_ && in.fc.heartbeat_us &&
             *in.fc.heartbeat_us > control_attempt_us_ &&
             in.t_us - control_attempt_us_ >= options_.failsafe.command_retry_us) {
    // MAVLink's command protocol: unanswered, the request goes again — only once a HEARTBEAT
    // newer than the last attempt has told the FC's mode: still not ours (guided_seen_ would
    // be set), and untouched (a mode change before control was ours is the pilot's, and the
    // failsafes have let go already).
    command(k, FlightCommand::kRequestControl);
    control_attempt_us_ = in.t_us;
  }
  if (state_ == FlightState::kArm && control_requested_ && !in.fc.armed && k.pad.valid &&
      (!last_command_us_ || in.t_us - *last_command_us_ >= options_.failsafe.command_retry_us)) {
    command(k, FlightCommand::kArm);
  }

  const bool withhold = engaged && withhold_setpoints(k);
  // Until the FC follows (its mode ours), the setpoints stream from where the vehicle is: a
  // profile run on meanwhile would meet the FC as a step when control comes.
  const bool control_not_ours = engaged && !guided_seen_;
  if (engaged && in.local && in.attitude && (withhold || withheld_ || control_not_ours)) {
    // ArduPilot's own take-off climbs: the controller waits at the vehicle, and resumes from
    // where it is once airborne, the ramp with it (not back down at the pad).
    controller_.start(in.t_us, *in.local, in.attitude->yaw_rad);
    out.setpoint_at_vehicle = true;
    if (k.h && state_ == FlightState::kAscend) height_target_m_ = std::max(height_target_m_, *k.h);
  }
  withheld_ = withhold;
  if (engaged && !withhold) {
    if (in.local) {
      out.setpoint = controller_.step(in.t_us, *in.local, in.attitude, demand(k), &out.controller);
    } else {
      out.setpoint = controller_.brake(in.t_us, &out.controller);
    }
  }

  out.state = state_;
  out.engaged = engaged;
  out.local = in.local;
  out.attitude = in.attitude;
  out.pad = k.pad;
  if (engaged && mission_ != Mission::kFollow) {
    out.expected_pad_ne_m = k.pad.initialised ? k.pad.p_ned_m : start_xy_;
  }
  out.fc_bias_m_s = k.fc_bias;
  out.height_m = k.h;
  out.height_valid = k.h_valid;
  out.ground_z_ned_m = ground_z_ned_m_;
  if (engaged) out.height_target_m = height_target_m_;
  out.horizontal_error_m = k.error_m;
  out.descent_paused = paused_;
  out.retries = std::min(retries_, options_.failsafe.max_retries);  // made, not the one refused
  if (state_ == FlightState::kFollow) {
    out.terrain_readings = in.terrain_heights;
    out.terrain_height = terrain_choice_;
    out.mission = k.mission;
    out.terrain_pid = k.terrain_pid;
  }
  prev_t_us_ = in.t_us;
  return out;
}

}  // namespace vtol
