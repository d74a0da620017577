#include "vtolpilot/loop/loop.hpp"

#include <limits>

#include "vtolpilot/core/json.hpp"
#include "vtolpilot/record/flight_dir.hpp"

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
      sonar_height_(config.sonars, config.height_filter) {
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
  std::optional<PadTarget> target;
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
    }
    const std::optional<AttitudeSample> attitude =
        fc_link_.alive(now_us) ? fc_link_.attitude_at(frame->t_capture_us) : std::nullopt;
    pin.attitude = attitude;
    seen = perception_->step(frame->image, pin);
    if (seen->flow.divergence.valid)
      sonar_height_.height_filter().add_time_to_contact(
          frame->t_capture_us, seen->flow.divergence.tau_s, config_.mount.z_m);
    if (seen->pad.found && attitude && pin.height_m) {
      target = pad_target(perception_->camera(), seen->pad.u_px, seen->pad.v_px, *attitude,
                          *pin.height_m, fc_link_.local_position_at(frame->t_capture_us));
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
  for (const std::string& e : events) log(e);
  if (decision.changed) services_.notifier.status(to_string(decision.state));
  const TimeUs t_tx = prof.now_us();
  timing.at(Stage::kDecide).add(t_tx - t_decide);

  // 6. Tell the flight controller; show the state. The pad goes out only while we may engage:
  // a degraded or faulty autopilot's measurements are not to be landed on.
  if (target && decision.state == SupervisorState::kStandby)
    fc_link_.queue_landing_target(*target, frame->t_capture_us, now_us);
  for (const std::vector<std::uint8_t>& out : fc_link_.poll(now_us, decision.mav_state))
    send(now_us, out);
  (void)devices_.light.show(decision.light, now_us);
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
  if (target) line.field("target", target_json(*target));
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
  summary_.parser = parser_.stats();
  summary_.link = fc_link_.counters();
  // Only a tick that completed pets the watchdog: a stalled loop lets systemd restart us.
  services_.notifier.watchdog(t_end);
  return true;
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
