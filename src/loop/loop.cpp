#include "vtolpilot/loop/loop.hpp"

#include <cmath>
#include <limits>

#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/loop/decision_log.hpp"
#include "vtolpilot/loop/realtime.hpp"
#include "vtolpilot/record/flight_dir.hpp"
#include "vtolpilot/sense/camera_height.hpp"
#include "vtolpilot/sense/laser_height.hpp"
#include "vtolpilot/vision/pad_geometry.hpp"

namespace vtol {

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
  if (config_.terrain.enabled && perception_) {
    Expected<TerrainEstimator> terrain =
        TerrainEstimator::create(config_.terrain, perception_->camera());
    if (terrain) {
      terrain_.emplace(std::move(terrain).value());
    } else {
      vision_failure_ = "terrain map: " + terrain.error().message;
    }
  }
}

void Loop::log(const std::string& line) const {
  if (services_.log) services_.log(line);
}

void Loop::start() {
  if (started_) return;
  started_ = true;
  for (const std::string& m : apply_realtime(config_.loop).messages) log(m);
  const TimeUs now_us = now();
  opened_ = true;
  std::vector<Device*> devices{&devices_.camera, &devices_.adc, &devices_.serial, &devices_.light};
  if (devices_.rangefinder != nullptr) devices.push_back(devices_.rangefinder);
  for (Device* device : devices) {
    Status status = device->open(now_us);
    if (device == &devices_.camera) camera_opened_ = bool(status);
    if (device == &devices_.adc) adc_opened_ = bool(status);
    if (device == &devices_.serial) serial_opened_ = bool(status);
    if (device == devices_.rangefinder) rangefinder_opened_ = bool(status);
    if (!status) {
      opened_ = false;
      open_failure_ +=
          (open_failure_.empty() ? "" : "; ") + device->name() + ": " + status.error().message;
      log("open " + device->name() + " failed: " + status.error().message);
    }
  }
  if (!perception_ || (config_.terrain.enabled && !terrain_)) {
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
  if (FlightRecorder* r = recorder()) recorded(r->link_frame(now_us, frame));
}

FlightRecorder* Loop::recorder() const {
  return summary_.recording_failure.empty() ? services_.recorder : nullptr;
}

void Loop::recorded(const Status& status) {
  if (status || !summary_.recording_failure.empty()) return;
  summary_.recording_failure = status.error().message;
  const std::string text = "recording stopped: " + status.error().message;
  log(text);
  fc_link_.queue_statustext(kSeverityWarning, text);
  services_.notifier.status("recording stopped");
}

bool Loop::tick() {
  if (services_.stop.stop_requested()) {
    summary_.reason = StopReason::kRequested;
    return false;
  }
  TimingReport& timing = summary_.timing;
  const Clock& prof = time_.profiler;
  // Each step's duration on the real clock, whatever the loop's time runs on.
  TimeUs t_mark = prof.now_us();
  auto lap = [&](Stage stage) {
    const TimeUs t = prof.now_us();
    timing.at(stage).add(t - t_mark);
    t_mark = t;
  };
  Tick k;
  if (!grab(k)) return false;
  lap(Stage::kGrab);
  const TimeUs t_work = t_mark;  // waiting for the frame is not work
  if (last_work_start_us_) timing.period.add(t_work - *last_work_start_us_);
  last_work_start_us_ = t_work;
  advance_time(k);
  if (time_.replay != nullptr &&
      (devices_.adc.recording_ended(k.now_us) || devices_.serial.recording_ended(k.now_us))) {
    summary_.reason = StopReason::kEndOfRecording;
    return false;
  }
  read_adc(k);
  lap(Stage::kAdc);
  receive(k);
  sense(k);
  lap(Stage::kLinkRx);
  perceive(k);
  const TimeUs vision_us = prof.now_us() - t_mark;
  lap(Stage::kVision);
  if (k.exposure_timing) {
    // The latency budget: exposure → the frame's result, and how old the FC's state was then.
    LatencyBudget& b = timing.latency;
    b.exposure_to_processed.add(k.now_us - k.frame->t_capture_us + vision_us);
    if (k.exposure_timing->position_age_us)
      b.fc_sample_age.add(*k.exposure_timing->position_age_us);
    if (k.exposure_timing->clock) {
      ++b.offset_source[static_cast<std::size_t>(k.exposure_timing->clock->source)];
      b.offset_uncertainty.add(k.exposure_timing->clock->uncertainty_us);
    }
  }
  supervise(k);
  fly(k);
  lap(Stage::kDecide);
  transmit(k);
  lap(Stage::kLinkTx);
  record(k);
  lap(Stage::kRecord);
  const TimeUs work_us = t_mark - t_work;
  timing.at(Stage::kWork).add(work_us);
  if (work_us > timing.budget_us) ++timing.overruns;
  finish(k);
  // Only a tick that completed pets the watchdog: a stalled loop lets systemd restart us.
  services_.notifier.watchdog(t_mark);
  return true;
}

bool Loop::grab(Tick& k) {
  // The frame paces the loop (a live camera blocks until the next exposure).
  if (!camera_opened_) return true;
  Expected<Frame> grabbed = devices_.camera.grab();
  if (grabbed) {
    k.frame = std::move(grabbed).value();
    ++summary_.frames;
  } else if (grabbed.error().code == ErrorCode::kEndOfStream) {
    summary_.reason = StopReason::kEndOfRecording;
    return false;
  }
  return true;
}

void Loop::advance_time(Tick& k) {
  const TimeUs period_us = summary_.timing.budget_us;
  if (time_.replay != nullptr) {
    // Replayed time follows the recording; without a frame it moves on by one period.
    if (k.frame) {
      time_.replay->set_us(k.frame->t_capture_us);
    } else {
      time_.replay->advance_us(period_us);
    }
  } else if (!k.frame && time_.wait_until) {
    // No camera to pace us (failed or stalled): keep the loop at its rate, not spinning.
    if (!next_idle_tick_us_ || now() - *next_idle_tick_us_ > period_us) next_idle_tick_us_ = now();
    *next_idle_tick_us_ += period_us;
    time_.wait_until(*next_idle_tick_us_);
  }
  k.now_us = now();
}

void Loop::read_adc(Tick& k) {
  const TimeUs now_us = k.now_us;
  if (devices_.rangefinder != nullptr && rangefinder_opened_) {
    // Non-blocking: a measurement is started and read back on later ticks (hal/lidarlite.hpp).
    Expected<std::optional<RangeSample>> sample = devices_.rangefinder->poll(now_us);
    if (sample && sample.value() && sample.value()->valid) {
      const RangeSample& r = *sample.value();
      last_range_ = RangeReading{r.t_us, r.distance_m, config_.rangefinder.min_range_m,
                                 config_.rangefinder.max_range_m, -1.0};
    }
  }
  const TimeUs adc_period_us = s_to_us(1.0 / config_.adc.rate_hz);
  if (!adc_opened_ || (next_adc_us_ && now_us + config_.loop.adc_poll_margin_us < *next_adc_us_))
    return;
  Expected<AdcSample> sample = devices_.adc.read(now_us);
  if (sample) {
    last_adc_ = *sample;
    k.adc_new = true;
    if (FlightRecorder* r = recorder()) recorded(r->adc(*sample));
  }
  next_adc_us_ = next_adc_us_ && now_us - *next_adc_us_ < adc_period_us
                     ? *next_adc_us_ + adc_period_us
                     : now_us + adc_period_us;
}

void Loop::receive(Tick& k) {
  // Everything the flight controller sent since the last tick, each chunk at its arrival (so
  // the FC's clock is measured against when its bytes came, not when the tick ran), recorded
  // at that time.
  rx_chunks_.clear();
  if (serial_opened_ && devices_.serial.read_timed(k.now_us, rx_chunks_)) {
    fc_link_.receive(rx_chunks_, [&](TimeUs t_rx_us, const std::vector<std::uint8_t>& raw) {
      if (FlightRecorder* r = recorder()) recorded(r->link_frame(t_rx_us, raw));
    });
  }
}

void Loop::sense(Tick& k) {
  // A jump of the FC's local frame first: the terrain map moves with it before this tick's
  // frame is placed in the new frame.
  if (const Eigen::Vector3d& shift = fc_link_.local_frame_shift_ned_m(); shift != frame_shift_) {
    k.local_frame_shift_ned_m = shift - frame_shift_;
    frame_shift_ = shift;
    if (terrain_) terrain_->shift_frame(*k.local_frame_shift_ned_m);
  }
  // The sonars, tilt-corrected with the attitude at the sample's time, and the FC's altitude go
  // into the height filter (after the link so that the attitude is the freshest).
  const TimeUs now_us = k.now_us;
  if (k.adc_new) {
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
}

void Loop::perceive(Tick& k) {
  if (!k.frame || !perception_) return;
  const TimeUs now_us = k.now_us;
  const TimeUs t_capture_us = k.frame->t_capture_us;
  const bool adc_ok = devices_.adc.health().status(now_us) == DeviceStatus::kOk;
  const bool fc_alive = fc_link_.alive(now_us);
  CameraHeightSources heights;
  heights.filtered = sonar_height_.height_filter().estimate(t_capture_us);
  if (last_sonar_step_ && adc_ok) heights.ground = last_sonar_step_->ground;
  heights.standing =
      last_sonar_step_ && adc_ok && fc_alive &&
      standing_on_legs(last_sonar_step_->legs, fc_link_.on_ground_or_disarmed(now_us));
  heights.fc_alive = fc_alive;

  PerceptionInput pin;
  pin.t_capture_us = t_capture_us;
  pin.height_m = camera_height_m(heights, config_.mount.z_m, config_.sonars.standing_height_m);
  const std::optional<AttitudeSample> attitude =
      fc_alive ? fc_link_.attitude_at(t_capture_us) : std::nullopt;
  pin.attitude = attitude;
  const std::optional<LocalPositionSample> local_then = fc_link_.local_position_at(t_capture_us);
  if (last_flight_.expected_pad_ne_m && local_then) {
    // Last tick's expectation, in this tick's frame.
    const Eigen::Vector2d jump = k.local_frame_shift_ned_m
                                     ? Eigen::Vector2d(k.local_frame_shift_ned_m->head<2>())
                                     : Eigen::Vector2d::Zero();
    pin.expected_pad_offset_ne_m =
        *last_flight_.expected_pad_ne_m + jump - local_then->p_ned_m.head<2>();
  }
  k.seen = perception_->step(k.frame->image, pin);
  if (k.seen->flow.divergence.valid)
    sonar_height_.height_filter().add_time_to_contact(t_capture_us, k.seen->flow.divergence.tau_s,
                                                      config_.mount.z_m);
  last_frame_us_ = t_capture_us;
  k.exposure_timing = fc_link_.timing_at(t_capture_us);
  if (terrain_ && attitude && local_then) {
    k.terrain = terrain_->add_frame(k.seen->flow, t_capture_us, *attitude, local_then->p_ned_m);
  }
  if (k.seen->pad.found && attitude && pin.height_m) {
    if (std::optional<PadTarget> t =
            pad_target(perception_->camera(), k.seen->pad.u_px, k.seen->pad.v_px, *attitude,
                       *pin.height_m, local_then)) {
      k.pad_fix.emplace();
      k.pad_fix->t_capture_us = t_capture_us;
      k.pad_fix->target = std::move(*t);
      k.pad_fix->attitude = *attitude;
      k.pad_fix->height_sigma_m = camera_height_sigma_m(heights.filtered);
    }
  }
  if (k.seen->ground && k.seen->ground->valid && attitude) {
    const std::optional<Eigen::Vector3d> v_fc_then = fc_link_.position_following_velocity_at(
        t_capture_us, config_.flight.pad_filter.fc_velocity_window_us);
    if (v_fc_then) {
      k.flow_fix =
          FlowMeasurement{t_capture_us, *k.seen->ground, *attitude, *v_fc_then,
                          local_then ? std::optional(local_then->v_ned_m_s) : std::nullopt};
    }
  }
}

void Loop::supervise(Tick& k) {
  const TimeUs now_us = k.now_us;
  SupervisorInput& in = k.health;
  in.now_us = now_us;
  in.devices_opened = opened_;
  in.open_failure = open_failure_;
  in.camera = devices_.camera.health().status(now_us);
  in.adc = devices_.adc.health().status(now_us);
  in.serial = devices_.serial.health().status(now_us);
  in.fc_link_alive = fc_link_.alive(now_us);
  k.decision = supervisor_.step(in);
  if (k.decision.changed) k.events.push_back(std::string("state ") + to_string(k.decision.state));
  const bool frame_size_ok = !k.seen || k.seen->frame_size_ok;
  if (frame_size_ok != frame_size_was_ok_) {
    k.events.push_back(frame_size_ok
                           ? "frames of the configured size again"
                           : "frame " + std::to_string(k.frame->image.cols) + "x" +
                                 std::to_string(k.frame->image.rows) + " is not the configured " +
                                 std::to_string(config_.camera.width_px) + "x" +
                                 std::to_string(config_.camera.height_px) +
                                 " 8-bit BGR: vision skipped");
    frame_size_was_ok_ = frame_size_ok;
  }
  if (in.fc_link_alive != link_was_alive_) {
    k.events.push_back(in.fc_link_alive ? "link up" : "link lost");
    link_was_alive_ = in.fc_link_alive;
  }
  for (const SupervisorMessage& m : k.decision.messages) {
    fc_link_.queue_statustext(m.severity, m.text);
    k.events.push_back(m.text);
  }
}

void Loop::fly(Tick& k) {
  // Landing, take-off and their failsafes, on the state at this tick.
  const TimeUs now_us = k.now_us;
  FlightInput fin;
  fin.t_us = now_us;
  fin.may_engage = k.decision.state == SupervisorState::kStandby;
  if (!fin.may_engage) fin.engage_blocker = std::string("autopilot ") + to_string(k.decision.state);
  fin.fc = fc_link_.fc_state(now_us);
  if (fin.fc.link_alive) {
    fin.local = fc_link_.local_position_at(now_us);
    fin.attitude = fc_link_.attitude_at(now_us);
  }
  fin.local_frame_shift_ned_m = k.local_frame_shift_ned_m;
  fin.pad = k.pad_fix;
  fin.flow = k.flow_fix;
  fin.last_frame_us = last_frame_us_;
  fin.height = sonar_height_.height_filter().estimate(now_us);
  terrain_heights_into(fin);
  for (const CompanionRequest& r : fc_link_.take_requests(pending_request_)) {
    k.events.push_back(std::string("request ") +
                       (r.kind == RequestKind::kLand      ? "land"
                        : r.kind == RequestKind::kTakeoff ? "take-off"
                                                          : "terrain following") +
                       " from " + std::to_string(r.command.from_system) + "/" +
                       std::to_string(r.command.from_component));
  }
  request_into(fin, k.events);
  k.flight = flight_.step(fin);
  if (pending_request_ && fin.request != FlightRequest::kNone) {
    const bool taken =
        k.flight.state != FlightState::kStandby || fin.request == FlightRequest::kAbort;
    fc_link_.answer(*pending_request_, taken ? RequestAnswer::kAccepted : RequestAnswer::kDenied);
    pending_request_.reset();
  }
  if (const std::optional<Setpoint>& sp = k.flight.setpoint) {
    fc_link_.queue_setpoint(sp->p_ned_m, sp->v_ned_m_s, sp->a_ned_m_s2, sp->yaw_rad, now_us);
  }
  send_commands(k.flight);
  if (k.flight.changed) k.events.push_back(std::string("flight ") + to_string(k.flight.state));
  for (const FlightEvent& e : k.flight.events) {
    fc_link_.queue_statustext(e.severity, e.text);
    k.events.push_back(e.text);
  }
  for (const std::string& e : k.events) log(e);
  if (k.decision.changed) services_.notifier.status(to_string(k.decision.state));
}

void Loop::transmit(Tick& k) {
  // The pad goes out only while we may engage: a degraded or faulty autopilot's measurements are
  // not to be landed on.
  const TimeUs now_us = k.now_us;
  if (k.pad_fix && k.decision.state == SupervisorState::kStandby)
    fc_link_.queue_landing_target(k.pad_fix->target, k.frame->t_capture_us, now_us);
  k.engaged = k.flight.engaged && k.decision.state != SupervisorState::kFault;
  for (const std::vector<std::uint8_t>& out :
       fc_link_.poll(now_us, k.decision.mav_state, k.engaged))
    send(now_us, out);
  (void)devices_.light.show(k.engaged ? LightPattern::kEngaged : k.decision.light, now_us);
}

void Loop::record(Tick& k) {
  FlightRecorder* recorder = this->recorder();
  if (recorder == nullptr) return;
  const bool looked = k.seen && k.seen->frame_size_ok;
  DecisionRecord r;
  r.tick = summary_.ticks;
  r.t_us = k.now_us;
  if (k.frame) {
    r.frame_seq = k.frame->sequence;
    r.frame_t_capture_us = k.frame->t_capture_us;
  }
  r.state = k.decision.state;
  r.camera = k.health.camera;
  r.adc = k.health.adc;
  r.serial = k.health.serial;
  r.light = k.decision.light;
  r.link_alive = k.health.fc_link_alive;
  r.heartbeat_age_us = fc_link_.heartbeat_age_us(k.now_us);
  r.rx_frames = fc_link_.parser_stats().frames_ok;
  r.crc_errors = fc_link_.parser_stats().crc_errors;
  if (k.adc_new) {
    r.sonar_options = &config_.sonars;
    r.sonar_sample = &*last_adc_;
    r.sonar = &*last_sonar_step_;
  }
  if (looked) {
    r.pad = &k.seen->pad;
    r.flow = &k.seen->flow;
  }
  if (k.pad_fix) r.target = &k.pad_fix->target;
  if (k.exposure_timing) r.timing = &*k.exposure_timing;
  if (k.terrain) {
    r.terrain = &*k.terrain;
    r.terrain_points = terrain_->map().size();
  }
  r.flight = &k.flight;
  r.events = &k.events;

  Status status = k.frame ? recorder->frame(*k.frame) : ok_status();
  if (status) status = recorder->decision(decision_line(r));
  if (status) status = recorder->flush_if_due(k.now_us, config_.loop.flush_interval_us);
  recorded(status);
}

void Loop::finish(const Tick& k) {
  ++summary_.ticks;
  summary_.final_state = k.decision.state;
  summary_.final_flight_state = k.flight.state;
  last_flight_ = k.flight;
  last_pad_.reset();
  if (k.seen && k.seen->frame_size_ok && k.seen->pad.found) last_pad_ = k.seen->pad;
  summary_.parser = fc_link_.parser_stats();
  summary_.link = fc_link_.counters();
}

namespace {

std::optional<Eigen::Vector2d> fc_global_to_local(double lat_deg, double lon_deg,
                                                  const void* link) {
  return static_cast<const FcLink*>(link)->global_to_local_ne(lat_deg, lon_deg);
}

}  // namespace

void Loop::terrain_heights_into(FlightInput& in) const {
  const HeightEstimate& h = in.height;
  in.terrain_heights.sonar =
      HeightReading{h.valid, h.height_m, h.height_sigma_m(), h.rate_m_s, true};
  if (in.local && in.attitude) {
    std::optional<RangeReading> range;
    if (config_.laser.source == "device") {
      range = last_range_;
    } else if (const std::optional<FcRange>& r = fc_link_.downward_range()) {
      range = RangeReading{r->t_us, r->distance_m, r->min_m, r->max_m,
                           r->covariance_m2 > 0 ? std::sqrt(r->covariance_m2) : -1.0};
    }
    if (std::optional<LaserHeight> laser = laser_height(
            range, in.attitude->roll_rad, in.attitude->pitch_rad, in.t_us, config_.laser)) {
      in.terrain_heights.laser = HeightReading{true, laser->height_m, laser->sigma_m, 0.0, false};
    }
  }
  if (!terrain_ || !in.local) return;
  const TimeUs now_us = in.t_us;
  const TerrainHeight g = terrain_->ground_at(in.local->p_ned_m.head<2>(), now_us);
  if (g.valid) {
    in.terrain_heights.vision =
        HeightReading{true, g.ground_z_ned_m - in.local->p_ned_m.z(), g.sigma_m, 0.0, false};
  }
  in.terrain_z_ned_m = [this, now_us](const Eigen::Vector2d& ne_m) -> std::optional<double> {
    const TerrainHeight at = terrain_->ground_at(ne_m, now_us);
    return at.valid ? std::optional<double>(at.ground_z_ned_m) : std::nullopt;
  };
}

void Loop::request_into(FlightInput& in, std::vector<std::string>& events) const {
  if (!pending_request_) return;
  const CompanionRequest& req = *pending_request_;
  const bool land = req.kind == RequestKind::kLand;
  in.request = land                                ? FlightRequest::kLand
               : req.kind == RequestKind::kTakeoff ? FlightRequest::kTakeoff
                                                   : FlightRequest::kFollow;
  const MissionOptions& mission = config_.flight.terrain.mission;
  if (in.request == FlightRequest::kFollow && mission.pattern == "file") {
    // Read when asked: lat/lon waypoints need the FC's home as it is now.
    Expected<std::string> text = csv::read_file(mission.file);
    Expected<std::vector<MissionWaypoint>> waypoints =
        text ? parse_mission_csv(text.value(), mission.file, mission, fc_global_to_local, &fc_link_)
             : Expected<std::vector<MissionWaypoint>>(text.error());
    if (waypoints) {
      in.mission = std::move(waypoints).value();
    } else {
      events.push_back("mission: " + waypoints.error().message);
    }
  }
  // Where: the command's latitude/longitude when given (NAV_LAND params 5, 6), else here. The
  // ground's z: below us by the fused height, else the local frame's origin (home, on the ground).
  Eigen::Vector3d p = in.local ? in.local->p_ned_m : Eigen::Vector3d::Zero();
  if (land && req.lat_lon_deg) {
    if (auto ne = fc_link_.global_to_local_ne(req.lat_lon_deg->x(), req.lat_lon_deg->y()))
      p.head<2>() = *ne;
  }
  const double ground_z =
      in.local && in.height.valid ? in.local->p_ned_m.z() + in.height.height_m : 0.0;
  in.start = default_start(config_.flight.landing, Eigen::Vector3d(p.x(), p.y(), ground_z));
  // NAV_TAKEOFF param7 / NAV_LAND param7: the altitude of h1 above the ground when given.
  if (req.altitude_m && *req.altitude_m > in.start.h2_m) in.start.h1_m = *req.altitude_m;
}

void Loop::send_commands(const FlightOutput& out) {
  for (FlightCommand c : out.commands) {
    switch (c) {
      case FlightCommand::kRequestControl:
        fc_link_.request_control();
        break;
      case FlightCommand::kArm:
      case FlightCommand::kDisarm:
        fc_link_.arm(c == FlightCommand::kArm);
        break;
      case FlightCommand::kHandBack:
        fc_link_.hand_back();
        break;
      case FlightCommand::kLandMode:
        fc_link_.land_mode();
        break;
      case FlightCommand::kTakeoff:
        fc_link_.takeoff(out.takeoff_altitude_m);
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
