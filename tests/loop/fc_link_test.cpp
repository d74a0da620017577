// FcLink: listens only to the configured flight controller, times the link out, sends our
// heartbeat on schedule and splits long status texts.
#include <gtest/gtest.h>

#include "vtolpilot/loop/fc_link.hpp"

namespace vtol {
namespace {

mavlink::Frame decode_one(const std::vector<std::uint8_t>& bytes) {
  mavlink::Parser parser;
  std::vector<mavlink::Frame> frames;
  parser.push(bytes.data(), bytes.size(), frames);
  EXPECT_EQ(frames.size(), 1u);
  return frames.empty() ? mavlink::Frame{} : frames[0];
}

mavlink::Frame heartbeat_from(std::uint8_t sysid, std::uint8_t compid) {
  mavlink::Encoder e(sysid, compid);
  mavlink::Heartbeat hb;
  hb.autopilot = mavlink::kMavAutopilotPx4;
  return decode_one(e.encode(mavlink::kMsgIdHeartbeat, mavlink::pack(hb)));
}

TEST(FcLink, AliveOnlyWhileHeartbeatsArrive) {
  MavlinkOptions options;
  options.link_timeout_us = 3 * kUsPerSecond;
  FcLink link(options);
  // GIVEN no heartbeat THEN not alive
  EXPECT_FALSE(link.alive(0));
  // WHEN the FC's heartbeat arrives THEN alive until the timeout passes
  link.on_frame(heartbeat_from(1, 1), 1'000'000);
  EXPECT_TRUE(link.alive(1'000'000));
  EXPECT_TRUE(link.alive(4'000'000));
  EXPECT_FALSE(link.alive(4'000'001));
  ASSERT_TRUE(link.fc_heartbeat());
  EXPECT_EQ(link.fc_heartbeat()->autopilot, mavlink::kMavAutopilotPx4);
}

TEST(FcLink, IgnoresOtherSystemsAndComponents) {
  FcLink link(MavlinkOptions{});
  // GIVEN heartbeats from a GCS (255) and a camera component (100) WHEN received THEN ignored
  link.on_frame(heartbeat_from(255, 190), 0);
  link.on_frame(heartbeat_from(1, 100), 0);
  EXPECT_FALSE(link.alive(0));
  EXPECT_EQ(link.counters().frames_ignored, 2u);
  EXPECT_EQ(link.counters().heartbeats, 0u);
}

TEST(FcLink, SendsHeartbeatAtItsRate) {
  MavlinkOptions options;
  options.heartbeat_rate_hz = 2.0;
  FcLink link(options);
  int heartbeats = 0;
  // WHEN polled every 100 ms for 2 s THEN 4 heartbeats (0, 0.5, 1.0, 1.5 s)
  for (TimeUs t = 0; t < 2 * kUsPerSecond; t += 100'000) {
    for (const auto& bytes : link.poll(t, mavlink::kMavStateStandby)) {
      const mavlink::Frame f = decode_one(bytes);
      auto hb = mavlink::unpack_heartbeat(f);
      ASSERT_TRUE(hb);
      EXPECT_EQ(f.system_id, 1);
      EXPECT_EQ(f.component_id, 191);
      EXPECT_EQ(hb->type, mavlink::kMavTypeOnboardController);
      EXPECT_EQ(hb->system_status, mavlink::kMavStateStandby);
      ++heartbeats;
    }
  }
  EXPECT_EQ(heartbeats, 4);
}

TEST(FcLink, LongStatusTextIsSplit) {
  FcLink link(MavlinkOptions{});
  const std::string text(120, 'x');
  link.queue_statustext(mavlink::kMavSeverityWarning, text);
  const auto out = link.poll(0, 0);
  // THEN heartbeat + 3 chunks of at most 50 characters that add up to the text
  ASSERT_EQ(out.size(), 4u);
  std::string joined;
  for (std::size_t i = 1; i < out.size(); ++i) {
    auto st = mavlink::unpack_statustext(decode_one(out[i]));
    ASSERT_TRUE(st);
    EXPECT_EQ(st->severity, mavlink::kMavSeverityWarning);
    joined += st->text;
  }
  EXPECT_EQ(joined, text);
}

}  // namespace
}  // namespace vtol
