// The loop over scripted devices on replayed time: it runs N frames and stops cleanly, reads
// the ADC at its own rate, reports faults by light and STATUSTEXT, pets the watchdog only for
// completed ticks, and writes one decision line per tick.
#include <gtest/gtest.h>

#include <deque>

#include "support/test_support.hpp"
#include "vtolpilot/hal/light_backends.hpp"
#include "vtolpilot/loop/loop.hpp"
#include "vtolpilot/record/flight_dir.hpp"

namespace vtol {
namespace {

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

// A flight controller that sends a heartbeat every second; captures what we write.
class ScriptedSerial final : public SerialLink {
 public:
  ScriptedSerial() : SerialLink("serial", HealthOptions{}), fc_(1, 1) {}
  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override {
    std::size_t n = 0;
    while (fc_alive_until_us_ > next_heartbeat_us_ && next_heartbeat_us_ <= now_us) {
      mavlink::Heartbeat hb;
      hb.autopilot = mavlink::kMavAutopilotPx4;
      const auto bytes = fc_.encode(mavlink::kMsgIdHeartbeat, mavlink::pack(hb));
      out.insert(out.end(), bytes.begin(), bytes.end());
      n += bytes.size();
      next_heartbeat_us_ += kUsPerSecond;
    }
    mutable_health().on_success(now_us);
    return n;
  }
  Status write(TimeUs, const std::uint8_t* data, std::size_t size) override {
    std::vector<mavlink::Frame> frames;
    parser_.push(data, size, frames);
    for (auto& f : frames) written.push_back(std::move(f));
    return ok_status();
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

 protected:
  Status do_open() override { return ok_status(); }

 private:
  mavlink::Encoder fc_;
  mavlink::Parser parser_;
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
    return loop.run();
  }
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

TEST(Loop, RunsEveryFrameAndStopsAtTheEnd) {
  // GIVEN 30 recorded frames and healthy devices
  Rig rig(30);
  NeverStop never;
  // WHEN the loop runs
  const LoopSummary s = rig.run(never);
  // THEN it ticks once per frame and ends with the recording, ready
  EXPECT_EQ(s.ticks, 30u);
  EXPECT_EQ(s.frames, 30u);
  EXPECT_EQ(s.reason, StopReason::kEndOfRecording);
  EXPECT_EQ(s.final_state, SupervisorState::kStandby);
  // AND it told the service manager it was ready once, petted once per tick, and said goodbye
  EXPECT_EQ(rig.notifier.ready_calls, 1);
  EXPECT_EQ(rig.notifier.pets, 30);
  EXPECT_EQ(rig.notifier.stopping_calls, 1);
  // AND the light shows ready
  EXPECT_EQ(rig.light.pattern(), LightPattern::kReady);
  // AND the time of every stage was measured for every tick
  EXPECT_EQ(s.timing.at(Stage::kWork).count(), 30u);
  EXPECT_EQ(s.timing.budget_us, 100'000);
}

TEST(Loop, StopRequestEndsItCleanly) {
  Rig rig(100);
  StopAfter stop(7);
  const LoopSummary s = rig.run(stop);
  EXPECT_EQ(s.reason, StopReason::kRequested);
  EXPECT_EQ(s.ticks, 7u);
  EXPECT_EQ(rig.notifier.stopping_calls, 1);
}

TEST(Loop, ReadsTheAdcAtItsOwnRate) {
  // GIVEN frames at 10 Hz and the ADC at 5 Hz for 4 s
  Rig rig(40);
  NeverStop never;
  rig.run(never);
  // THEN the ADC was read every other tick
  EXPECT_EQ(rig.adc.reads, 20);
}

TEST(Loop, SendsHeartbeatsAndAnnouncesReady) {
  Rig rig(25);
  NeverStop never;
  rig.run(never);
  int heartbeats = 0;
  for (const auto& f : rig.serial.written) {
    if (auto hb = mavlink::unpack_heartbeat(f)) {
      ++heartbeats;
      EXPECT_EQ(f.component_id, 191);
    }
  }
  // 2.5 s at 1 Hz: heartbeats at 0, 1 and 2 s
  EXPECT_EQ(heartbeats, 3);
  const auto texts = rig.serial.statustexts();
  ASSERT_EQ(texts.size(), 1u);
  EXPECT_EQ(texts[0], "vtolpilot ready");
}

TEST(Loop, CameraThatDoesNotOpenIsAFaultShownByLightAndStatustext) {
  // GIVEN a camera whose device is missing
  Rig rig(0, /*camera_opens=*/false);
  StopAfter stop(20);
  // WHEN the loop runs (it keeps running: the supervisor must say why it will not engage)
  const LoopSummary s = rig.run(stop);
  // THEN fault state, the fault light, and a critical STATUSTEXT naming the device
  EXPECT_EQ(s.final_state, SupervisorState::kFault);
  EXPECT_EQ(rig.light.pattern(), LightPattern::kFault);
  bool named = false;
  for (const auto& f : rig.serial.written) {
    if (auto st = mavlink::unpack_statustext(f)) {
      EXPECT_EQ(st->severity, mavlink::kMavSeverityCritical);
      named = named || st->text.find("/dev/video9") != std::string::npos;
    }
  }
  EXPECT_TRUE(named);
  // AND time still moved on without frames, one period per tick
  EXPECT_EQ(s.ticks, 20u);
  EXPECT_EQ(rig.clock.now_us(), 20 * kFramePeriodUs);
}

TEST(Loop, VisionThatCannotBeBuiltIsAFaultLikeADeadDevice) {
  // GIVEN a configuration whose active colour profile does not exist (a hand-built Config: the
  // XML loader already refuses it)
  Rig rig(10);
  rig.config.detector.hsv_profile = "sunset";
  StopAfter stop(10);
  // WHEN the loop runs
  const LoopSummary s = rig.run(stop);
  // THEN it never leaves fault, and says why
  EXPECT_EQ(s.final_state, SupervisorState::kFault);
  bool named = false;
  for (const auto& f : rig.serial.written) {
    if (auto st = mavlink::unpack_statustext(f))
      named = named || st->text.find("vision") != std::string::npos;
  }
  EXPECT_TRUE(named);
}

TEST(Loop, FramesOfAnotherSizeAreLoggedOnceAndSkipVision) {
  // GIVEN a camera delivering 64×48 frames to a loop configured for 640×480
  Rig rig(5);
  StopAfter stop(100);
  // WHEN the loop runs
  (void)rig.run(stop);
  // THEN one log line says so (not one per frame)
  int said = 0;
  for (const std::string& l : rig.log)
    said += l.find("is not the configured 640x480") != std::string::npos;
  EXPECT_EQ(said, 1);
}

TEST(Loop, LinkLossDegradesAndIsLogged) {
  // GIVEN a flight controller that goes silent after 2 s
  Rig rig(80);
  rig.serial.fc_alive_until_us_ = kStartUs + 2 * kUsPerSecond;
  NeverStop never;
  const LoopSummary s = rig.run(never);
  // THEN after the 3 s link timeout the state is degraded, and the log has the state changes
  EXPECT_EQ(s.final_state, SupervisorState::kDegraded);
  EXPECT_NE(std::find(rig.log.begin(), rig.log.end(), "link lost"), rig.log.end());
  EXPECT_NE(std::find(rig.log.begin(), rig.log.end(), "state degraded"), rig.log.end());
  // AND only state changes were logged, not every tick
  EXPECT_LT(rig.log.size(), 10u);
}

TEST(Loop, RecordsOneDecisionPerTick) {
  test::TempDir dir;
  Rig rig(12);
  RecordOptions options;
  options.frames = "png";
  auto recorder =
      FlightRecorder::open(dir.path(), options, RecorderContents{}, FlightMeta{}, "<vtolpilot/>");
  ASSERT_TRUE(recorder) << recorder.error().message;
  NeverStop never;
  const LoopSummary s = rig.run(never, recorder->get());
  ASSERT_TRUE((*recorder)->finish(s.timing.json()));
  const std::string decisions = test::read_file(FlightPaths{dir.path()}.decisions());
  EXPECT_EQ(std::count(decisions.begin(), decisions.end(), '\n'), 12);
  EXPECT_NE(decisions.find("\"state\":\"standby\""), std::string::npos);
  // AND the frames, ADC samples and link traffic were recorded beside it
  EXPECT_FALSE(test::read_file(FlightPaths{dir.path()}.frames_csv()).empty());
  EXPECT_FALSE(test::read_file(FlightPaths{dir.path()}.adc()).empty());
  EXPECT_FALSE(test::read_file(FlightPaths{dir.path()}.tlog()).empty());
  EXPECT_NE(test::read_file(FlightPaths{dir.path()}.timing()).find("\"overruns\""),
            std::string::npos);
}

}  // namespace
}  // namespace vtol
