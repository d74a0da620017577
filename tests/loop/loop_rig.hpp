// Scripted devices for the loop's tests on replayed time: a camera of N black frames, an ADC
// whose four sonars read about 1 m, a flight controller on a scripted serial link, and the rig
// that runs a Loop over them.
#pragma once

#include <deque>
#include <limits>
#include <optional>
#include <utility>

#include "support/test_support.hpp"
#include "vtolpilot/hal/light_backends.hpp"
#include "vtolpilot/link/autopilot_modes.hpp"
#include "vtolpilot/loop/loop.hpp"
#include "vtolpilot/record/flight_dir.hpp"

namespace vtol::test {

constexpr TimeUs kStartUs = 50 * kUsPerSecond;
constexpr TimeUs kFramePeriodUs = 100'000;  // 10 Hz

class ScriptedCamera final : public Camera {
 public:
  explicit ScriptedCamera(int frames, bool open_ok = true)
      : Camera("camera", HealthOptions{}), frames_(frames), open_ok_(open_ok) {}
  Expected<Frame> grab() override {
    if (next_ >= frames_) return make_error(ErrorCode::kEndOfStream, "no more frames");
    Frame f;
    f.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0));
    f.t_capture_us = kStartUs + next_ * kFramePeriodUs;
    f.sequence = static_cast<std::uint64_t>(next_++);
    mutable_health().on_success(f.t_capture_us);
    return f;
  }

 protected:
  Status do_open() override {
    return open_ok_ ? ok_status()
                    : Status(make_error(ErrorCode::kNotFound, "/dev/video9: no such device"));
  }

 private:
  int frames_;
  bool open_ok_;
  int next_ = 0;
};

class ScriptedAdc final : public Adc {
 public:
  ScriptedAdc() : Adc("adc", HealthOptions{}) {}
  Expected<AdcSample> read(TimeUs now_us) override {
    ++reads;
    AdcSample s;
    s.t_us = now_us;
    for (int ch = 0; ch < 4; ++ch)
      s.counts[static_cast<std::size_t>(ch)] = static_cast<std::uint16_t>(100 + ch);
    s.valid_mask = 0x0F;
    mutable_health().on_success(now_us);
    return s;
  }
  int reads = 0;

 protected:
  Status do_open() override { return ok_status(); }
};

// A flight controller that sends a heartbeat every second (PX4, in custom_mode, armed when
// told) and, with `telemetry`, ATTITUDE and LOCAL_POSITION_NED (level, at rest at `p_ned_m`) on
// every read; frames queued with `inject` go out once their time has come. With
// `follow_mode_requests` it switches to the mode a DO_SET_MODE asks for, as a real FC would.
// Captures what we write.
class ScriptedSerial final : public SerialLink {
 public:
  ScriptedSerial() : SerialLink("serial", HealthOptions{}), fc_(1, 1), gcs_(255, 190) {}
  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override {
    const std::size_t before = out.size();
    auto put = [&out](const std::vector<std::uint8_t>& bytes) {
      out.insert(out.end(), bytes.begin(), bytes.end());
    };
    if (now_us >= pilot_switch_us) {
      custom_mode = pilot_mode;
      pilot_switch_us = std::numeric_limits<TimeUs>::max();
      next_heartbeat_us_ = 0;
    }
    while (fc_alive_until_us_ > next_heartbeat_us_ && next_heartbeat_us_ <= now_us) {
      mavlink::Heartbeat hb;
      hb.type = mavlink::kMavTypeQuadrotor;
      hb.autopilot = mavlink::kMavAutopilotPx4;
      hb.custom_mode = custom_mode;
      hb.base_mode = static_cast<std::uint8_t>(mavlink::kMavModeFlagCustomModeEnabled |
                                               (armed ? mavlink::kMavModeFlagSafetyArmed : 0));
      put(fc_.encode(hb));
      next_heartbeat_us_ = std::max(next_heartbeat_us_, now_us - kUsPerSecond) + kUsPerSecond;
    }
    if (telemetry && now_us < fc_alive_until_us_) {
      const auto boot_ms = static_cast<std::uint32_t>(now_us / 1000);
      mavlink::Attitude att;
      att.time_boot_ms = boot_ms;
      put(fc_.encode(att));
      mavlink::LocalPositionNed lp;
      lp.time_boot_ms = boot_ms;
      lp.x_m = static_cast<float>(p_ned_m.x());
      lp.y_m = static_cast<float>(p_ned_m.y());
      lp.z_m = static_cast<float>(p_ned_m.z());
      put(fc_.encode(lp));
    }
    while (!injected_.empty() && injected_.front().first <= now_us) {
      put(injected_.front().second);
      injected_.pop_front();
    }
    mutable_health().on_success(now_us);
    return out.size() - before;
  }
  Status write(TimeUs, const std::uint8_t* data, std::size_t size) override {
    std::vector<mavlink::Frame> frames;
    parser_.push(data, size, frames);
    for (auto& f : frames) {
      if (auto cmd = mavlink::unpack_command_long(f);
          cmd && follow_mode_requests && cmd->command == mavlink::kMavCmdDoSetMode) {
        custom_mode =
            mavlink::px4_custom_mode(static_cast<int>(cmd->param2), static_cast<int>(cmd->param3));
        next_heartbeat_us_ = 0;  // a real FC reports a mode change at once
      }
      if (keep_written) written.push_back(std::move(f));
    }
    return ok_status();
  }
  // A frame from the ground station (255/190), relayed at t_us.
  template <class Message>
  void inject_from_gcs(TimeUs t_us, const Message& m) {
    injected_.emplace_back(t_us, gcs_.encode(m));
  }
  template <class Message>
  std::vector<Message> sent(std::optional<Message> (*unpack)(const mavlink::Frame&)) const {
    std::vector<Message> out;
    for (const auto& f : written) {
      if (auto m = unpack(f)) out.push_back(*m);
    }
    return out;
  }
  std::vector<std::string> statustexts() const {
    std::vector<std::string> texts;
    for (const auto& f : written) {
      if (auto st = mavlink::unpack_statustext(f)) texts.push_back(st->text);
    }
    return texts;
  }
  TimeUs fc_alive_until_us_ = std::numeric_limits<TimeUs>::max();
  std::vector<mavlink::Frame> written;
  bool keep_written = true;  // off for the soak: a fake's own log is not the loop's memory
  std::uint32_t custom_mode = 0;
  bool armed = false;
  bool telemetry = false;
  bool follow_mode_requests = false;
  // The pilot switches the FC to pilot_mode at this time.
  TimeUs pilot_switch_us = std::numeric_limits<TimeUs>::max();
  std::uint32_t pilot_mode = 0;
  Eigen::Vector3d p_ned_m = Eigen::Vector3d(0, 0, -1.2);

 protected:
  Status do_open() override { return ok_status(); }

 private:
  mavlink::Encoder fc_;
  mavlink::Encoder gcs_;
  mavlink::Parser parser_;
  std::deque<std::pair<TimeUs, std::vector<std::uint8_t>>> injected_;
  TimeUs next_heartbeat_us_ = kStartUs;
};

class CountingNotifier final : public ServiceNotifier {
 public:
  void ready() override { ++ready_calls; }
  void watchdog(TimeUs) override { ++pets; }
  void status(const std::string& text) override { statuses.push_back(text); }
  void stopping() override { ++stopping_calls; }
  int ready_calls = 0, pets = 0, stopping_calls = 0;
  std::vector<std::string> statuses;
};

class StopAfter final : public StopSource {
 public:
  explicit StopAfter(int polls) : remaining_(polls) {}
  bool stop_requested() override { return remaining_-- <= 0; }

 private:
  int remaining_;
};

struct Rig {
  explicit Rig(int frames, bool camera_opens = true) : camera(frames, camera_opens) {
    config.camera.rate_hz = 10.0;
    config.adc.rate_hz = 5.0;
    config.loop.clock = "replay";
  }
  LoopSummary run(StopSource& stop, FlightRecorder* recorder = nullptr) {
    Loop loop(
        config, LoopDevices{camera, adc, serial, light}, LoopTime{clock, &clock, profiler, {}},
        LoopServices{notifier, stop, recorder, [this](const std::string& l) { log.push_back(l); }});
    LoopSummary s = loop.run();
    last_flight = loop.last_flight_output();
    return s;
  }
  bool logged(const std::string& text) const {
    for (const std::string& l : log) {
      if (l.find(text) != std::string::npos) return true;
    }
    return false;
  }
  FlightOutput last_flight;
  Config config;
  ScriptedCamera camera;
  ScriptedAdc adc;
  ScriptedSerial serial;
  MemoryStatusLight light;
  SimClock clock;
  MonotonicClock profiler;
  CountingNotifier notifier;
  std::vector<std::string> log;
};

}  // namespace vtol::test
