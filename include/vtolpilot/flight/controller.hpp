// The source design's proportional controller with its bounds: the desired position sent to the
// flight controller's position controller. Pure: the vehicle's state and what the flight logic
// wants in, one bounded setpoint out.
//
// Law, per tick (local NED; horizontal gains in the heading frame forward/right, yaw ψ):
//   pad      d_xy = p_xy + R(ψ)·diag(k_fwd, k_right)·R(ψ)ᵀ·(pad_xy − p_xy) + T_ff·v_pad + T_b·b
//   point    d_xy = the point (search pattern, return point, hold point) + T_b·b
//            b: the FC's velocity bias (fc_bias.hpp), |T_b·b| ≤ max_bias_correction; not added
//            to a point that is the vehicle's own position (standing on the ground). A loop
//            holding its biased velocity at K_p·(setpoint − position) stands b/K_p off: T_b = 1/K_p
//            puts it on the setpoint.
//   height   d_z  = p_z + k_z·(h − h_target)          (NED z is down, h up)
//   z        d_z  = the given z
// Bounds, in this order:
//   a_max = g·tan(θ_max) − a_reserve: the tilt that accelerates a hovering multicopter
//   horizontally by a = g·tan θ, less what the FC needs to reject gusts (the drag of the worst
//   air speed, disturbance_reserve): the FC tracking the trajectory, fed forward or not, then
//   tilts at most atan((a_max + a_reserve)/g) = θ_max.
//   1. correction: |d_xy − p_xy| ≤ g·tan(θ_max)/ω², |d_z − p_z| ≤ max_vertical_correction.
//      A position controller of natural frequency ω asked, from rest, to move by e accelerates
//      at ω²·e; bounding e bounds that acceleration by the tilt's. The setpoint moves towards
//      d only along bound 3's trajectory, so this bounds how far the desired position runs
//      ahead (a position-only FC cruising at v lags v/K_p), not the acceleration asked for.
//   2. attitude: while the measured tilt (angle of body z from the vertical) exceeds θ_max, or
//      the attitude is unknown, d = the previous setpoint: stop correcting and hold.
//   3. the emitted setpoint's horizontal velocity v = Δsp/dt towards d is bounded by
//      max_speed (per second), max_step/dt (per tick), the speed from which braking stops at d
//      (≈ √(2·a_max·|d − sp|); exactly, n ticks of braking by a_max·dt cover a_max·dt²·n(n+1)/2),
//      and changes by at most a_max·dt per tick: the setpoint trajectory itself never needs
//      more than a_max to follow. The velocity taken is the one
//      nearest the wanted one inside both the speed disc and the acceleration disc;
//      max_speed ≤ 2√(max_step·a_max) makes them intersect for any dt (a long tick shrinks the
//      speed disc to max_step/dt), and the configuration requires it.
//      Vertically: Δz ≤ max_vertical_step per tick, climb and descent rates per second.
//   4. floor: with max_z_ned set (never below h2 without a valid height), the setpoint's z does
//      not move down past it (it never moves down at all when it already is past it).
#pragma once

#include <cmath>
#include <optional>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/physics.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/state/history.hpp"

namespace vtol {

struct ControllerOptions {
  double gain_forward = 0.8;   // k_fwd: fraction of the pad offset corrected per tick, forward
  double gain_right = 0.8;     // k_right: the same, to the right
  double gain_vertical = 1.0;  // k_z: height error
  // T_ff: lead on the pad's apparent velocity. The lag of the flight controller's position loop
  // behind a moving setpoint: 2ζ/ω for a PD loop; 0 for one with integral action or velocity
  // feed-forward of its own (PX4, ArduPilot), where a lead would overshoot.
  TimeUs feedforward_us = 0;
  double max_tilt_rad = 10.0 * M_PI / 180.0;
  double fc_bandwidth_rad_s = 1.0;  // ω: natural frequency of the FC's position loop
  double max_step_m = 0.35;         // horizontal setpoint change per tick
  double max_speed_m_s = 1.0;       // ... per second
  double max_vertical_step_m = 0.15;
  double max_climb_rate_m_s = 1.0;
  double max_descent_rate_m_s = 1.0;
  double max_vertical_correction_m = 1.0;
  // T_b: 1/K_p of the FC's horizontal position loop (PX4 MPC_XY_P 0.95, ArduPilot PSC_POSXY_P
  // 1.0); 0: no bias correction.
  TimeUs bias_lead_us = 0;
  double max_bias_correction_m = 0.75;

  // Kept back from the tilt's acceleration for the FC to reject disturbances with: the drag of
  // a 3 m/s gust against the vehicle at 1 m/s on the simulator's 2.5 kg airframe,
  // (0.25 + 0.08·4 m/s)·4 m/s / 2.5 kg = 0.91 m/s², with the FC's 5 % overshoot of the
  // trajectory's acceleration (PX4-like gains): r = (0.05·g·tan 10° + 0.91)/1.05 = 0.95 m/s²,
  // so that 1.05·(g·tan θ − r) + 0.91 = g·tan θ (the README's derivation).
  double disturbance_reserve_m_s2 = 0.95;

  // The trajectory's acceleration bound: what the tilt limit gives, less the reserve.
  double max_accel_m_s2() const {
    return kGravity_m_s2 * std::tan(max_tilt_rad) - disturbance_reserve_m_s2;
  }
  // Bound 1, on the whole tilt: it is the lag a moving setpoint may have ahead of the vehicle
  // (v/K_p cruising), whose acceleration bound 3 already shapes.
  double max_correction_m() const {
    return kGravity_m_s2 * std::tan(max_tilt_rad) / (fc_bandwidth_rad_s * fc_bandwidth_rad_s);
  }
};
void describe(config::Schema& s, ControllerOptions& o);

struct Demand {
  enum class Horizontal { kFreeze, kPoint, kPad };
  enum class Vertical { kFreeze, kHeight, kZ };
  Horizontal horizontal = Horizontal::kFreeze;
  Eigen::Vector2d xy_ned_m = Eigen::Vector2d::Zero();              // the point, or the pad
  Eigen::Vector2d pad_velocity_ned_m_s = Eigen::Vector2d::Zero();  // kPad feed-forward
  Vertical vertical = Vertical::kFreeze;
  double height_target_m = 0.0;       // kHeight
  double height_m = 0.0;              // kHeight: the current height above the ground
  double z_ned_m = 0.0;               // kZ
  std::optional<double> max_z_ned_m;  // floor (bound 4)
  std::optional<Eigen::Vector2d> fc_velocity_bias_m_s;  // b, north/east, when known
  bool correct_bias = true;  // false: the point is the vehicle itself (standing)
  // Bound 3's max_speed for this demand instead of the option's (a terrain-following leg's
  // speed); max_step/dt still applies.
  std::optional<double> max_speed_m_s;
};

// The desired position with its rates, for a flight controller that feeds them forward: the
// horizontal velocity and acceleration of bound 3's trajectory (|a| ≤ g·tan θ_max), the vertical
// rate of the z steps (their acceleration is not shaped: a_z = 0).
struct Setpoint {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ned_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ned_m_s2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

struct ControllerReport {
  Eigen::Vector2d correction_m = Eigen::Vector2d::Zero();  // d_xy − p_xy after bound 1
  bool correction_limited = false;                         // bound 1 cut the horizontal correction
  bool attitude_hold = false;                              // bound 2
  bool speed_limited = false;  // bound 3 (horizontal speed, step or braking)
  bool accel_limited = false;  // bound 3 (acceleration)
  bool vertical_limited = false;
  bool floor_limited = false;                                   // bound 4
  double implied_accel_m_s2 = 0.0;                              // |Δv|/dt of the emitted setpoint
  double tilt_rad = 0.0;                                        // measured
  Eigen::Vector2d bias_correction_m = Eigen::Vector2d::Zero();  // T_b·b as added
};

class Controller {
 public:
  explicit Controller(const ControllerOptions& options) : options_(options) {}

  // Engages at the vehicle's position and horizontal velocity (clamped to max_speed), holding
  // heading yaw_rad.
  void start(TimeUs t_us, const LocalPositionSample& now, double yaw_rad);
  bool started() const { return started_; }
  // The local frame moved by d (new − old): the setpoint is the same place, new coordinates.
  void shift(const Eigen::Vector3d& d_ned_m) { sp_ += d_ned_m; }
  void stop() { started_ = false; }

  // One bounded setpoint towards the demand. attitude: the measured attitude now (nullopt:
  // unknown, which holds like an excessive tilt); yaw_rad of the heading frame for the gains.
  Setpoint step(TimeUs t_us, const LocalPositionSample& now,
                const std::optional<AttitudeSample>& attitude, const Demand& demand,
                ControllerReport* report = nullptr);
  // Without a vehicle state to correct with (no local position): the setpoint brakes to a stop
  // within the same bounds, as a freeze demand would.
  Setpoint brake(TimeUs t_us, ControllerReport* report = nullptr);
  // The last setpoint.
  Setpoint hold() const { return setpoint(); }
  const Eigen::Vector2d& setpoint_velocity() const { return v_xy_; }

  const ControllerOptions& options() const { return options_; }

 private:
  Setpoint setpoint() const;

  ControllerOptions options_;
  bool started_ = false;
  TimeUs t_us_ = 0;
  Eigen::Vector3d sp_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d v_xy_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d a_xy_ = Eigen::Vector2d::Zero();
  double v_z_ = 0.0;
  double yaw_rad_ = 0.0;
};

}  // namespace vtol
