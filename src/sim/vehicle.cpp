#include "vtolpilot/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, AirframeOptions& o) {
  s.number("mass", o.mass_kg, Dimension::kRatio, 0.1, 100, "Take-off mass (kg)");
  s.number("arm_length", o.arm_length_m, Dimension::kLength, 0.05, 5,
           "Motor to centre distance of the X frame");
  s.number("max_thrust", o.max_thrust_n, Dimension::kRatio, 0.1, 1000,
           "Maximum thrust of one rotor (N)");
  s.duration("motor_time_constant", o.motor_time_constant_us, 1'000, kUsPerSecond,
             "First-order time constant of a rotor's thrust response");
  s.number("inertia_xx", o.inertia_xx_kg_m2, Dimension::kRatio, 1e-4, 100,
           "Moment of inertia about body x (kg m²)");
  s.number("inertia_yy", o.inertia_yy_kg_m2, Dimension::kRatio, 1e-4, 100,
           "Moment of inertia about body y (kg m²)");
  s.number("inertia_zz", o.inertia_zz_kg_m2, Dimension::kRatio, 1e-4, 100,
           "Moment of inertia about body z (kg m²)");
  s.number("yaw_torque_per_thrust", o.yaw_torque_per_thrust_m, Dimension::kLength, 0, 1,
           "Rotor drag torque per newton of thrust");
  s.number("drag_linear", o.drag_linear_n_per_m_s, Dimension::kRatio, 0, 100,
           "Linear translational drag against the air velocity (N per m/s)");
  s.number("drag_quadratic", o.drag_quadratic_n_per_m2_s2, Dimension::kRatio, 0, 100,
           "Quadratic translational drag against the air velocity (N per (m/s)²)");
  s.number("rotational_damping", o.rotational_damping_nm_per_rad_s, Dimension::kRatio, 0, 10,
           "Aerodynamic damping torque per body rate (N m per rad/s)");
  s.number("contact_height", o.contact_height_m, Dimension::kLength, 0, 5,
           "Height of the body origin above the ground when standing on the legs");
}

double VehicleState::roll_rad() const {
  const auto& q = q_ned_body;
  return std::atan2(2.0 * (q.w() * q.x() + q.y() * q.z()),
                    1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y()));
}

double VehicleState::pitch_rad() const {
  const auto& q = q_ned_body;
  return std::asin(std::clamp(2.0 * (q.w() * q.y() - q.z() * q.x()), -1.0, 1.0));
}

double VehicleState::yaw_rad() const {
  const auto& q = q_ned_body;
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

double VehicleState::total_thrust_n() const {
  return rotor_thrust_n[0] + rotor_thrust_n[1] + rotor_thrust_n[2] + rotor_thrust_n[3];
}

Eigen::Quaterniond yaw_quaternion(double yaw_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
}

VehicleState hover_state(const AirframeOptions& airframe, const Eigen::Vector3d& p_ned_m,
                         double yaw_rad, double ground_z_ned_m) {
  if (p_ned_m.z() >= ground_z_ned_m - airframe.contact_height_m) {
    return resting_state(airframe, p_ned_m.head<2>(), yaw_rad, ground_z_ned_m);
  }
  VehicleState s;
  s.p_ned_m = p_ned_m;
  s.q_ned_body = yaw_quaternion(yaw_rad);
  s.rotor_thrust_n.fill(airframe.mass_kg * kGravity_m_s2 / 4.0);
  return s;
}

VehicleState resting_state(const AirframeOptions& airframe, const Eigen::Vector2d& ne_m,
                           double yaw_rad, double ground_z_ned_m) {
  VehicleState s;
  s.p_ned_m = Eigen::Vector3d(ne_m.x(), ne_m.y(), ground_z_ned_m - airframe.contact_height_m);
  s.q_ned_body = yaw_quaternion(yaw_rad);
  s.on_ground = true;
  return s;
}

std::array<Eigen::Vector3d, 4> rotor_positions_body_m(const AirframeOptions& airframe) {
  const double a = airframe.arm_length_m / std::sqrt(2.0);
  return {Eigen::Vector3d(a, a, 0), Eigen::Vector3d(-a, -a, 0), Eigen::Vector3d(a, -a, 0),
          Eigen::Vector3d(-a, a, 0)};
}

void rotor_wrench(const AirframeOptions& airframe, const std::array<double, 4>& thrust_n,
                  double& total_n, Eigen::Vector3d& torque_body_nm) {
  const auto r = rotor_positions_body_m(airframe);
  total_n = 0.0;
  torque_body_nm.setZero();
  for (int i = 0; i < 4; ++i) {
    total_n += thrust_n[i];
    torque_body_nm += r[i].cross(Eigen::Vector3d(0, 0, -thrust_n[i]));
    torque_body_nm.z() += kRotorSpin[i] * airframe.yaw_torque_per_thrust_m * thrust_n[i];
  }
}

std::array<double, 4> mix(const AirframeOptions& airframe, double thrust_n,
                          const Eigen::Vector3d& torque_body_nm) {
  const auto r = rotor_positions_body_m(airframe);
  const double a = airframe.arm_length_m / std::sqrt(2.0);
  const double t_max = airframe.max_thrust_n;
  const double k = std::max(airframe.yaw_torque_per_thrust_m, 1e-9);
  // Roll τx = Σ −y·T and pitch τy = Σ x·T with |x| = |y| = a invert to ∓τ/(4a) per rotor.
  std::array<double, 4> rp{}, yaw{};
  for (int i = 0; i < 4; ++i) {
    rp[i] = (-std::copysign(1.0, r[i].y()) * torque_body_nm.x() +
             std::copysign(1.0, r[i].x()) * torque_body_nm.y()) /
            (4.0 * a);
    yaw[i] = kRotorSpin[i] * torque_body_nm.z() / (4.0 * k);
  }
  const auto [rp_min, rp_max] = std::minmax_element(rp.begin(), rp.end());
  const double spread = *rp_max - *rp_min;
  if (spread > t_max) {
    const double scale = t_max / spread;
    for (double& v : rp) v *= scale;
  }
  const double lo = -*std::min_element(rp.begin(), rp.end());
  const double hi = t_max - *std::max_element(rp.begin(), rp.end());
  const double collective = std::clamp(std::max(thrust_n, 0.0) / 4.0, lo, hi);
  // Largest share of the yaw request that keeps every rotor inside [0, t_max].
  double yaw_share = 1.0;
  for (int i = 0; i < 4; ++i) {
    const double base = collective + rp[i];
    if (yaw[i] > 1e-12) yaw_share = std::min(yaw_share, (t_max - base) / yaw[i]);
    if (yaw[i] < -1e-12) yaw_share = std::min(yaw_share, base / -yaw[i]);
  }
  yaw_share = std::max(yaw_share, 0.0);
  std::array<double, 4> command{};
  for (int i = 0; i < 4; ++i) {
    command[i] = std::clamp((collective + rp[i] + yaw_share * yaw[i]) / t_max, 0.0, 1.0);
  }
  return command;
}

Vehicle::Vehicle(const AirframeOptions& options, const VehicleState& initial)
    : options_(options), state_(initial) {
  inertia_ =
      Eigen::Vector3d(options.inertia_xx_kg_m2, options.inertia_yy_kg_m2, options.inertia_zz_kg_m2)
          .asDiagonal();
  inertia_inv_ = inertia_.inverse();
  state_.q_ned_body.normalize();
}

void Vehicle::step(double dt_s, const std::array<double, 4>& motor_command_01,
                   const Eigen::Vector3d& wind_ned_m_s, double ground_z_ned_m) {
  if (dt_s <= 0.0) return;
  VehicleState& s = state_;
  const double m = options_.mass_kg;
  // Exact first-order response over dt, so any step size is stable.
  const double tau_s = std::max(us_to_s(options_.motor_time_constant_us), 1e-6);
  const double blend = 1.0 - std::exp(-dt_s / tau_s);
  for (int i = 0; i < 4; ++i) {
    const double target = std::clamp(motor_command_01[i], 0.0, 1.0) * options_.max_thrust_n;
    s.rotor_thrust_n[i] += (target - s.rotor_thrust_n[i]) * blend;
  }
  double thrust_n = 0.0;
  Eigen::Vector3d torque_nm;
  rotor_wrench(options_, s.rotor_thrust_n, thrust_n, torque_nm);
  torque_nm -= options_.rotational_damping_nm_per_rad_s * s.omega_body_rad_s;

  const Eigen::Matrix3d R = s.R_ned_body();
  const Eigen::Vector3d v_air = s.v_ned_m_s - wind_ned_m_s;
  const Eigen::Vector3d drag_n =
      -(options_.drag_linear_n_per_m_s + options_.drag_quadratic_n_per_m2_s2 * v_air.norm()) *
      v_air;
  const Eigen::Vector3d force_n =
      R * Eigen::Vector3d(0, 0, -thrust_n) + drag_n + Eigen::Vector3d(0, 0, m * kGravity_m_s2);

  const double ground_z = ground_z_ned_m - options_.contact_height_m;
  const bool touching = s.p_ned_m.z() >= ground_z - 1e-9;
  // Resting: the legs carry whatever the rotors do not lift; friction holds it in place.
  if (touching && force_n.z() >= 0.0) {
    s.p_ned_m.z() = ground_z;
    s.v_ned_m_s.setZero();
    s.omega_body_rad_s.setZero();
    s.q_ned_body = yaw_quaternion(s.yaw_rad());
    s.on_ground = true;
    return;
  }

  const Eigen::Vector3d& w = s.omega_body_rad_s;
  s.v_ned_m_s += force_n / m * dt_s;
  s.omega_body_rad_s += inertia_inv_ * (torque_nm - w.cross(inertia_ * w)) * dt_s;
  s.p_ned_m += s.v_ned_m_s * dt_s;
  const Eigen::Vector3d rotation = s.omega_body_rad_s * dt_s;
  const double angle = rotation.norm();
  if (angle > 1e-12) {
    s.q_ned_body = s.q_ned_body * Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle));
    s.q_ned_body.normalize();
  }
  s.on_ground = false;

  if (s.p_ned_m.z() > ground_z) {
    // Touchdown: no penetration and no bounce; the next step decides whether it rests.
    last_touchdown_speed_m_s_ = std::max(s.v_ned_m_s.z(), 0.0);
    ++touchdowns_;
    s.p_ned_m.z() = ground_z;
    s.v_ned_m_s.z() = std::min(s.v_ned_m_s.z(), 0.0);
    s.on_ground = true;
  }
}

}  // namespace vtol
