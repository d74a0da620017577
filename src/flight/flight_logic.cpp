#include "vtolpilot/flight/flight_logic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vtolpilot/link/mavlink.hpp"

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

namespace {

constexpr std::uint8_t kInfo = mavlink::kMavSeverityInfo;
constexpr std::uint8_t kWarning = mavlink::kMavSeverityWarning;

std::string metres(double value_m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", value_m);
  return buf;
}

std::string retry_text(int retries, int max_retries) {
  return std::to_string(retries) + "/" + std::to_string(max_retries);
}

}  // namespace

struct FlightLogic::Tick {
  Tick(const FlightInput& input, FlightOutput& output) : in(input), out(output) {}
  const FlightInput& in;
  FlightOutput& out;
  double dt_s = 0.0;
  PadEstimate pad;
  bool h_valid = false;
  std::optional<double> h;
  std::optional<double> error_m;

  Eigen::Vector2d p_xy() const { return in.local->p_ned_m.head<2>(); }
};

FlightLogic::FlightLogic(const FlightOptions& options)
    : options_(options), pad_filter_(options.pad_filter), controller_(options.controller) {}

void FlightLogic::command(Tick& k, FlightCommand c) {
  k.out.commands.push_back(c);
  if (c != FlightCommand::kRequestControl) last_command_us_ = k.in.t_us;
}

void FlightLogic::enter(FlightState next, Tick& k, const std::string& reason,
                        std::uint8_t severity) {
  state_ = next;
  entered_us_ = k.in.t_us;
  since_us_.reset();
  last_command_us_.reset();
  k.out.changed = true;
  k.out.events.push_back(
      {severity, std::string("flight ") + to_string(next) + (reason.empty() ? "" : ": " + reason)});
  const bool have_local = k.in.local.has_value();
  switch (next) {
    case FlightState::kStandby:
      controller_.stop();
      mission_ = Mission::kNone;
      control_requested_ = false;
      guided_seen_ = false;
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
      command(k, FlightCommand::kDisarm);
      break;
    case FlightState::kArm:
      break;
    case FlightState::kAscend:
      height_target_m_ = k.h ? *k.h : 0.0;
      break;
    case FlightState::kHover:
      height_target_m_ = start_.h1_m;
      break;
    case FlightState::kHandBack:
    case FlightState::kAbort:
      command(k, FlightCommand::kHandBack);
      break;
    case FlightState::kLost:
      if (have_local) hold_xy_ = k.p_xy();
      if (k.h) height_target_m_ = *k.h;
      break;
    case FlightState::kReturn:
      height_target_m_ = start_.h1_m;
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
  return state_ == FlightState::kTouchdown && !k.h_valid && last_valid_height_m_ &&
         *last_valid_height_m_ <=
             options_.landing.blind_height_m + options_.landing.height_tolerance_m;
}

void FlightLogic::handle_request(Tick& k) {
  const FlightInput& in = k.in;
  if (in.request == FlightRequest::kNone) return;
  if (in.request == FlightRequest::kAbort) {
    k.out.events.push_back({kInfo, "flight abort: not engaged"});
    return;
  }
  const bool land = in.request == FlightRequest::kLand;
  const std::string what = land ? "land refused: " : "take-off refused: ";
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
    k.out.events.push_back({kWarning, what + why});
    return;
  }
  mission_ = land ? Mission::kLanding : Mission::kTakeoff;
  start_ = in.start;
  start_xy_ = land ? Eigen::Vector2d(in.start.p_ned_m.head<2>()) : k.pad.p_ned_m;
  retries_ = 0;
  engaged_us_ = in.t_us;
  control_requested_ = false;
  guided_seen_ = in.fc.guided;
  if (!in.height.valid) {
    ground_z_ned_m_ = in.start.p_ned_m.z();
    k.h = *ground_z_ned_m_ - in.local->p_ned_m.z();
  }
  controller_.start(in.t_us, *in.local, in.attitude->yaw_rad);
  enter(land ? FlightState::kSearch : FlightState::kArm, k,
        land ? "landing engaged" : "take-off engaged");
}

bool FlightLogic::global_failsafes(Tick& k) {
  const FlightInput& in = k.in;
  if (!in.fc.link_alive) {
    enter(FlightState::kStandby, k, "link lost", kWarning);
    return true;
  }
  const bool returning = state_ == FlightState::kHandBack || state_ == FlightState::kAbort;
  if (in.fc.pilot_override || (guided_seen_ && !in.fc.guided)) {
    if (returning) {
      enter(FlightState::kStandby, k, "control handed back");
    } else {
      enter(FlightState::kStandby, k, "pilot took over", kWarning);
    }
    return true;
  }
  if (returning) return false;
  if (in.request == FlightRequest::kAbort) {
    enter(FlightState::kAbort, k, "abort requested", kWarning);
    return true;
  }
  if (in.request != FlightRequest::kNone) {
    k.out.events.push_back(
        {kInfo, std::string("flight busy: ") + to_string(in.request) + " ignored"});
  }
  if (!in.local) {
    enter(FlightState::kAbort, k, "no local position", kWarning);
    return true;
  }
  if (in.fc.command_denied && state_ != FlightState::kDisarm) {
    enter(FlightState::kAbort, k, "command refused", kWarning);
    return true;
  }
  if (control_requested_ && !guided_seen_ &&
      in.t_us - control_request_us_ > options_.failsafe.control_timeout_us) {
    enter(FlightState::kAbort, k, "no control given", kWarning);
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
      enter(FlightState::kAbort, k, "camera stalled", kWarning);
      return true;
    }
  }
  return false;
}

void FlightLogic::transition(Tick& k) {
  const FlightInput& in = k.in;
  const LandingOptions& lo = options_.landing;
  const FailsafeOptions& fo = options_.failsafe;
  const TimeUs in_state_us = in.t_us - entered_us_;
  const bool retry_due = !last_command_us_ || in.t_us - *last_command_us_ >= fo.command_retry_us;
  switch (state_) {
    case FlightState::kStandby:
      break;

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
          enter(FlightState::kAbort, k, "pad not found", kWarning);
        } else {
          enter(FlightState::kSearch, k,
                "pad not found, retry " + retry_text(retries_, fo.max_retries), kWarning);
        }
      }
      break;
    }

    case FlightState::kAlign:
      if (!k.pad.valid) {
        resume_ = FlightState::kAlign;
        enter(FlightState::kLost, k, "pad lost", kWarning);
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
        enter(FlightState::kLost, k, "pad lost", kWarning);
        break;
      }
      if (!paused_ && k.error_m && *k.error_m > lo.pause_error_m) {
        paused_ = true;
        k.out.events.push_back({kInfo, "flight descent paused: error " + metres(*k.error_m)});
      } else if (paused_ && k.error_m && *k.error_m <= lo.align_tolerance_m) {
        paused_ = false;
        k.out.events.push_back({kInfo, "flight descent resumed"});
      }
      if (!paused_) {
        height_target_m_ = std::max(start_.h2_m, height_target_m_ - lo.descent_rate_m_s * k.dt_s);
      }
      if (k.h_valid && k.h && *k.h <= start_.h2_m + lo.height_tolerance_m) {
        enter(FlightState::kTouchdown, k, "below h2");
      } else if (!k.h_valid && height_target_m_ <= start_.h2_m) {
        if (!since_us_) since_us_ = in.t_us;
        if (in.t_us - *since_us_ >= fo.height_timeout_us) {
          enter(FlightState::kAbort, k, "no valid height at h2", kWarning);
        }
      } else {
        since_us_.reset();
      }
      break;
    }

    case FlightState::kTouchdown: {
      if (!k.h_valid && !blind_touchdown(k)) {
        enter(FlightState::kDescend, k, "height lost below h2, back to h2", kWarning);
        break;
      }
      if (!paused_ && k.pad.valid && k.error_m && *k.error_m > lo.pause_error_m) {
        paused_ = true;
        k.out.events.push_back({kInfo, "flight touchdown paused: error " + metres(*k.error_m)});
      } else if (paused_ && (!k.pad.valid || (k.error_m && *k.error_m <= lo.align_tolerance_m))) {
        paused_ = false;
        k.out.events.push_back({kInfo, "flight touchdown resumed"});
      }
      const double floor_m = lo.landed_height_m - lo.touchdown_push_m;
      if (!paused_) {
        height_target_m_ = std::max(floor_m, height_target_m_ - lo.touchdown_rate_m_s * k.dt_s);
      }
      const double v_down = in.local->v_ned_m_s.z();
      const bool still = std::abs(v_down) <= lo.landed_speed_m_s;
      const bool pushed =
          controller_.hold().p_ned_m.z() - in.local->p_ned_m.z() >= 0.5 * lo.touchdown_push_m;
      const bool touching =
          in.fc.landed == LandedState::kOnGround ||
          (k.h && still && (*k.h <= lo.landed_height_m || (*k.h <= lo.blind_height_m && pushed)));
      if (!touching) {
        since_us_.reset();
      } else {
        if (!since_us_) since_us_ = in.t_us;
        if (in.t_us - *since_us_ >= lo.landed_dwell_us) enter(FlightState::kLanded, k, "touchdown");
      }
      break;
    }

    case FlightState::kLanded:
      if (in_state_us >= lo.disarm_delay_us) enter(FlightState::kDisarm, k);
      break;

    case FlightState::kDisarm:
      if (!in.fc.armed) {
        command(k, FlightCommand::kHandBack);
        enter(FlightState::kStandby, k, "landed and disarmed");
      } else if (in_state_us >= lo.disarm_timeout_us) {
        command(k, FlightCommand::kHandBack);
        enter(FlightState::kStandby, k, "disarm not confirmed", kWarning);
      } else if (retry_due) {
        command(k, FlightCommand::kDisarm);
      }
      break;

    case FlightState::kArm:
      if (in.fc.armed && control_requested_) {
        enter(FlightState::kAscend, k, "armed");
      } else if (!in.fc.armed && !k.pad.valid) {
        enter(FlightState::kAbort, k, "no pad fix, not arming", kWarning);
      } else if (in_state_us >= options_.takeoff.arm_timeout_us) {
        enter(FlightState::kAbort, k, "not armed", kWarning);
      }
      break;

    case FlightState::kAscend:
      height_target_m_ =
          std::min(start_.h1_m, height_target_m_ + options_.takeoff.ascent_rate_m_s * k.dt_s);
      if (k.h && *k.h >= start_.h1_m - lo.height_tolerance_m) {
        enter(FlightState::kHover, k, "at h1");
      } else if (!k.pad.valid && k.h && *k.h >= options_.takeoff.track_height_m) {
        resume_ = FlightState::kAscend;
        enter(FlightState::kLost, k, "pad lost", kWarning);
      }
      break;

    case FlightState::kHover:
      if (in_state_us >= options_.takeoff.hover_dwell_us) {
        enter(FlightState::kHandBack, k, "take-off complete");
      }
      break;

    case FlightState::kHandBack:
    case FlightState::kAbort:
      if (!guided_seen_) {
        // We never had control: the flight controller is in the pilot's mode already.
        enter(FlightState::kStandby, k, "control with the flight controller");
      } else if (in_state_us >= fo.hand_back_timeout_us) {
        enter(FlightState::kStandby, k, "hand-back not confirmed", kWarning);
      } else if (retry_due) {
        command(k, FlightCommand::kHandBack);
      }
      break;

    case FlightState::kLost:
      // Back only on min_fixes fixes in a row: after the loss the filter restarts from any fix,
      // and one false detection must not resume a descent.
      if (pad_found(k)) {
        enter(resume_, k, "pad found again");
      } else if (in_state_us >= fo.lost_timeout_us) {
        ++retries_;
        if (retries_ > fo.max_retries) {
          enter(FlightState::kAbort, k,
                "pad lost, " + std::to_string(fo.max_retries) + " retries done", kWarning);
        } else {
          enter(FlightState::kReturn, k, "retry " + retry_text(retries_, fo.max_retries), kWarning);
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
  }
}

Demand FlightLogic::demand(Tick& k) {
  Demand d;
  const TakeoffOptions& to = options_.takeoff;
  auto pad = [&d, &k] {
    d.horizontal = Demand::Horizontal::kPad;
    d.xy_ned_m = k.pad.p_ned_m;
    d.pad_velocity_ned_m_s = k.pad.v_ned_m_s;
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
      // The pad fills the view close to the ground: its prediction (drift from flow) carries on.
      if (k.pad.initialised) pad();
      height(height_target_m_);
      break;
    case FlightState::kAscend:
      if (k.pad.valid || (k.pad.initialised && k.h && *k.h < to.track_height_m)) {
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
    case FlightState::kStandby:
    case FlightState::kLanded:
    case FlightState::kDisarm:
    case FlightState::kArm:
    case FlightState::kHandBack:
    case FlightState::kAbort:
      break;  // freeze: hold the setpoint where it is
  }
  // Never below h2 without a valid height (except the final metres the sonars cannot see).
  if (!k.h_valid && ground_z_ned_m_ && !blind_touchdown(k)) {
    d.max_z_ned_m = *ground_z_ned_m_ - start_.h2_m;
  }
  return d;
}

FlightOutput FlightLogic::step(const FlightInput& in) {
  FlightOutput out;
  Tick k(in, out);
  k.dt_s = prev_t_us_ && in.t_us > *prev_t_us_ ? us_to_s(in.t_us - *prev_t_us_) : 0.0;
  k.pad = pad_filter_.step(in.t_us, in.pad, in.flow);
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
  if (state_ != FlightState::kStandby && in.fc.guided) guided_seen_ = true;

  if (state_ == FlightState::kStandby) {
    handle_request(k);
  } else if (!global_failsafes(k)) {
    transition(k);
  }
  if (state_ != FlightState::kStandby && in.fc.guided) guided_seen_ = true;

  const bool engaged = state_ != FlightState::kStandby;
  if (engaged && !control_requested_ && state_ != FlightState::kAbort &&
      state_ != FlightState::kHandBack &&
      in.t_us - engaged_us_ >= options_.failsafe.control_request_delay_us) {
    command(k, FlightCommand::kRequestControl);
    control_requested_ = true;
    control_request_us_ = in.t_us;
  }
  if (state_ == FlightState::kArm && control_requested_ && !in.fc.armed && k.pad.valid &&
      (!last_command_us_ || in.t_us - *last_command_us_ >= options_.failsafe.command_retry_us)) {
    command(k, FlightCommand::kArm);
  }

  if (engaged) {
    if (in.local) {
      out.setpoint = controller_.step(in.t_us, *in.local, in.attitude, demand(k), &out.controller);
    } else {
      out.setpoint = controller_.brake(in.t_us, &out.controller);
    }
  }

  out.state = state_;
  out.engaged = engaged;
  out.pad = k.pad;
  out.height_m = k.h;
  out.height_valid = k.h_valid;
  out.ground_z_ned_m = ground_z_ned_m_;
  if (engaged) out.height_target_m = height_target_m_;
  out.horizontal_error_m = k.error_m;
  out.descent_paused = paused_;
  out.retries = std::min(retries_, options_.failsafe.max_retries);  // made, not the one refused
  prev_t_us_ = in.t_us;
  return out;
}

JsonObject to_json(const FlightOutput& out) {
  JsonObject j;
  j.field("state", to_string(out.state));
  j.field("engaged", out.engaged);
  if (out.setpoint) {
    const Eigen::Vector3d& p = out.setpoint->p_ned_m;
    j.field("sp", std::vector<double>{p.x(), p.y(), p.z()});
    j.field("yaw", out.setpoint->yaw_rad);
  } else {
    j.null_field("sp");
  }
  std::vector<std::string> commands;
  for (FlightCommand c : out.commands) commands.emplace_back(to_string(c));
  j.field("cmd", commands);
  JsonObject pad;
  pad.field("valid", out.pad.valid);
  if (out.pad.initialised) {
    pad.field("ne", std::vector<double>{out.pad.p_ned_m.x(), out.pad.p_ned_m.y()});
    pad.field("sigma", out.pad.position_sigma_m());
  }
  pad.field("update", to_string(out.pad.last_update));
  j.field("pad", pad);
  if (out.height_m) {
    j.field("h", *out.height_m);
  } else {
    j.null_field("h");
  }
  j.field("h_valid", out.height_valid);
  if (out.height_target_m) j.field("h_target", *out.height_target_m);
  if (out.horizontal_error_m) j.field("err", *out.horizontal_error_m);
  j.field("paused", out.descent_paused);
  j.field("retries", out.retries);
  j.field("hold", out.controller.attitude_hold);
  return j;
}

}  // namespace vtol
