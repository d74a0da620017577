// The flight controller's velocity bias against optical flow: the low-pass, its start, staleness
// and rejection of a bad flow field.
#include "vtolpilot/flight/fc_bias.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vtol {
namespace {

// Level, heading yaw_rad (90°: body forward is east).
FlowMeasurement flow_at(TimeUs t_us, const Eigen::Vector3d& v_body, const Eigen::Vector3d& v_fc,
                        double yaw_rad = 0.0) {
  FlowMeasurement f;
  f.t_us = t_us;
  f.ground.valid = true;
  f.ground.v_body_m_s = v_body;
  f.attitude.yaw_rad = yaw_rad;
  f.v_fc_ned_m_s = v_fc;
  return f;
}

TEST(FcBias, ConvergesOnTheReportedVelocityMinusTheGroundVelocityInNed) {
  // GIVEN heading east, flow saying 0.3 m/s forward (east), the FC reporting 0.3 m/s east and
  // 0.4 m/s north (a 0.4 m/s north bias), at 30 Hz, τ = 1 s
  FcBiasFilter f{FcBiasOptions{}};
  std::optional<Eigen::Vector2d> b;
  for (int i = 0; i <= 150; ++i) {
    const TimeUs t = i * 33'333;
    FlowMeasurement m =
        flow_at(t, Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(0, 0.3, 0), M_PI / 2);
    m.v_fc_reported_ned_m_s = Eigen::Vector3d(0.4, 0.3, 0);
    b = f.step(t, m);
    // THEN nothing before min_samples
    if (i < FcBiasOptions{}.min_samples - 1) {
      EXPECT_FALSE(b) << i;
    }
  }
  // AND after 5 τ the bias, from the reported velocity (not the position-following one)
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->x(), 0.4, 0.01);
  EXPECT_NEAR(b->y(), 0.0, 0.01);
}

TEST(FcBias, FollowsAStepWithItsTimeConstant) {
  // GIVEN a settled zero bias, then a 0.5 m/s east step at t = 2 s, τ = 1 s, 50 Hz
  FcBiasFilter f{FcBiasOptions{}};
  std::optional<Eigen::Vector2d> b;
  for (TimeUs t = 0; t <= 3'000'000; t += 20'000) {
    const double bias = t > 2'000'000 ? 0.5 : 0.0;
    b = f.step(t, flow_at(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, bias, 0)));
  }
  // THEN 1 s after the step it is at 1 − 1/e of it
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->y(), 0.5 * (1 - std::exp(-1.0)), 0.01);
}

TEST(FcBias, RejectsAWildFlowFieldAndRestartsWhenStale) {
  // GIVEN a settled 0.2 m/s bias north
  FcBiasFilter f{FcBiasOptions{}};
  TimeUs t = 0;
  for (; t <= 1'000'000; t += 20'000)
    f.step(t, flow_at(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0, 0)));
  // WHEN one flow field says 3 m/s
  std::optional<Eigen::Vector2d> b =
      f.step(t, flow_at(t, Eigen::Vector3d(-3, 0, 0), Eigen::Vector3d(0.2, 0, 0)));
  // THEN it is rejected
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->x(), 0.2, 1e-6);
  EXPECT_EQ(f.rejected(), 1);
  // WHEN flow stops for longer than stale_after
  t += 600'000;
  // THEN the bias is unknown until min_samples new ones
  EXPECT_FALSE(f.step(t, std::nullopt));
  EXPECT_FALSE(
      f.step(t + 20'000, flow_at(t + 20'000, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero())));
}

}  // namespace
}  // namespace vtol
