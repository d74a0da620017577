// FcLink: listens only to the configured flight controller, times the link out, sends our
// heartbeat on schedule and splits long status texts; which COMMAND_ACKs are ours (addressed to
// us, for a command we sent and still await: PX4 forwards the ground station's and answers a
// mode change twice), the take-off and land-mode commands, and the LANDING_TARGET form chosen
// from the heartbeat's autopilot.
#include <gtest/gtest.h>

#include <cmath>

#include "link/mavlink_test_support.hpp"
#include "vtolpilot/link/fc_link.hpp"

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

TEST(FcLink, HearsAFlightControllerThatSignsEveryFrame) {
  // GIVEN the FC's heartbeat signed the way PX4 sends everything (incompat flag 0x01 and the
  // 13-byte signature, all-zero key)
  mavlink::Heartbeat hb;
  hb.autopilot = mavlink::kMavAutopilotPx4;
  const std::vector<std::uint8_t> bytes = mavlink::test::hand_v2(
      0, 1, 1, mavlink::kMsgIdHeartbeat, mavlink::pack(hb), 50, mavlink::kIncompatFlagSigned);
  FcLink link(MavlinkOptions{});
  std::vector<std::vector<std::uint8_t>> recorded;
  // WHEN its bytes are received
  link.receive(bytes, 1'000'000, [&recorded](TimeUs, const std::vector<std::uint8_t>& raw) {
    recorded.push_back(raw);
  });
  // THEN the link is alive, the frame counted as signed and recorded whole
  EXPECT_TRUE(link.alive(1'000'000));
  EXPECT_EQ(link.counters().heartbeats, 1u);
  EXPECT_EQ(link.parser_stats().signed_frames, 1u);
  ASSERT_EQ(recorded.size(), 1u);
  EXPECT_EQ(recorded[0], bytes);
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

TEST(FcLink, LongStatusTextGoesOutInNumberedChunks) {
  FcLink link(MavlinkOptions{});
  // GIVEN a 120-character text and one of exactly 100
  link.queue_statustext(mavlink::kMavSeverityWarning, std::string(120, 'x'));
  link.queue_statustext(mavlink::kMavSeverityInfo, std::string(100, 'y'));
  link.queue_statustext(mavlink::kMavSeverityInfo, "short");
  const auto out = link.poll(0, 0);
  // THEN heartbeat + 3 chunks sharing an id, + 2 full chunks and an empty last one with the next
  // id, + the short text alone with id 0
  ASSERT_EQ(out.size(), 1u + 3u + 3u + 1u);
  std::vector<mavlink::Statustext> st;
  for (std::size_t i = 1; i < out.size(); ++i)
    st.push_back(*mavlink::unpack_statustext(decode_one(out[i])));
  EXPECT_EQ(st[0].text + st[1].text + st[2].text, std::string(120, 'x'));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(st[i].id, st[0].id);
    EXPECT_EQ(st[i].chunk_seq, i);
    EXPECT_EQ(st[i].severity, mavlink::kMavSeverityWarning);
  }
  EXPECT_NE(st[0].id, 0);
  EXPECT_NE(st[3].id, st[0].id);
  EXPECT_EQ(st[3].text + st[4].text, std::string(100, 'y'));
  EXPECT_EQ(st[5].text, "");
  EXPECT_EQ(st[5].chunk_seq, 2);
  EXPECT_EQ(st[6].text, "short");
  EXPECT_EQ(st[6].id, 0);
}

template <class Message>
mavlink::Frame from_fc(const Message& m, std::uint8_t sysid = 1, std::uint8_t compid = 1) {
  mavlink::Encoder e(sysid, compid);
  return decode_one(e.encode(Message::kId, mavlink::pack(m)));
}

// Every frame of a poll decoded, in order.
std::vector<mavlink::Frame> poll_frames(FcLink& link, TimeUs now_us) {
  std::vector<mavlink::Frame> frames;
  for (const auto& bytes : link.poll(now_us, mavlink::kMavStateStandby))
    frames.push_back(decode_one(bytes));
  return frames;
}

TEST(FcLink, AnswersTheFlightControllersTimesyncRequest) {
  FcLink link(MavlinkOptions{});
  // GIVEN a TIMESYNC request from the FC
  mavlink::Timesync request;
  request.ts1_ns = 987'654'321'000;
  link.on_frame(from_fc(request), 2'000'000);
  // WHEN we poll THEN one answer carries our time and its stamp, addressed to it
  int answers = 0;
  for (const mavlink::Frame& f : poll_frames(link, 2'000'000)) {
    auto ts = mavlink::unpack_timesync(f);
    if (!ts || ts->tc1_ns == 0) continue;
    ++answers;
    EXPECT_EQ(ts->tc1_ns, 2'000'000'000);
    EXPECT_EQ(ts->ts1_ns, 987'654'321'000);
    EXPECT_EQ(ts->target_system, 1);
    EXPECT_EQ(ts->target_component, 1);
  }
  EXPECT_EQ(answers, 1);
}

// A flight controller whose clock reads ours + offset, answering our TIMESYNC requests at once.
void sync(FcLink& link, TimeUs offset_us, TimeUs& now_us, int exchanges) {
  link.on_frame(heartbeat_from(1, 1), now_us);
  for (int i = 0; i < exchanges; ++i) {
    for (const mavlink::Frame& f : poll_frames(link, now_us)) {
      auto ts = mavlink::unpack_timesync(f);
      if (!ts || ts->tc1_ns != 0) continue;
      mavlink::Timesync answer;
      answer.ts1_ns = ts->ts1_ns;
      answer.tc1_ns = (now_us + 2'000 + offset_us) * 1000;  // 2 ms each way
      link.on_frame(from_fc(answer), now_us + 4'000);
    }
    now_us += kUsPerSecond;
    link.on_frame(heartbeat_from(1, 1), now_us);
  }
}

TEST(FcLink, AttitudeIsStampedOnOurClockThroughTheTimesyncOffset) {
  // GIVEN a synchronised link to an FC whose boot clock is 40 s behind ours
  FcLink link(MavlinkOptions{});
  TimeUs now = 100 * kUsPerSecond;
  sync(link, -40 * kUsPerSecond, now, 4);
  const std::optional<ClockEstimate> clock = link.clock_sync().estimate(now);
  ASSERT_TRUE(clock);
  EXPECT_EQ(clock->offset_us, -40 * kUsPerSecond);
  EXPECT_EQ(clock->source, OffsetSource::kTimesync);
  EXPECT_EQ(clock->uncertainty_us, 2'000);  // half the 4 ms round trip
  // WHEN two ATTITUDEs measured at FC times 64.00 s and 64.02 s arrive 15 ms late each
  mavlink::Attitude a, b;
  a.time_boot_ms = 64'000;
  a.pitch_rad = 0.0f;
  b.time_boot_ms = 64'020;
  b.pitch_rad = 0.02f;
  link.on_frame(from_fc(a), 104'015'000);
  link.on_frame(from_fc(b), 104'035'000);
  // THEN a frame exposed at 104.010 s on our clock gets the attitude of 64.010 s FC time
  const std::optional<AttitudeSample> at = link.attitude_at(104'010'000);
  ASSERT_TRUE(at);
  EXPECT_NEAR(at->pitch_rad, 0.01, 1e-6);
  // AND the FC's state at that exposure is 10 ms before its newest sample
  EXPECT_EQ(*link.timing_at(104'010'000).attitude_age_us, -10'000);
}

TEST(FcLink, WithoutTimesyncTheFcStampsAreTakenAtTheirMinimumDelay) {
  // GIVEN an FC whose clock is 3 s behind ours, not answering TIMESYNC; its ATTITUDEs measured
  // 20 ms apart arrive 1 ms (the assumed shortest delay) and 12 ms after they were measured
  FcLink link(MavlinkOptions{});
  mavlink::Attitude a, b;
  a.time_boot_ms = 2'000;
  b.time_boot_ms = 2'020;
  b.roll_rad = 0.1f;
  link.on_frame(from_fc(a), 5'001'000);
  link.on_frame(from_fc(b), 5'032'000);
  // THEN the offset is the fastest message's, and the attitude at 5.010 s on our clock is the one
  // measured at 2.010 s FC time, whatever the second message's delay
  const std::optional<ClockEstimate> clock = link.clock_sync().estimate(5'010'000);
  ASSERT_TRUE(clock);
  EXPECT_EQ(clock->source, OffsetSource::kMinDelay);
  EXPECT_EQ(clock->offset_us, -3 * kUsPerSecond);
  EXPECT_NEAR(link.attitude_at(5'010'000)->roll_rad, 0.05, 1e-6);
  EXPECT_FALSE(link.attitude_at(4'990'000));
}

TEST(FcLink, EveryMessageReadInOneTickIsKept) {
  // GIVEN three ATTITUDEs 20 ms apart read together in one chunk (a 10 Hz loop, a 50 Hz stream)
  FcLink link(MavlinkOptions{});
  mavlink::Encoder fc(1, 1);
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 3; ++i) {
    mavlink::Attitude a;
    a.time_boot_ms = static_cast<std::uint32_t>(1'000 + 20 * i);
    a.yaw_rad = 0.1f * static_cast<float>(i);
    const std::vector<std::uint8_t> f = fc.encode(a);
    bytes.insert(bytes.end(), f.begin(), f.end());
  }
  // WHEN received with one arrival stamp
  link.receive(std::vector<TimedBytes>{TimedBytes{2'100'000, bytes}});
  // THEN all three are in the history (by their own stamps), none dropped as out of order
  EXPECT_EQ(link.counters().attitudes, 3u);
  const std::optional<ClockEstimate> clock = link.clock_sync().estimate(2'100'000);
  ASSERT_TRUE(clock);
  const TimeUs t_second = 1'020'000 - clock->offset_us;
  EXPECT_NEAR(link.attitude_at(t_second)->yaw_rad, 0.1, 1e-6);
}

TEST(FcLink, ARebootedFcRestartsTheHistoriesAndNothingElseDoes) {
  // GIVEN an FC streaming ATTITUDE at 50 Hz for 3 s, then answering TIMESYNC (the sync state
  // changes from min-delay to timesync)
  FcLink link(MavlinkOptions{});
  TimeUs now = 10 * kUsPerSecond;
  mavlink::Attitude a;
  for (int i = 0; i < 150; ++i, now += 20'000) {
    a.time_boot_ms = static_cast<std::uint32_t>(1'000 + 20 * i);
    link.on_frame(from_fc(a), now + 1'000);
  }
  const std::size_t before = link.counters().attitudes;
  EXPECT_EQ(link.clock_sync().estimate(now)->source, OffsetSource::kMinDelay);
  sync(link, 1'000'000 - 10 * kUsPerSecond, now, 2);
  EXPECT_EQ(link.clock_sync().estimate(now)->source, OffsetSource::kTimesync);
  // THEN the history still answers for a time before the change
  EXPECT_TRUE(link.attitude_at(12 * kUsPerSecond));
  EXPECT_EQ(link.clock_sync().epoch(), 0u);
  // WHEN it reboots (its clock starts again at 0.5 s) and streams again
  for (int i = 0; i < 5; ++i, now += 20'000) {
    a.time_boot_ms = static_cast<std::uint32_t>(500 + 20 * i);
    link.on_frame(from_fc(a), now + 1'000);
  }
  // THEN a new clock is taken after reset_after samples, and the old history is gone
  EXPECT_EQ(link.clock_sync().epoch(), 1u);
  EXPECT_FALSE(link.attitude_at(12 * kUsPerSecond));
  EXPECT_TRUE(link.attitude_at(now - 30'000));
  EXPECT_GT(link.counters().attitudes, before);
}

PadTarget target_at(double x, double y, double z) {
  PadTarget t;
  t.p_body_m = Eigen::Vector3d(x, y, z);
  t.distance_m = t.p_body_m.norm();
  t.los_body = t.p_body_m.normalized();
  t.angle_x_rad = std::atan2(y, z);
  t.angle_y_rad = std::atan2(-x, z);
  return t;
}

TEST(FcLink, LandingTargetInThePx4Form) {
  // GIVEN the PX4 form and a target with a local position
  FcLink link(MavlinkOptions{});
  PadTarget t = target_at(0.3, -0.2, 2.0);
  t.p_ned_m = Eigen::Vector3d(5.3, 1.8, 0.0);
  // WHEN queued (exposed at 7.5 s) and sent
  link.queue_landing_target(t, 7'500'000, 7'520'000);
  PadTarget no_position = target_at(0.3, -0.2, 2.0);
  link.queue_landing_target(no_position, 7'500'000, 7'520'000);
  std::vector<mavlink::LandingTarget> sent;
  for (const mavlink::Frame& f : poll_frames(link, 7'520'000))
    if (auto lt = mavlink::unpack_landing_target(f)) sent.push_back(*lt);
  // THEN one LANDING_TARGET in MAV_FRAME_LOCAL_NED with x, y, z and position_valid; the target
  // without a local position is not sent (PX4 takes nothing else) and counted
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].frame, mavlink::kMavFrameLocalNed);
  EXPECT_EQ(sent[0].position_valid, 1);
  EXPECT_FLOAT_EQ(sent[0].x_m, 5.3f);
  EXPECT_FLOAT_EQ(sent[0].y_m, 1.8f);
  EXPECT_FLOAT_EQ(sent[0].z_m, 0.0f);
  EXPECT_EQ(sent[0].time_usec, 7'500'000u);  // our clock, synchronised or not
  EXPECT_EQ(link.counters().landing_targets_unsent, 1u);
}

TEST(FcLink, LandingTargetInTheArduPilotForm) {
  MavlinkOptions options;
  options.landing_target = "ardupilot";
  FcLink link(options);
  link.queue_landing_target(target_at(0.3, -0.2, 2.0), 1'000'000, 1'000'000);
  std::vector<mavlink::LandingTarget> sent;
  for (const mavlink::Frame& f : poll_frames(link, 1'000'000))
    if (auto lt = mavlink::unpack_landing_target(f)) sent.push_back(*lt);
  // THEN MAV_FRAME_BODY_FRD with the body position, distance > 0 and the angles
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(sent[0].frame, mavlink::kMavFrameBodyFrd);
  EXPECT_EQ(sent[0].position_valid, 1);
  EXPECT_FLOAT_EQ(sent[0].x_m, 0.3f);
  EXPECT_FLOAT_EQ(sent[0].y_m, -0.2f);
  EXPECT_FLOAT_EQ(sent[0].z_m, 2.0f);
  EXPECT_NEAR(sent[0].distance_m, std::sqrt(0.09 + 0.04 + 4.0), 1e-6);
  EXPECT_NEAR(sent[0].angle_x_rad, std::atan2(-0.2, 2.0), 1e-6);
  EXPECT_NEAR(sent[0].angle_y_rad, std::atan2(-0.3, 2.0), 1e-6);
}

TEST(FcLink, DeselectedMessagesAreNotSent) {
  MavlinkOptions options;
  options.landing_target = "none";
  options.distance_sensor = false;
  options.setpoints = false;
  options.commands = false;
  FcLink link(options);
  link.queue_landing_target(target_at(0, 0, 1), 0, 0);
  link.queue_distance_sensor(1.0, 0.2, 7.0, 0, 0);
  link.queue_setpoint(Eigen::Vector3d(1, 2, -3), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                      0, 0);
  link.queue_command(mavlink::kMavCmdComponentArmDisarm, {1, 0, 0, 0, 0, 0, 0});
  const auto frames = poll_frames(link, 0);
  ASSERT_EQ(frames.size(), 1u);  // the heartbeat only
  EXPECT_TRUE(mavlink::unpack_heartbeat(frames[0]));
}

TEST(FcLink, SetpointCarriesTheFeedForwardItIsToldTo) {
  for (const std::string ff : {"velocity", "acceleration"}) {
    // GIVEN a link told to send velocity, or velocity and acceleration
    MavlinkOptions options;
    options.setpoint_feedforward = ff;
    FcLink link(options);
    // WHEN a setpoint with rates is queued
    link.queue_setpoint(Eigen::Vector3d(1.5, -2.0, -5.0), Eigen::Vector3d(0.5, 0.25, 0.1),
                        Eigen::Vector3d(1, 2, 0), 0.7, 0);
    std::optional<mavlink::SetPositionTargetLocalNed> sp;
    for (const mavlink::Frame& f : poll_frames(link, 0)) {
      if (auto m = mavlink::unpack_set_position_target_local_ned(f)) sp = m;
    }
    ASSERT_TRUE(sp);
    // THEN the rates named are in the message and not masked; the others masked and zero
    EXPECT_FLOAT_EQ(sp->vx_m_s, 0.5f);
    EXPECT_FLOAT_EQ(sp->vy_m_s, 0.25f);
    EXPECT_FLOAT_EQ(sp->vz_m_s, 0.1f);
    if (ff == "velocity") {
      EXPECT_EQ(sp->type_mask, 0x09C0);  // acceleration (bits 6–8) and yaw rate (11) ignored
      EXPECT_EQ(sp->afx_m_s2, 0.0f);
    } else {
      EXPECT_EQ(sp->type_mask, 0x0800);  // only the yaw rate ignored
      EXPECT_FLOAT_EQ(sp->afx_m_s2, 1.0f);
      EXPECT_FLOAT_EQ(sp->afy_m_s2, 2.0f);
    }
  }
}

TEST(FcLink, SetpointIgnoresAllButPositionAndYaw) {
  FcLink link(MavlinkOptions{});
  link.queue_setpoint(Eigen::Vector3d(1.5, -2.0, -5.0), Eigen::Vector3d(0.5, 0.25, 0.1),
                      Eigen::Vector3d(1, 2, 3), 0.7, 0);
  link.queue_command(mavlink::kMavCmdComponentArmDisarm, {1, 0, 0, 0, 0, 0, 0});
  link.queue_distance_sensor(1.234, 0.2, 7.0, 0, 0);
  std::optional<mavlink::SetPositionTargetLocalNed> sp;
  std::optional<mavlink::CommandLong> cmd;
  std::optional<mavlink::DistanceSensor> ds;
  for (const mavlink::Frame& f : poll_frames(link, 0)) {
    if (auto m = mavlink::unpack_set_position_target_local_ned(f)) sp = m;
    if (auto m = mavlink::unpack_command_long(f)) cmd = m;
    if (auto m = mavlink::unpack_distance_sensor(f)) ds = m;
  }
  ASSERT_TRUE(sp && cmd && ds);
  // 0b0000_1001_1111_1000: velocity (bits 3–5), acceleration (6–8) and yaw rate (11) ignored
  EXPECT_EQ(sp->type_mask, 0x09F8);
  EXPECT_EQ(sp->vx_m_s, 0.0f);  // the rates given are not sent without setpoint_feedforward
  EXPECT_EQ(sp->afx_m_s2, 0.0f);
  EXPECT_EQ(sp->coordinate_frame, mavlink::kMavFrameLocalNed);
  EXPECT_EQ(sp->target_system, 1);
  EXPECT_EQ(sp->target_component, 1);
  EXPECT_FLOAT_EQ(sp->z_m, -5.0f);
  EXPECT_FLOAT_EQ(sp->yaw_rad, 0.7f);
  EXPECT_EQ(cmd->command, mavlink::kMavCmdComponentArmDisarm);
  EXPECT_FLOAT_EQ(cmd->param1, 1.0f);
  EXPECT_EQ(ds->current_distance_cm, 123);
  EXPECT_EQ(ds->min_distance_cm, 20);
  EXPECT_EQ(ds->max_distance_cm, 700);
  EXPECT_EQ(ds->orientation, mavlink::kMavSensorRotationPitch270);
}

TEST(FcLink, SequenceNumbersFollowTheSendingOrder) {
  FcLink link(MavlinkOptions{});
  link.queue_statustext(mavlink::kMavSeverityInfo, "a");
  link.queue_statustext(mavlink::kMavSeverityInfo, "b");
  const auto frames = poll_frames(link, 0);
  ASSERT_EQ(frames.size(), 3u);
  for (std::size_t i = 1; i < frames.size(); ++i)
    EXPECT_EQ(static_cast<std::uint8_t>(frames[i].seq),
              static_cast<std::uint8_t>(frames[i - 1].seq + 1));
}

}  // namespace
}  // namespace vtol

namespace vtol {
namespace {

template <class Message>
mavlink::Frame frame_from(std::uint8_t sysid, std::uint8_t compid, const Message& m) {
  mavlink::Encoder e(sysid, compid);
  return decode_one(e.encode(m));
}

TEST(FcLink, CommandsAddressedToUsAreQueuedFromAnySenderAndAnswered) {
  FcLink link(MavlinkOptions{});
  // GIVEN a ground station's NAV_LAND to us (1/191) and one to the FC (1/1)
  mavlink::CommandLong land;
  land.command = mavlink::kMavCmdNavLand;
  land.target_system = 1;
  land.target_component = 191;
  link.on_frame(frame_from(255, 190, land), 1'000);
  land.target_component = 1;
  link.on_frame(frame_from(255, 190, land), 2'000);
  // THEN only ours is taken, once, with its sender
  std::vector<CompanionCommand> got = link.take_companion_commands();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].from_system, 255);
  EXPECT_EQ(got[0].t_us, 1'000);
  EXPECT_TRUE(link.take_companion_commands().empty());
  // WHEN answered THEN the ACK goes back to the sender
  link.queue_command_ack(got[0], mavlink::kMavResultAccepted);
  bool acked = false;
  for (const auto& bytes : link.poll(3'000, mavlink::kMavStateStandby)) {
    if (auto ack = mavlink::unpack_command_ack(decode_one(bytes))) {
      acked = ack->command == mavlink::kMavCmdNavLand && ack->target_system == 255 &&
              ack->target_component == 190;
    }
  }
  EXPECT_TRUE(acked);
}

TEST(FcLink, MissionStartToUsIsATerrainFollowingRequest) {
  FcLink link(MavlinkOptions{});
  // GIVEN a ground station's MISSION_START (300) to us and a DO_JUMP we do not do
  mavlink::CommandLong start;
  start.command = mavlink::kMavCmdMissionStart;
  start.target_system = 1;
  start.target_component = 191;
  link.on_frame(frame_from(255, 190, start), 1'000);
  mavlink::CommandLong other = start;
  other.command = 177;
  link.on_frame(frame_from(255, 190, other), 2'000);
  // WHEN the requests are taken
  std::optional<CompanionRequest> pending;
  const std::vector<CompanionRequest> got = link.take_requests(pending);
  // THEN the mission start is a follow request, the other answered unsupported
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].kind, RequestKind::kFollow);
  ASSERT_TRUE(pending);
  bool unsupported = false;
  for (const auto& bytes : link.poll(3'000, mavlink::kMavStateStandby)) {
    if (auto ack = mavlink::unpack_command_ack(decode_one(bytes))) {
      unsupported =
          unsupported || (ack->command == 177 && ack->result == mavlink::kMavResultUnsupported);
    }
  }
  EXPECT_TRUE(unsupported);
}

TEST(FcLink, TheFlightControllersDownwardRangefinderIsKeptOthersNot) {
  FcLink link(MavlinkOptions{});
  link.on_frame(heartbeat_from(1, 1), 1'000'000);
  // GIVEN a forward-looking DISTANCE_SENSOR and a downward laser one from the FC
  mavlink::DistanceSensor ds;
  ds.type = 0;  // laser
  ds.min_distance_cm = 5;
  ds.max_distance_cm = 4000;
  ds.current_distance_cm = 312;
  ds.orientation = 0;  // forward
  link.on_frame(frame_from(1, 1, ds), 1'100'000);
  // THEN the forward one is not a height
  EXPECT_FALSE(link.downward_range());
  ds.orientation = mavlink::kMavSensorRotationPitch270;
  ds.covariance_cm2 = 4;
  link.on_frame(frame_from(1, 1, ds), 1'200'000);
  // WHEN the downward one comes THEN it is kept in metres, its covariance with it
  ASSERT_TRUE(link.downward_range());
  EXPECT_DOUBLE_EQ(link.downward_range()->distance_m, 3.12);
  EXPECT_DOUBLE_EQ(link.downward_range()->max_m, 40.0);
  EXPECT_NEAR(link.downward_range()->covariance_m2, 4e-4, 1e-12);
  EXPECT_LE(link.downward_range()->t_us, 1'200'000);
  // and one from another system is ignored
  ds.current_distance_cm = 100;
  link.on_frame(frame_from(42, 1, ds), 1'300'000);
  EXPECT_DOUBLE_EQ(link.downward_range()->distance_m, 3.12);
}

TEST(FcLink, LandedStateIsKeptWhileFresh) {
  MavlinkOptions options;
  options.link_timeout_us = 3 * kUsPerSecond;
  FcLink link(options);
  mavlink::ExtendedSysState ess;
  ess.landed_state = mavlink::kMavLandedStateOnGround;
  link.on_frame(frame_from(1, 1, ess), 1'000'000);
  ASSERT_TRUE(link.landed_state(2'000'000));
  EXPECT_EQ(*link.landed_state(2'000'000), mavlink::kMavLandedStateOnGround);
  EXPECT_FALSE(link.landed_state(4'000'001));
}

TEST(FcLink, LatitudeLongitudeBecomeLocalNorthEast) {
  FcLink link(MavlinkOptions{});
  // GIVEN the FC at 47.0 N 8.0 E, local position (10, -5)
  mavlink::LocalPositionNed lp;
  lp.time_boot_ms = 1000;
  lp.x_m = 10.0f;
  lp.y_m = -5.0f;
  link.on_frame(frame_from(1, 1, lp), 1'000'000);
  mavlink::GlobalPositionInt gp;
  gp.time_boot_ms = 1000;
  gp.lat_degE7 = 470000000;
  gp.lon_degE7 = 80000000;
  link.on_frame(frame_from(1, 1, gp), 1'000'000);
  // WHEN asked for a point 1e-4° north and east of it
  const std::optional<Eigen::Vector2d> ne = link.global_to_local_ne(47.0001, 8.0001);
  // THEN it is 11.13 m north and 11.13·cos 47° = 7.59 m east of the vehicle
  ASSERT_TRUE(ne);
  EXPECT_NEAR(ne->x(), 10.0 + 11.132, 0.01);
  EXPECT_NEAR(ne->y(), -5.0 + 7.592, 0.01);
}

TEST(FcLink, CountsModeChangesAndSaysWhenTheNewestHeartbeatCame) {
  // GIVEN heartbeats in one mode, then another, then the same again
  FcLink link(MavlinkOptions{});
  mavlink::Heartbeat hb;
  hb.autopilot = mavlink::kMavAutopilotPx4;
  hb.custom_mode = mavlink::px4_custom_mode(4, 3);  // AUTO.LOITER
  link.on_frame(frame_from(1, 1, hb), 1'000'000);
  link.on_frame(frame_from(1, 1, hb), 2'000'000);
  hb.custom_mode = mavlink::px4_custom_mode(3, 0);  // POSCTL
  link.on_frame(frame_from(1, 1, hb), 3'000'000);
  link.on_frame(frame_from(1, 1, hb), 4'000'000);
  // THEN one change is counted, and the newest heartbeat's arrival is known
  const FcState fc = link.fc_state(4'100'000);
  EXPECT_EQ(fc.mode_changes, 1u);
  ASSERT_TRUE(fc.heartbeat_us);
  EXPECT_EQ(*fc.heartbeat_us, 4'000'000);
}

mavlink::LocalPositionNed moving_north(std::uint32_t t_ms, double east_m) {
  // 2 m/s north, at 5 m, from north 0 at t = 1 s.
  mavlink::LocalPositionNed lp;
  lp.time_boot_ms = t_ms;
  lp.x_m = static_cast<float>(2.0 * (t_ms - 1000) / 1000.0);
  lp.y_m = static_cast<float>(east_m);
  lp.z_m = -5.0f;
  lp.vx_m_s = 2.0f;
  return lp;
}

TEST(FcLink, AJumpOfTheLocalPositionIsAFrameResetAndTheKeptPositionsMoveWithIt) {
  // GIVEN local positions at 20 Hz of a vehicle flying north at 2 m/s, then 5 m east of where
  // the motion puts them from the 11th on (a GPS glitch)
  FcLink link(MavlinkOptions{});
  for (int i = 0; i < 20; ++i) {
    const std::uint32_t t_ms = 1000 + 50 * i;
    link.on_frame(frame_from(1, 1, moving_north(t_ms, i < 10 ? 0.0 : 5.0)),
                  static_cast<TimeUs>(t_ms) * 1000 + 10'000);
  }
  // THEN one reset of 5 m east is counted, and the positions kept from before it are in the new
  // frame: read between the last old and the first new sample, east is 5 m, north is continuous
  EXPECT_EQ(link.counters().local_frame_resets, 1u);
  EXPECT_NEAR((link.local_frame_shift_ned_m() - Eigen::Vector3d(0, 5, 0)).norm(), 0.0, 1e-5);
  const std::optional<LocalPositionSample> across = link.local_position_at(1'485'000);
  ASSERT_TRUE(across);
  EXPECT_NEAR(across->p_ned_m.y(), 5.0, 1e-5);
  EXPECT_NEAR(across->p_ned_m.x(), 2.0 * 0.475, 0.01);  // the clock sync within a few ms
}

TEST(FcLink, FastFlightAndAGapAreNotAFrameReset) {
  // GIVEN local positions at 3 m/s with their velocity, then a 1 s gap: the position moved
  // 3 m and an unseen 1.5 m/s² acceleration 0.75 m more than the velocities say
  FcLink link(MavlinkOptions{});
  mavlink::LocalPositionNed lp;
  lp.vx_m_s = 3.0f;
  for (int i = 0; i < 10; ++i) {
    lp.time_boot_ms = 1000 + 100 * i;
    lp.x_m = static_cast<float>(0.3 * i);
    link.on_frame(frame_from(1, 1, lp), static_cast<TimeUs>(lp.time_boot_ms) * 1000);
  }
  lp.time_boot_ms += 1000;
  lp.x_m += 3.75f;
  link.on_frame(frame_from(1, 1, lp), static_cast<TimeUs>(lp.time_boot_ms) * 1000);
  // THEN no reset (the allowance grows with ½·g·dt² over the gap)
  EXPECT_EQ(link.counters().local_frame_resets, 0u);
  EXPECT_EQ(link.local_frame_shift_ned_m(), Eigen::Vector3d::Zero());
}

// ---- Commands and the FC's answers, the LANDING_TARGET form ----

mavlink::CommandAck ack(std::uint16_t command, std::uint8_t result, std::uint8_t to_system = 1,
                        std::uint8_t to_component = 191) {
  mavlink::CommandAck a;
  a.command = command;
  a.result = result;
  a.target_system = to_system;
  a.target_component = to_component;
  return a;
}

mavlink::Heartbeat heartbeat(std::uint8_t autopilot) {
  mavlink::Heartbeat hb;
  hb.autopilot = autopilot;
  hb.base_mode = mavlink::kMavModeFlagCustomModeEnabled | mavlink::kMavModeFlagSafetyArmed;
  return hb;
}

PadTarget target_with_local() {
  PadTarget t = target_at(0.3, -0.2, 2.0);
  t.p_ned_m = Eigen::Vector3d(5.3, 1.8, 0.0);
  return t;
}

// The messages a poll sends that `unpack` takes, decoded.
template <class Unpack>
auto sent_of(FcLink& link, TimeUs now_us, Unpack unpack) {
  std::vector<typename decltype(unpack(mavlink::Frame{}))::value_type> out;
  for (const mavlink::Frame& f : poll_frames(link, now_us))
    if (auto m = unpack(f)) out.push_back(*m);
  return out;
}

std::optional<mavlink::LandingTarget> sent_target(FcLink& link, TimeUs now_us) {
  link.queue_landing_target(target_with_local(), now_us, now_us);
  const auto sent = sent_of(link, now_us, mavlink::unpack_landing_target);
  if (sent.empty()) return std::nullopt;
  return sent.back();
}

// Each test: a link of its own to a PX4 that is heard (1/1), we are 1/191.
class FcLinkCommands : public ::testing::Test {
 protected:
  FcLinkCommands() { link.on_frame(from_fc(heartbeat(mavlink::kMavAutopilotPx4)), now_us); }
  void receive(const mavlink::CommandAck& a) { link.on_frame(from_fc(a), now_us); }
  FcLink link{MavlinkOptions{}};
  TimeUs now_us = 1'000'000;
};

TEST_F(FcLinkCommands, AnUnansweredCommandSentAgainCountsUpItsConfirmation) {
  const auto sent_confirmation = [this] {
    std::optional<std::uint8_t> c;
    for (const mavlink::Frame& f : poll_frames(link, now_us)) {
      if (auto m = mavlink::unpack_command_long(f)) c = m->confirmation;
    }
    return c;
  };
  // GIVEN control asked for: the first sending's confirmation is 0
  link.request_control();
  EXPECT_EQ(sent_confirmation(), 0);
  // WHEN it is asked for again unanswered THEN the confirmation counts up (MAVLink's command
  // protocol: a retransmission)
  link.request_control();
  EXPECT_EQ(sent_confirmation(), 1);
  link.request_control();
  EXPECT_EQ(sent_confirmation(), 2);
  // AND the same command with other parameters is a new one
  link.queue_command(mavlink::kMavCmdDoSetMode, {1, 4, 3, 0, 0, 0, 0});
  EXPECT_EQ(sent_confirmation(), 0);
  // AND once answered, the next sending is a first one again
  receive(ack(mavlink::kMavCmdDoSetMode, mavlink::kMavResultAccepted));
  link.request_control();
  EXPECT_EQ(sent_confirmation(), 0);
}

TEST_F(FcLinkCommands, AckForTheGroundStationIsNotARefusalOfOurs) {
  // GIVEN we asked for a mode change
  link.request_control();
  (void)poll_frames(link, now_us);
  // WHEN the FC's refusal of a ground station's mode change (to 255/190) arrives on our link
  receive(ack(mavlink::kMavCmdDoSetMode, mavlink::kMavResultDenied, 255, 190));
  // THEN it is not ours: no refusal, counted as ignored
  EXPECT_FALSE(link.fc_state(now_us).command_denied);
  EXPECT_EQ(link.counters().command_acks_ignored, 1u);
  EXPECT_EQ(link.counters().command_acks, 0u);
  // AND our own refusal still is
  receive(ack(mavlink::kMavCmdDoSetMode, mavlink::kMavResultTemporarilyRejected));
  const FcState fc = link.fc_state(now_us);
  EXPECT_TRUE(fc.command_denied);
  EXPECT_EQ(fc.denied_command, FcCommand::kMode);
  EXPECT_EQ(fc.denied_result, mavlink::kMavResultTemporarilyRejected);
}

TEST_F(FcLinkCommands, UnaddressedAckIsNotOurs) {
  // GIVEN an arm sent WHEN an ACK without targets (0/0, a MAVLink 1 or old sender) refuses it
  link.arm(true);
  receive(ack(mavlink::kMavCmdComponentArmDisarm, mavlink::kMavResultDenied, 0, 0));
  // THEN not addressed means not ours; nor to our system but another component
  receive(ack(mavlink::kMavCmdComponentArmDisarm, mavlink::kMavResultDenied, 1, 0));
  EXPECT_FALSE(link.fc_state(now_us).command_denied);
  EXPECT_EQ(link.counters().command_acks_ignored, 2u);
}

TEST_F(FcLinkCommands, AckForACommandNotSentIsIgnored) {
  // GIVEN nothing sent WHEN a refusal addressed to us arrives THEN it is not an answer of ours
  receive(ack(mavlink::kMavCmdComponentArmDisarm, mavlink::kMavResultDenied));
  EXPECT_FALSE(link.fc_state(now_us).command_denied);
  EXPECT_EQ(link.counters().command_acks_ignored, 1u);
}

TEST_F(FcLinkCommands, Px4sTwoAcksOfAModeChangeCountOnce) {
  // GIVEN a mode change sent
  link.request_control();
  // WHEN PX4 answers it twice, accepted, then a late duplicate refusal arrives
  receive(ack(mavlink::kMavCmdDoSetMode, mavlink::kMavResultAccepted));
  receive(ack(mavlink::kMavCmdDoSetMode, mavlink::kMavResultAccepted));
  receive(ack(mavlink::kMavCmdDoSetMode, mavlink::kMavResultDenied));
  // THEN one answer of ours, no refusal
  EXPECT_EQ(link.counters().command_acks, 1u);
  EXPECT_EQ(link.counters().command_acks_ignored, 2u);
  EXPECT_FALSE(link.fc_state(now_us).command_denied);
}

TEST_F(FcLinkCommands, AnAcceptedModeChangeIsTheModeUntilTheNextHeartbeatSays) {
  // GIVEN a PX4 heard in AUTO.LOITER, and we asked for OFFBOARD
  mavlink::Heartbeat hb = heartbeat(mavlink::kMavAutopilotPx4);
  hb.custom_mode = mavlink::px4_custom_mode(4, 3);
  link.on_frame(from_fc(hb), now_us);
  link.request_control();
  (void)poll_frames(link, now_us);
  EXPECT_FALSE(link.fc_state(now_us).guided);
  // WHEN it accepts (its heartbeat, up to a second away, has not said so yet)
  receive(ack(mavlink::kMavCmdDoSetMode, mavlink::kMavResultAccepted));
  // THEN it is in OFFBOARD from that answer on
  EXPECT_TRUE(link.fc_state(now_us).guided);
  // WHEN its next heartbeat says position control (the pilot switched meanwhile)
  hb.custom_mode = mavlink::px4_custom_mode(3, 0);
  link.on_frame(from_fc(hb), now_us + 500'000);
  // THEN the heartbeat is believed, not the older answer
  EXPECT_FALSE(link.fc_state(now_us + 500'000).guided);
}

TEST_F(FcLinkCommands, InProgressKeepsTheWaitAndARefusalInATickIsNotLostToALaterAck) {
  // GIVEN an arm and a take-off sent
  link.arm(true);
  link.takeoff(5.0);
  // WHEN the arm is in progress, then refused, and the take-off accepted, all in one tick
  receive(ack(mavlink::kMavCmdComponentArmDisarm, mavlink::kMavResultInProgress));
  receive(ack(mavlink::kMavCmdComponentArmDisarm, mavlink::kMavResultFailed));
  receive(ack(mavlink::kMavCmdNavTakeoff, mavlink::kMavResultAccepted));
  // THEN the refusal of the arm is what the tick reads, once
  FcState fc = link.fc_state(now_us);
  EXPECT_TRUE(fc.command_denied);
  EXPECT_EQ(fc.denied_command, FcCommand::kArm);
  EXPECT_EQ(fc.denied_result, mavlink::kMavResultFailed);
  fc = link.fc_state(now_us);
  EXPECT_FALSE(fc.command_denied);
}

TEST_F(FcLinkCommands, TakeoffAndLandModeCommands) {
  // WHEN a take-off to 4.5 m and the land mode are asked of an ArduPilot
  link.on_frame(from_fc(heartbeat(mavlink::kMavAutopilotArdupilotmega)), now_us);
  link.takeoff(4.5);
  link.land_mode();
  const auto sent = sent_of(link, now_us, mavlink::unpack_command_long);
  // THEN NAV_TAKEOFF with param7 = 4.5 and DO_SET_MODE custom mode 9 (LAND), to the FC
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0].command, mavlink::kMavCmdNavTakeoff);
  EXPECT_FLOAT_EQ(sent[0].param7, 4.5f);
  EXPECT_EQ(sent[0].target_system, 1);
  EXPECT_EQ(sent[0].target_component, 1);
  EXPECT_EQ(sent[1].command, mavlink::kMavCmdDoSetMode);
  EXPECT_FLOAT_EQ(sent[1].param1, 1.0f);
  EXPECT_FLOAT_EQ(sent[1].param2, 9.0f);
  EXPECT_EQ(link.fc_state(now_us).stack, FcStack::kArduPilot);
}

TEST(FcLinkLandingTarget, AutoFormFollowsTheHeartbeatsAutopilot) {
  // GIVEN the default form (auto)
  EXPECT_EQ(MavlinkOptions{}.landing_target, "auto");
  // WHEN the FC is a PX4 THEN LOCAL_NED position
  FcLink px4(MavlinkOptions{});
  px4.on_frame(from_fc(heartbeat(mavlink::kMavAutopilotPx4)), 0);
  auto lt = sent_target(px4, 0);
  ASSERT_TRUE(lt);
  EXPECT_EQ(lt->frame, mavlink::kMavFrameLocalNed);
  EXPECT_FLOAT_EQ(lt->x_m, 5.3f);
  // WHEN an ArduPilot THEN BODY_FRD with the angles and distance = |(x, y, z)|
  FcLink ardupilot(MavlinkOptions{});
  ardupilot.on_frame(from_fc(heartbeat(mavlink::kMavAutopilotArdupilotmega)), 0);
  lt = sent_target(ardupilot, 0);
  ASSERT_TRUE(lt);
  EXPECT_EQ(lt->frame, mavlink::kMavFrameBodyFrd);
  EXPECT_FLOAT_EQ(lt->x_m, 0.3f);
  EXPECT_NEAR(lt->distance_m, std::sqrt(0.09 + 0.04 + 4.0), 1e-6);
  EXPECT_NEAR(lt->angle_x_rad, std::atan2(-0.2, 2.0), 1e-6);
}

TEST(FcLinkLandingTarget, AnExplicitFormWinsOverTheHeartbeat) {
  // GIVEN the px4 form chosen WHEN the FC is an ArduPilot THEN still LOCAL_NED
  MavlinkOptions options;
  options.landing_target = "px4";
  FcLink link(options);
  link.on_frame(from_fc(heartbeat(mavlink::kMavAutopilotArdupilotmega)), 0);
  const auto lt = sent_target(link, 0);
  ASSERT_TRUE(lt);
  EXPECT_EQ(lt->frame, mavlink::kMavFrameLocalNed);
}

}  // namespace
}  // namespace vtol
