#include "vtolpilot/sense/height_filter.hpp"

#include <algorithm>
#include <cmath>

#include "vtolpilot/core/kalman.hpp"

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, HeightFilterOptions& o) {
  s.number("rate_walk", o.rate_walk_m_s, Dimension::kSpeed, 0.01, 50,
           "Process noise: how much the vertical rate may change in one second (1 sigma)");
  s.number("fc_bias_walk", o.fc_bias_walk_m, Dimension::kLength, 0, 10,
           "Drift over one second (1 sigma) of the flight controller's altitude against the "
           "ground (barometer drift, terrain)");
  s.number("fc_altitude_sigma", o.fc_altitude_sigma_m, Dimension::kLength, 0.001, 100,
           "Noise (1 sigma) of the flight controller's altitude");
  s.number("inverse_tau_sigma", o.inverse_tau_sigma_hz, Dimension::kFrequency, 0.001, 10,
           "Noise (1 sigma) of the flow's inverse time-to-contact 1/tau, in 1/s (Hz)");
  s.number("min_tau_height", o.min_tau_height_m, Dimension::kLength, 0, 10,
           "No time-to-contact fusion with the camera closer to the ground than this");
  s.number("gate", o.gate_sigma, Dimension::kRatio, 1, 100,
           "Innovation gate: a measurement further than this many sigma from the prediction is "
           "rejected");
  s.integer("reset_after", o.reset_after, 1, 1000,
            "This many rejected sonar heights in a row restart the height there (a terrain step)");
  s.duration("max_delay", o.max_delay_us, 0, 2 * kUsPerSecond,
             "A measurement older than the filter by up to this is applied at the filter's time; "
             "older ones are dropped");
  s.duration("sonar_timeout", o.sonar_timeout_us, 10'000, 60 * kUsPerSecond,
             "The estimate is valid only while a sonar height was fused this recently");
  s.number("max_height_sigma", o.max_height_sigma_m, Dimension::kLength, 0.001, 10,
           "... and while the height's 1 sigma is below this");
  s.number("initial_rate_sigma", o.initial_rate_sigma_m_s, Dimension::kSpeed, 0.01, 20,
           "Uncertainty (1 sigma) of the vertical rate at start");
}

const char* to_string(Fused result) {
  switch (result) {
    case Fused::kFused:
      return "fused";
    case Fused::kGated:
      return "gated";
    case Fused::kLate:
      return "late";
    case Fused::kNotStarted:
      return "not-started";
    case Fused::kStarted:
      return "started";
    case Fused::kRestarted:
      return "restarted";
    case Fused::kIgnored:
      return "ignored";
  }
  return "unknown";
}

double HeightEstimate::height_sigma_m() const {
  return std::sqrt(std::max(0.0, covariance(0, 0)));
}
double HeightEstimate::rate_sigma_m_s() const {
  return std::sqrt(std::max(0.0, covariance(1, 1)));
}

HeightFilter::HeightFilter(const HeightFilterOptions& options) : options_(options) {}

void HeightFilter::predict(double dt_s, Vec& x, Mat& P) const {
  if (dt_s <= 0) return;
  Mat F = Mat::Identity();
  F(0, 1) = dt_s;
  const double q2 = options_.rate_walk_m_s * options_.rate_walk_m_s;
  const kalman::WhiteAcceleration q = kalman::white_acceleration(q2, dt_s);
  Mat Q = Mat::Zero();
  Q(0, 0) = q.pp;
  Q(0, 1) = Q(1, 0) = q.pv;
  Q(1, 1) = q.vv;
  // The bias is unknown (and kept out of every update) until the first FC altitude.
  if (bias_known_) Q(2, 2) = options_.fc_bias_walk_m * options_.fc_bias_walk_m * dt_s;
  kalman::propagate(F, Q, x, P);
}

bool HeightFilter::advance(TimeUs t_us) {
  if (kalman::catch_up(t_us_, t_us, options_.max_delay_us,
                       [this](double dt_s) { predict(dt_s, x_, P_); })) {
    return true;
  }
  ++stats_.late;
  return false;
}

bool HeightFilter::update(double z, double hx, const Eigen::RowVector3d& H, double r) {
  const double innovation = z - hx;
  const double s = (H * P_ * H.transpose())(0, 0) + r;
  if (kalman::outside_gate(innovation, s, options_.gate_sigma * options_.gate_sigma)) return false;
  const Vec K = P_ * H.transpose() / s;
  kalman::joseph_update(K, H, innovation, r, x_, P_);
  return true;
}

Fused HeightFilter::add_sonar(TimeUs t_us, double height_m, double sigma_m) {
  const double r = sigma_m * sigma_m;
  if (!started_) {
    started_ = true;
    t_us_ = t_us;
    x_ = Vec(height_m, 0.0, 0.0);
    P_ = Mat::Zero();
    P_(0, 0) = r;
    P_(1, 1) = options_.initial_rate_sigma_m_s * options_.initial_rate_sigma_m_s;
    last_sonar_us_ = t_us;
    return Fused::kStarted;
  }
  if (!advance(t_us)) return Fused::kLate;
  if (update(height_m, x_(0), Eigen::RowVector3d(1, 0, 0), r)) {
    ++stats_.sonar_fused;
    sonar_gated_run_.clear();
    last_sonar_us_ = t_us;
    return Fused::kFused;
  }
  if (!sonar_gated_run_.restart_due(options_.reset_after)) {
    ++stats_.sonar_gated;
    return Fused::kGated;
  }
  // The ground moved (a step in the terrain, a box under one side): restart h at the sonar and
  // carry the step into b, so that h + b (the FC altitude) stays what it was.
  ++stats_.sonar_restarts;
  sonar_gated_run_.clear();
  last_sonar_us_ = t_us;
  const double fc_altitude_var = P_(0, 0) + P_(2, 2) + 2 * P_(0, 2);
  const double rate_fc_cov = P_(1, 0) + P_(1, 2);
  x_(2) += x_(0) - height_m;
  x_(0) = height_m;
  P_(0, 0) = r;
  P_(0, 1) = P_(1, 0) = 0.0;
  if (bias_known_) {
    P_(2, 2) = fc_altitude_var + r;
    P_(0, 2) = P_(2, 0) = -r;
    P_(1, 2) = P_(2, 1) = rate_fc_cov;
  }
  return Fused::kRestarted;
}

Fused HeightFilter::add_fc_altitude(TimeUs t_us, double altitude_m) {
  if (!started_) return Fused::kNotStarted;
  if (!advance(t_us)) return Fused::kLate;
  const double r = options_.fc_altitude_sigma_m * options_.fc_altitude_sigma_m;
  auto set_bias = [&] {
    // b = altitude − h: its errors are the measurement's and h's, opposite to h's.
    x_(2) = altitude_m - x_(0);
    P_(2, 2) = P_(0, 0) + r;
    P_(0, 2) = P_(2, 0) = -P_(0, 0);
    P_(1, 2) = P_(2, 1) = -P_(1, 0);
    bias_known_ = true;
    fc_gated_run_.clear();
  };
  if (!bias_known_) {
    set_bias();
    return Fused::kStarted;
  }
  if (update(altitude_m, x_(0) + x_(2), Eigen::RowVector3d(1, 0, 1), r)) {
    ++stats_.fc_fused;
    fc_gated_run_.clear();
    return Fused::kFused;
  }
  if (!fc_gated_run_.restart_due(options_.reset_after)) {
    ++stats_.fc_gated;
    return Fused::kGated;
  }
  ++stats_.fc_restarts;
  set_bias();  // the FC's datum jumped (EKF reset, home change): take its new offset
  return Fused::kRestarted;
}

Fused HeightFilter::add_time_to_contact(TimeUs t_us, double tau_s, double camera_depth_m) {
  if (!started_) return Fused::kNotStarted;
  const double inverse_tau = 1.0 / tau_s;  // τ = ±inf (hover) is 1/τ = 0, a measurement
  if (!std::isfinite(inverse_tau)) {
    ++stats_.tau_ignored;
    return Fused::kIgnored;
  }
  if (!advance(t_us)) return Fused::kLate;
  const double d = x_(0) - camera_depth_m;  // the camera's height above the ground
  if (d < options_.min_tau_height_m) {
    ++stats_.tau_ignored;
    return Fused::kIgnored;
  }
  const double r = options_.inverse_tau_sigma_hz * options_.inverse_tau_sigma_hz;
  const Eigen::RowVector3d H(x_(1) / (d * d), -1.0 / d, 0.0);
  if (update(inverse_tau, -x_(1) / d, H, r)) {
    ++stats_.tau_fused;
    return Fused::kFused;
  }
  ++stats_.tau_gated;
  return Fused::kGated;
}

HeightEstimate HeightFilter::estimate(TimeUs now_us) const {
  HeightEstimate e;
  e.started = started_;
  if (!started_) return e;
  Vec x = x_;
  Mat P = P_;
  const TimeUs t_us = std::max(now_us, t_us_);
  predict(us_to_s(t_us - t_us_), x, P);
  e.t_us = t_us;
  e.height_m = x(0);
  e.rate_m_s = x(1);
  e.fc_bias_m = x(2);
  e.fc_bias_known = bias_known_;
  e.covariance = P;
  if (last_sonar_us_) e.sonar_age_us = t_us - *last_sonar_us_;
  e.valid = kalman::fresh(e.sonar_age_us, options_.sonar_timeout_us) &&
            e.height_sigma_m() <= options_.max_height_sigma_m;
  return e;
}

}  // namespace vtol
