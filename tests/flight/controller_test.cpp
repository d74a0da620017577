// The proportional controller and its bounds against hand-computed cases, and the box search's
// geometry.
#include "vtolpilot/flight/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "vtolpilot/flight/search.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

LocalPositionSample at(double n, double e, double d) {
  return LocalPositionSample{Eigen::Vector3d(n, e, d), Eigen::Vector3d::Zero()};
}

AttitudeSample level(double yaw_rad = 0.0) {
  AttitudeSample a;
  a.yaw_rad = yaw_rad;
  return a;
}

Demand pad_at(double n, double e) {
  Demand d;
  d.horizontal = Demand::Horizontal::kPad;
  d.xy_ned_m = Eigen::Vector2d(n, e);
  return d;
}

Demand point_at(double n, double e) {
  Demand d;
  d.horizontal = Demand::Horizontal::kPoint;
  d.xy_ned_m = Eigen::Vector2d(n, e);
  return d;
}

TEST(Controller, TiltBoundsFollowFromTheLaw) {
  // GIVEN the defaults: 10°, 0.95 m/s² kept for the FC's disturbance rejection, ω = 1 rad/s
  // THEN a_max = g·tan 10° − 0.95 and the correction g·tan 10°/ω²
  ControllerOptions o;
  EXPECT_NEAR(o.max_accel_m_s2(), 9.80665 * 0.17632698 - 0.95, 1e-6);
  EXPECT_NEAR(o.max_correction_m(), 1.729177, 1e-5);
  o.fc_bandwidth_rad_s = 2.0;
  EXPECT_NEAR(o.max_correction_m(), 1.729177 / 4, 1e-5);
  // AND without a reserve the trajectory may use the whole tilt
  o.disturbance_reserve_m_s2 = 0.0;
  EXPECT_NEAR(o.max_accel_m_s2(), 1.729177, 1e-5);
}

TEST(Controller, PadGainsApplyAlongAndAcrossTheHeading) {
  // GIVEN gains 0.2 forward, 0.6 right, heading east, the pad 1 m north (to the left) and 0.5 m
  // east (ahead)
  ControllerOptions o;
  o.gain_forward = 0.2;
  o.gain_right = 0.6;
  o.feedforward_us = 0;
  Controller c(o);
  c.start(0, at(10, 20, -5), 90 * kDeg);
  ControllerReport r;
  c.step(100'000, at(10, 20, -5), level(90 * kDeg), pad_at(11, 20.5), &r);
  // THEN the correction is 0.6 × 1 m north and 0.2 × 0.5 m east
  EXPECT_NEAR(r.correction_m.x(), 0.6, 1e-12);
  EXPECT_NEAR(r.correction_m.y(), 0.1, 1e-12);
  EXPECT_FALSE(r.correction_limited);
}

TEST(Controller, FeedForwardLeadsThePadVelocity) {
  // GIVEN the pad straight below, drifting 0.2 m/s north in the local frame, T_ff = 0.5 s
  ControllerOptions o;
  o.feedforward_us = 500'000;
  Controller c(o);
  c.start(0, at(0, 0, -5), 0);
  Demand d = pad_at(0, 0);
  d.pad_velocity_ned_m_s = Eigen::Vector2d(0.2, 0);
  ControllerReport r;
  c.step(100'000, at(0, 0, -5), level(), d, &r);
  // THEN the desired position leads it by 0.1 m
  EXPECT_NEAR(r.correction_m.x(), 0.1, 1e-12);
  EXPECT_NEAR(r.correction_m.y(), 0.0, 1e-12);
}

TEST(Controller, BiasLeadOffsetsTheDemandUnlessStanding) {
  // GIVEN the pad straight below, a flight controller velocity bias of 0.3 m/s north, 0.4 east,
  // T_b = 1 s, the bias correction capped at 0.4 m
  ControllerOptions o;
  o.bias_lead_us = 1'000'000;
  o.max_bias_correction_m = 0.4;
  Controller c(o);
  c.start(0, at(0, 0, -5), 0);
  Demand d = pad_at(0, 0);
  d.fc_velocity_bias_m_s = Eigen::Vector2d(0.3, 0.4);
  ControllerReport r;
  c.step(100'000, at(0, 0, -5), level(), d, &r);
  // THEN the desired position leads by T_b·b cut to 0.4 m, along b
  EXPECT_NEAR(r.correction_m.x(), 0.24, 1e-12);
  EXPECT_NEAR(r.correction_m.y(), 0.32, 1e-12);
  // AND a point gets it too, but not the vehicle's own position on the ground
  Demand p = point_at(1, 0);
  p.fc_velocity_bias_m_s = d.fc_velocity_bias_m_s;
  c.step(200'000, at(0, 0, -5), level(), p, &r);
  EXPECT_NEAR(r.correction_m.x(), 1.24, 1e-12);
  p.correct_bias = false;
  c.step(300'000, at(0, 0, -5), level(), p, &r);
  EXPECT_NEAR(r.correction_m.x(), 1.0, 1e-12);
  EXPECT_NEAR(r.correction_m.y(), 0.0, 1e-12);
}

TEST(Controller, CorrectionIsBoundedSoThatTheFlightControllerNeedsAtMostTheTiltLimit) {
  // GIVEN a pad 10 m away (gain 0.5 would ask for 5 m)
  Controller c{ControllerOptions{}};
  c.start(0, at(0, 0, -5), 0);
  ControllerReport r;
  c.step(100'000, at(0, 0, -5), level(), pad_at(6, 8), &r);
  // THEN the correction is cut to g·tan10°/ω² in the pad's direction
  EXPECT_TRUE(r.correction_limited);
  EXPECT_NEAR(r.correction_m.norm(), 1.729177, 1e-5);
  EXPECT_NEAR(r.correction_m.x() / r.correction_m.y(), 6.0 / 8.0, 1e-12);
}

TEST(Controller, SetpointAcceleratesWithinTheTiltAndCapsAtTheSpeed) {
  // GIVEN a point 20 m north and the vehicle following the setpoint exactly at 10 Hz
  ControllerOptions o;
  o.fc_bandwidth_rad_s = 0.2;  // a large correction bound, to see the trajectory bounds
  Controller c(o);
  c.start(0, at(0, 0, -5), 0);
  Eigen::Vector3d p(0, 0, -5);
  double v_prev = 0;
  for (int k = 1; k <= 30; ++k) {
    const Setpoint sp = c.step(k * 100'000, at(p.x(), p.y(), p.z()), level(), point_at(20, 0));
    const double v = (sp.p_ned_m.x() - p.x()) / 0.1;
    // THEN each tick adds at most a_max·dt = 0.078 m/s, and the speed stops at 1 m/s
    EXPECT_LE(v - v_prev, o.max_accel_m_s2() * 0.1 + 1e-12) << k;
    EXPECT_LE(v, o.max_speed_m_s + 1e-12);
    if (k <= 5) {
      EXPECT_NEAR(v, k * o.max_accel_m_s2() * 0.1, 1e-9);
    }
    if (k >= 13) {
      EXPECT_NEAR(v, 1.0, 1e-9);
    }
    v_prev = v;
    p = sp.p_ned_m;
  }
}

TEST(Controller, ALongTickIsBoundedByTheStep) {
  // GIVEN a far point WHEN a 2 s tick comes (the loop stalled) THEN the step is max_step
  ControllerOptions o;
  Controller c(o);
  c.start(0, at(0, 0, -5), 0);
  ControllerReport r;
  const Setpoint sp = c.step(2'000'000, at(0, 0, -5), level(), point_at(0, 20), &r);
  EXPECT_NEAR(sp.p_ned_m.y(), o.max_step_m, 1e-12);
  EXPECT_TRUE(r.speed_limited);
}

TEST(Controller, BrakesToStopAtThePoint) {
  // GIVEN a point 3 m north, the vehicle following exactly
  ControllerOptions o;
  o.fc_bandwidth_rad_s = 0.5;
  Controller c(o);
  c.start(0, at(0, 0, -5), 0);
  Eigen::Vector3d p(0, 0, -5);
  double max_north = 0;
  for (int k = 1; k <= 100; ++k) {
    p = c.step(k * 100'000, at(p.x(), p.y(), p.z()), level(), point_at(3, 0)).p_ned_m;
    max_north = std::max(max_north, p.x());
  }
  // THEN it arrives and stops there without overshooting by more than a tick's braking
  EXPECT_NEAR(p.x(), 3.0, 1e-9);
  EXPECT_LT(max_north - 3.0, o.max_accel_m_s2() * 0.01);
  EXPECT_NEAR(c.setpoint_velocity().norm(), 0.0, 1e-9);
}

TEST(Controller, StartsFromTheVehiclesVelocity) {
  // GIVEN a vehicle moving 3 m/s east when engaged WHEN holding THEN the setpoint starts at
  // max_speed east and brakes within the acceleration bound, not in one tick
  ControllerOptions o;
  Controller c(o);
  LocalPositionSample moving = at(0, 0, -5);
  moving.v_ned_m_s = Eigen::Vector3d(0, 3, 0);
  c.start(0, moving, 0);
  EXPECT_NEAR(c.setpoint_velocity().y(), 1.0, 1e-12);
  Demand hold;  // freeze
  const Setpoint sp = c.step(100'000, moving, level(), hold);
  EXPECT_NEAR(c.setpoint_velocity().y(), 1.0 - o.max_accel_m_s2() * 0.1, 1e-9);
  EXPECT_GT(sp.p_ned_m.y(), 0.0);
}

TEST(Controller, ExcessiveOrUnknownAttitudeHolds) {
  for (const bool unknown : {false, true}) {
    SCOPED_TRACE(unknown ? "unknown" : "12 deg pitch");
    // GIVEN at rest, a pad 1 m north
    Controller c{ControllerOptions{}};
    c.start(0, at(0, 0, -5), 0);
    AttitudeSample tilted = level();
    tilted.pitch_rad = -12 * kDeg;
    ControllerReport r;
    // WHEN the measured tilt is beyond 10° (or unknown)
    const Setpoint sp = c.step(100'000, at(0, 0, -5),
                               unknown ? std::nullopt : std::optional(tilted), pad_at(1, 0), &r);
    // THEN it does not correct: the setpoint stays
    EXPECT_TRUE(r.attitude_hold);
    EXPECT_EQ(sp.p_ned_m, Eigen::Vector3d(0, 0, -5));
    if (!unknown) {
      EXPECT_NEAR(r.tilt_rad, 12 * kDeg, 1e-12);
    }
  }
  // AND 7° of roll with 7° of pitch is 9.9° of tilt: within the limit
  Controller c{ControllerOptions{}};
  c.start(0, at(0, 0, -5), 0);
  AttitudeSample both = level();
  both.roll_rad = both.pitch_rad = 7 * kDeg;
  ControllerReport r;
  c.step(100'000, at(0, 0, -5), both, pad_at(1, 0), &r);
  EXPECT_FALSE(r.attitude_hold);
  EXPECT_NEAR(r.tilt_rad, std::acos(std::cos(7 * kDeg) * std::cos(7 * kDeg)), 1e-12);
}

TEST(Controller, VerticalFollowsTheHeightErrorWithinItsRates) {
  // GIVEN at 5 m, a height target of 2 m, k_z = 1
  ControllerOptions o;
  Controller c(o);
  c.start(0, at(0, 0, -5), 0);
  Demand d;
  d.vertical = Demand::Vertical::kHeight;
  d.height_target_m = 2.0;
  d.height_m = 5.0;
  ControllerReport r;
  // THEN a 100 ms tick moves down by the descent rate (1 m/s → 0.1 m)
  Setpoint sp = c.step(100'000, at(0, 0, -5), level(), d, &r);
  EXPECT_NEAR(sp.p_ned_m.z(), -4.9, 1e-12);
  EXPECT_TRUE(r.vertical_limited);
  // AND a 1 s tick by max_vertical_step (0.15 m)
  sp = c.step(1'100'000, at(0, 0, -5), level(), d, &r);
  EXPECT_NEAR(sp.p_ned_m.z(), -4.75, 1e-12);
  // AND up: a target 0.3 m above moves up by the climb rate (1 m/s → 0.1 m)
  d.height_target_m = 5.3;
  sp = c.step(1'200'000, at(0, 0, -4.75), level(), d, &r);
  EXPECT_NEAR(sp.p_ned_m.z(), -4.75 - 0.1, 1e-12);
}

TEST(Controller, FloorStopsTheDescentAndNeverPushesDownPastIt) {
  // GIVEN a floor at z = −2 (h2 over ground at 0) and a target below it
  Controller c{ControllerOptions{}};
  c.start(0, at(0, 0, -2.05), 0);
  Demand d;
  d.vertical = Demand::Vertical::kZ;
  d.z_ned_m = -1.0;
  d.max_z_ned_m = -2.0;
  ControllerReport r;
  // THEN the setpoint stops at the floor
  Setpoint sp = c.step(100'000, at(0, 0, -2.05), level(), d, &r);
  EXPECT_NEAR(sp.p_ned_m.z(), -2.0, 1e-12);
  EXPECT_TRUE(r.floor_limited);
  sp = c.step(200'000, at(0, 0, -2.0), level(), d, &r);
  EXPECT_NEAR(sp.p_ned_m.z(), -2.0, 1e-12);
  // AND a setpoint already below the floor may climb but not go further down
  Controller below{ControllerOptions{}};
  below.start(0, at(0, 0, -1.5), 0);
  sp = below.step(100'000, at(0, 0, -1.5), level(), d, &r);
  EXPECT_NEAR(sp.p_ned_m.z(), -1.5, 1e-12);
  d.z_ned_m = -3.0;
  sp = below.step(200'000, at(0, 0, -1.5), level(), d, &r);
  EXPECT_NEAR(sp.p_ned_m.z(), -1.6, 1e-12);
}

TEST(Controller, ZeroOrBackwardsTimeChangesNothing) {
  Controller c{ControllerOptions{}};
  c.start(1'000'000, at(0, 0, -5), 0);
  EXPECT_EQ(c.step(1'000'000, at(0, 0, -5), level(), point_at(5, 5)).p_ned_m,
            Eigen::Vector3d(0, 0, -5));
  EXPECT_EQ(c.step(900'000, at(0, 0, -5), level(), point_at(5, 5)).p_ned_m,
            Eigen::Vector3d(0, 0, -5));
}

TEST(SearchPath, ExpandingSquareFromTheVehicle) {
  // GIVEN the vehicle 4 m east of the landing coordinates (10, 10), L = 2 m, 5 legs
  SearchOptions o;
  o.leg_length_m = 2;
  o.legs = 5;
  const SearchPath path(Eigen::Vector2d(10, 14), Eigen::Vector2d(10, 10), o);
  // THEN to the centre, then N 2, E 2, S 4, W 4, N 6
  const std::vector<Eigen::Vector2d> expected = {{10, 14}, {10, 10}, {12, 10}, {12, 12},
                                                 {8, 12},  {8, 8},   {14, 8}};
  ASSERT_EQ(path.waypoints().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(path.waypoints()[i], expected[i]) << i;
  }
  EXPECT_NEAR(path.length_m(), 4 + 2 + 2 + 4 + 4 + 6, 1e-12);
  // AND points along it by arc length, clamped at the ends
  EXPECT_EQ(path.point(-1), Eigen::Vector2d(10, 14));
  EXPECT_EQ(path.point(2), Eigen::Vector2d(10, 12));
  EXPECT_EQ(path.point(5), Eigen::Vector2d(11, 10));
  EXPECT_EQ(path.point(9), Eigen::Vector2d(11, 12));
  EXPECT_EQ(path.point(100), Eigen::Vector2d(14, 8));
}

}  // namespace
}  // namespace vtol
