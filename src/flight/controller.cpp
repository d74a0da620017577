#include "vtolpilot/flight/controller.hpp"

#include <algorithm>
#include <cmath>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, ControllerOptions& o) {
  s.number("gain_forward", o.gain_forward, Dimension::kRatio, 0, 1,
           "Proportional gain on the pad offset along the heading: desired = current + gain * "
           "offset");
  s.number("gain_right", o.gain_right, Dimension::kRatio, 0, 1,
           "Proportional gain on the pad offset across the heading (to the right)");
  s.number("gain_vertical", o.gain_vertical, Dimension::kRatio, 0, 1,
           "Proportional gain on the height error: desired z = current z + gain * (height - "
           "target height)");
  s.duration("feedforward", o.feedforward_us, 0, 5 * kUsPerSecond,
             "Velocity feed-forward: the desired position leads the pad's apparent velocity (the "
             "flight controller's position drift) by this time. Set it to the lag of the flight "
             "controller's position loop behind a moving setpoint (2*zeta/omega for a PD loop); "
             "0 (off) for one with integral action, which a lead would overshoot");
  s.duration("bias_lead", o.bias_lead_us, 0, 5 * kUsPerSecond,
             "The desired position leads the flight controller's velocity bias (its velocity "
             "minus optical flow's, <fc_bias>) by this time, so that a position loop holding a "
             "biased velocity stands on its setpoint: 1/K_p of its horizontal position loop "
             "(PX4 MPC_XY_P, ArduPilot PSC_POSXY_P). 0: off");
  s.number("max_bias_correction", o.max_bias_correction_m, Dimension::kLength, 0, 5,
           "Largest bias correction (bias_lead times the bias)");
  s.number("max_tilt", o.max_tilt_rad, Dimension::kAngle, 1 * M_PI / 180, 45 * M_PI / 180,
           "Tilt limit: desired positions never imply more (acceleration g*tan(max_tilt)), and "
           "correction stops while the measured tilt exceeds it");
  s.number("disturbance_reserve", o.disturbance_reserve_m_s2, Dimension::kRatio, 0, 10,
           "Acceleration (m/s^2) kept back from the tilt limit's g*tan(max_tilt) for the flight "
           "controller to reject gusts with: the setpoint trajectory accelerates at most "
           "g*tan(max_tilt) - disturbance_reserve. The drag of the worst air speed per kg: "
           "0.95 m/s^2 is a 3 m/s gust against a 2.5 kg quad flying at 1 m/s with the flight "
           "controller overshooting the trajectory's acceleration by 5 %");
  s.number("fc_bandwidth", o.fc_bandwidth_rad_s, Dimension::kRatio, 0.1, 20,
           "Natural frequency of the flight controller's position loop, rad/s (its acceleration "
           "per metre of position error is its square): bounds the horizontal correction to "
           "g*tan(max_tilt)/fc_bandwidth^2");
  s.number("max_step", o.max_step_m, Dimension::kLength, 0.001, 10,
           "Largest horizontal change of the desired position in one tick");
  s.number("max_speed", o.max_speed_m_s, Dimension::kSpeed, 0.01, 10,
           "Largest horizontal change of the desired position per second");
  s.number("max_vertical_step", o.max_vertical_step_m, Dimension::kLength, 0.001, 10,
           "Largest vertical change of the desired position in one tick");
  s.number("max_climb_rate", o.max_climb_rate_m_s, Dimension::kSpeed, 0.01, 10,
           "Largest upward change of the desired position per second");
  s.number("max_descent_rate", o.max_descent_rate_m_s, Dimension::kSpeed, 0.01, 10,
           "Largest downward change of the desired position per second");
  s.number("max_vertical_correction", o.max_vertical_correction_m, Dimension::kLength, 0.01, 10,
           "Largest distance of the desired position above or below the vehicle");
  s.require(o.max_accel_m_s2() >= 0.2 * kGravity_m_s2 * std::tan(o.max_tilt_rad),
            "disturbance_reserve must leave the trajectory at least a fifth of "
            "g*tan(max_tilt)");
  s.require(o.max_speed_m_s <= 2.0 * std::sqrt(o.max_step_m * o.max_accel_m_s2()),
            "max_speed must not exceed 2*sqrt(max_step*(g*tan(max_tilt) - disturbance_reserve)), "
            "or a long tick could force a harder stop than max_tilt allows");
}

void Controller::start(TimeUs t_us, const LocalPositionSample& now, double yaw_rad) {
  started_ = true;
  t_us_ = t_us;
  sp_ = now.p_ned_m;
  v_xy_ = now.v_ned_m_s.head<2>();
  const double speed = v_xy_.norm();
  if (speed > options_.max_speed_m_s) v_xy_ *= options_.max_speed_m_s / speed;
  a_xy_.setZero();
  v_z_ = 0.0;
  yaw_rad_ = yaw_rad;
}

Setpoint Controller::setpoint() const {
  Setpoint s;
  s.p_ned_m = sp_;
  s.v_ned_m_s << v_xy_, v_z_;
  s.a_ned_m_s2 << a_xy_, 0.0;
  s.yaw_rad = yaw_rad_;
  return s;
}

namespace {

Eigen::Vector2d clamp_norm(const Eigen::Vector2d& v, double max_norm, bool* limited) {
  const double n = v.norm();
  if (n <= max_norm) return v;
  if (limited) *limited = true;
  return v * (max_norm / n);
}

bool in_disc(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double r) {
  return (p - c).norm() <= r * (1 + 1e-12) + 1e-12;
}

Eigen::Vector2d project(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double r) {
  return c + clamp_norm(p - c, r, nullptr);
}

// The point nearest `target` in the intersection of the disc of radius r0 around the origin
// and the disc of radius r1 around c1. The intersection is convex, so the answer is the target
// itself, its projection onto one disc when that lies in the other, or one of the two points
// where the circles cross. Without an intersection (the configuration rule makes that
// impossible), the first disc wins: the speed and step bounds are hard.
Eigen::Vector2d nearest_in_discs(const Eigen::Vector2d& target, double r0,
                                 const Eigen::Vector2d& c1, double r1, bool* limited0,
                                 bool* limited1) {
  const Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  const bool in0 = in_disc(target, origin, r0), in1 = in_disc(target, c1, r1);
  if (in0 && in1) return target;
  if (!in0) *limited0 = true;
  if (!in1) *limited1 = true;
  const Eigen::Vector2d p0 = project(target, origin, r0);
  if (!in0 && in_disc(p0, c1, r1)) return p0;
  const Eigen::Vector2d p1 = project(target, c1, r1);
  if (!in1 && in_disc(p1, origin, r0)) return p1;
  const double d = c1.norm();
  // Apart (the speed cap dropped below the speed the setpoint has, a faster demand ending):
  // brake as hard as the acceleration bound allows, the tilt bound holding over the speed's.
  if (d > r0 + r1) return project(origin, c1, r1);
  if (d < 1e-15 || d < std::abs(r0 - r1)) return project(c1, origin, r0);
  // Where the circles cross: a along the centre line, ±h across it.
  const double a = (r0 * r0 - r1 * r1 + d * d) / (2 * d);
  const double h = std::sqrt(std::max(0.0, r0 * r0 - a * a));
  const Eigen::Vector2d u = c1 / d;
  const Eigen::Vector2d w(-u.y(), u.x());
  const Eigen::Vector2d x1 = a * u + h * w, x2 = a * u - h * w;
  *limited0 = *limited1 = true;
  return (x1 - target).norm() <= (x2 - target).norm() ? x1 : x2;
}

}  // namespace

Setpoint Controller::step(TimeUs t_us, const LocalPositionSample& now,
                          const std::optional<AttitudeSample>& attitude, const Demand& demand,
                          ControllerReport* report) {
  ControllerReport r;
  if (!started_) start(t_us, now, attitude ? attitude->yaw_rad : 0.0);
  const double dt_s = us_to_s(t_us - t_us_);
  const Eigen::Vector2d p_xy = now.p_ned_m.head<2>();

  if (demand.fc_velocity_bias_m_s && demand.correct_bias) {
    r.bias_correction_m = clamp_norm(us_to_s(options_.bias_lead_us) * *demand.fc_velocity_bias_m_s,
                                     options_.max_bias_correction_m, nullptr);
  }

  // The unbounded demand.
  Eigen::Vector2d d_xy = sp_.head<2>();
  switch (demand.horizontal) {
    case Demand::Horizontal::kFreeze:
      break;
    case Demand::Horizontal::kPoint:
      d_xy = demand.xy_ned_m + r.bias_correction_m;
      break;
    case Demand::Horizontal::kPad: {
      const double yaw = attitude ? attitude->yaw_rad : yaw_rad_;
      const double c = std::cos(yaw), s = std::sin(yaw);
      const Eigen::Vector2d offset = demand.xy_ned_m - p_xy;
      const double fwd = c * offset.x() + s * offset.y();
      const double right = -s * offset.x() + c * offset.y();
      const double kf = options_.gain_forward * fwd, kr = options_.gain_right * right;
      d_xy = p_xy + Eigen::Vector2d(c * kf - s * kr, s * kf + c * kr) +
             us_to_s(options_.feedforward_us) * demand.pad_velocity_ned_m_s + r.bias_correction_m;
      break;
    }
  }
  double d_z = sp_.z();
  switch (demand.vertical) {
    case Demand::Vertical::kFreeze:
      break;
    case Demand::Vertical::kHeight:
      d_z = now.p_ned_m.z() + options_.gain_vertical * (demand.height_m - demand.height_target_m);
      break;
    case Demand::Vertical::kZ:
      d_z = demand.z_ned_m;
      break;
  }

  // 1. Correction.
  if (demand.horizontal != Demand::Horizontal::kFreeze) {
    d_xy = p_xy + clamp_norm(d_xy - p_xy, options_.max_correction_m(), &r.correction_limited);
  }
  if (demand.vertical != Demand::Vertical::kFreeze) {
    d_z = now.p_ned_m.z() + std::clamp(d_z - now.p_ned_m.z(), -options_.max_vertical_correction_m,
                                       options_.max_vertical_correction_m);
  }
  // 2. Attitude.
  if (attitude) {
    r.tilt_rad = std::acos(
        std::clamp(std::cos(attitude->roll_rad) * std::cos(attitude->pitch_rad), -1.0, 1.0));
  }
  if (!attitude || r.tilt_rad > options_.max_tilt_rad) {
    r.attitude_hold = true;
    d_xy = sp_.head<2>();
    d_z = sp_.z();
  }
  r.correction_m = d_xy - p_xy;

  if (dt_s > 0) {
    // 3. Horizontal speed, step, braking and acceleration.
    const double a_max = options_.max_accel_m_s2();
    const Eigen::Vector2d to_go = d_xy - sp_.head<2>();
    const double distance = to_go.norm();
    // A demand's own speed stays within the bound that keeps the speed and acceleration discs
    // intersecting (the configuration's rule on max_speed).
    const double speed_cap =
        std::min({demand.max_speed_m_s.value_or(options_.max_speed_m_s),
                  2.0 * std::sqrt(options_.max_step_m * a_max), options_.max_step_m / dt_s});
    double speed = distance / dt_s;
    // The fastest speed from which decelerating by a_max·dt per tick stops within the distance:
    // n ticks of braking from n·a·dt cover a·dt²·n(n+1)/2.
    const double a_dt = a_max * dt_s;
    const double braking = a_dt * (std::sqrt(0.25 + 2.0 * distance / (a_dt * dt_s)) - 0.5);
    if (speed > speed_cap || speed > braking) r.speed_limited = true;
    speed = std::min({speed, speed_cap, braking});
    const Eigen::Vector2d v_want =
        distance > 0 ? Eigen::Vector2d(to_go * (speed / distance)) : Eigen::Vector2d::Zero();
    // The velocity nearest the wanted one within both the speed cap (around zero) and the
    // acceleration bound (around the last velocity).
    const Eigen::Vector2d v = nearest_in_discs(v_want, speed_cap, v_xy_, a_max * dt_s,
                                               &r.speed_limited, &r.accel_limited);
    a_xy_ = (v - v_xy_) / dt_s;
    r.implied_accel_m_s2 = a_xy_.norm();
    sp_.head<2>() += v * dt_s;
    v_xy_ = v;

    // Vertical: per tick and per second, up (−z) and down (+z) separately.
    const double up_cap =
        std::min(options_.max_vertical_step_m, options_.max_climb_rate_m_s * dt_s);
    const double down_cap =
        std::min(options_.max_vertical_step_m, options_.max_descent_rate_m_s * dt_s);
    const double dz = d_z - sp_.z();
    const double dz_bounded = std::clamp(dz, -up_cap, down_cap);
    if (dz_bounded != dz) r.vertical_limited = true;
    double z = sp_.z() + dz_bounded;
    // 4. Floor.
    if (demand.max_z_ned_m && z > *demand.max_z_ned_m) {
      const double floor_z = std::max(sp_.z(), *demand.max_z_ned_m);
      if (z > floor_z) {
        z = floor_z;
        r.floor_limited = true;
      }
    }
    v_z_ = (z - sp_.z()) / dt_s;
    sp_.z() = z;
    t_us_ = t_us;
  }
  if (report) *report = r;
  return setpoint();
}

Setpoint Controller::brake(TimeUs t_us, ControllerReport* report) {
  const LocalPositionSample at_setpoint{sp_, Eigen::Vector3d::Zero()};
  return step(t_us, at_setpoint, AttitudeSample{}, Demand{}, report);
}

}  // namespace vtol
