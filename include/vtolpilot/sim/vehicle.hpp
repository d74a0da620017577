// Rigid-body quadrotor for the software-in-the-loop simulator: Newton–Euler dynamics in world
// NED with the body in FRD, four first-order rotors, drag against the air and a ground contact
// at the ground's z under it (given each step by the world: 0 for flat ground; the vehicle
// stands level on it, its body origin contact_height above). Pure: commands, wind, ground and
// dt in, state out.
//
// Rotor layout (PX4 quad-X order), positions in body FRD at a = arm/√2:
//   1 front-right (+a, +a) CCW    3 front-left (+a, −a) CW
//   2 rear-left   (−a, −a) CCW    4 rear-right (−a, +a) CW
// Each rotor pushes along body −z. A CCW rotor (seen from above) twists the body clockwise seen
// from above, i.e. +yaw about FRD z, by yaw_torque_per_thrust · thrust.
//
// Integration: semi-implicit Euler (velocities first, then positions with the new velocities;
// the attitude through the exact rotation of ω·dt), stable at dt = 1–2 ms.
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/physics.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

struct AirframeOptions {
  double mass_kg = 2.5;         // take-off mass
  double arm_length_m = 0.405;  // motor to centre (81 cm X frame, motor to motor diagonal)
  double max_thrust_n = 1.3 * kGravity_m_s2;  // per rotor (1.3 kgf)
  TimeUs motor_time_constant_us = 40'000;     // first-order thrust response
  // Inertia of a 2.5 kg, 81 cm quad: four 0.15 kg motor+prop+ESC masses at 0.405 m give
  // Izz ≈ 0.098 and Ixx = Iyy ≈ 0.049 kg m²; the 1.9 kg centre (battery, frame, electronics,
  // ~0.2 m across) adds ≈ 0.01 about each axis.
  double inertia_xx_kg_m2 = 0.06;
  double inertia_yy_kg_m2 = 0.06;
  double inertia_zz_kg_m2 = 0.11;
  double yaw_torque_per_thrust_m = 0.016;  // rotor drag torque / thrust (15–16" props)
  // Translational drag against the air velocity va = v − wind: F = −(lin + quad·|va|)·va.
  double drag_linear_n_per_m_s = 0.25;
  double drag_quadratic_n_per_m2_s2 = 0.08;
  double rotational_damping_nm_per_rad_s = 0.02;  // τ = −c·ω
  double contact_height_m = 0.30;  // body origin above the ground when standing on the legs
};
void describe(config::Schema& s, AirframeOptions& o);

struct VehicleState {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ned_m_s = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ned_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body_rad_s = Eigen::Vector3d::Zero();
  std::array<double, 4> rotor_thrust_n = {0.0, 0.0, 0.0, 0.0};
  bool on_ground = false;

  Eigen::Matrix3d R_ned_body() const { return q_ned_body.toRotationMatrix(); }
  // ZYX (yaw, pitch, roll) Euler angles of q_ned_body.
  double roll_rad() const;
  double pitch_rad() const;
  double yaw_rad() const;
  double total_thrust_n() const;
};

// Level, still, at p_ned_m with the rotors at the thrust that balances the weight (or standing
// on the ground with rotors off when p_ned_m is at or below the contact height above the ground
// at ground_z_ned_m).
VehicleState hover_state(const AirframeOptions& airframe, const Eigen::Vector3d& p_ned_m,
                         double yaw_rad = 0.0, double ground_z_ned_m = 0.0);
// Standing on its legs at (north, east) on the ground at ground_z_ned_m, rotors off.
VehicleState resting_state(const AirframeOptions& airframe, const Eigen::Vector2d& ne_m,
                           double yaw_rad = 0.0, double ground_z_ned_m = 0.0);
// Yaw quaternion (rotation about NED down) for a heading.
Eigen::Quaterniond yaw_quaternion(double yaw_rad);

// Rotor positions in body FRD and spin (+1 CCW: +yaw torque, −1 CW), in the order above.
std::array<Eigen::Vector3d, 4> rotor_positions_body_m(const AirframeOptions& airframe);
constexpr std::array<double, 4> kRotorSpin = {+1.0, +1.0, -1.0, -1.0};

// Collective thrust and body torque to motor commands (0..1 of max thrust). On saturation roll
// and pitch are kept first (scaled down only when their spread alone exceeds the motor range),
// then the collective (shifted as little as possible to fit), and yaw gets the headroom left.
std::array<double, 4> mix(const AirframeOptions& airframe, double thrust_n,
                          const Eigen::Vector3d& torque_body_nm);
// Collective thrust and torque produced by four rotor thrusts (the inverse of mix).
void rotor_wrench(const AirframeOptions& airframe, const std::array<double, 4>& thrust_n,
                  double& total_n, Eigen::Vector3d& torque_body_nm);

class Vehicle {
 public:
  Vehicle(const AirframeOptions& options, const VehicleState& initial);

  // Advances dt_s with motor commands 0..1 (clamped), the wind at the vehicle and the ground's
  // z (NED) under it.
  void step(double dt_s, const std::array<double, 4>& motor_command_01,
            const Eigen::Vector3d& wind_ned_m_s, double ground_z_ned_m = 0.0);

  const VehicleState& state() const { return state_; }
  const AirframeOptions& options() const { return options_; }
  // Downward speed at the last air-to-ground contact (0 before any), for the impact check.
  double last_touchdown_speed_m_s() const { return last_touchdown_speed_m_s_; }
  int touchdowns() const { return touchdowns_; }

 private:
  AirframeOptions options_;
  VehicleState state_;
  Eigen::Matrix3d inertia_;
  Eigen::Matrix3d inertia_inv_;
  double last_touchdown_speed_m_s_ = 0.0;
  int touchdowns_ = 0;
};

}  // namespace vtol
