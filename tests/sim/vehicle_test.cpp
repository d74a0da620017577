// The quadrotor model: hover balance, free fall, ground contact, drag against the air and the
// mixer's signs and saturation priorities.
#include <gtest/gtest.h>

#include <cmath>

#include "vtolpilot/sim/vehicle.hpp"

namespace vtol {
namespace {

constexpr double kDt = 0.002;

std::array<double, 4> all(double command) {
  return {command, command, command, command};
}

AirframeOptions no_drag() {
  AirframeOptions o;
  o.drag_linear_n_per_m_s = 0.0;
  o.drag_quadratic_n_per_m2_s2 = 0.0;
  return o;
}

TEST(Vehicle, HoversInPlaceAtTheThrustThatBalancesTheWeight) {
  // GIVEN a level vehicle at 10 m and the command whose four thrusts equal the weight
  const AirframeOptions o;
  const double hover_command = o.mass_kg * kGravity_m_s2 / (4.0 * o.max_thrust_n);
  Vehicle v(o, hover_state(o, Eigen::Vector3d(1, 2, -10), 0.3));
  // WHEN it flies 5 s in still air
  for (int i = 0; i < 2500; ++i) v.step(kDt, all(hover_command), Eigen::Vector3d::Zero());
  // THEN it has not moved, tilted or turned
  EXPECT_LT((v.state().p_ned_m - Eigen::Vector3d(1, 2, -10)).norm(), 1e-6);
  EXPECT_LT(v.state().v_ned_m_s.norm(), 1e-6);
  EXPECT_NEAR(v.state().yaw_rad(), 0.3, 1e-9);
  EXPECT_NEAR(v.state().roll_rad(), 0.0, 1e-9);
  EXPECT_FALSE(v.state().on_ground);
  // AND a 10 % higher command climbs with (T − mg)/m
  Vehicle up(o, hover_state(o, Eigen::Vector3d(0, 0, -10)));
  for (int i = 0; i < 500; ++i) up.step(kDt, all(1.1 * hover_command), Eigen::Vector3d::Zero());
  EXPECT_LT(up.state().v_ned_m_s.z(), -0.5);
}

TEST(Vehicle, FallsFreelyWithMotorsOff) {
  // GIVEN a vehicle at 50 m with rotors spun down and no drag
  const AirframeOptions o = no_drag();
  VehicleState s = hover_state(o, Eigen::Vector3d(0, 0, -50));
  s.rotor_thrust_n.fill(0.0);
  Vehicle v(o, s);
  // WHEN it falls for 2 s
  for (int i = 0; i < 1000; ++i) v.step(kDt, all(0.0), Eigen::Vector3d::Zero());
  // THEN v = g t and the drop is g t²/2 (semi-implicit Euler: within g·t·dt)
  EXPECT_NEAR(v.state().v_ned_m_s.z(), 2.0 * kGravity_m_s2, 1e-6);
  EXPECT_NEAR(v.state().p_ned_m.z(), -50.0 + 0.5 * kGravity_m_s2 * 4.0, 2.0 * kGravity_m_s2 * kDt);
}

TEST(Vehicle, LandsOnTheGroundAndRestsWithoutBouncingOrSliding) {
  // GIVEN a vehicle dropped with motors off from 2 m (origin 1.7 m above its standing height)
  const AirframeOptions o = no_drag();
  VehicleState s = hover_state(o, Eigen::Vector3d(0, 0, -2.0));
  s.rotor_thrust_n.fill(0.0);
  s.v_ned_m_s = Eigen::Vector3d(0.5, 0, 0);
  Vehicle v(o, s);
  // WHEN it falls and then sits 2 s in a 10 m/s wind with the rotors at 40 % of the weight
  double lowest_z = -10;
  bool left_ground_after_contact = false;
  bool touched = false;
  for (int i = 0; i < 2000; ++i) {
    const bool resting = v.state().on_ground;
    const double command = resting ? 0.4 * o.mass_kg * kGravity_m_s2 / (4 * o.max_thrust_n) : 0;
    v.step(kDt, all(command), resting ? Eigen::Vector3d(10, 0, 0) : Eigen::Vector3d::Zero());
    lowest_z = std::max(lowest_z, v.state().p_ned_m.z());
    if (touched && !v.state().on_ground) left_ground_after_contact = true;
    touched = touched || v.state().on_ground;
  }
  // THEN it never went below the contact height, hit at √(2 g h), and stays put and level
  EXPECT_LE(lowest_z, -o.contact_height_m + 1e-12);
  EXPECT_NEAR(v.state().p_ned_m.z(), -o.contact_height_m, 1e-12);
  EXPECT_TRUE(v.state().on_ground);
  EXPECT_FALSE(left_ground_after_contact);
  EXPECT_EQ(v.touchdowns(), 1);
  EXPECT_NEAR(v.last_touchdown_speed_m_s(), std::sqrt(2 * kGravity_m_s2 * 1.7), 0.03);
  EXPECT_LT(v.state().v_ned_m_s.norm(), 1e-12);
  const Eigen::Vector3d resting_at = v.state().p_ned_m;
  for (int i = 0; i < 500; ++i) v.step(kDt, all(0.2), Eigen::Vector3d(10, 0, 0));
  EXPECT_EQ(v.state().p_ned_m, resting_at);
  // AND full thrust lifts it off again
  for (int i = 0; i < 200; ++i) v.step(kDt, all(1.0), Eigen::Vector3d::Zero());
  EXPECT_FALSE(v.state().on_ground);
  EXPECT_LT(v.state().p_ned_m.z(), -o.contact_height_m - 0.1);
}

TEST(Vehicle, FallsAtTheDragLawsTerminalVelocityAndDriftsWithTheWind) {
  // GIVEN a vehicle falling with motors off in a steady 3 m/s north, −2 m/s east wind
  const AirframeOptions o;
  VehicleState s = hover_state(o, Eigen::Vector3d(0, 0, -2000));
  s.rotor_thrust_n.fill(0.0);
  Vehicle v(o, s);
  const Eigen::Vector3d wind(3, -2, 0);
  // WHEN it has fallen 20 s
  for (int i = 0; i < 10000; ++i) v.step(kDt, all(0.0), wind);
  // THEN it moves with the air horizontally and falls at the speed where drag = weight:
  // quad·v² + lin·v = m g
  const double a = o.drag_quadratic_n_per_m2_s2, b = o.drag_linear_n_per_m_s;
  const double terminal = (-b + std::sqrt(b * b + 4 * a * o.mass_kg * kGravity_m_s2)) / (2 * a);
  EXPECT_NEAR(v.state().v_ned_m_s.x(), 3.0, 1e-3);
  EXPECT_NEAR(v.state().v_ned_m_s.y(), -2.0, 1e-3);
  EXPECT_NEAR(v.state().v_ned_m_s.z(), terminal, 1e-3);
}

TEST(Vehicle, RollTorqueGivesTheInertiasAngularAcceleration) {
  // GIVEN a hovering vehicle whose left rotors (3 front-left, 2 rear-left) push 1 N more
  const AirframeOptions o = no_drag();
  Vehicle v(o, hover_state(o, Eigen::Vector3d(0, 0, -20)));
  const double hover = o.mass_kg * kGravity_m_s2 / 4.0;
  std::array<double, 4> cmd = all(hover / o.max_thrust_n);
  cmd[1] += 1.0 / o.max_thrust_n;
  cmd[2] += 1.0 / o.max_thrust_n;
  // WHEN the rotors have settled (10 time constants) and 20 ms more pass
  const int settle = static_cast<int>(10 * us_to_s(o.motor_time_constant_us) / kDt);
  for (int i = 0; i < settle; ++i) v.step(kDt, cmd, Eigen::Vector3d::Zero());
  const double w0 = v.state().omega_body_rad_s.x();
  for (int i = 0; i < 10; ++i) v.step(kDt, cmd, Eigen::Vector3d::Zero());
  // THEN it rolls right (+x) at (2·1 N·a − damping·ω) / Ixx
  const double a = o.arm_length_m / std::sqrt(2.0);
  const double w_mid = 0.5 * (w0 + v.state().omega_body_rad_s.x());
  const double expected =
      (2.0 * a - o.rotational_damping_nm_per_rad_s * w_mid) / o.inertia_xx_kg_m2;
  EXPECT_GT(w0, 1.0);
  EXPECT_NEAR((v.state().omega_body_rad_s.x() - w0) / 0.02, expected, 0.01 * expected);
  EXPECT_NEAR(v.state().omega_body_rad_s.y(), 0.0, 1e-9);
  EXPECT_GT(v.state().roll_rad(), 0.0);
}

TEST(Mixer, ProducesTheAskedThrustAndTorqueOnEachAxis) {
  // GIVEN the default airframe at hover thrust
  const AirframeOptions o;
  const double hover_n = o.mass_kg * kGravity_m_s2;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      // WHEN a moderate torque about one axis is mixed
      Eigen::Vector3d torque = Eigen::Vector3d::Zero();
      torque[axis] = sign * (axis == 2 ? 0.3 : 1.0);
      const auto cmd = mix(o, hover_n, torque);
      std::array<double, 4> thrust{};
      for (int i = 0; i < 4; ++i) thrust[i] = cmd[i] * o.max_thrust_n;
      double total = 0;
      Eigen::Vector3d produced;
      rotor_wrench(o, thrust, total, produced);
      // THEN the rotors give that torque and the collective
      EXPECT_NEAR(total, hover_n, 1e-9) << "axis " << axis;
      EXPECT_LT((produced - torque).norm(), 1e-9) << "axis " << axis << " sign " << sign;
    }
  }
}

TEST(Mixer, SaturatesYawFirstAndKeepsRollPitchAndThrust) {
  // GIVEN a hover collective with a roll torque and an impossible yaw torque
  const AirframeOptions o;
  const double hover_n = o.mass_kg * kGravity_m_s2;
  const Eigen::Vector3d asked(1.5, -0.5, 5.0);
  // WHEN mixed
  const auto cmd = mix(o, hover_n, asked);
  std::array<double, 4> thrust{};
  for (int i = 0; i < 4; ++i) {
    EXPECT_GE(cmd[i], 0.0);
    EXPECT_LE(cmd[i], 1.0);
    thrust[i] = cmd[i] * o.max_thrust_n;
  }
  double total = 0;
  Eigen::Vector3d produced;
  rotor_wrench(o, thrust, total, produced);
  // THEN roll, pitch and thrust are exact and yaw is reduced but keeps its sign
  EXPECT_NEAR(total, hover_n, 1e-9);
  EXPECT_NEAR(produced.x(), asked.x(), 1e-9);
  EXPECT_NEAR(produced.y(), asked.y(), 1e-9);
  EXPECT_GT(produced.z(), 0.0);
  EXPECT_LT(produced.z(), asked.z());

  // AND a roll request beyond the motor range is scaled, keeping its sign, with no yaw added
  const auto big = mix(o, hover_n, Eigen::Vector3d(-50.0, 0.0, 0.0));
  for (int i = 0; i < 4; ++i) thrust[i] = big[i] * o.max_thrust_n;
  rotor_wrench(o, thrust, total, produced);
  EXPECT_LT(produced.x(), -0.5 * o.arm_length_m / std::sqrt(2.0) * 4 * o.max_thrust_n * 0.9);
  EXPECT_NEAR(produced.z(), 0.0, 1e-9);
  // AND a collective above the maximum is cut to it
  const auto full = mix(o, 10 * hover_n, Eigen::Vector3d::Zero());
  for (double c : full) EXPECT_DOUBLE_EQ(c, 1.0);
}

}  // namespace
}  // namespace vtol
