#include "vtolpilot/loop/loop.hpp"

#include <cmath>
#include <limits>

#include "vtolpilot/core/json.hpp"
#include "vtolpilot/flight/flight_json.hpp"
#include "vtolpilot/record/flight_dir.hpp"

namespace vtol {

namespace {
// 1σ of a camera height from one sonar ground fit, before the height filter is valid: the fit is
// centimetre-exact on flat ground, this allows for grass, slopes and an unfiltered spike.
constexpr double kUnfilteredHeightSigma_m = 0.1;
}  // namespace

const char* to_string(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "none";
    case StopReason::kRequested:
      return "stop requested";
    case StopReason::kEndOfRecording:
      return "end of recording";
    case StopReason::kTickLimit:
      return "tick limit";
    case StopReason::kRecorderFailed:
      return "recorder failed";
  }
  return "unknown";
}

Loop::Loop(const Config& config, LoopDevices devices, LoopTime time, LoopServices services)
    : config_(config),
      devices_(devices),
      time_(time),
      services_(std::move(services)),
      supervisor_(config.supervisor),
      fc_link_(config.mavlink),
      sonar_height_(config.sonars, config.height_filter),
      flight_(config.flight) {
  // One tick per frame: the budget is the camera period.
  summary_.timing.budget_us = s_to_us(1.0 / config_.camera.rate_hz);
  Expected<Perception> perception = Perception::create(config_);
  if (perception) {
    perception_.emplace(std::move(perception).value());
  } else {
    vision_failure_ = perception.error().message;
  }
}

void Loop::log(const std::string& line) const {
  if (services_.log) services_.log(line);
}

void Loop::start() {
  const TimeUs now_us = now();
  opened_ = true;
  for (Device* device : std::initializer_list<Device*>{&devices_.camera, &devices_.adc,
                                                       &devices_.serial, &devices_.light}) {
    Status status = device->open(now_us);
    if (device == &devices_.camera) camera_opened_ = bool(status);
    if (device == &devices_.adc) adc_opened_ = bool(status);
    if (device == &devices_.serial) serial_opened_ = bool(status);
    if (!status) {
      opened_ = false;
      open_failure_ +=
          (open_failure_.empty() ? "" : "; ") + device->name() + ": " + status.error().message;
      log("open " + device->name() + " failed: " + status.error().message);
    }
  }
  if (!perception_) {
    // Without its eyes the autopilot must never engage: the same fault as a dead device.
    opened_ = false;
    open_failure_ +=
        (open_failure_.empty() ? "" : "; ") + std::string("vision: ") + vision_failure_;
    log("vision stage failed: " + vision_failure_);
  }
  services_.notifier.ready();
  services_.notifier.status(opened_ ? "initialising" : "fault: " + open_failure_);
}

void Loop::send(TimeUs now_us, const std::vector<std::uint8_t>& frame) {
  if (frame.empty() || !serial_opened_) return;
  // A failed write is counted by the serial device's health; the loop carries on.
  (void)devices_.serial.write(now_us, frame.data(), frame.size());
  if (services_.recorder != nullptr) (void)services_.recorder->link_frame(now_us, frame);
}

bool Loop::tick() {
  if (services_.stop.stop_requested()) {
    summary_.reason = StopReason::kRequested;
    return false;
  }
  const Clock& prof = time_.profiler;
  const TimeUs period_us = summary_.timing.budget_us;
  TimingReport& timing = summary_.timing;

  // 1. The frame paces the loop (a live camera blocks until the next exposure).
  const TimeUs t_grab = prof.now_us();
  std::optional<Frame> frame;
  if (camera_opened_) {
    Expected<Frame> grabbed = devices_.camera.grab();
    if (grabbed) {
      frame = std::move(grabbed).value();
      ++summary_.frames;
    } else if (grabbed.error().code == ErrorCode::kEndOfStream) {
      summary_.reason = StopReason::kEndOfRecording;
      return false;
    }
  }
  const TimeUs t_adc = prof.now_us();
  timing.at(Stage::kGrab).add(t_adc - t_grab);

  if (time_.replay != nullptr) {
    // Replayed time follows the recording; without a frame it moves on by one period.
    if (frame) {
      time_.replay->set_us(frame->t_capture_us);
    } else {
      time_.replay->advance_us(period_us);
    }
  } else if (!frame && time_.wait_until) {
    // No camera to pace us (failed or stalled): keep the loop at its rate, not spinning.
    if (!next_idle_tick_us_ || now() - *next_idle_tick_us_ > period_us) next_idle_tick_us_ = now();
    *next_idle_tick_us_ += period_us;
    time_.wait_until(*next_idle_tick_us_);
  }
  const TimeUs now_us = now();

  // 2. ADC at its own rate.
  bool adc_new = false;
  const TimeUs adc_period_us = s_to_us(1.0 / config_.adc.rate_hz);
  if (adc_opened_ && (!next_adc_us_ || now_us + config_.loop.adc_poll_margin_us >= *next_adc_us_)) {
    Expected<AdcSample> sample = devices_.adc.read(now_us);
    if (sample) {
      last_adc_ = *sample;
      adc_new = true;
      if (services_.recorder != nullptr) (void)services_.recorder->adc(*sample);
    }
    next_adc_us_ = next_adc_us_ && now_us - *next_adc_us_ < adc_period_us
                       ? *next_adc_us_ + adc_period_us
                       : now_us + adc_period_us;
  }
  const TimeUs t_rx = prof.now_us();
  timing.at(Stage::kAdc).add(t_rx - t_adc);

  // 3. Everything the flight controller sent since the last tick.
  rx_buffer_.clear();
  rx_frames_.clear();
  if (serial_opened_ && devices_.serial.read(now_us, rx_buffer_)) {
    parser_.push(rx_buffer_.data(), rx_buffer_.size(), rx_frames_);
  }
  for (const mavlink::Frame& f : rx_frames_) {
    if (services_.recorder != nullptr) (void)services_.recorder->link_frame(now_us, f.raw);
    fc_link_.on_frame(f, now_us);
  }
  // The sonars, tilt-corrected with the attitude at the sample's time, and the FC's altitude go
  // into the height filter (after the link so that the attitude is the freshest).
  if (adc_new) {
    const std::optional<AttitudeSample> att =
        fc_link_.alive(now_us) ? fc_link_.attitude_at(last_adc_->t_us) : std::nullopt;
    last_sonar_step_ =
        sonar_height_.on_sample(*last_adc_, att ? att->roll_rad : 0.0, att ? att->pitch_rad : 0.0);
    if (last_sonar_step_->height.valid && summary_.final_state != SupervisorState::kFault)
      fc_link_.queue_distance_sensor(last_sonar_step_->height.height_m, config_.sonars.min_range_m,
                                     config_.sonars.max_range_m, last_adc_->t_us, now_us);
  }
  if (const auto& alt = fc_link_.altitude(); alt && alt->t_us != last_fc_altitude_us_) {
    sonar_height_.height_filter().add_fc_altitude(alt->t_us, alt->altitude_m);
    last_fc_altitude_us_ = alt->t_us;
  }
  const TimeUs t_vision = prof.now_us();
  timing.at(Stage::kLinkRx).add(t_vision - t_rx);

  // 4. What the frame shows, with the vehicle's state at its exposure time.
  std::optional<PerceptionOutput> seen;
  std::optional<PadMeasurement> pad_fix;  // the pad seen, with the state it was seen in
  std::optional<FlowMeasurement> flow_fix;
  if (frame && perception_) {
    PerceptionInput pin;
    pin.t_capture_us = frame->t_capture_us;
    // The camera's height from the filter at the exposure; before it is valid, the ground fit of
    // the last sample while the ADC is healthy (a stale reading is no height).
    const HeightEstimate h = sonar_height_.height_filter().estimate(frame->t_capture_us);
    if (h.valid) {
      pin.height_m = h.height_m - config_.mount.z_m;
    } else if (last_sonar_step_ && last_sonar_step_->ground.valid &&
               devices_.adc.health().status(now_us) == DeviceStatus::kOk) {
      pin.height_m = last_sonar_step_->ground.height_m - config_.mount.z_m;
    } else if (standing_on_the_ground(now_us)) {
      pin.height_m = config_.sonars.standing_height_m - config_.mount.z_m;
    } else if (h.started && h.fc_bias_known && fc_link_.alive(now_us)) {
      // Sonars gone: the filter carries the height on the FC's altitude (its offset to the
      // ground learnt while they worked), as the source design falls back to the FC's height.
      pin.height_m = h.height_m - config_.mount.z_m;
    }
    const std::optional<AttitudeSample> attitude =
        fc_link_.alive(now_us) ? fc_link_.attitude_at(frame->t_capture_us) : std::nullopt;
    pin.attitude = attitude;
    seen = perception_->step(frame->image, pin);
    if (seen->flow.divergence.valid)
      sonar_height_.height_filter().add_time_to_contact(
          frame->t_capture_us, seen->flow.divergence.tau_s, config_.mount.z_m);
    last_frame_us_ = frame->t_capture_us;
    const std::optional<LocalPositionSample> local_then =
        fc_link_.local_position_at(frame->t_capture_us);
    if (seen->pad.found && attitude && pin.height_m) {
      if (std::optional<PadTarget> t =
              pad_target(perception_->camera(), seen->pad.u_px, seen->pad.v_px, *attitude,
                         *pin.height_m, local_then)) {
        // The height's uncertainty scales the fix's: the filter's σ while valid, else at least
        // a coarse one (a single sonar fit, or the FC's altitude without the sonars).
        pad_fix.emplace();
        pad_fix->t_capture_us = frame->t_capture_us;
        pad_fix->target = std::move(*t);
        pad_fix->attitude = *attitude;
        pad_fix->height_sigma_m = h.valid ? h.height_sigma_m()
                                  : h.started
                                      ? std::max(h.height_sigma_m(), kUnfilteredHeightSigma_m)
                                      : kUnfilteredHeightSigma_m;
      }
    }
    if (seen->ground && seen->ground->valid && attitude && local_then) {
      flow_fix =
          FlowMeasurement{frame->t_capture_us, *seen->ground, *attitude, local_then->v_ned_m_s};
    }
  }
  const bool frame_size_ok = !seen || seen->frame_size_ok;
  const TimeUs t_decide = prof.now_us();
  timing.at(Stage::kVision).add(t_decide - t_vision);

  // 5. Decide.
  SupervisorInput in;
  in.now_us = now_us;
  in.devices_opened = opened_;
  in.open_failure = open_failure_;
  in.camera = devices_.camera.health().status(now_us);
  in.adc = devices_.adc.health().status(now_us);
  in.serial = devices_.serial.health().status(now_us);
  in.fc_link_alive = fc_link_.alive(now_us);
  const SupervisorOutput decision = supervisor_.step(in);
  std::vector<std::string> events;
  if (decision.changed) events.push_back(std::string("state ") + to_string(decision.state));
  if (frame_size_ok != frame_size_was_ok_) {
    events.push_back(frame_size_ok
                         ? "frames of the configured size again"
                         : "frame " + std::to_string(frame->image.cols) + "x" +
                               std::to_string(frame->image.rows) + " is not the configured " +
                               std::to_string(config_.camera.width_px) + "x" +
                               std::to_string(config_.camera.height_px) +
                               " 8-bit BGR: vision skipped");
    frame_size_was_ok_ = frame_size_ok;
  }
  if (in.fc_link_alive != link_was_alive_) {
    events.push_back(in.fc_link_alive ? "link up" : "link lost");
    link_was_alive_ = in.fc_link_alive;
  }
  for (const SupervisorMessage& m : decision.messages) {
    fc_link_.queue_statustext(m.severity, m.text);
    events.push_back(m.text);
  }

  // 5b. The flight logic: landing, take-off and their failsafes, on the state at this tick.
  FlightInput fin;
  fin.t_us = now_us;
  fin.may_engage = decision.state == SupervisorState::kStandby;
  if (!fin.may_engage) fin.engage_blocker = std::string("autopilot ") + to_string(decision.state);
  fin.fc = fc_state(now_us);
  if (fin.fc.link_alive) {
    fin.local = fc_link_.local_position_at(now_us);
    fin.attitude = fc_link_.attitude_at(now_us);
  }
  fin.pad = pad_fix;
  fin.flow = flow_fix;
  fin.last_frame_us = last_frame_us_;
  fin.height = sonar_height_.height_filter().estimate(now_us);
  take_requests(fin, events);
  const FlightOutput flight = flight_.step(fin);
  if (pending_request_ && fin.request != FlightRequest::kNone) {
    const bool taken =
        flight.state != FlightState::kStandby || fin.request == FlightRequest::kAbort;
    fc_link_.queue_command_ack(*pending_request_,
                               taken ? mavlink::kMavResultAccepted : mavlink::kMavResultDenied);
    pending_request_.reset();
  }
  if (flight.setpoint)
    fc_link_.queue_setpoint(flight.setpoint->p_ned_m, flight.setpoint->yaw_rad, now_us);
  send_commands(flight);
  if (flight.changed) events.push_back(std::string("flight ") + to_string(flight.state));
  for (const FlightEvent& e : flight.events) {
    fc_link_.queue_statustext(
        e.severity == kFlightWarning ? mavlink::kMavSeverityWarning : mavlink::kMavSeverityInfo,
        e.text);
    events.push_back(e.text);
  }
  for (const std::string& e : events) log(e);
  if (decision.changed) services_.notifier.status(to_string(decision.state));
  const TimeUs t_tx = prof.now_us();
  timing.at(Stage::kDecide).add(t_tx - t_decide);

  // 6. Tell the flight controller; show the state. The pad goes out only while we may engage:
  // a degraded or faulty autopilot's measurements are not to be landed on.
  if (pad_fix && decision.state == SupervisorState::kStandby)
    fc_link_.queue_landing_target(pad_fix->target, frame->t_capture_us, now_us);
  const bool engaged = flight.engaged && decision.state != SupervisorState::kFault;
  for (const std::vector<std::uint8_t>& out :
       fc_link_.poll(now_us, engaged ? mavlink::kMavStateActive : decision.mav_state))
    send(now_us, out);
  (void)devices_.light.show(engaged ? LightPattern::kEngaged : decision.light, now_us);
  const TimeUs t_record = prof.now_us();
  timing.at(Stage::kLinkTx).add(t_record - t_tx);

  // 7. The decision line for this tick.
  JsonObject line;
  line.field("tick", summary_.ticks).field("t_us", now_us);
  if (frame) {
    line.field(
        "frame",
        JsonObject().field("seq", frame->sequence).field("t_capture_us", frame->t_capture_us));
  } else {
    line.null_field("frame");
  }
  line.field("state", to_string(decision.state));
  line.field("devices", JsonObject()
                            .field("camera", to_string(in.camera))
                            .field("adc", to_string(in.adc))
                            .field("serial", to_string(in.serial))
                            .field("light", to_string(decision.light)));
  JsonObject link;
  link.field("alive", in.fc_link_alive);
  if (auto age = fc_link_.heartbeat_age_us(now_us)) {
    link.field("heartbeat_age_us", *age);
  } else {
    link.null_field("heartbeat_age_us");
  }
  link.field("rx_frames", parser_.stats().frames_ok)
      .field("crc_errors", parser_.stats().crc_errors);
  line.field("link", link);
  if (adc_new) {
    JsonObject sonar;
    sonar.field("t_us", last_adc_->t_us);
    add_sonar_height_fields(sonar, config_.sonars, *last_adc_, *last_sonar_step_);
    line.field("sonar", sonar);
  }
  if (seen && seen->frame_size_ok) {
    line.field("pad", pad_json(seen->pad));
    line.field("flow", flow_json(seen->flow));
  }
  if (pad_fix) line.field("target", target_json(pad_fix->target));
  line.field("flight", to_json(flight));
  if (!events.empty()) line.field("events", events);

  if (services_.recorder != nullptr) {
    Status recorded = frame ? services_.recorder->frame(*frame) : ok_status();
    if (recorded) recorded = services_.recorder->decision(line.str());
    if (recorded)
      recorded = services_.recorder->flush_if_due(now_us, config_.loop.flush_interval_us);
    if (!recorded) {
      log("recording failed: " + recorded.error().message);
      summary_.reason = StopReason::kRecorderFailed;
      return false;
    }
  }
  const TimeUs t_end = prof.now_us();
  timing.at(Stage::kRecord).add(t_end - t_record);
  const TimeUs work_us = t_end - t_adc;  // waiting for the frame is not work
  timing.at(Stage::kWork).add(work_us);
  if (work_us > period_us) ++timing.overruns;

  ++summary_.ticks;
  summary_.final_state = decision.state;
  summary_.final_flight_state = flight.state;
  last_flight_ = flight;
  last_pad_.reset();
  if (seen && seen->frame_size_ok && seen->pad.found) last_pad_ = seen->pad;
  summary_.parser = parser_.stats();
  summary_.link = fc_link_.counters();
  // Only a tick that completed pets the watchdog: a stalled loop lets systemd restart us.
  services_.notifier.watchdog(t_end);
  return true;
}

bool Loop::standing_on_the_ground(TimeUs now_us) const {
  if (!last_sonar_step_ || last_sonar_step_->legs.empty() ||
      devices_.adc.health().status(now_us) != DeviceStatus::kOk || !fc_link_.alive(now_us))
    return false;
  for (const SonarRange& leg : last_sonar_step_->legs) {
    if (leg.status != SonarStatus::kBelowRange) return false;
  }
  const std::optional<std::uint8_t> landed = fc_link_.landed_state(now_us);
  const std::optional<mavlink::Heartbeat>& hb = fc_link_.fc_heartbeat();
  return (landed && *landed == mavlink::kMavLandedStateOnGround) || (hb && !mavlink::armed(*hb));
}

FcState Loop::fc_state(TimeUs now_us) {
  FcState fc;
  fc.link_alive = fc_link_.alive(now_us);
  const std::optional<mavlink::Heartbeat>& hb = fc_link_.fc_heartbeat();
  if (fc.link_alive && hb) {
    fc.armed = mavlink::armed(*hb);
    fc.guided = mavlink::flight_mode_of(fc_link_.autopilot(), hb->custom_mode) ==
                mavlink::FlightMode::kGuided;
  }
  if (const std::optional<std::uint8_t> landed = fc_link_.landed_state(now_us);
      landed && *landed <= static_cast<std::uint8_t>(LandedState::kLanding)) {
    fc.landed = static_cast<LandedState>(*landed);
  }
  // A refusal of the arm, disarm or mode command we sent since the last tick.
  if (fc_link_.counters().command_acks != acks_seen_) {
    acks_seen_ = fc_link_.counters().command_acks;
    const mavlink::CommandAck& ack = *fc_link_.last_command_ack();
    const bool ours = ack.command == mavlink::kMavCmdDoSetMode ||
                      ack.command == mavlink::kMavCmdComponentArmDisarm;
    fc.command_denied = ours && ack.result != mavlink::kMavResultAccepted &&
                        ack.result != mavlink::kMavResultInProgress;
  }
  return fc;
}

void Loop::take_requests(FlightInput& in, std::vector<std::string>& events) {
  for (const CompanionCommand& c : fc_link_.take_companion_commands()) {
    const std::uint16_t id = c.command.command;
    const bool land = id == mavlink::kMavCmdNavLand;
    const bool takeoff = id == mavlink::kMavCmdNavTakeoff;
    if (!land && !takeoff) {
      fc_link_.queue_command_ack(c, mavlink::kMavResultUnsupported);
      continue;
    }
    if (pending_request_)
      fc_link_.queue_command_ack(*pending_request_, mavlink::kMavResultCancelled);
    pending_request_ = c;
    events.push_back(std::string("request ") + (land ? "land" : "take-off") + " from " +
                     std::to_string(c.from_system) + "/" + std::to_string(c.from_component));
  }
  if (!pending_request_) return;
  const mavlink::CommandLong& cmd = pending_request_->command;
  const bool land = cmd.command == mavlink::kMavCmdNavLand;
  in.request = land ? FlightRequest::kLand : FlightRequest::kTakeoff;
  // Where: the command's latitude/longitude when given (NAV_LAND params 5, 6), else here. The
  // ground's z: below us by the fused height, else the local frame's origin (home, on the ground).
  Eigen::Vector3d p = in.local ? in.local->p_ned_m : Eigen::Vector3d::Zero();
  if (land && std::isfinite(cmd.param5) && std::isfinite(cmd.param6) &&
      (cmd.param5 != 0.0f || cmd.param6 != 0.0f)) {
    if (auto ne = fc_link_.global_to_local_ne(cmd.param5, cmd.param6)) p.head<2>() = *ne;
  }
  const double ground_z =
      in.local && in.height.valid ? in.local->p_ned_m.z() + in.height.height_m : 0.0;
  in.start = default_start(config_.flight.landing, Eigen::Vector3d(p.x(), p.y(), ground_z));
  // NAV_TAKEOFF param7 / NAV_LAND param7: the altitude of h1 above the ground when given.
  if (std::isfinite(cmd.param7) && cmd.param7 > in.start.h2_m) in.start.h1_m = cmd.param7;
}

void Loop::send_commands(const FlightOutput& out) {
  const mavlink::Autopilot autopilot = fc_link_.autopilot();
  const std::optional<mavlink::Heartbeat>& hb = fc_link_.fc_heartbeat();
  for (FlightCommand c : out.commands) {
    switch (c) {
      case FlightCommand::kRequestControl:
        if (hb &&
            mavlink::flight_mode_of(autopilot, hb->custom_mode) != mavlink::FlightMode::kGuided)
          hand_back_mode_ = hb->custom_mode;
        fc_link_.queue_command(
            mavlink::kMavCmdDoSetMode,
            mavlink::set_mode_params(
                autopilot, mavlink::custom_mode_of(autopilot, mavlink::FlightMode::kGuided)));
        break;
      case FlightCommand::kArm:
      case FlightCommand::kDisarm:
        fc_link_.queue_command(mavlink::kMavCmdComponentArmDisarm,
                               {c == FlightCommand::kArm ? 1.0f : 0.0f, 0, 0, 0, 0, 0, 0});
        break;
      case FlightCommand::kHandBack:
        // Back to the pilot's mode; without one, the FC's own position hold.
        fc_link_.queue_command(
            mavlink::kMavCmdDoSetMode,
            mavlink::set_mode_params(
                autopilot, hand_back_mode_
                               ? *hand_back_mode_
                               : mavlink::custom_mode_of(autopilot, mavlink::FlightMode::kHold)));
        break;
    }
  }
}

LoopSummary Loop::run(std::uint64_t max_ticks) {
  start();
  while (max_ticks == 0 || summary_.ticks < max_ticks) {
    if (!tick()) break;
  }
  if (max_ticks != 0 && summary_.ticks >= max_ticks) summary_.reason = StopReason::kTickLimit;
  services_.notifier.stopping();
  return summary_;
}

}  // namespace vtol
