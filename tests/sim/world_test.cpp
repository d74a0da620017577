// SimWorld: the devices' view of the simulated world — frames at the camera rate stamped at
// exposure and delivered after the capture latency, sonar counts from the beam geometry through
// the ADC's quantisation, the FC's MAVLink over the serial link with the request relayed, and
// the scenario's faults triggered by height.
#include <gtest/gtest.h>

#include "sim/quiet_config.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/link/autopilot_modes.hpp"
#include "vtolpilot/sim/sim_config.hpp"
#include "vtolpilot/sim/world.hpp"

namespace vtol {
namespace {

using test::quiet_config;

std::vector<mavlink::Frame> parse(const std::vector<std::uint8_t>& bytes) {
  mavlink::Parser parser;
  std::vector<mavlink::Frame> frames;
  parser.push(bytes.data(), bytes.size(), frames);
  return frames;
}

TEST(SimWorld, FramesComeAtTheCameraRateStampedAtExposureAfterTheLatency) {
  const SimConfig config = quiet_config();
  SimWorld world(config, config.sim, 1);
  const TimeUs period_us = s_to_us(1.0 / config.camera.rate_hz);
  std::optional<Frame> a = world.next_frame();
  std::optional<Frame> b = world.next_frame();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(b->t_capture_us - a->t_capture_us, period_us);
  // THEN the loop's clock reads the delivery time, the exposure plus the capture latency
  EXPECT_EQ(world.now_us(), b->t_capture_us + config.sim.capture_latency_us);
  EXPECT_EQ(b->image.cols, config.camera.width_px);
  EXPECT_EQ(b->sequence, 1u);
}

TEST(SimWorld, SonarCountsAreTheBeamRangesQuantisedByTheAdc) {
  // GIVEN a level hover at 5 m (legs 0.25 m below the body origin), no noise
  const SimConfig config = quiet_config();
  SimWorld world(config, config.sim, 2);
  const AdcSample s = world.adc_sample(world.now_us() + 200'000);
  const double height_m = -world.vehicle().p_ned_m.z();
  for (const SonarLegOptions& leg : config.sonars.legs) {
    ASSERT_TRUE(s.valid(leg.channel));
    // THEN each reads (height − 0.25 m) at 1 cm per count, to the count
    EXPECT_NEAR(s.counts[static_cast<std::size_t>(leg.channel)], (height_m - leg.z_m) * 100.0, 1.0);
  }
}

TEST(SimWorld, TheGroundStationsRequestArrivesOverTheSerialLink) {
  const SimConfig config = quiet_config();
  SimWorld world(config, config.sim, 3);
  std::vector<std::uint8_t> bytes;
  world.read_serial(world.now_us() + config.sim.request_delay_us + 100'000, bytes);
  bool heartbeat = false, land = false;
  for (const mavlink::Frame& f : parse(bytes)) {
    heartbeat = heartbeat || mavlink::unpack_heartbeat(f).has_value();
    if (auto c = mavlink::unpack_command_long(f)) {
      land = c->command == mavlink::kMavCmdNavLand && c->target_component == 191;
    }
  }
  EXPECT_TRUE(heartbeat);
  EXPECT_TRUE(land);
}

TEST(SimWorld, SerialBytesComeWithTheirSimulatedArrivalTimes) {
  // GIVEN a world whose link adds 0–10 ms of jitter to the FC's bytes
  SimConfig config = quiet_config();
  config.sim.link_jitter_us = 10'000;
  SimWorld world(config, config.sim, 5);
  // WHEN 200 ms of telemetry are read at once
  const TimeUs now = world.now_us() + 200'000;
  std::vector<TimedBytes> chunks;
  EXPECT_GT(world.read_serial(now, chunks), 0u);
  // THEN each chunk has its own arrival, in order, none after the read, many distinct
  ASSERT_GT(chunks.size(), 10u);
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    EXPECT_LE(chunks[i].t_us, now);
    if (i > 0) {
      EXPECT_GE(chunks[i].t_us, chunks[i - 1].t_us);
    }
  }
  EXPECT_LT(chunks.front().t_us, now - 100'000);
}

TEST(SimWorld, LinkLossSilencesTheSerialLinkForItsDuration) {
  // GIVEN a link loss triggered at 6 m (at once: the hover is at 5 m) for 2 s after the request
  SimConfig config = quiet_config();
  config.sim.faults.link_loss_height_m = 6.0;
  config.sim.faults.link_loss_duration_s = 2.0;
  SimWorld world(config, config.sim, 4);
  const TimeUs t_fault = world.now_us() + config.sim.request_delay_us;
  std::vector<std::uint8_t> bytes;
  world.read_serial(t_fault + 100'000, bytes);  // what came before the loss
  bytes.clear();
  world.read_serial(t_fault + 1'900'000, bytes);
  EXPECT_TRUE(bytes.empty());
  world.read_serial(t_fault + 3'000'000, bytes);
  EXPECT_FALSE(parse(bytes).empty());
}

TEST(SimWorld, CameraStallDeliversNothingForItsDuration) {
  SimConfig config = quiet_config();
  config.sim.faults.camera_stall_height_m = 6.0;
  config.sim.faults.camera_stall_duration_s = 1.0;
  config.sim.request_delay_us = 0;
  SimWorld world(config, config.sim, 5);
  int delivered = 0, stalled = 0;
  while (world.now_us() < 10 * kUsPerSecond + 2 * kUsPerSecond) {
    (world.next_frame() ? delivered : stalled)++;
  }
  // THEN 1 s of 30 Hz frames is missing out of 2 s
  EXPECT_NEAR(stalled, 30, 1);
  EXPECT_NEAR(delivered, 30, 1);
}

TEST(SimWorld, DeadSonarsReadZeroVolts) {
  SimConfig config = quiet_config();
  config.sim.faults.sonar_failure_height_m = 6.0;
  config.sim.faults.sonar_failed_legs = 2;
  config.sim.request_delay_us = 0;
  SimWorld world(config, config.sim, 6);
  const AdcSample s = world.adc_sample(world.now_us() + 300'000);
  EXPECT_EQ(s.counts[0], 0);
  EXPECT_EQ(s.counts[1], 0);
  EXPECT_GT(s.counts[2], 400);
}

TEST(SimWorld, AGpsGlitchMovesTheFcsPositionEstimateOnceByItsSize) {
  // GIVEN a 5 m GPS glitch triggered at 6 m (at once: the hover is at 5 m) 1 s after the start
  SimConfig config = quiet_config();
  config.sim.faults.gps_glitch_height_m = 6.0;
  config.sim.faults.gps_glitch_m = 5.0;
  config.sim.fc.bias_drift_sigma_m_s = 0.0;  // so that only the glitch moves the bias
  config.sim.request_delay_us = kUsPerSecond;
  SimWorld world(config, config.sim, 7);
  // WHEN the world runs past the trigger, and on
  world.advance_to(world.now_us() + 900'000);
  const Eigen::Vector2d before = world.fc().position_bias_ned_m().head<2>();
  world.advance_to(world.now_us() + 200'000);
  const Eigen::Vector2d after = world.fc().position_bias_ned_m().head<2>();
  world.advance_to(world.now_us() + 2 * kUsPerSecond);
  const Eigen::Vector2d later = world.fc().position_bias_ned_m().head<2>();
  // THEN the estimate's bias jumped by 5 m horizontally, once, and stays
  EXPECT_NEAR((after - before).norm(), 5.0, 0.01);
  EXPECT_NEAR((later - after).norm(), 0.0, 1e-9);
}

TEST(SimWorld, ADecoyPadIsTheSameDiscAtItsDistance) {
  // GIVEN a decoy 4 m from the pad
  SimConfig config = quiet_config();
  config.sim.faults.decoy_distance_m = 4.0;
  SimWorld world(config, config.sim, 8);
  // THEN the scene holds one more disc of the pad's size and colour, 4 m from the pad
  ASSERT_EQ(world.scene().distractors.size(), 1U);
  const RedDistractor& d = world.scene().distractors.front();
  EXPECT_EQ(d.shape, RedDistractor::Shape::kDisc);
  EXPECT_DOUBLE_EQ(d.size_m, world.scene().pad_radius_m);
  EXPECT_EQ(d.bgr, world.scene().pad_bgr);
  EXPECT_NEAR((d.ne_m - world.scene().pad_ne_m).norm(), 4.0, 1e-9);
}

}  // namespace
}  // namespace vtol
