// The "tlog" backend: replays the flight controller's side of a recording on time.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_backends.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace vtol {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Recording made while the monotonic clock read t_epoch - kOffsetUs.
constexpr TimeUs kOffsetUs = 1'700'000'000'000'000;

struct Recording {
  std::string path;
  std::vector<Bytes> fc_frames;  // system 1, in order
  TimeUs fc_first_mono_us = 0;
};

// FC heartbeats at mono 10 s, 10.5 s, 11 s; our own (system 42) frames between them.
Recording make_recording(const test::TempDir& dir) {
  Recording rec;
  rec.path = dir.file("flight.tlog");
  mavlink::Encoder fc(1, 1);
  mavlink::Encoder us(42, mavlink::kMavCompIdOnboardComputer);
  Expected<mavlink::TlogWriter> writer = mavlink::TlogWriter::open(rec.path);
  EXPECT_TRUE(writer);
  for (int i = 0; i < 3; ++i) {
    mavlink::Heartbeat hb;
    hb.custom_mode = static_cast<std::uint32_t>(i);
    const Bytes f = fc.encode(mavlink::kMsgIdHeartbeat, mavlink::pack(hb));
    const TimeUs t_mono = 10 * kUsPerSecond + i * 500'000;
    EXPECT_TRUE(writer->write(t_mono + kOffsetUs, f));
    rec.fc_frames.push_back(f);
    const Bytes ours =
        us.encode(mavlink::kMsgIdStatustext, mavlink::pack(mavlink::Statustext{6, "tick"}));
    EXPECT_TRUE(writer->write(t_mono + 100'000 + kOffsetUs, ours));
  }
  EXPECT_TRUE(writer->close());
  rec.fc_first_mono_us = 10 * kUsPerSecond;
  return rec;
}

SerialOptions tlog_options(const std::string& path) {
  SerialOptions options;
  options.type = "tlog";
  options.path = path;
  options.replay_system_id = 1;
  options.tlog_epoch_offset_us = kOffsetUs;
  options.timeout_us = 2 * kUsPerSecond;
  return options;
}

TEST(TlogLink, EachFrameArrivesAtItsRecordedTimeInsideTheTicksWindow) {
  // GIVEN a recording whose FC frames are 0.5 s apart
  test::TempDir dir;
  const Recording rec = make_recording(dir);
  TlogReplayLink link(tlog_options(rec.path));
  ASSERT_TRUE(link.open(0));
  // WHEN a slow tick reads at 12 s, past all three
  std::vector<TimedBytes> chunks;
  ASSERT_EQ(*link.read_timed(12'000'000, chunks),
            rec.fc_frames[0].size() + rec.fc_frames[1].size() + rec.fc_frames[2].size());
  // THEN each comes as its own chunk stamped with its recorded time, as the live link would
  // have stamped it, not with the tick's
  ASSERT_EQ(chunks.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(chunks[i].t_us, rec.fc_first_mono_us + static_cast<TimeUs>(i) * 500'000);
    EXPECT_EQ(chunks[i].bytes, rec.fc_frames[i]);
  }
}

TEST(TlogLink, DeliversOnlyTheChosenSystemAndOnlyWhenDue) {
  // GIVEN a recording and the tlog backend with the recording's epoch offset
  test::TempDir dir;
  const Recording rec = make_recording(dir);
  Expected<std::unique_ptr<SerialLink>> made = make_serial_link(tlog_options(rec.path));
  ASSERT_TRUE(made) << made.error().message;
  SerialLink& link = **made;
  ASSERT_TRUE(link.open(0));

  Bytes out;
  // WHEN read before the first frame is due THEN nothing comes
  ASSERT_EQ(*link.read(9'999'999, out), 0u);
  EXPECT_TRUE(out.empty());
  // WHEN read at exactly its time THEN the first FC frame comes, and only it
  ASSERT_EQ(*link.read(10'000'000, out), rec.fc_frames[0].size());
  EXPECT_EQ(out, rec.fc_frames[0]);
  EXPECT_EQ(link.health().status(10'000'000), DeviceStatus::kOk);
  // WHEN read just before the second THEN our own frame at 10.1 s is not replayed
  out.clear();
  ASSERT_EQ(*link.read(10'499'999, out), 0u);
  // WHEN the loop falls behind past both remaining frames THEN both come at once, in order
  ASSERT_EQ(*link.read(12'000'000, out), rec.fc_frames[1].size() + rec.fc_frames[2].size());
  Bytes expected = rec.fc_frames[1];
  expected.insert(expected.end(), rec.fc_frames[2].begin(), rec.fc_frames[2].end());
  EXPECT_EQ(out, expected);
  // AND the bytes parse as the recorded heartbeats
  mavlink::Parser parser;
  std::vector<mavlink::Frame> frames;
  parser.push(out.data(), out.size(), frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(mavlink::unpack_heartbeat(frames[1])->custom_mode, 2u);

  // WHEN the recording is over THEN reads return nothing and the health timeout trips
  out.clear();
  ASSERT_EQ(*link.read(13'000'000, out), 0u);
  EXPECT_TRUE(static_cast<TlogReplayLink&>(link).finished());
  EXPECT_EQ(static_cast<TlogReplayLink&>(link).frames_delivered(), 3u);
  EXPECT_EQ(link.health().status(12'000'000 + 2 * kUsPerSecond + 1), DeviceStatus::kTimeout);
}

TEST(TlogLink, ReplaysAnotherSystemWhenAsked) {
  test::TempDir dir;
  const Recording rec = make_recording(dir);
  SerialOptions options = tlog_options(rec.path);
  options.replay_system_id = 42;
  options.replay_component_id = 0;  // any: ours are component 191
  TlogReplayLink link(options);
  ASSERT_TRUE(link.open(0));
  Bytes out;
  ASSERT_TRUE(link.read(20 * kUsPerSecond, out));
  mavlink::Parser parser;
  std::vector<mavlink::Frame> frames;
  parser.push(out.data(), out.size(), frames);
  ASSERT_EQ(frames.size(), 3u);
  for (const auto& f : frames) EXPECT_EQ(f.system_id, 42);
}

TEST(TlogLink, ComponentFilterSeparatesACompanionSharingTheSystemId) {
  // GIVEN a recording where the companion uses the FC's system id (1) with component 191
  test::TempDir dir;
  const std::string path = dir.file("shared.tlog");
  mavlink::Encoder fc(1, mavlink::kMavCompIdAutopilot1);
  mavlink::Encoder us(1, mavlink::kMavCompIdOnboardComputer);
  {
    Expected<mavlink::TlogWriter> writer = mavlink::TlogWriter::open(path);
    ASSERT_TRUE(writer);
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(writer->write(
          kOffsetUs + i, fc.encode(mavlink::kMsgIdHeartbeat, mavlink::pack(mavlink::Heartbeat{}))));
      ASSERT_TRUE(writer->write(
          kOffsetUs + i, us.encode(mavlink::kMsgIdHeartbeat, mavlink::pack(mavlink::Heartbeat{}))));
    }
  }
  auto replay_count = [&](int component_id) {
    SerialOptions options = tlog_options(path);
    options.replay_component_id = component_id;
    TlogReplayLink link(options);
    EXPECT_TRUE(link.open(0));
    Bytes out;
    EXPECT_TRUE(link.read(kUsPerSecond, out));
    mavlink::Parser parser;
    std::vector<mavlink::Frame> frames;
    parser.push(out.data(), out.size(), frames);
    for (const auto& f : frames) {
      if (component_id != 0) {
        EXPECT_EQ(f.component_id, component_id);
      }
    }
    return frames.size();
  };
  // THEN component 0 replays both, component 1 only the flight controller's frames
  EXPECT_EQ(replay_count(0), 8u);
  EXPECT_EQ(replay_count(mavlink::kMavCompIdAutopilot1), 4u);
}

TEST(TlogLink, ZeroOffsetComparesEpochTimesDirectly) {
  // GIVEN the default offset of 0: timestamps are taken as they are
  test::TempDir dir;
  const Recording rec = make_recording(dir);
  SerialOptions options = tlog_options(rec.path);
  options.tlog_epoch_offset_us = 0;
  TlogReplayLink link(options);
  ASSERT_TRUE(link.open(0));
  Bytes out;
  // THEN at monotonic 20 s nothing is due yet (the frames are at epoch ~1.7e15 us)
  ASSERT_EQ(*link.read(20 * kUsPerSecond, out), 0u);
  ASSERT_GT(*link.read(kOffsetUs + 10 * kUsPerSecond, out), 0u);
}

TEST(TlogLink, WritesAreAcceptedAndCounted) {
  test::TempDir dir;
  const Recording rec = make_recording(dir);
  TlogReplayLink link(tlog_options(rec.path));
  ASSERT_TRUE(link.open(0));
  const Bytes frame = rec.fc_frames[0];
  EXPECT_TRUE(link.write(0, frame.data(), frame.size()));
  EXPECT_TRUE(link.write(0, frame.data(), frame.size()));
  EXPECT_EQ(link.writes_discarded(), 2u);
  EXPECT_EQ(link.bytes_discarded(), 2 * frame.size());
}

TEST(TlogLink, MissingFileFailsOpenWithItsName) {
  test::TempDir dir;
  Expected<std::unique_ptr<SerialLink>> made =
      make_serial_link(tlog_options(dir.file("nope.tlog")));
  ASSERT_TRUE(made);
  Status opened = (*made)->open(0);
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kNotFound);
  EXPECT_NE(opened.error().message.find("nope.tlog"), std::string::npos);
  EXPECT_EQ((*made)->health().status(0), DeviceStatus::kFailed);
}

TEST(TlogLink, TruncatedRecordingEndsCleanly) {
  // GIVEN a recording whose last record was cut by a kill
  test::TempDir dir;
  const Recording rec = make_recording(dir);
  std::string bytes = test::read_file(rec.path);
  bytes.resize(bytes.size() - 5);
  test::write_file(rec.path, bytes);
  TlogReplayLink link(tlog_options(rec.path));
  ASSERT_TRUE(link.open(0));
  Bytes out;
  // THEN every complete FC frame is replayed and then the link just goes quiet
  EXPECT_EQ(*link.read(60 * kUsPerSecond, out),
            rec.fc_frames[0].size() + rec.fc_frames[1].size() + rec.fc_frames[2].size());
  EXPECT_TRUE(link.finished());
}

}  // namespace
}  // namespace vtol
