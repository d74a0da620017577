#include "vtolpilot/sim/fc_sim.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <utility>

namespace vtol {

using config::Dimension;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kClimbIntentSpeed_m_s = 0.3;  // a velocity demand upwards beyond this lifts off
constexpr TimeUs kOffboardStreamWindowUs = 500'000;
constexpr double kIntegrateBelowError_m_s = 1.0;
constexpr TimeUs kTakeoffReportUs = 3 * kUsPerSecond;
constexpr double kTakeoffDoneWithin_m = 0.1;          // ArduPilot NAV_TAKEOFF reached
constexpr double kGuidedTargetBelowGround_m = 0.1;    // ArduPilot GUIDED: the detector never fires
constexpr std::uint16_t kMavCmdRequestMessage = 512;  // a ground station's usual command

std::uint8_t mav_autopilot(mavlink::Autopilot autopilot) {
  return autopilot == mavlink::Autopilot::kArduPilot ? mavlink::kMavAutopilotArdupilotmega
                                                     : mavlink::kMavAutopilotPx4;
}

TimeUs period_us(double rate_hz) {
  return rate_hz > 0.0 ? static_cast<TimeUs>(std::llround(1e6 / rate_hz)) : 0;
}

}  // namespace

void describe(config::Schema& s, FcSimOptions& o) {
  s.choice("flavour", o.flavour, {"px4", "ardupilot"},
           "Which flight controller to imitate: mode numbers, offboard rules, heartbeat");
  s.integer("system_id", o.system_id, 1, 255, "MAVLink system id of the flight controller");
  s.integer("component_id", o.component_id, 1, 255,
            "MAVLink component id of the flight controller");
  s.integer("companion_system_id", o.companion_system_id, 1, 255,
            "System id relayed GCS commands are addressed to");
  s.integer("companion_component_id", o.companion_component_id, 1, 255,
            "Component id relayed GCS commands are addressed to");
  s.duration("boot_time_offset", o.boot_time_offset_us, 0, 1000 * 3600 * kUsPerSecond,
             "Flight controller uptime when the simulation starts (time_boot_ms offset)");
  s.number("clock_skew", o.clock_skew, Dimension::kRatio, -0.05, 0.05,
           "Rate error of the flight controller's clock against ours (0.01 = 1 % fast)");
  s.number("heartbeat_rate", o.heartbeat_rate_hz, Dimension::kFrequency, 0, 100, "HEARTBEAT rate");
  s.number("attitude_rate", o.attitude_rate_hz, Dimension::kFrequency, 0, 500, "ATTITUDE rate");
  s.number("local_position_rate", o.local_position_rate_hz, Dimension::kFrequency, 0, 500,
           "LOCAL_POSITION_NED rate");
  s.number("altitude_rate", o.altitude_rate_hz, Dimension::kFrequency, 0, 500, "ALTITUDE rate");
  s.number("extended_sys_state_rate", o.extended_sys_state_rate_hz, Dimension::kFrequency, 0, 100,
           "EXTENDED_SYS_STATE rate");
  s.flag("rangefinder", o.rangefinder,
         "A downward laser rangefinder on the flight controller (LIDAR-Lite v3), streamed as "
         "DISTANCE_SENSOR: the true range to the terrain along body +z");
  s.number("rangefinder_rate", o.rangefinder_rate_hz, Dimension::kFrequency, 0.1, 500,
           "DISTANCE_SENSOR rate of the rangefinder");
  s.number("rangefinder_noise", o.rangefinder_noise_m, Dimension::kLength, 0, 10,
           "Rangefinder noise, 1σ per reading");
  s.number("rangefinder_min", o.rangefinder_min_m, Dimension::kLength, 0.01, 10,
           "Rangefinder minimum distance");
  s.number("rangefinder_max", o.rangefinder_max_m, Dimension::kLength, 0.1, 600,
           "Rangefinder maximum distance");
  s.integer("rangefinder_id", o.rangefinder_id, 0, 255, "DISTANCE_SENSOR.id of the rangefinder");
  s.require(o.rangefinder_min_m < o.rangefinder_max_m,
            "rangefinder_min must be below rangefinder_max");
  s.number("position_bias", o.position_bias_m, Dimension::kLength, 0, 100,
           "Horizontal magnitude of the local position bias (GPS-like), random direction");
  s.number("position_bias_vertical", o.position_bias_vertical_m, Dimension::kLength, 0, 100,
           "Standard deviation of the vertical part of the position bias");
  s.number("bias_drift_sigma", o.bias_drift_sigma_m_s, Dimension::kSpeed, 0, 10,
           "Standard deviation of the bias drift rate, per horizontal axis (half of it "
           "vertically)");
  s.duration("bias_drift_correlation", o.bias_drift_correlation_us, 1'000, 3600 * kUsPerSecond,
             "Correlation time of the bias drift rate");
  s.number("position_noise", o.position_noise_m, Dimension::kLength, 0, 10,
           "Standard deviation of the position estimate noise, per axis");
  s.number("velocity_noise", o.velocity_noise_m_s, Dimension::kSpeed, 0, 10,
           "Standard deviation of the velocity estimate noise, per axis");
  s.number("attitude_noise", o.attitude_noise_rad, Dimension::kAngle, 0, 0.5,
           "Standard deviation of the attitude estimate noise, per axis");
  s.duration("noise_correlation", o.noise_correlation_us, 1'000, 10 * kUsPerSecond,
             "Correlation time of the estimate noise (an EKF's output wanders slowly: smooth "
             "from one camera frame to the next)");
  s.number("altitude_bias", o.altitude_bias_m, Dimension::kLength, -100, 100,
           "Extra offset of ALTITUDE.altitude_local over the estimated height");
  s.number("position_p_xy", o.position_p_xy, Dimension::kRatio, 0, 10,
           "Horizontal position gain (m/s per m)");
  s.number("position_p_z", o.position_p_z, Dimension::kRatio, 0, 10,
           "Vertical position gain (m/s per m)");
  s.number("velocity_p_xy", o.velocity_p_xy, Dimension::kRatio, 0, 20,
           "Horizontal velocity gain (m/s² per m/s)");
  s.number("velocity_i_xy", o.velocity_i_xy, Dimension::kRatio, 0, 20,
           "Horizontal velocity integral gain (m/s² per m)");
  s.number("velocity_p_z", o.velocity_p_z, Dimension::kRatio, 0, 20,
           "Vertical velocity gain (m/s² per m/s)");
  s.number("velocity_i_z", o.velocity_i_z, Dimension::kRatio, 0, 20,
           "Vertical velocity integral gain (m/s² per m)");
  s.number("attitude_p_rp", o.attitude_p_rp, Dimension::kRatio, 0, 50,
           "Roll and pitch attitude gain (rad/s per rad)");
  s.number("attitude_p_yaw", o.attitude_p_yaw, Dimension::kRatio, 0, 50,
           "Yaw attitude gain (rad/s per rad)");
  s.number("rate_p_rp", o.rate_p_rp, Dimension::kRatio, 0, 200,
           "Roll and pitch rate gain (rad/s² per rad/s)");
  s.number("rate_p_yaw", o.rate_p_yaw, Dimension::kRatio, 0, 200,
           "Yaw rate gain (rad/s² per rad/s)");
  s.number("max_rate_rp", o.max_rate_rp_rad_s, Dimension::kAngularRate, 0.1, 20,
           "Roll and pitch rate limit");
  s.number("max_rate_yaw", o.max_rate_yaw_rad_s, Dimension::kAngularRate, 0.1, 20,
           "Yaw rate limit");
  s.number("max_tilt", o.max_tilt_rad, Dimension::kAngle, 0.02, 1.3,
           "The flight controller's own tilt limit");
  s.number("max_speed_xy", o.max_speed_xy_m_s, Dimension::kSpeed, 0.1, 30,
           "Horizontal speed limit");
  s.number("max_speed_up", o.max_speed_up_m_s, Dimension::kSpeed, 0.1, 20, "Climb rate limit");
  s.number("max_speed_down", o.max_speed_down_m_s, Dimension::kSpeed, 0.1, 20,
           "Descent rate limit");
  s.number("land_speed", o.land_speed_m_s, Dimension::kSpeed, 0.05, 5, "Descent rate in land mode");
  s.number("idle_command", o.idle_command, Dimension::kRatio, 0, 0.5,
           "Motor command when armed and landed");
  s.duration("setpoint_timeout", o.setpoint_timeout_us, 10'000, 60 * kUsPerSecond,
             "PX4: without a setpoint for this long OFFBOARD falls back to AUTO_LOITER");
  s.number("land_max_vz", o.land_max_vz_m_s, Dimension::kSpeed, 0.01, 5,
           "Land detector: vertical speed below this");
  s.number("land_thrust_ratio", o.land_thrust_ratio, Dimension::kRatio, 0, 1.5,
           "Land detector: collective thrust below this fraction of the hover thrust");
  s.duration("land_detect_time", o.land_detect_time_us, 0, 10 * kUsPerSecond,
             "Land detector: conditions held this long");
  s.duration("disarm_after_landing", o.disarm_after_landing_us, 0, 600 * kUsPerSecond,
             "Automatic disarm this long after a landing (0: never); land mode disarms at once");
  s.duration("disarm_preflight", o.disarm_preflight_us, 0, 600 * kUsPerSecond,
             "Automatic disarm when armed this long without taking off (0: never); ArduPilot "
             "(DISARM_DELAY): also this long after a landing");
  s.number("gcs_ack_rate", o.gcs_ack_rate_hz, Dimension::kFrequency, 0, 100,
           "PX4: COMMAND_ACKs to the ground station also sent on the companion's link, this often");
  s.integer("gcs_system_id", o.gcs_system_id, 1, 255, "System id of the ground station");
  s.integer("gcs_component_id", o.gcs_component_id, 0, 255, "Component id of the ground station");
}

bool FcSim::Stream::due(TimeUs t_us) {
  if (period_us <= 0 || t_us < next_us) return false;
  next_us += period_us;
  if (next_us <= t_us) next_us = t_us + period_us;  // after a gap: no burst of catch-up frames
  return true;
}

FcSim::FcSim(const FcSimOptions& options, const AirframeOptions& airframe, std::uint64_t seed,
             TimeUs t0_us)
    : options_(options),
      airframe_(airframe),
      autopilot_(options.flavour == "ardupilot" ? mavlink::Autopilot::kArduPilot
                                                : mavlink::Autopilot::kPx4),
      rng_(seed),
      encoder_(static_cast<std::uint8_t>(options.system_id),
               static_cast<std::uint8_t>(options.component_id)),
      rangefinder_rng_(seed ^ 0x2545F4914F6CDD1DULL),
      now_us_(t0_us) {
  boot_us_ = t0_us;
  boot_offset_us_ = options.boot_time_offset_us;
  for (auto [stream, rate] :
       {std::pair{&heartbeat_, options.heartbeat_rate_hz},
        {&attitude_, options.attitude_rate_hz},
        {&local_position_, options.local_position_rate_hz},
        {&altitude_, options.altitude_rate_hz},
        {&extended_sys_state_, options.extended_sys_state_rate_hz},
        {&gcs_ack_, options.flavour == "px4" ? options.gcs_ack_rate_hz : 0.0},
        {&rangefinder_stream_, options.rangefinder ? options.rangefinder_rate_hz : 0.0}}) {
    stream->period_us = period_us(rate);
    stream->next_us = t0_us;
  }
  const double heading = 2.0 * kPi * std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  bias_ned_m_ = Eigen::Vector3d(options.position_bias_m * std::cos(heading),
                                options.position_bias_m * std::sin(heading),
                                options.position_bias_vertical_m * normal_(rng_));
  // Every error process starts in its stationary distribution.
  const auto draw = [this](double sigma_xy, double sigma_z) {
    return Eigen::Vector3d(sigma_xy * normal_(rng_), sigma_xy * normal_(rng_),
                           sigma_z * normal_(rng_));
  };
  bias_rate_ned_m_s_ = draw(options.bias_drift_sigma_m_s, 0.5 * options.bias_drift_sigma_m_s);
  noise_p_m_ = draw(options.position_noise_m, options.position_noise_m);
  noise_v_m_s_ = draw(options.velocity_noise_m_s, options.velocity_noise_m_s);
  noise_att_rad_ = draw(options.attitude_noise_rad, options.attitude_noise_rad);
  airborne_since_us_ = t0_us - kTakeoffReportUs;
}

void FcSim::start(mavlink::FlightMode mode, bool armed, const VehicleState& truth, TimeUs t_us) {
  now_us_ = t_us;
  update_estimate(0.0, truth);
  if (mode != mavlink::FlightMode::kOther) mode_ = mode;
  armed_ = armed;
  landed_ = truth.on_ground;
  flown_since_arming_ = !truth.on_ground;
  armed_us_ = t_us;
  landed_since_us_ = t_us;
  land_condition_us_ = 0;
  hold_ned_m_ = estimate_.p_ned_m;
  hold_yaw_rad_ = estimate_.yaw_rad;
  hold_pending_ = false;
  target_ned_m_ = hold_ned_m_;
  target_yaw_rad_ = hold_yaw_rad_;
  velocity_integral_.setZero();
  collective_n_ = armed && !truth.on_ground ? airframe_.mass_kg * kGravity_m_s2 : 0.0;
}

TimeUs FcSim::fc_clock_us(TimeUs t_us) const {
  // Its crystal runs clock_skew off ours.
  const double since_us = static_cast<double>(t_us - boot_us_) * (1.0 + options_.clock_skew);
  return static_cast<TimeUs>(std::llround(since_us)) + boot_offset_us_;
}

std::uint32_t FcSim::time_boot_ms(TimeUs t_us) const {
  return static_cast<std::uint32_t>(fc_clock_us(t_us) / 1000);
}

std::uint8_t FcSim::landed_state() const {
  if (landed_) return mavlink::kMavLandedStateOnGround;
  if (armed_ && mode_ == mavlink::FlightMode::kLand) return mavlink::kMavLandedStateLanding;
  if (takeoff_active_) return mavlink::kMavLandedStateTakeoff;
  if (armed_ && now_us_ - airborne_since_us_ < kTakeoffReportUs && estimate_.v_ned_m_s.z() < -0.2) {
    return mavlink::kMavLandedStateTakeoff;
  }
  return mavlink::kMavLandedStateInAir;
}

// ---- Link ------------------------------------------------------------------------------------

template <class Message>
void FcSim::send(const Message& m, std::vector<std::uint8_t>& out) {
  const std::vector<std::uint8_t> bytes = encoder_.encode(m);
  out.insert(out.end(), bytes.begin(), bytes.end());
  ++counters_.frames_sent;
}

void FcSim::receive(TimeUs t_us, const std::uint8_t* data, std::size_t n) {
  if (rebooting(t_us)) return;  // nobody listening
  frames_.clear();
  parser_.push(data, n, frames_);
  counters_.crc_errors = parser_.stats().crc_errors;
  for (const mavlink::Frame& frame : frames_) handle(frame, t_us);
}

void FcSim::handle(const mavlink::Frame& frame, TimeUs t_us) {
  ++counters_.frames_received;
  const auto for_us = [this](std::uint8_t system, std::uint8_t component) {
    return (system == 0 || system == options_.system_id) &&
           (component == 0 || component == options_.component_id);
  };
  switch (frame.message_id) {
    case mavlink::kMsgIdHeartbeat:
      ++counters_.companion_heartbeats;
      break;
    case mavlink::kMsgIdCommandLong:
      if (auto c = mavlink::unpack_command_long(frame);
          c && for_us(c->target_system, c->target_component)) {
        handle_command(*c, frame, t_us);
      }
      break;
    case mavlink::kMsgIdSetPositionTargetLocalNed: {
      const auto sp = mavlink::unpack_set_position_target_local_ned(frame);
      constexpr std::uint16_t kPositionBits =
          mavlink::kTypeMaskXIgnore | mavlink::kTypeMaskYIgnore | mavlink::kTypeMaskZIgnore;
      if (!sp || !for_us(sp->target_system, sp->target_component) ||
          sp->coordinate_frame != mavlink::kMavFrameLocalNed ||
          (sp->type_mask & kPositionBits) != 0) {
        ++counters_.setpoints_ignored;
        break;
      }
      handle_setpoint(*sp, t_us);
      break;
    }
    case mavlink::kMsgIdTimesync:
      if (auto ts = mavlink::unpack_timesync(frame);
          ts && ts->tc1_ns == 0 &&
          (ts->target_system == 0 || ts->target_system == options_.system_id)) {
        mavlink::Timesync answer;
        answer.tc1_ns = fc_clock_us(t_us) * 1000;
        answer.ts1_ns = ts->ts1_ns;
        answer.target_system = frame.system_id;
        answer.target_component = frame.component_id;
        send(answer, pending_);
        ++counters_.timesync_answered;
      }
      break;
    case mavlink::kMsgIdCommandAck:
      if (auto ack = mavlink::unpack_command_ack(frame)) companion_acks_.push_back(*ack);
      break;
    case mavlink::kMsgIdStatustext:
      if (auto st = mavlink::unpack_statustext(frame)) {
        // Chunks of one long text (same non-zero id, chunk_seq > 0) join the text they continue.
        if (st->id != 0 && st->chunk_seq > 0 && st->id == statustext_chunk_id_ &&
            !statustexts_.empty()) {
          statustexts_.back() += st->text;
        } else {
          statustexts_.push_back(st->text);
        }
        statustext_chunk_id_ = st->id;
      }
      break;
    case mavlink::kMsgIdLandingTarget:
      handle_landing_target(frame);
      break;
    case mavlink::kMsgIdDistanceSensor:
      ++counters_.distance_sensors;
      distance_sensor_ = mavlink::unpack_distance_sensor(frame);
      break;
    default:
      break;
  }
}

void FcSim::handle_setpoint(const mavlink::SetPositionTargetLocalNed& sp, TimeUs t_us) {
  if (!px4() && armed_ && landed_ && mode_ == mavlink::FlightMode::kGuided) {
    // ArduPilot landed: the target switches GUIDED to position control, which sits on the
    // ground (a NAV_TAKEOFF still on the ground is cancelled by it).
    takeoff_active_ = false;
    ++counters_.setpoints_ignored;
    return;
  }
  if (takeoff_active_) {
    // In the air: the target replaces the take-off, holding from here.
    takeoff_active_ = false;
  }
  ++counters_.setpoints_received;
  setpoint_ = sp;
  last_setpoint_us_ = t_us;
  setpoint_times_us_.push_back(t_us);
  while (setpoint_times_us_.front() < t_us - kUsPerSecond) setpoint_times_us_.pop_front();
}

void FcSim::handle_landing_target(const mavlink::Frame& frame) {
  ++counters_.landing_targets;
  landing_target_ = mavlink::unpack_landing_target(frame);
  if (!landing_target_) return;
  constexpr std::uint8_t kMavFrameLocalFrd = 20;
  const std::uint8_t f = landing_target_->frame;
  const bool taken = px4() ? f == mavlink::kMavFrameLocalNed && landing_target_->position_valid
                           : f == mavlink::kMavFrameBodyFrd || f == kMavFrameLocalFrd;
  if (taken) return;
  ++counters_.landing_targets_rejected;
  if (!px4() && !plnd_frame_warned_) {
    plnd_frame_warned_ = true;  // once, as AC_PrecLand does
    send_statustext(mavlink::kMavSeverityWarning, "Plnd: Frame not supported");
  }
}

void FcSim::send_statustext(std::uint8_t severity, const std::string& text) {
  mavlink::Statustext st;
  st.severity = severity;
  st.text = text.substr(0, mavlink::kStatustextLen);
  send(st, pending_);
  sent_statustexts_.push_back(st.text);
}

void FcSim::handle_command(const mavlink::CommandLong& c, const mavlink::Frame& frame,
                           TimeUs t_us) {
  ++counters_.commands_received;
  std::uint8_t result = mavlink::kMavResultUnsupported;
  if (c.command == mavlink::kMavCmdComponentArmDisarm) {
    result = command_arm(c, t_us);
  } else if (c.command == mavlink::kMavCmdDoSetMode) {
    result = command_set_mode(c, t_us);
  } else if (c.command == mavlink::kMavCmdNavTakeoff && !px4()) {
    result = command_takeoff(c);
  }
  commands_.push_back(FcCommandRecord{t_us, c, result});
  mavlink::CommandAck ack;
  ack.command = c.command;
  ack.result = result;
  ack.target_system = frame.system_id;
  ack.target_component = frame.component_id;
  send(ack, pending_);
  ++counters_.acks_sent;
  if (px4() && c.command == mavlink::kMavCmdDoSetMode) {
    send(ack, pending_);  // PX4 answers a mode change twice
    ++counters_.acks_sent;
  }
}

std::uint8_t FcSim::command_takeoff(const mavlink::CommandLong& c) {
  const bool ok = armed_ && landed_ && mode_ == mavlink::FlightMode::kGuided &&
                  std::isfinite(c.param7) && c.param7 > 0.0f;
  if (!ok) return mavlink::kMavResultFailed;
  takeoff_active_ = true;
  takeoff_ned_m_ = Eigen::Vector3d(estimate_.p_ned_m.x(), estimate_.p_ned_m.y(),
                                   home_ned_m_.z() - static_cast<double>(c.param7));
  setpoint_.reset();  // the take-off, not an older target
  return mavlink::kMavResultAccepted;
}

std::uint8_t FcSim::command_arm(const mavlink::CommandLong& c, TimeUs t_us) {
  if (c.param1 > 0.5f) {
    if (armed_) return mavlink::kMavResultAccepted;
    if (!landed_ || mode_ == mavlink::FlightMode::kLand)
      return mavlink::kMavResultTemporarilyRejected;
    if (refuse_arming_) {
      send_statustext(mavlink::kMavSeverityCritical, "Arming denied: pre-arm check failed");
      return mavlink::kMavResultDenied;
    }
    if (autopilot_ == mavlink::Autopilot::kPx4 && mode_ == mavlink::FlightMode::kGuided &&
        !offboard_stream_ok(t_us)) {
      return mavlink::kMavResultTemporarilyRejected;
    }
    arm(t_us);
    return mavlink::kMavResultAccepted;
  }
  if (!armed_) return mavlink::kMavResultAccepted;
  if (!landed_ && c.param2 != kForceDisarmMagic) {
    if (!px4()) return mavlink::kMavResultFailed;
    send_statustext(mavlink::kMavSeverityCritical, "Disarming denied: not landed");
    return mavlink::kMavResultTemporarilyRejected;
  }
  disarm();
  return mavlink::kMavResultAccepted;
}

std::uint8_t FcSim::command_set_mode(const mavlink::CommandLong& c, TimeUs t_us) {
  const std::optional<std::uint32_t> custom = mavlink::custom_mode_of_set_mode(
      autopilot_, {c.param1, c.param2, c.param3, c.param4, c.param5, c.param6, c.param7});
  if (!custom) return mavlink::kMavResultFailed;
  const mavlink::FlightMode mode = mavlink::flight_mode_of(autopilot_, *custom);
  if (mode == mavlink::FlightMode::kOther) return mavlink::kMavResultFailed;
  if (refuse_control_ && mode == mavlink::FlightMode::kGuided) return mavlink::kMavResultDenied;
  if (autopilot_ == mavlink::Autopilot::kPx4 && mode == mavlink::FlightMode::kGuided &&
      !offboard_stream_ok(t_us)) {
    return mavlink::kMavResultTemporarilyRejected;
  }
  enter_mode(mode, t_us);
  return mavlink::kMavResultAccepted;
}

bool FcSim::offboard_stream_ok(TimeUs t_us) const {
  // "> 2 Hz over the last 0.5 s": at least two setpoints inside the window.
  const auto recent =
      std::count_if(setpoint_times_us_.begin(), setpoint_times_us_.end(),
                    [t_us](TimeUs s) { return s > t_us - kOffboardStreamWindowUs; });
  return recent >= 2;
}

void FcSim::reboot(TimeUs t_us, TimeUs gap_us) {
  rebooting_until_us_ = t_us + gap_us;
  reboot_pending_ = true;
  pending_.clear();
  setpoint_.reset();
  last_setpoint_us_.reset();
  setpoint_times_us_.clear();
  takeoff_active_ = false;
  enter_mode(mavlink::FlightMode::kHold, t_us);
}

void FcSim::set_mode(mavlink::FlightMode mode, TimeUs t_us) {
  if (mode != mavlink::FlightMode::kOther) enter_mode(mode, t_us);
}

void FcSim::send_companion_command(std::uint16_t command, const std::array<float, 7>& params) {
  send(mavlink::command_long(static_cast<std::uint8_t>(options_.companion_system_id),
                             static_cast<std::uint8_t>(options_.companion_component_id), command,
                             params),
       pending_);
}

// ---- Modes -----------------------------------------------------------------------------------

void FcSim::enter_mode(mavlink::FlightMode mode, TimeUs t_us) {
  now_us_ = std::max(now_us_, t_us);
  if (mode == mode_) return;
  mode_ = mode;
  takeoff_active_ = false;
  if (estimate_valid_) {
    hold_ned_m_ = estimate_.p_ned_m;
    hold_yaw_rad_ = estimate_.yaw_rad;
  } else {
    hold_pending_ = true;
  }
}

void FcSim::arm(TimeUs t_us) {
  armed_ = true;
  armed_us_ = t_us;
  flown_since_arming_ = false;
  takeoff_active_ = false;
  home_ned_m_ = estimate_.p_ned_m;
  velocity_integral_.setZero();
  hold_ned_m_ = estimate_.p_ned_m;
  hold_yaw_rad_ = estimate_.yaw_rad;
}

void FcSim::disarm() {
  armed_ = false;
  takeoff_active_ = false;
  velocity_integral_.setZero();
  collective_n_ = 0.0;
}

// ---- Estimator and land detector -------------------------------------------------------------

Eigen::Vector3d FcSim::gauss_markov(const Eigen::Vector3d& x, double sigma, double tau_s,
                                    double dt_s) {
  if (dt_s <= 0.0) return x;
  const double a = std::exp(-dt_s / std::max(tau_s, 1e-6));
  const double b = sigma * std::sqrt(1.0 - a * a);
  return a * x + b * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
}

void FcSim::update_estimate(double dt_s, const VehicleState& truth) {
  const double noise_tau_s = us_to_s(options_.noise_correlation_us);
  Eigen::Vector3d rate = gauss_markov(bias_rate_ned_m_s_, options_.bias_drift_sigma_m_s,
                                      us_to_s(options_.bias_drift_correlation_us), dt_s);
  if (dt_s > 0.0) {
    // The vertical rate is kept at half the horizontal sigma (rescale that axis's innovation).
    rate.z() = bias_rate_ned_m_s_.z() + 0.5 * (rate.z() - bias_rate_ned_m_s_.z());
  }
  bias_rate_ned_m_s_ = rate;
  bias_ned_m_ += bias_rate_ned_m_s_ * dt_s;
  noise_p_m_ = gauss_markov(noise_p_m_, options_.position_noise_m, noise_tau_s, dt_s);
  noise_v_m_s_ = gauss_markov(noise_v_m_s_, options_.velocity_noise_m_s, noise_tau_s, dt_s);
  noise_att_rad_ = gauss_markov(noise_att_rad_, options_.attitude_noise_rad, noise_tau_s, dt_s);

  estimate_.p_ned_m = truth.p_ned_m + bias_ned_m_ + noise_p_m_;
  estimate_.v_ned_m_s = truth.v_ned_m_s + noise_v_m_s_;
  const double angle = noise_att_rad_.norm();
  estimate_.q_ned_body =
      angle > 1e-12
          ? truth.q_ned_body * Eigen::Quaterniond(Eigen::AngleAxisd(angle, noise_att_rad_ / angle))
          : truth.q_ned_body;
  estimate_.omega_body_rad_s = truth.omega_body_rad_s;
  VehicleState est_attitude;
  est_attitude.q_ned_body = estimate_.q_ned_body;
  estimate_.roll_rad = est_attitude.roll_rad();
  estimate_.pitch_rad = est_attitude.pitch_rad();
  estimate_.yaw_rad = est_attitude.yaw_rad();
  position_error_ned_m_ = estimate_.p_ned_m - truth.p_ned_m;
  estimate_valid_ = true;
}

void FcSim::update_land_detector(TimeUs t_us, double dt_s, const VehicleState& truth) {
  if (!armed_) {
    landed_ = truth.on_ground;
    land_condition_us_ = 0;
    return;
  }
  if (landed_) {
    if (!truth.on_ground) {
      landed_ = false;
      flown_since_arming_ = true;
      airborne_since_us_ = t_us;
    }
    return;
  }
  const bool conditions =
      truth.on_ground && !land_detector_blocked() &&
      std::abs(estimate_.v_ned_m_s.z()) < options_.land_max_vz_m_s &&
      collective_n_ < options_.land_thrust_ratio * airframe_.mass_kg * kGravity_m_s2;
  land_condition_us_ = conditions ? land_condition_us_ + s_to_us(dt_s) : 0;
  if (land_condition_us_ >= options_.land_detect_time_us) {
    landed_ = true;
    landed_since_us_ = t_us;
    land_condition_us_ = 0;
  }
}

bool FcSim::land_detector_blocked() const {
  // ArduPilot GUIDED with the target below the vehicle: the throttle never reaches the
  // detector's lower limit.
  return !px4() && mode_ == mavlink::FlightMode::kGuided && setpoint_ &&
         static_cast<double>(setpoint_->z_m) > estimate_.p_ned_m.z() + kGuidedTargetBelowGround_m;
}

// ---- Control ---------------------------------------------------------------------------------

std::array<double, 4> FcSim::control(double dt_s) {
  const FcEstimate& est = estimate_;
  const double m = airframe_.mass_kg;
  const double g = kGravity_m_s2;

  // Where to go.
  target_ned_m_ = hold_ned_m_;
  target_yaw_rad_ = hold_yaw_rad_;
  Eigen::Vector3d v_ff = Eigen::Vector3d::Zero(), a_ff = Eigen::Vector3d::Zero();
  if (takeoff_active_) {
    target_ned_m_ = takeoff_ned_m_;
  } else if (mode_ == mavlink::FlightMode::kGuided && setpoint_) {
    const auto& sp = *setpoint_;
    target_ned_m_ = Eigen::Vector3d(sp.x_m, sp.y_m, sp.z_m);
    if ((sp.type_mask & mavlink::kTypeMaskYawIgnore) == 0) hold_yaw_rad_ = sp.yaw_rad;
    target_yaw_rad_ = hold_yaw_rad_;
    if ((sp.type_mask & mavlink::kTypeMaskVelocityIgnore) == 0)
      v_ff = Eigen::Vector3d(sp.vx_m_s, sp.vy_m_s, sp.vz_m_s);
    if ((sp.type_mask & (mavlink::kTypeMaskAccelerationIgnore | mavlink::kTypeMaskForceSet)) == 0)
      a_ff = Eigen::Vector3d(sp.afx_m_s2, sp.afy_m_s2, sp.afz_m_s2);
  }

  // Position → velocity, limited.
  Eigen::Vector3d v_sp;
  v_sp.head<2>() =
      options_.position_p_xy * (target_ned_m_ - est.p_ned_m).head<2>() + v_ff.head<2>();
  v_sp.z() = mode_ == mavlink::FlightMode::kLand
                 ? options_.land_speed_m_s
                 : options_.position_p_z * (target_ned_m_.z() - est.p_ned_m.z()) + v_ff.z();
  const double speed_xy = v_sp.head<2>().norm();
  if (speed_xy > options_.max_speed_xy_m_s) v_sp.head<2>() *= options_.max_speed_xy_m_s / speed_xy;
  v_sp.z() = std::clamp(v_sp.z(), -options_.max_speed_up_m_s, options_.max_speed_down_m_s);

  // Landed and not asked to climb: idle (the legs carry it; nothing to wind up). ArduPilot
  // climbs off the ground only in its take-off.
  if (landed_) {
    velocity_integral_.setZero();
    if (v_sp.z() > -kClimbIntentSpeed_m_s || (!px4() && !takeoff_active_)) {
      collective_n_ = 4.0 * options_.idle_command * airframe_.max_thrust_n;
      std::array<double, 4> idle;
      idle.fill(options_.idle_command);
      return idle;
    }
  }

  // Velocity → acceleration (PI, the integral clamped against windup).
  const Eigen::Vector3d v_err = v_sp - est.v_ned_m_s;
  // Integrate only near the setpoint and while the output is not limited: a step or a climb
  // does not wind up the integral (and overshoot), a steady wind is still trimmed out.
  if (!xy_limited_ && v_err.head<2>().norm() < kIntegrateBelowError_m_s) {
    velocity_integral_.head<2>() += options_.velocity_i_xy * v_err.head<2>() * dt_s;
  }
  if (std::abs(v_err.z()) < kIntegrateBelowError_m_s) {
    velocity_integral_.z() += options_.velocity_i_z * v_err.z() * dt_s;
  }
  const double i_max_xy = g * std::tan(options_.max_tilt_rad) * 0.5;
  const double i_norm = velocity_integral_.head<2>().norm();
  if (i_norm > i_max_xy) velocity_integral_.head<2>() *= i_max_xy / i_norm;
  velocity_integral_.z() = std::clamp(velocity_integral_.z(), -0.5 * g, 0.5 * g);
  const Eigen::Vector3d a_sp =
      Eigen::Vector3d(options_.velocity_p_xy * v_err.x(), options_.velocity_p_xy * v_err.y(),
                      options_.velocity_p_z * v_err.z()) +
      velocity_integral_ + a_ff;

  // Acceleration → thrust vector, vertical first, then the tilt limit on the horizontal part.
  Eigen::Vector3d force_n = m * (a_sp - Eigen::Vector3d(0, 0, g));
  force_n.z() = std::min(force_n.z(), -0.1 * m * g);
  const double horizontal_max = -force_n.z() * std::tan(options_.max_tilt_rad);
  const double horizontal = force_n.head<2>().norm();
  xy_limited_ = horizontal > horizontal_max;
  if (xy_limited_) force_n.head<2>() *= horizontal_max / horizontal;

  // Thrust direction and heading → desired attitude (body z opposite the thrust force).
  const Eigen::Vector3d z_des = -force_n.normalized();
  const Eigen::Vector3d x_heading(std::cos(target_yaw_rad_), std::sin(target_yaw_rad_), 0.0);
  const Eigen::Vector3d y_des = z_des.cross(x_heading).normalized();
  Eigen::Matrix3d R_des;
  R_des.col(0) = y_des.cross(z_des);
  R_des.col(1) = y_des;
  R_des.col(2) = z_des;
  const Eigen::Quaterniond q_des(R_des);

  // Attitude → rates → angular acceleration → torque.
  Eigen::Quaterniond q_err = est.q_ned_body.conjugate() * q_des;
  if (q_err.w() < 0.0) q_err.coeffs() *= -1.0;
  Eigen::Vector3d rate_sp(2.0 * options_.attitude_p_rp * q_err.x(),
                          2.0 * options_.attitude_p_rp * q_err.y(),
                          2.0 * options_.attitude_p_yaw * q_err.z());
  rate_sp.x() = std::clamp(rate_sp.x(), -options_.max_rate_rp_rad_s, options_.max_rate_rp_rad_s);
  rate_sp.y() = std::clamp(rate_sp.y(), -options_.max_rate_rp_rad_s, options_.max_rate_rp_rad_s);
  rate_sp.z() = std::clamp(rate_sp.z(), -options_.max_rate_yaw_rad_s, options_.max_rate_yaw_rad_s);
  const Eigen::Vector3d& w = est.omega_body_rad_s;
  const Eigen::Vector3d inertia(airframe_.inertia_xx_kg_m2, airframe_.inertia_yy_kg_m2,
                                airframe_.inertia_zz_kg_m2);
  const Eigen::Vector3d alpha(options_.rate_p_rp * (rate_sp.x() - w.x()),
                              options_.rate_p_rp * (rate_sp.y() - w.y()),
                              options_.rate_p_yaw * (rate_sp.z() - w.z()));
  const Eigen::Vector3d torque_nm = inertia.cwiseProduct(alpha) + w.cross(inertia.cwiseProduct(w));

  // Collective: the thrust force projected on the current body axis.
  const Eigen::Vector3d body_up = -(est.q_ned_body * Eigen::Vector3d::UnitZ());
  collective_n_ = std::clamp(force_n.dot(body_up), 0.0, 4.0 * airframe_.max_thrust_n);
  return mix(airframe_, collective_n_, torque_nm);
}

// ---- Step and telemetry ----------------------------------------------------------------------

std::array<double, 4> FcSim::step(TimeUs t_us, double dt_s, const VehicleState& truth,
                                  std::vector<std::uint8_t>& out) {
  now_us_ = t_us;
  update_estimate(dt_s, truth);
  if (hold_pending_) {
    hold_ned_m_ = estimate_.p_ned_m;
    hold_yaw_rad_ = estimate_.yaw_rad;
    hold_pending_ = false;
  }
  update_land_detector(t_us, dt_s, truth);
  if (reboot_pending_ && !rebooting(t_us)) {
    // Booted: its clock from 0, its local origin here (the hold point moves with it).
    reboot_pending_ = false;
    boot_us_ = t_us;
    boot_offset_us_ = 0;
    const Eigen::Vector3d origin_ned_m = estimate_.p_ned_m;
    bias_ned_m_ -= origin_ned_m;
    estimate_.p_ned_m -= origin_ned_m;
    hold_ned_m_ -= origin_ned_m;
    target_ned_m_ -= origin_ned_m;
    home_ned_m_ -= origin_ned_m;
    encoder_ = mavlink::Encoder(static_cast<std::uint8_t>(options_.system_id),
                                static_cast<std::uint8_t>(options_.component_id));
    parser_ = mavlink::Parser();
  }
  if (takeoff_active_ && !landed_ &&
      std::abs(estimate_.p_ned_m.z() - takeoff_ned_m_.z()) <= kTakeoffDoneWithin_m) {
    takeoff_active_ = false;  // reached: GUIDED holds there
    hold_ned_m_ = takeoff_ned_m_;
  }

  if (autopilot_ == mavlink::Autopilot::kPx4 && mode_ == mavlink::FlightMode::kGuided &&
      (!last_setpoint_us_ || t_us - *last_setpoint_us_ > options_.setpoint_timeout_us)) {
    enter_mode(mavlink::FlightMode::kHold, t_us);  // PX4 COM_OBL_RC_ACT: position hold
  }
  if (armed_ && landed_) {
    const TimeUs since_landed = t_us - std::max(landed_since_us_, armed_us_);
    if (mode_ == mavlink::FlightMode::kLand) {
      disarm();
    } else if (px4() && flown_since_arming_ && options_.disarm_after_landing_us > 0 &&
               since_landed >= options_.disarm_after_landing_us) {
      disarm();
    } else if ((!px4() || !flown_since_arming_) && options_.disarm_preflight_us > 0 &&
               since_landed >= options_.disarm_preflight_us) {
      disarm();  // ArduPilot DISARM_DELAY: landed and armed, flown or not
    }
  }

  std::array<double, 4> command = {0.0, 0.0, 0.0, 0.0};
  if (armed_) {
    command = control(dt_s);
  } else {
    collective_n_ = 0.0;
    velocity_integral_.setZero();
  }

  if (rebooting(t_us)) {
    pending_.clear();
    return command;  // booting: nothing on the wire
  }
  out.insert(out.end(), pending_.begin(), pending_.end());
  pending_.clear();
  emit_telemetry(t_us, out);
  if (rangefinder_stream_.due(t_us)) {
    rangefinder_ = measure_range(t_us, truth);
    send(*rangefinder_, out);
  }
  return command;
}

mavlink::DistanceSensor FcSim::measure_range(TimeUs t_us, const VehicleState& truth) {
  mavlink::DistanceSensor d;
  d.time_boot_ms = time_boot_ms(t_us);
  const auto cm = [](double m) {
    return static_cast<std::uint16_t>(std::clamp<long>(std::lround(m * 100.0), 0, 0xFFFF));
  };
  d.min_distance_cm = cm(options_.rangefinder_min_m);
  d.max_distance_cm = cm(options_.rangefinder_max_m);
  d.type = mavlink::kMavDistanceSensorLaser;
  d.id = static_cast<std::uint8_t>(options_.rangefinder_id);
  d.orientation = mavlink::kMavSensorRotationPitch270;
  const double sigma_cm = options_.rangefinder_noise_m * 100.0;
  d.covariance_cm2 = static_cast<std::uint8_t>(std::min(254.0, std::round(sigma_cm * sigma_cm)));
  d.horizontal_fov_rad = d.vertical_fov_rad = 0.008f;  // LIDAR-Lite v3: 8 mrad divergence
  // The beam along body +z from the FC (at the body origin), to the ground.
  const Eigen::Vector3d beam = truth.R_ned_body() * Eigen::Vector3d::UnitZ();
  const std::optional<double> range_m =
      terrain_ ? terrain_->ray_range_m(truth.p_ned_m, beam, options_.rangefinder_max_m)
               : Terrain().ray_range_m(truth.p_ned_m, beam, options_.rangefinder_max_m);
  const double noise_m = options_.rangefinder_noise_m * normal_rangefinder_(rangefinder_rng_);
  if (!range_m) {
    d.current_distance_cm = static_cast<std::uint16_t>(d.max_distance_cm + 1);
    d.signal_quality_pct = 1;  // invalid
    return d;
  }
  const double reading_m = std::max(*range_m + noise_m, options_.rangefinder_min_m);
  d.current_distance_cm = cm(std::min(reading_m, options_.rangefinder_max_m));
  d.signal_quality_pct = 100;
  return d;
}

void FcSim::emit_telemetry(TimeUs t_us, std::vector<std::uint8_t>& out) {
  const std::uint32_t boot_ms = time_boot_ms(t_us);
  if (heartbeat_.due(t_us)) {
    mavlink::Heartbeat hb;
    hb.type = mavlink::kMavTypeQuadrotor;
    hb.autopilot = mav_autopilot(autopilot_);
    hb.base_mode =
        mavlink::kMavModeFlagCustomModeEnabled | (armed_ ? mavlink::kMavModeFlagSafetyArmed : 0);
    hb.custom_mode = mavlink::custom_mode_of(autopilot_, mode_);
    hb.system_status = armed_ ? mavlink::kMavStateActive : mavlink::kMavStateStandby;
    send(hb, out);
  }
  if (attitude_.due(t_us)) {
    mavlink::Attitude a;
    a.time_boot_ms = boot_ms;
    a.roll_rad = static_cast<float>(estimate_.roll_rad);
    a.pitch_rad = static_cast<float>(estimate_.pitch_rad);
    a.yaw_rad = static_cast<float>(estimate_.yaw_rad);
    a.rollspeed_rad_s = static_cast<float>(estimate_.omega_body_rad_s.x());
    a.pitchspeed_rad_s = static_cast<float>(estimate_.omega_body_rad_s.y());
    a.yawspeed_rad_s = static_cast<float>(estimate_.omega_body_rad_s.z());
    send(a, out);
  }
  if (local_position_.due(t_us)) {
    mavlink::LocalPositionNed lp;
    lp.time_boot_ms = boot_ms;
    lp.x_m = static_cast<float>(estimate_.p_ned_m.x());
    lp.y_m = static_cast<float>(estimate_.p_ned_m.y());
    lp.z_m = static_cast<float>(estimate_.p_ned_m.z());
    lp.vx_m_s = static_cast<float>(estimate_.v_ned_m_s.x());
    lp.vy_m_s = static_cast<float>(estimate_.v_ned_m_s.y());
    lp.vz_m_s = static_cast<float>(estimate_.v_ned_m_s.z());
    send(lp, out);
  }
  if (altitude_.due(t_us)) {
    mavlink::Altitude alt;
    alt.time_usec = static_cast<std::uint64_t>(fc_clock_us(t_us));
    const float up_m = static_cast<float>(-estimate_.p_ned_m.z() + options_.altitude_bias_m);
    alt.altitude_monotonic_m = up_m;
    alt.altitude_amsl_m = up_m;
    alt.altitude_local_m = up_m;
    alt.altitude_relative_m = up_m;
    alt.altitude_terrain_m = std::numeric_limits<float>::quiet_NaN();
    alt.bottom_clearance_m = std::numeric_limits<float>::quiet_NaN();
    send(alt, out);
  }
  if (extended_sys_state_.due(t_us)) {
    mavlink::ExtendedSysState ess;
    ess.landed_state = landed_state();
    send(ess, out);
  }
  if (gcs_ack_.due(t_us)) {
    // What PX4 answers the ground station, on every link: commands we use too, refused.
    static constexpr std::pair<std::uint16_t, std::uint8_t> kCycle[] = {
        {mavlink::kMavCmdDoSetMode, mavlink::kMavResultDenied},
        {mavlink::kMavCmdComponentArmDisarm, mavlink::kMavResultTemporarilyRejected},
        {kMavCmdRequestMessage, mavlink::kMavResultUnsupported}};
    const auto& [command, result] = kCycle[gcs_acks_cycle_++ % std::size(kCycle)];
    mavlink::CommandAck ack;
    ack.command = command;
    ack.result = result;
    ack.target_system = static_cast<std::uint8_t>(options_.gcs_system_id);
    ack.target_component = static_cast<std::uint8_t>(options_.gcs_component_id);
    send(ack, out);
    ++counters_.gcs_acks_sent;
  }
}

}  // namespace vtol
