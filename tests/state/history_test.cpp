// The flight controller's state at a frame's exposure time: interpolation between samples,
// extrapolating the newest for a moment, nothing outside, yaw across ±π, out-of-order samples.
#include "vtolpilot/state/history.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

AttitudeSample att(double roll_deg, double pitch_deg, double yaw_deg, double p_rate = 0) {
  AttitudeSample s;
  s.roll_rad = roll_deg * kDeg;
  s.pitch_rad = pitch_deg * kDeg;
  s.yaw_rad = yaw_deg * kDeg;
  s.rates_rad_s = Eigen::Vector3d(0, p_rate, 0);
  return s;
}

TEST(TimeHistory, InterpolatesBetweenSamplesAtTheExposureTime) {
  // GIVEN attitude at 50 Hz, pitching from 0° to 4° over 20 ms
  TimeHistory<AttitudeSample> h(1 * kUsPerSecond, 30'000);
  h.push(1'000'000, att(2, 0, 10, 0.0));
  h.push(1'020'000, att(2, 4, 10, 1.0));
  // WHEN asked at 5 ms after the first
  const std::optional<AttitudeSample> s = h.at(1'005'000);
  // THEN a quarter of the way, angles and rates
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->pitch_rad / kDeg, 1.0, 1e-3);
  EXPECT_NEAR(s->roll_rad / kDeg, 2.0, 1e-3);
  EXPECT_NEAR(s->yaw_rad / kDeg, 10.0, 1e-3);
  EXPECT_NEAR(s->rates_rad_s.y(), 0.25, 1e-12);
}

TEST(TimeHistory, YawInterpolatesAcrossPlusMinusPi) {
  TimeHistory<AttitudeSample> h(1 * kUsPerSecond, 0);
  h.push(0, att(0, 0, 178));
  h.push(10'000, att(0, 0, -178));
  const std::optional<AttitudeSample> s = h.at(5'000);
  ASSERT_TRUE(s);
  EXPECT_NEAR(std::abs(s->yaw_rad) / kDeg, 180.0, 1e-6);  // through 180°, not through 0°
}

TEST(TimeHistory, ExtrapolatesTheNewestBrieflyAndKnowsNothingElse) {
  // GIVEN positions 100 ms apart, the newest moving north at 8 m/s, and a 30 ms max hold
  TimeHistory<LocalPositionSample> h(200'000, 30'000);
  LocalPositionSample a, b;
  b.p_ned_m = Eigen::Vector3d(1, 2, -3);
  b.v_ned_m_s = Eigen::Vector3d(8, 0, 0);
  h.push(100'000, a);
  h.push(200'000, b);
  // THEN between samples it interpolates, 20 ms after the newest it moves on with the velocity
  // (not held: that was 16 cm behind), and too late or too early there is no answer
  EXPECT_EQ(h.at(150'000)->p_ned_m, Eigen::Vector3d(0.5, 1, -1.5));
  EXPECT_NEAR((h.at(220'000)->p_ned_m - Eigen::Vector3d(1.16, 2, -3)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(h.at(240'000));
  EXPECT_FALSE(h.at(99'999));
}

TEST(TimeHistory, AttitudeExtrapolatesWithItsBodyRates) {
  // GIVEN a level vehicle yawed 90° pitching up at 0.5 rad/s, and one rolled 10° yawing at 1 rad/s
  TimeHistory<AttitudeSample> h(1 * kUsPerSecond, 100'000);
  h.push(0, att(0, 0, 90, 0.5));
  // WHEN asked 40 ms after the newest
  const std::optional<AttitudeSample> s = h.at(40'000);
  // THEN the pitch moved on by 0.02 rad, the rest unchanged
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->pitch_rad, 0.02, 1e-9);
  EXPECT_NEAR(s->roll_rad, 0.0, 1e-9);
  EXPECT_NEAR(s->yaw_rad / kDeg, 90.0, 1e-6);
  // AND a body yaw rate with roll turns the heading and pitch as the body frame says
  AttitudeSample r = att(10, 0, 0);
  r.rates_rad_s = Eigen::Vector3d(0, 0, 1.0);
  const AttitudeSample e = extrapolate(r, 0.05);
  // Body z is tilted by the roll: yaw rate 1·cos(10°), pitch rate −1·sin(10°)·… to first order.
  EXPECT_NEAR(e.yaw_rad, 0.05 * std::cos(10 * kDeg), 2e-3);
  EXPECT_NEAR(e.pitch_rad, -0.05 * std::sin(10 * kDeg), 2e-3);
}

TEST(TimeHistory, DropsOldSamplesAndOutOfOrderOnes) {
  // GIVEN a 100 ms span
  TimeHistory<LocalPositionSample> h(100'000, 0);
  for (TimeUs t = 0; t <= 1'000'000; t += 10'000) h.push(t, LocalPositionSample{});
  // THEN only the span (plus the sample before it) is kept
  EXPECT_LE(h.size(), 12u);
  EXPECT_FALSE(h.at(500'000));
  // AND a sample older than the newest is refused and counted
  EXPECT_FALSE(h.push(990'000, LocalPositionSample{}));
  EXPECT_EQ(h.out_of_order(), 1u);
}

TEST(PositionFollowingVelocity, IsTheReportedVelocityWhenThePositionIntegratesIt) {
  // GIVEN an estimate accelerating at 0.5 m/s² north whose position integrates its velocity,
  // sampled at 50 Hz for 2 s
  TimeHistory<LocalPositionSample> h(3 * kUsPerSecond, 60'000);
  for (TimeUs t = 0; t <= 2'000'000; t += 20'000) {
    const double s = us_to_s(t);
    h.push(t, LocalPositionSample{Eigen::Vector3d(0.25 * s * s, 0, -5),
                                  Eigen::Vector3d(0.5 * s, 0, 0)});
  }
  // WHEN asked at 1.9 s over a 1 s window
  const std::optional<Eigen::Vector3d> v = position_following_velocity(h, 1'900'000, 1'000'000);
  // THEN it is the reported 0.95 m/s (Simpson's rule is exact on a linear velocity)
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->x(), 0.95, 1e-3);
  EXPECT_NEAR(v->y(), 0.0, 1e-12);
}

TEST(PositionFollowingVelocity, RemovesABiasThePositionDoesNotFollow) {
  // GIVEN an estimate pinned to GPS: its position moves east at 0.2 m/s, its velocity reports
  // 0.2 m/s east plus a bias of 0.4 m/s north
  TimeHistory<LocalPositionSample> h(3 * kUsPerSecond, 60'000);
  for (TimeUs t = 0; t <= 2'000'000; t += 20'000) {
    h.push(t, LocalPositionSample{Eigen::Vector3d(1, 0.2 * us_to_s(t), -5),
                                  Eigen::Vector3d(0.4, 0.2, 0)});
  }
  // WHEN asked over a 1 s window, and with no window
  const std::optional<Eigen::Vector3d> v = position_following_velocity(h, 1'500'000, 1'000'000);
  const std::optional<Eigen::Vector3d> raw = position_following_velocity(h, 1'500'000, 0);
  // THEN the bias is gone; without a window it is the report
  ASSERT_TRUE(v && raw);
  EXPECT_NEAR(v->x(), 0.0, 1e-9);
  EXPECT_NEAR(v->y(), 0.2, 1e-9);
  EXPECT_NEAR(raw->x(), 0.4, 1e-12);
}

TEST(PositionFollowingVelocity, NothingWhenTheWindowIsNotInTheHistory) {
  // GIVEN 0.5 s of samples
  TimeHistory<LocalPositionSample> h(3 * kUsPerSecond, 60'000);
  for (TimeUs t = 0; t <= 500'000; t += 20'000) h.push(t, LocalPositionSample{});
  // WHEN a 1 s window is asked for THEN there is no answer
  EXPECT_FALSE(position_following_velocity(h, 500'000, 1'000'000));
  EXPECT_TRUE(position_following_velocity(h, 500'000, 400'000));
}

}  // namespace
}  // namespace vtol
