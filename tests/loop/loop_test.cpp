// The loop over scripted devices on replayed time: it runs N frames and stops cleanly, reads
// the ADC at its own rate, reports faults by light and STATUSTEXT, pets the watchdog only for
// completed ticks, and writes one decision line per tick.
#include <gtest/gtest.h>

#include <filesystem>

#include "loop/loop_rig.hpp"
#include "vtolpilot/record/flight_dir.hpp"

namespace vtol {
namespace {

using test::kFramePeriodUs;
using test::kStartUs;
using test::Rig;
using test::StopAfter;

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

Expected<std::unique_ptr<FlightRecorder>> open_recorder(const test::TempDir& dir) {
  RecordOptions options;
  options.frames = "png";
  return FlightRecorder::open(dir.path(), options, RecorderContents{}, FlightMeta{},
                              "<vtolpilot/>");
}

TEST(Loop, RecordsOneDecisionPerTick) {
  test::TempDir dir;
  Rig rig(12);
  auto recorder = open_recorder(dir);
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

TEST(Loop, AFailingRecordingStopsItselfNotTheLoopAndSaysSoOnce) {
  // GIVEN a recording whose decisions log cannot be written (a full disk: /dev/full)
  test::TempDir dir;
  std::filesystem::create_symlink("/dev/full", FlightPaths{dir.path()}.decisions());
  Rig rig(12);
  auto recorder = open_recorder(dir);
  ASSERT_TRUE(recorder) << recorder.error().message;
  // WHEN the loop runs over its 12 frames
  NeverStop never;
  const LoopSummary s = rig.run(never, recorder->get());
  // THEN every tick ran and the recording stopped at its first failed flush, with the cause
  EXPECT_EQ(s.ticks, 12u);
  EXPECT_NE(s.reason, StopReason::kRequested);
  EXPECT_NE(s.recording_failure.find("decisions.jsonl"), std::string::npos) << s.recording_failure;
  // AND it was said once: the log (journal), a STATUSTEXT warning, the service's status
  EXPECT_EQ(std::count_if(rig.log.begin(), rig.log.end(),
                          [](const std::string& l) {
                            return l.find("recording stopped: ") != std::string::npos;
                          }),
            1);
  int texts = 0;
  for (const mavlink::Frame& f : rig.serial.written) {
    if (auto st = mavlink::unpack_statustext(f);
        st && st->text.rfind("recording stopped", 0) == 0) {
      ++texts;
      EXPECT_EQ(st->severity, kSeverityWarning);
    }
  }
  EXPECT_EQ(texts, 1);
  EXPECT_NE(
      std::find(rig.notifier.statuses.begin(), rig.notifier.statuses.end(), "recording stopped"),
      rig.notifier.statuses.end());
  // AND the recording closes on what it holds (its own failure comes back, it is not new)
  (void)(*recorder)->finish(s.timing.json());
  EXPECT_FALSE(test::read_file(FlightPaths{dir.path()}.tlog()).empty());
}

}  // namespace
}  // namespace vtol
