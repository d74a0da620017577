#include "vtolpilot/flight/pad_filter.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "vtolpilot/core/kalman.hpp"
#include "vtolpilot/vision/camera_model.hpp"

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, PadFilterOptions& o) {
  s.number("los_sigma", o.los_sigma_rad, Dimension::kAngle, 0.001 * M_PI / 180, 20 * M_PI / 180,
           "Noise (1 sigma) of the line of sight to the pad: pixel noise and attitude error");
  s.number(
      "min_fix_sigma", o.min_fix_sigma_m, Dimension::kLength, 0, 1,
      "Noise added to every pad fix, 1σ per axis: the detector's jitter near the ground and the "
      "flight controller's local-position noise");
  s.number("drift_accel_sigma", o.drift_accel_sigma_m_s2, Dimension::kRatio, 0, 10,
           "Process noise, m/s^2 (1 sigma white acceleration): how fast the drift of the flight "
           "controller's local position (the pad's apparent velocity) may change");
  s.number("initial_velocity_sigma", o.initial_velocity_sigma_m_s, Dimension::kSpeed, 0.001, 10,
           "Uncertainty (1 sigma) of that drift at the first fix");
  s.number("flow_velocity_sigma", o.flow_velocity_sigma_m_s, Dimension::kSpeed, 0.001, 10,
           "Noise (1 sigma per axis) of the optical-flow ground velocity");
  s.duration("fc_velocity_window", o.fc_velocity_window_us, 0, 2 * kUsPerSecond,
             "The flow measurement takes the flight controller's velocity as its position follows "
             "it over this window (reported velocity + position rate − mean reported velocity): "
             "an estimate pinned to GPS can report a velocity bias its position never integrates. "
             "0: the reported velocity. At most the link's history_span");
  s.number("gate", o.gate_chi2, Dimension::kRatio, 1, 1000,
           "Innovation gate: a fix whose squared Mahalanobis distance exceeds this is rejected "
           "(chi-square, 2 degrees of freedom: 9.2 = 99 %, 13.8 = 99.9 %)");
  s.integer("reset_after", o.reset_after, 1, 1000,
            "This many rejected fixes in a row restart the filter at the new fix");
  s.duration("max_delay", o.max_delay_us, 0, 2 * kUsPerSecond,
             "A fix older than the filter by up to this is applied at the filter's time; older "
             "ones are dropped");
  s.duration("coast_timeout", o.coast_timeout_us, 10'000, 60 * kUsPerSecond,
             "The estimate is predicted through dropouts and stays valid this long after the "
             "last fused fix");
  s.number("max_sigma", o.max_sigma_m, Dimension::kLength, 0.001, 100,
           "... and while its position's 1 sigma is below this");
}

const char* to_string(PadUpdate update) {
  switch (update) {
    case PadUpdate::kNone:
      return "none";
    case PadUpdate::kInitialised:
      return "initialised";
    case PadUpdate::kFused:
      return "fused";
    case PadUpdate::kGated:
      return "gated";
    case PadUpdate::kRestarted:
      return "restarted";
    case PadUpdate::kLate:
      return "late";
    case PadUpdate::kNoPosition:
      return "no-position";
  }
  return "unknown";
}

double PadEstimate::position_sigma_m() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance.topLeftCorner<2, 2>(),
                                                           Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

Eigen::Matrix2d pad_fix_covariance(const PadMeasurement& m, double los_sigma_rad) {
  const Eigen::Matrix3d R_ned_body =
      CameraModel::rotation_ned_body(m.attitude.roll_rad, m.attitude.pitch_rad, m.attitude.yaw_rad);
  const Eigen::Vector3d offset_ned = R_ned_body * m.target.p_body_m;
  const Eigen::Vector3d los_ned = (R_ned_body * m.target.los_body).normalized();
  const double depth_m = std::max(offset_ned.z(), 0.01);
  const double cos_theta = std::clamp(los_ned.z(), 1e-3, 1.0);
  const double tan_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta)) / cos_theta;
  const double sigma_across_m = depth_m * los_sigma_rad / cos_theta;
  const double sigma_radial_m2 = std::pow(depth_m * los_sigma_rad / (cos_theta * cos_theta), 2) +
                                 std::pow(tan_theta * m.height_sigma_m, 2);
  const Eigen::Vector2d horizontal = los_ned.head<2>();
  const Eigen::Vector2d u = horizontal.norm() > 1e-9 ? Eigen::Vector2d(horizontal.normalized())
                                                     : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d w(-u.y(), u.x());
  return sigma_radial_m2 * u * u.transpose() + sigma_across_m * sigma_across_m * w * w.transpose();
}

void PadFilter::predict(double dt_s, Vec& x, Mat& P) const {
  if (!(dt_s > 0)) return;
  Mat F = Mat::Identity();
  F.topRightCorner<2, 2>() = dt_s * Eigen::Matrix2d::Identity();
  const double q2 = options_.drift_accel_sigma_m_s2 * options_.drift_accel_sigma_m_s2;
  const kalman::WhiteAcceleration q = kalman::white_acceleration(q2, dt_s);
  Mat Q = Mat::Zero();
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  Q.topLeftCorner<2, 2>() = q.pp * I;
  Q.topRightCorner<2, 2>() = q.pv * I;
  Q.bottomLeftCorner<2, 2>() = q.pv * I;
  Q.bottomRightCorner<2, 2>() = q.vv * I;
  kalman::propagate(F, Q, x, P);
}

void PadFilter::advance(TimeUs t_us) {
  if (!initialised_) {
    t_us_ = std::max(t_us_, t_us);
    return;
  }
  if (t_us <= t_us_) return;
  predict(us_to_s(t_us - t_us_), x_, P_);
  t_us_ = t_us;
}

void PadFilter::start(TimeUs t_us, const Eigen::Vector2d& z, const Eigen::Matrix2d& R) {
  initialised_ = true;
  t_us_ = t_us;
  x_ << z, 0.0, 0.0;
  P_.setZero();
  P_.topLeftCorner<2, 2>() = R;
  const double v2 = options_.initial_velocity_sigma_m_s * options_.initial_velocity_sigma_m_s;
  P_.bottomRightCorner<2, 2>() = v2 * Eigen::Matrix2d::Identity();
  last_fix_us_ = t_us;
  gated_run_.clear();
  fixes_in_row_ = 1;
}

void PadFilter::update(int first, const Eigen::Vector2d& nu, const Eigen::Matrix2d& S_inv,
                       const Eigen::Matrix2d& R) {
  // H picks two consecutive states; K = P Hᵀ S⁻¹.
  Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
  H.block<2, 2>(0, first).setIdentity();
  const Eigen::Matrix<double, 4, 2> K = P_.middleCols<2>(first) * S_inv;
  kalman::joseph_update(K, H, nu, R, x_, P_);
}

PadUpdate PadFilter::apply_fix(const PadMeasurement& fix) {
  if (!fix.target.p_ned_m) {
    ++stats_.no_position;
    return PadUpdate::kNoPosition;
  }
  const Eigen::Vector2d z = fix.target.p_ned_m->head<2>();
  const Eigen::Matrix2d R =
      pad_fix_covariance(fix, options_.los_sigma_rad) +
      options_.min_fix_sigma_m * options_.min_fix_sigma_m * Eigen::Matrix2d::Identity();
  const bool lost = last_fix_us_ && fix.t_capture_us - *last_fix_us_ > options_.coast_timeout_us &&
                    t_us_ - *last_fix_us_ > options_.coast_timeout_us;
  if (!initialised_ || lost) {
    // A first fix, or one after the estimate has coasted out: nothing to gate it against that
    // is still worth trusting.
    start(std::max(t_us_, fix.t_capture_us), z, R);
    return PadUpdate::kInitialised;
  }
  if (!kalman::catch_up(t_us_, fix.t_capture_us, options_.max_delay_us,
                        [this](double dt_s) { predict(dt_s, x_, P_); })) {
    ++stats_.late;
    return PadUpdate::kLate;
  }
  const Eigen::Vector2d nu = z - x_.head<2>();
  const Eigen::Matrix2d S = P_.topLeftCorner<2, 2>() + R;
  const Eigen::Matrix2d S_inv = S.inverse();
  last_d2_ = kalman::mahalanobis2(nu, S_inv);
  if (last_d2_ > options_.gate_chi2) {
    ++stats_.gated;
    fixes_in_row_ = 0;
    if (gated_run_.restart_due(options_.reset_after)) {
      ++stats_.restarts;
      start(t_us_, z, R);
      return PadUpdate::kRestarted;
    }
    return PadUpdate::kGated;
  }
  update(0, nu, S_inv, R);
  ++stats_.fused;
  gated_run_.clear();
  ++fixes_in_row_;
  last_fix_us_ = std::max(last_fix_us_.value_or(fix.t_capture_us), fix.t_capture_us);
  return PadUpdate::kFused;
}

Eigen::Vector2d FlowMeasurement::ground_velocity_ne_m_s() const {
  const Eigen::Matrix3d R_ned_body =
      CameraModel::rotation_ned_body(attitude.roll_rad, attitude.pitch_rad, attitude.yaw_rad);
  return (R_ned_body * ground.v_body_m_s).head<2>();
}

void PadFilter::apply_flow(const FlowMeasurement& flow) {
  if (!initialised_ || !flow.ground.valid) return;
  if (!kalman::catch_up(t_us_, flow.t_us, options_.max_delay_us,
                        [this](double dt_s) { predict(dt_s, x_, P_); })) {
    return;
  }
  const Eigen::Vector2d z = flow.v_fc_ned_m_s.head<2>() - flow.ground_velocity_ne_m_s();
  const double r = options_.flow_velocity_sigma_m_s * options_.flow_velocity_sigma_m_s;
  const Eigen::Matrix2d R = r * Eigen::Matrix2d::Identity();
  const Eigen::Vector2d nu = z - x_.tail<2>();
  const Eigen::Matrix2d S = P_.bottomRightCorner<2, 2>() + R;
  const Eigen::Matrix2d S_inv = S.inverse();
  if (kalman::mahalanobis2(nu, S_inv) > options_.gate_chi2) {
    ++stats_.flow_gated;
    return;
  }
  update(2, nu, S_inv, R);
  ++stats_.flow_fused;
}

PadEstimate PadFilter::step(TimeUs t_us, const std::optional<PadMeasurement>& fix,
                            const std::optional<FlowMeasurement>& flow) {
  last_update_ = PadUpdate::kNone;
  if (fix) last_update_ = apply_fix(*fix);
  if (flow) apply_flow(*flow);
  advance(t_us);
  if (last_fix_us_ && t_us - *last_fix_us_ > options_.coast_timeout_us) fixes_in_row_ = 0;
  return estimate(t_us);
}

void PadFilter::forget() {
  initialised_ = false;
  last_fix_us_.reset();
  gated_run_.clear();
  fixes_in_row_ = 0;
  last_update_ = PadUpdate::kNone;
  last_d2_ = 0.0;
}

PadEstimate PadFilter::estimate(TimeUs t_us) const {
  PadEstimate e;
  e.initialised = initialised_;
  e.t_us = t_us;
  e.last_update = last_update_;
  e.last_d2 = last_d2_;
  e.fixes_in_row = fixes_in_row_;
  if (!initialised_) return e;
  Vec x = x_;
  Mat P = P_;
  if (t_us > t_us_) predict(us_to_s(t_us - t_us_), x, P);
  e.p_ned_m = x.head<2>();
  e.v_ned_m_s = x.tail<2>();
  e.covariance = P;
  if (last_fix_us_) e.fix_age_us = std::max<TimeUs>(0, t_us - *last_fix_us_);
  e.valid = kalman::fresh(e.fix_age_us, options_.coast_timeout_us) &&
            e.position_sigma_m() <= options_.max_sigma_m;
  return e;
}

}  // namespace vtol
