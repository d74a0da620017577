#include "vtolpilot/link/fc_link.hpp"

#include <algorithm>
#include <cmath>

#include "vtolpilot/core/physics.hpp"

namespace vtol {

namespace {

std::uint16_t to_cm(double m) {
  return static_cast<std::uint16_t>(std::clamp(std::lround(m * 100.0), 0L, 65535L));
}

}  // namespace

mavlink::Signing signing_of(const SigningOptions& options) {
  const mavlink::SigningMode mode =
      mavlink::signing_mode_of(options.mode).value_or(mavlink::SigningMode::kRequire);
  if (mode == mavlink::SigningMode::kOff) return mavlink::Signing();
  const std::string path = options.key_file;
  return mavlink::Signing(mode, mavlink::read_key_file(path),
                          static_cast<std::uint8_t>(options.link_id),
                          [path](std::uint64_t timestamp) {
                            return mavlink::write_key_file_timestamp(path, timestamp);
                          });
}

FcLink::FcLink(const MavlinkOptions& options)
    : FcLink(options, signing_of(options.signing), wall_clock_epoch_us) {}

FcLink::FcLink(const MavlinkOptions& options, mavlink::Signing signing, UnixClock unix_clock)
    : options_(options),
      encoder_(static_cast<std::uint8_t>(options.system_id),
               static_cast<std::uint8_t>(options.component_id)),
      clock_(options.clock_sync),
      attitude_(options.history_span_us, options.history_max_hold_us),
      local_position_(options.history_span_us, options.history_max_hold_us),
      signing_(std::move(signing)),
      unix_clock_(std::move(unix_clock)) {
  // The option strings are parsed once here, not compared each tick; describe() has checked
  // them against the same names.
  if (options.setpoint_feedforward == "velocity") feedforward_ = FeedForward::kVelocity;
  if (options.setpoint_feedforward == "acceleration") feedforward_ = FeedForward::kAcceleration;
  if (options.landing_target == "none") landing_target_ = LandingTargetForm::kNone;
  if (options.landing_target == "px4") landing_target_ = LandingTargetForm::kPx4;
  if (options.landing_target == "ardupilot") landing_target_ = LandingTargetForm::kArduPilot;
}

TimeUs FcLink::local_time_us(TimeUs fc_us, TimeUs t_rx_us) const {
  if (auto t = clock_.to_local_us(fc_us)) {
    // A stamp from the future is a bad offset or a clock glitch: never later than arrival.
    return std::min(*t, t_rx_us);
  }
  return t_rx_us - options_.assumed_latency_us;
}

TimeUs FcLink::fc_time_us(TimeUs t_us) const {
  const std::optional<TimeUs> fc = clock_.to_fc_us(t_us);
  return fc ? *fc : t_us;
}

std::uint32_t FcLink::fc_time_boot_ms(TimeUs t_us) const {
  return static_cast<std::uint32_t>(std::max<TimeUs>(0, fc_time_us(t_us)) / 1000);
}

void FcLink::detect_local_jump(TimeUs dt_us, const LocalPositionSample& next) {
  // Where the newest kept sample and the mean velocity put the next one.
  const LocalPositionSample* newest = local_position_.newest();
  if (options_.local_jump_m <= 0 || newest == nullptr) return;
  const double dt_s = us_to_s(dt_us);
  const Eigen::Vector3d jump =
      next.p_ned_m - newest->p_ned_m - 0.5 * (newest->v_ned_m_s + next.v_ned_m_s) * dt_s;
  if (jump.norm() <= options_.local_jump_m + 0.5 * kGravity_m_s2 * dt_s * dt_s) return;
  // A new frame: what is kept moves into it, so that a frame exposed just before the jump is
  // read in the same frame as the ones after.
  local_position_.transform([&jump](LocalPositionSample& sample) { sample.p_ned_m += jump; });
  local_frame_shift_ned_m_ += jump;
  ++counters_.local_frame_resets;
}

void FcLink::restart_histories() {
  attitude_ = TimeHistory<AttitudeSample>(options_.history_span_us, options_.history_max_hold_us);
  local_position_ =
      TimeHistory<LocalPositionSample>(options_.history_span_us, options_.history_max_hold_us);
}

bool FcLink::take_fc_stamp(TimeUs fc_us, TimeUs t_rx_us) {
  const std::uint64_t outliers = clock_.counters().outliers;
  clock_.on_message(fc_us, t_rx_us);
  if (clock_.epoch() != clock_epoch_) {
    // A new FC clock (reboot): its times do not compare with the histories' any more.
    clock_epoch_ = clock_.epoch();
    restart_histories();
  }
  return clock_.counters().outliers == outliers;
}

std::optional<AttitudeSample> FcLink::attitude_at(TimeUs t_us) const {
  const std::optional<TimeUs> fc = clock_.to_fc_us(t_us);
  return fc ? attitude_.at(*fc) : std::nullopt;
}

std::optional<LocalPositionSample> FcLink::local_position_at(TimeUs t_us) const {
  const std::optional<TimeUs> fc = clock_.to_fc_us(t_us);
  return fc ? local_position_.at(*fc) : std::nullopt;
}

std::optional<Eigen::Vector3d> FcLink::position_following_velocity_at(TimeUs t_us,
                                                                      TimeUs window_us) const {
  const std::optional<TimeUs> fc = clock_.to_fc_us(t_us);
  return fc ? position_following_velocity(local_position_, *fc, window_us) : std::nullopt;
}

FcTiming FcLink::timing_at(TimeUs t_us) const {
  FcTiming out;
  out.clock = clock_.estimate(t_us);
  if (!out.clock) return out;
  const TimeUs fc = t_us + out.clock->offset_us;
  if (auto n = attitude_.newest_us()) out.attitude_age_us = fc - *n;
  if (auto n = local_position_.newest_us()) out.position_age_us = fc - *n;
  return out;
}

void FcLink::receive(const std::vector<TimedBytes>& chunks, const RecordFrame& record) {
  for (const TimedBytes& chunk : chunks) receive(chunk.bytes, chunk.t_us, record);
}

void FcLink::receive(const std::vector<std::uint8_t>& bytes, TimeUs t_rx_us,
                     const RecordFrame& record) {
  rx_frames_.clear();
  if (!bytes.empty()) parser_.push(bytes.data(), bytes.size(), rx_frames_);
  const TimeUs unix_us =
      rx_frames_.empty() || signing_.mode() == mavlink::SigningMode::kOff ? 0 : unix_clock_();
  for (const mavlink::Frame& f : rx_frames_) {
    if (!mavlink::accepted(signing_.check(f, unix_us))) continue;
    if (record) record(t_rx_us, f.raw);
    on_frame(f, t_rx_us);
  }
}

void FcLink::on_frame(const mavlink::Frame& frame, TimeUs t_rx_us) {
  if (auto cmd = mavlink::unpack_command_long(frame);
      cmd && cmd->target_system == options_.system_id &&
      (cmd->target_component == options_.component_id || cmd->target_component == 0)) {
    ++counters_.companion_commands;
    companion_commands_.push_back(
        CompanionCommand{t_rx_us, *cmd, frame.system_id, frame.component_id});
    return;
  }
  if (frame.system_id != options_.fc_system_id || frame.component_id != options_.fc_component_id) {
    ++counters_.frames_ignored;
    return;
  }
  ++counters_.frames_from_fc;
  last_frame_us_ = t_rx_us;
  constexpr TimeUs kUsPerMs = 1000;
  if (auto hb = mavlink::unpack_heartbeat(frame)) {
    ++counters_.heartbeats;
    if (fc_heartbeat_ && hb->custom_mode != fc_heartbeat_->custom_mode) ++counters_.mode_changes;
    fc_heartbeat_ = *hb;
    last_heartbeat_us_ = t_rx_us;
    accepted_mode_.reset();  // the heartbeat tells again
  } else if (auto att = mavlink::unpack_attitude(frame)) {
    ++counters_.attitudes;
    const TimeUs fc_us = static_cast<TimeUs>(att->time_boot_ms) * kUsPerMs;
    if (!take_fc_stamp(fc_us, t_rx_us)) return;
    AttitudeSample s;
    s.roll_rad = att->roll_rad;
    s.pitch_rad = att->pitch_rad;
    s.yaw_rad = att->yaw_rad;
    s.rates_rad_s =
        Eigen::Vector3d(att->rollspeed_rad_s, att->pitchspeed_rad_s, att->yawspeed_rad_s);
    attitude_.push(fc_us, s);
  } else if (auto pos = mavlink::unpack_local_position_ned(frame)) {
    ++counters_.local_positions;
    const TimeUs fc_us = static_cast<TimeUs>(pos->time_boot_ms) * kUsPerMs;
    if (!take_fc_stamp(fc_us, t_rx_us)) return;
    LocalPositionSample s;
    s.p_ned_m = Eigen::Vector3d(pos->x_m, pos->y_m, pos->z_m);
    s.v_ned_m_s = Eigen::Vector3d(pos->vx_m_s, pos->vy_m_s, pos->vz_m_s);
    if (const std::optional<TimeUs> previous_us = local_position_.newest_us();
        previous_us && fc_us > *previous_us) {
      detect_local_jump(fc_us - *previous_us, s);
    }
    local_position_.push(fc_us, s);
  } else if (auto alt = mavlink::unpack_altitude(frame)) {
    // time_usec is the FC's boot clock on PX4 and ArduPilot; anything else (an epoch time) is
    // not believed: arrival then.
    TimeUs t = local_time_us(static_cast<TimeUs>(alt->time_usec), t_rx_us);
    if (t_rx_us - t > options_.clock_sync.max_delay_us) t = t_rx_us - options_.assumed_latency_us;
    altitude_ = FcAltitude{t, alt->altitude_local_m};
  } else if (auto gpi = mavlink::unpack_global_position_int(frame)) {
    const TimeUs fc_us = static_cast<TimeUs>(gpi->time_boot_ms) * kUsPerMs;
    if (!take_fc_stamp(fc_us, t_rx_us)) return;
    const TimeUs t = local_time_us(fc_us, t_rx_us);
    global_ = GlobalFix{t, gpi->lat_degE7 * 1e-7, gpi->lon_degE7 * 1e-7};
    // Only when ALTITUDE is not streamed: it is the better (local) altitude.
    if (!altitude_ || t_rx_us - altitude_->t_us > options_.link_timeout_us) {
      altitude_ = FcAltitude{t, gpi->relative_alt_mm * 1e-3};
    }
  } else if (auto ts = mavlink::unpack_timesync(frame)) {
    if (ts->tc1_ns == 0) {
      // The FC synchronising with us: answered at the next poll with our time, its stamp
      // mirrored.
      const bool for_us = ts->target_system == 0 || ts->target_system == options_.system_id;
      if (for_us)
        timesync_requests_.push_back(
            TimesyncRequest{ts->ts1_ns, frame.system_id, frame.component_id, t_rx_us});
    } else {
      clock_.on_timesync(ts->tc1_ns, ts->ts1_ns, t_rx_us);
      if (clock_.epoch() != clock_epoch_) {
        clock_epoch_ = clock_.epoch();
        restart_histories();
      }
    }
  } else if (auto ds = mavlink::unpack_distance_sensor(frame)) {
    if (ds->orientation != mavlink::kMavSensorRotationPitch270) return;
    const TimeUs fc_us = static_cast<TimeUs>(ds->time_boot_ms) * kUsPerMs;
    FcRange r;
    r.t_us = local_time_us(fc_us, t_rx_us);
    // A stamp we cannot place (no FC clock yet, or not its boot clock): arrival then.
    if (t_rx_us - r.t_us > options_.clock_sync.max_delay_us) {
      r.t_us = t_rx_us - options_.assumed_latency_us;
    }
    r.distance_m = ds->current_distance_cm * 0.01;
    r.min_m = ds->min_distance_cm * 0.01;
    r.max_m = ds->max_distance_cm * 0.01;
    r.type = ds->type;
    if (ds->covariance_cm2 != 0xFF && ds->covariance_cm2 != 0) {
      r.covariance_m2 = ds->covariance_cm2 * 1e-4;
    }
    downward_range_ = r;
  } else if (auto ack = mavlink::unpack_command_ack(frame)) {
    on_command_ack(*ack);
  } else if (auto ess = mavlink::unpack_extended_sys_state(frame)) {
    landed_state_ = std::make_pair(t_rx_us, ess->landed_state);
  }
}

std::optional<std::uint8_t> FcLink::landed_state(TimeUs now_us) const {
  if (!landed_state_ || now_us - landed_state_->first > options_.link_timeout_us)
    return std::nullopt;
  return landed_state_->second;
}

std::optional<Eigen::Vector2d> FcLink::global_to_local_ne(double lat_deg, double lon_deg) const {
  if (!global_) return std::nullopt;
  const std::optional<LocalPositionSample> here = local_position_at(global_->t_us);
  if (!here) return std::nullopt;
  // Flat earth over the few metres to hundreds of metres a landing point is away.
  constexpr double kEarthRadius_m = 6378137.0;
  constexpr double kDegToRad = M_PI / 180.0;
  const double dn = (lat_deg - global_->lat_deg) * kDegToRad * kEarthRadius_m;
  const double de = (lon_deg - global_->lon_deg) * kDegToRad * kEarthRadius_m *
                    std::cos(global_->lat_deg * kDegToRad);
  return Eigen::Vector2d(here->p_ned_m.x() + dn, here->p_ned_m.y() + de);
}

std::vector<CompanionCommand> FcLink::take_companion_commands() {
  std::vector<CompanionCommand> out;
  out.swap(companion_commands_);
  return out;
}

void FcLink::queue_command_ack(const CompanionCommand& to, std::uint8_t result) {
  mavlink::CommandAck ack;
  ack.command = to.command.command;
  ack.result = result;
  ack.target_system = to.from_system;
  ack.target_component = to.from_component;
  queue(ack);
}

void FcLink::on_command_ack(const mavlink::CommandAck& ack) {
  // Ours only when addressed to us exactly (0 is "not addressed": PX4 sends the ground
  // station's ACKs on our link too) and for a command we still await.
  const bool to_us =
      ack.target_system == options_.system_id && ack.target_component == options_.component_id;
  const auto waiting = std::find_if(awaited_.begin(), awaited_.end(),
                                    [&ack](const auto& a) { return a.command == ack.command; });
  if (!to_us || waiting == awaited_.end()) {
    ++counters_.command_acks_ignored;
    return;
  }
  command_ack_ = ack;
  ++counters_.command_acks;
  if (ack.result == mavlink::kMavResultInProgress) return;  // the final answer follows
  const bool refused = ack.result != mavlink::kMavResultAccepted;
  if (refused && !refusal_) refusal_ = std::make_pair(waiting->kind, ack.result);
  if (!refused && waiting->custom_mode) accepted_mode_ = waiting->custom_mode;
  awaited_.erase(waiting);  // a second ACK for it (PX4's mode change) is not ours any more
}

FcState FcLink::fc_state(TimeUs now_us) {
  FcState fc;
  fc.link_alive = alive(now_us);
  switch (autopilot()) {
    case mavlink::Autopilot::kPx4:
      fc.stack = FcStack::kPx4;
      break;
    case mavlink::Autopilot::kArduPilot:
      fc.stack = FcStack::kArduPilot;
      break;
    case mavlink::Autopilot::kUnknown:
      break;
  }
  if (fc.link_alive && fc_heartbeat_) {
    fc.armed = mavlink::armed(*fc_heartbeat_);
    const mavlink::FlightMode mode = mavlink::flight_mode_of(
        autopilot(), accepted_mode_ ? *accepted_mode_ : fc_heartbeat_->custom_mode);
    fc.guided = mode == mavlink::FlightMode::kGuided;
    fc.land_mode = mode == mavlink::FlightMode::kLand;
  }
  fc.mode_changes = counters_.mode_changes;
  fc.heartbeat_us = last_heartbeat_us_;
  if (const std::optional<std::uint8_t> landed = landed_state(now_us);
      landed && *landed <= static_cast<std::uint8_t>(LandedState::kLanding)) {
    fc.landed = static_cast<LandedState>(*landed);
  }
  if (refusal_) {
    fc.command_denied = true;
    fc.denied_command = refusal_->first;
    fc.denied_result = refusal_->second;
    refusal_.reset();
  }
  return fc;
}

bool FcLink::on_ground_or_disarmed(TimeUs now_us) const {
  const std::optional<std::uint8_t> landed = landed_state(now_us);
  return (landed && *landed == mavlink::kMavLandedStateOnGround) ||
         (fc_heartbeat_ && !mavlink::armed(*fc_heartbeat_));
}

std::vector<CompanionRequest> FcLink::take_requests(std::optional<CompanionRequest>& pending) {
  std::vector<CompanionRequest> taken;
  for (const CompanionCommand& c : take_companion_commands()) {
    const std::uint16_t id = c.command.command;
    if (id != mavlink::kMavCmdNavLand && id != mavlink::kMavCmdNavTakeoff &&
        id != mavlink::kMavCmdMissionStart) {
      queue_command_ack(c, mavlink::kMavResultUnsupported);
      continue;
    }
    if (pending) answer(*pending, RequestAnswer::kCancelled);
    CompanionRequest r;
    r.kind = id == mavlink::kMavCmdNavLand      ? RequestKind::kLand
             : id == mavlink::kMavCmdNavTakeoff ? RequestKind::kTakeoff
                                                : RequestKind::kFollow;
    r.command = c;
    const mavlink::CommandLong& cmd = c.command;
    if (r.kind == RequestKind::kLand && std::isfinite(cmd.param5) && std::isfinite(cmd.param6) &&
        (cmd.param5 != 0.0f || cmd.param6 != 0.0f))
      r.lat_lon_deg = Eigen::Vector2d(cmd.param5, cmd.param6);
    if (std::isfinite(cmd.param7)) r.altitude_m = cmd.param7;
    pending = r;
    taken.push_back(r);
  }
  return taken;
}

void FcLink::answer(const CompanionRequest& request, RequestAnswer answer) {
  switch (answer) {
    case RequestAnswer::kAccepted:
      return queue_command_ack(request.command, mavlink::kMavResultAccepted);
    case RequestAnswer::kDenied:
      return queue_command_ack(request.command, mavlink::kMavResultDenied);
    case RequestAnswer::kCancelled:
      return queue_command_ack(request.command, mavlink::kMavResultCancelled);
  }
}

void FcLink::request_control() {
  const mavlink::Autopilot ap = autopilot();
  if (fc_heartbeat_ &&
      mavlink::flight_mode_of(ap, fc_heartbeat_->custom_mode) != mavlink::FlightMode::kGuided)
    hand_back_mode_ = fc_heartbeat_->custom_mode;
  queue_command(
      mavlink::kMavCmdDoSetMode,
      mavlink::set_mode_params(ap, mavlink::custom_mode_of(ap, mavlink::FlightMode::kGuided)));
}

void FcLink::arm(bool on) {
  queue_command(mavlink::kMavCmdComponentArmDisarm, {on ? 1.0f : 0.0f, 0, 0, 0, 0, 0, 0});
}

void FcLink::takeoff(double altitude_above_home_m) {
  queue_command(mavlink::kMavCmdNavTakeoff,
                {0, 0, 0, 0, 0, 0, static_cast<float>(altitude_above_home_m)});
}

void FcLink::land_mode() {
  const mavlink::Autopilot ap = autopilot();
  queue_command(
      mavlink::kMavCmdDoSetMode,
      mavlink::set_mode_params(ap, mavlink::custom_mode_of(ap, mavlink::FlightMode::kLand)));
}

void FcLink::hand_back() {
  const mavlink::Autopilot ap = autopilot();
  queue_command(mavlink::kMavCmdDoSetMode,
                mavlink::set_mode_params(
                    ap, hand_back_mode_ ? *hand_back_mode_
                                        : mavlink::custom_mode_of(ap, mavlink::FlightMode::kHold)));
}

bool FcLink::alive(TimeUs now_us) const {
  const auto age = heartbeat_age_us(now_us);
  return age && *age <= options_.heartbeat_timeout_us && last_frame_us_ &&
         now_us - *last_frame_us_ <= options_.link_timeout_us;
}

std::optional<TimeUs> FcLink::heartbeat_age_us(TimeUs now_us) const {
  if (!last_heartbeat_us_) return std::nullopt;
  return now_us - *last_heartbeat_us_;
}

void FcLink::queue_statustext(std::uint8_t severity, const std::string& text) {
  mavlink::Statustext m;
  m.severity = severity;
  if (text.size() <= mavlink::kStatustextLen) {
    m.text = text;  // id 0: a message in one chunk
    queue(m);
    return;
  }
  // Longer texts go out in chunks with one non-zero id for the receiver to join them; the last
  // chunk ends with a NUL, so a text filling whole chunks gets an empty one after them.
  statustext_id_ = static_cast<std::uint16_t>(statustext_id_ == 0xFFFF ? 1 : statustext_id_ + 1);
  m.id = statustext_id_;
  for (std::size_t start = 0; start <= text.size(); start += mavlink::kStatustextLen) {
    m.text = text.substr(start, mavlink::kStatustextLen);
    queue(m);
    ++m.chunk_seq;
    if (m.text.size() < mavlink::kStatustextLen) break;
  }
}

void FcLink::queue_landing_target(const PadTarget& target, TimeUs t_capture_us, TimeUs /*now_us*/) {
  if (landing_target_ == LandingTargetForm::kNone) return;
  mavlink::LandingTarget m;
  // The exposure on our clock, always: PX4 converts it with its own TIMESYNC estimate of our
  // clock (sync_stamp), ArduPilot ignores it. One clock, so no switch mid-flight.
  m.time_usec = static_cast<std::uint64_t>(std::max<TimeUs>(0, t_capture_us));
  m.angle_x_rad = static_cast<float>(target.angle_x_rad);
  m.angle_y_rad = static_cast<float>(target.angle_y_rad);
  m.distance_m = static_cast<float>(target.distance_m);
  m.type = mavlink::kLandingTargetTypeVisionOther;
  m.position_valid = 1;
  // auto: the form of the stack the heartbeat names (PX4 LOCAL_NED position, ArduPilot BODY_FRD);
  // before a heartbeat, or for another autopilot, PX4's.
  const bool px4_form =
      landing_target_ == LandingTargetForm::kPx4 || (landing_target_ == LandingTargetForm::kAuto &&
                                                     autopilot() != mavlink::Autopilot::kArduPilot);
  if (px4_form) {
    if (!target.p_ned_m) {
      ++counters_.landing_targets_unsent;  // PX4 takes local NED only
      return;
    }
    m.frame = mavlink::kMavFrameLocalNed;
    m.x_m = static_cast<float>(target.p_ned_m->x());
    m.y_m = static_cast<float>(target.p_ned_m->y());
    m.z_m = static_cast<float>(target.p_ned_m->z());
  } else {
    m.frame = mavlink::kMavFrameBodyFrd;
    m.x_m = static_cast<float>(target.p_body_m.x());
    m.y_m = static_cast<float>(target.p_body_m.y());
    m.z_m = static_cast<float>(target.p_body_m.z());
  }
  queue(m);
  ++counters_.landing_targets;
}

void FcLink::queue_distance_sensor(double height_m, double min_m, double max_m, TimeUs t_us,
                                   TimeUs /*now_us*/) {
  if (!options_.distance_sensor) return;
  mavlink::DistanceSensor m;
  m.time_boot_ms = fc_time_boot_ms(t_us);
  m.min_distance_cm = to_cm(min_m);
  m.max_distance_cm = to_cm(max_m);
  m.current_distance_cm = to_cm(height_m);
  m.type = mavlink::kMavDistanceSensorUltrasound;
  m.orientation = mavlink::kMavSensorRotationPitch270;
  queue(m);
}

void FcLink::queue_setpoint(const Eigen::Vector3d& p_ned_m, const Eigen::Vector3d& v_ned_m_s,
                            const Eigen::Vector3d& a_ned_m_s2, double yaw_rad, TimeUs now_us) {
  if (!options_.setpoints) return;
  mavlink::SetPositionTargetLocalNed m;
  m.time_boot_ms = fc_time_boot_ms(now_us);
  m.target_system = static_cast<std::uint8_t>(options_.fc_system_id);
  m.target_component = static_cast<std::uint8_t>(options_.fc_component_id);
  m.coordinate_frame = mavlink::kMavFrameLocalNed;
  const bool velocity = feedforward_ != FeedForward::kNone;
  const bool acceleration = feedforward_ == FeedForward::kAcceleration;
  // Position and yaw always; the feed-forward the options name; the rest ignored.
  m.type_mask = mavlink::kTypeMaskYawRateIgnore;
  if (!velocity) m.type_mask |= mavlink::kTypeMaskVelocityIgnore;
  if (!acceleration) m.type_mask |= mavlink::kTypeMaskAccelerationIgnore;
  m.x_m = static_cast<float>(p_ned_m.x());
  m.y_m = static_cast<float>(p_ned_m.y());
  m.z_m = static_cast<float>(p_ned_m.z());
  if (velocity) {
    m.vx_m_s = static_cast<float>(v_ned_m_s.x());
    m.vy_m_s = static_cast<float>(v_ned_m_s.y());
    m.vz_m_s = static_cast<float>(v_ned_m_s.z());
  }
  if (acceleration) {
    m.afx_m_s2 = static_cast<float>(a_ned_m_s2.x());
    m.afy_m_s2 = static_cast<float>(a_ned_m_s2.y());
    m.afz_m_s2 = static_cast<float>(a_ned_m_s2.z());
  }
  m.yaw_rad = static_cast<float>(yaw_rad);
  queue(m);
}

void FcLink::queue_command(std::uint16_t command, const std::array<float, 7>& params) {
  if (!options_.commands) return;
  // Awaited from now on; a repeat of a command still awaited keeps the one wait.
  FcCommand kind = FcCommand::kNone;
  if (command == mavlink::kMavCmdDoSetMode) kind = FcCommand::kMode;
  if (command == mavlink::kMavCmdNavTakeoff) kind = FcCommand::kTakeoff;
  if (command == mavlink::kMavCmdComponentArmDisarm)
    kind = params[0] > 0.5f ? FcCommand::kArm : FcCommand::kDisarm;
  const std::optional<std::uint32_t> custom_mode =
      kind == FcCommand::kMode ? mavlink::custom_mode_of_set_mode(autopilot(), params)
                               : std::nullopt;
  const auto same = std::find_if(awaited_.begin(), awaited_.end(),
                                 [command](const auto& a) { return a.command == command; });
  std::uint8_t confirmation = 0;
  if (same != awaited_.end()) {
    // MAVLink's command protocol: an unanswered command sent again counts up `confirmation`;
    // other parameters make it a new command.
    if (same->params == params && same->confirmation < 255) confirmation = same->confirmation + 1;
    *same = AwaitedCommand{command, kind, custom_mode, params, confirmation};
  } else {
    awaited_.push_back(AwaitedCommand{command, kind, custom_mode, params, 0});
  }
  mavlink::CommandLong c =
      mavlink::command_long(static_cast<std::uint8_t>(options_.fc_system_id),
                            static_cast<std::uint8_t>(options_.fc_component_id), command, params);
  c.confirmation = confirmation;
  queue(c);
}

std::vector<std::vector<std::uint8_t>> FcLink::poll(TimeUs now_us, std::uint8_t mav_state,
                                                    bool engaged) {
  std::vector<std::vector<std::uint8_t>> out;
  if (!next_heartbeat_us_ || now_us >= *next_heartbeat_us_) {
    mavlink::Heartbeat hb;
    hb.type = mavlink::kMavTypeOnboardController;
    hb.autopilot = mavlink::kMavAutopilotInvalid;
    hb.system_status = engaged ? mavlink::kMavStateActive : mav_state;
    out.push_back(encode(mavlink::kMsgIdHeartbeat, mavlink::pack(hb)));
    const TimeUs period_us = s_to_us(1.0 / options_.heartbeat_rate_hz);
    // Keep the schedule on a grid; after a long gap restart it from now instead of bursting.
    next_heartbeat_us_ = next_heartbeat_us_ && now_us - *next_heartbeat_us_ < period_us
                             ? *next_heartbeat_us_ + period_us
                             : now_us + period_us;
  }
  // The FC's requests: tc1 halfway between their arrival and our answer going out, where a
  // symmetric round trip puts it.
  for (const TimesyncRequest& r : timesync_requests_) {
    mavlink::Timesync answer;
    answer.tc1_ns = (r.t_rx_us + (now_us - r.t_rx_us) / 2) * 1000;
    answer.ts1_ns = r.ts1_ns;
    answer.target_system = r.system;
    answer.target_component = r.component;
    out.push_back(encode(mavlink::kMsgIdTimesync, mavlink::pack(answer)));
    ++counters_.timesync_answered;
  }
  timesync_requests_.clear();
  // Our own exchange only once the FC is heard: a request into a dead link is noise.
  if (last_heartbeat_us_) {
    if (auto ts1 = clock_.request(now_us)) {
      mavlink::Timesync request;
      request.ts1_ns = *ts1;
      request.target_system = static_cast<std::uint8_t>(options_.fc_system_id);
      request.target_component = static_cast<std::uint8_t>(options_.fc_component_id);
      out.push_back(encode(mavlink::kMsgIdTimesync, mavlink::pack(request)));
    }
  }
  while (!outbox_.empty()) {
    out.push_back(encode(outbox_.front().id, outbox_.front().payload));
    outbox_.pop_front();
  }
  // Without a key nothing goes (Signing counts it): an unsigned frame would be a downgrade.
  out.erase(std::remove_if(out.begin(), out.end(), [](const auto& f) { return f.empty(); }),
            out.end());
  counters_.frames_sent += out.size();
  return out;
}

std::vector<std::uint8_t> FcLink::encode(std::uint32_t id,
                                         const std::vector<std::uint8_t>& payload) {
  return signing_.encode(encoder_, id, payload,
                         signing_.signs_outgoing() ? unix_clock_() : TimeUs{0});
}

}  // namespace vtol
