// Kalman filter for the height above the ground and the vertical rate. Pure: every measurement
// carries its time (TimeUs); nothing reads a clock.
//
// State x = [h, ḣ, b]:
//   h  height of the body origin above the ground (m, up positive), the sonar fusion's quantity
//   ḣ  its rate (m/s; negative while descending)
//   b  the flight controller's altitude minus h (m): the ground's altitude in the FC's datum plus
//      the FC's drift (barometer). A random walk, so that the FC's altitude contributes its
//      changes (it carries ḣ when the sonars drop out) but never its absolute value.
// Model: constant velocity with white acceleration noise, F = [[1,dt,0],[0,1,0],[0,0,1]],
// Q = q_a²·[[dt³/3, dt²/2, 0],[dt²/2, dt, 0],[0,0,0]] + diag(0, 0, q_b²·dt).
// Measurements (each gated on its innovation, |ν| > gate·√S rejected):
//   sonar fused height      z = h
//   FC altitude (up)        z = h + b          (the first one after start or a reset sets b)
//   flow time-to-contact τ  z = 1/τ = −ḣ / (h − c), c the camera's depth below the body origin;
//                           τ > 0 approaching, τ < 0 receding. Fused as 1/τ (an EKF update with
//                           H = [ḣ/(h−c)², −1/(h−c), 0]): smooth through hover (1/τ → 0) where τ
//                           itself is unbounded; given h it is a measurement of ḣ.
// A measurement older than the filter's time by up to max_delay is applied at the filter's time
// (no retrodiction); older ones are dropped. The filter starts at the first sonar height; after
// reset_after consecutive gated sonar heights it restarts h there (a step in the terrain),
// moving b so that the FC altitude stays consistent. The timing, gate, Joseph update and reset
// steps are core/kalman.hpp's.
#pragma once

#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/kalman.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

struct HeightFilterOptions {
  // Process noise: how much the vertical rate may change in one second (1σ of the white
  // acceleration's random walk), and the FC altitude bias's drift over one second (1σ).
  double rate_walk_m_s = 0.5;
  double fc_bias_walk_m = 0.05;
  double fc_altitude_sigma_m = 0.1;    // FC altitude noise (1σ)
  double inverse_tau_sigma_hz = 0.05;  // 1/τ noise (1σ, 1/s)
  double min_tau_height_m = 0.4;       // no τ fusion with the camera closer to the ground
  double gate_sigma = 4.0;             // innovation gate
  int reset_after = 5;                 // consecutive gated sonar heights that restart h
  TimeUs max_delay_us = 200'000;
  // Valid while a sonar height was fused this recently and h's σ is below max_height_sigma.
  TimeUs sonar_timeout_us = 500'000;
  double max_height_sigma_m = 0.25;
  double initial_rate_sigma_m_s = 1.0;
};
void describe(config::Schema& s, HeightFilterOptions& o);

enum class Fused { kFused, kGated, kLate, kNotStarted, kStarted, kRestarted, kIgnored };
const char* to_string(Fused result);

struct HeightEstimate {
  bool started = false;  // a sonar height has been seen
  bool valid = false;    // started, sonar fresh and σ_h bounded
  TimeUs t_us = 0;
  double height_m = 0.0;
  double rate_m_s = 0.0;
  double fc_bias_m = 0.0;
  bool fc_bias_known = false;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of [h, ḣ, b]
  std::optional<TimeUs> sonar_age_us;                    // since the last fused sonar height
  double height_sigma_m() const;
  double rate_sigma_m_s() const;
};

struct HeightFilterStats {
  std::uint64_t sonar_fused = 0, sonar_gated = 0, sonar_restarts = 0;
  std::uint64_t fc_fused = 0, fc_gated = 0, fc_restarts = 0;
  std::uint64_t tau_fused = 0, tau_gated = 0, tau_ignored = 0;
  std::uint64_t late = 0;
};

class HeightFilter {
 public:
  explicit HeightFilter(const HeightFilterOptions& options);

  // A fused sonar height (GroundEstimate height_m / height_sigma_m).
  Fused add_sonar(TimeUs t_us, double height_m, double sigma_m);
  // The flight controller's altitude, up positive, in any datum (relative, AMSL, -z of NED).
  Fused add_fc_altitude(TimeUs t_us, double altitude_m);
  // Flow time-to-contact at the camera (s); camera_depth_m: the camera's optical centre below
  // the body origin (mount z, FRD). Ignored without a height or close to the ground.
  Fused add_time_to_contact(TimeUs t_us, double tau_s, double camera_depth_m = 0.0);

  // The state predicted to now_us (the filter itself is not advanced).
  HeightEstimate estimate(TimeUs now_us) const;
  const HeightFilterStats& stats() const { return stats_; }

 private:
  using Vec = Eigen::Vector3d;
  using Mat = Eigen::Matrix3d;
  // Brings the state to t_us; false when t_us is too late to use.
  bool advance(TimeUs t_us);
  void predict(double dt_s, Vec& x, Mat& P) const;
  // Scalar update z ≈ hx + H·(x' − x); false (nothing changed) when gated.
  bool update(double z, double hx, const Eigen::RowVector3d& H, double r);

  HeightFilterOptions options_;
  bool started_ = false;
  bool bias_known_ = false;
  TimeUs t_us_ = 0;
  Vec x_ = Vec::Zero();
  Mat P_ = Mat::Zero();
  std::optional<TimeUs> last_sonar_us_;
  kalman::GatedRun sonar_gated_run_;
  kalman::GatedRun fc_gated_run_;
  HeightFilterStats stats_;
};

}  // namespace vtol
