// Where the pad is, smoothed: a constant-velocity Kalman filter on the pad's horizontal position
// in the flight controller's local NED frame. Pure: measurements carry their times, nothing reads
// a clock.
//
// Why the pad's absolute local position and not its position relative to the vehicle: the pad
// does not move, so in local NED its only motion is the drift of the flight controller's own
// position estimate — slow, which makes "predict through a dropout" nearly exact (the vehicle's
// motion during the dropout is what the flight controller measures, already in the local
// position), makes a frame's latency harmless (the measurement is formed with the vehicle's
// position at the frame's exposure, PadTarget::p_ned_m), and is the form the setpoints are sent
// in (SET_POSITION_TARGET_LOCAL_NED) and PX4's LANDING_TARGET takes. A desired position needs the
// local position anyway, so nothing is lost when it is missing.
//
// State x = [n, e, vn, ve]: the pad's north/east in local NED and their rate (the frame's drift).
// Model: F = [[I, dt·I], [0, I]], Q = q²·[[dt³/3·I, dt²/2·I], [dt²/2·I, dt·I]] (white
// acceleration of the drift, q = drift_accel_sigma).
// Measurements:
//   pad fix     z = pad north/east (PadTarget::p_ned_m), H = [I 0]; R from the geometry below
//   flow        z = v_fc − v_ground: the flight controller's velocity minus the camera's velocity
//               over the ground measured by optical flow (rotated into NED) is the local frame's
//               drift, i.e. the pad's apparent velocity; H = [0 I], R = σ_flow²·I. This carries the
//               horizontal correction when the pad fills the view near the ground. v_fc is the
//               velocity the FC's position follows (fc_velocity_window): an estimate pinned to
//               GPS can report a biased velocity its position never integrates (PX4 SITL, 0.5
//               m/s for seconds), which read as drift walked the pad 1 m in 7 s on the ground.
// Pad fix noise (plus min_fix_sigma² on each axis): a line of sight with angular noise σ_θ (pixel
// noise, attitude error) hitting flat ground d below the camera at θ off the vertical (ρ = d·tan θ
// from the point below) moves the ground point by d/cos²θ·σ_θ radially and d/cosθ·σ_θ across; a
// height error σ_h moves it radially by tan θ·σ_h. R = σ_r²·u·uᵀ + σ_t²·w·wᵀ (u radial, w across),
// σ_r² = (d·σ_θ/cos²θ)² + (tan θ·σ_h)², σ_t = d·σ_θ/cos θ. Gating: a fix whose innovation has d² =
// νᵀS⁻¹ν > gate_chi2 is rejected; reset_after rejected fixes in a row restart the filter there (the
// pad was re-detected elsewhere, or the flight controller's position jumped). Flow updates are
// gated the same way but never restart it. Timing: a fix newer than the filter is applied at its
// exposure time; one older by up to max_delay at the filter's time (the pad does not move: the
// error is the drift over the delay); older ones are dropped. The estimate is predicted to the
// step's time. Valid while a fix was fused within coast_timeout and the position's σ is below
// max_sigma. The timing, gate, Joseph update and reset steps are core/kalman.hpp's.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/kalman.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/state/history.hpp"
#include "vtolpilot/state/pad_target.hpp"
#include "vtolpilot/vision/foe.hpp"

namespace vtol {

struct PadFilterOptions {
  double los_sigma_rad = 0.5 * M_PI / 180.0;  // line-of-sight noise (pixel + attitude), 1σ
  // Added to every fix (1σ per axis): near the ground the angular model gives millimetres, but a
  // rim fit on a pad filling the view jitters by a centimetre or two, and the fix carries the
  // flight controller's local-position noise (a few centimetres) whatever the height.
  double min_fix_sigma_m = 0.05;
  double drift_accel_sigma_m_s2 = 0.05;     // q: how fast the frame's drift may change
  double initial_velocity_sigma_m_s = 0.2;  // drift uncertainty at the first fix
  double flow_velocity_sigma_m_s = 0.15;    // flow ground velocity noise, 1σ per axis
  // The FC's velocity in the flow measurement is the one its position follows over this window
  // (state/history.hpp: position_following_velocity); 0: its velocity as reported.
  TimeUs fc_velocity_window_us = 1 * kUsPerSecond;
  double gate_chi2 = 13.8;  // χ² with 2 degrees of freedom: 99.9 %
  int reset_after = 5;      // rejected fixes in a row that restart the filter
  TimeUs max_delay_us = 300'000;
  TimeUs coast_timeout_us = 1 * kUsPerSecond;  // valid this long after the last fused fix
  double max_sigma_m = 1.0;
};
void describe(config::Schema& s, PadFilterOptions& o);

// One pad detection: the target computed from the frame's pixel (with p_ned_m), the attitude
// and the uncertainty of the height it was computed with.
struct PadMeasurement {
  TimeUs t_capture_us = 0;
  PadTarget target;
  AttitudeSample attitude;      // at the exposure (the one pad_target() used)
  double height_sigma_m = 0.1;  // 1σ of the camera height given to pad_target()
};

// The camera's velocity over the ground from optical flow, with the flight controller's state
// at the same time.
struct FlowMeasurement {
  TimeUs t_us = 0;
  GroundVelocity ground;                                   // body FRD
  AttitudeSample attitude;                                 // at t_us
  Eigen::Vector3d v_fc_ned_m_s = Eigen::Vector3d::Zero();  // the FC's velocity at t_us
  // As the FC reported it, when v_fc_ned_m_s is the one its position follows (FcBiasFilter).
  std::optional<Eigen::Vector3d> v_fc_reported_ned_m_s;
  // The camera's velocity over the ground, north/east: the body-frame flow turned by the attitude.
  Eigen::Vector2d ground_velocity_ne_m_s() const;
};

// Measurement noise of a fix, in local NED north/east (the model above).
Eigen::Matrix2d pad_fix_covariance(const PadMeasurement& m, double los_sigma_rad);

enum class PadUpdate {
  kNone,         // no fix this step
  kInitialised,  // the first fix (or after a long loss) started the filter
  kFused,
  kGated,
  kRestarted,   // reset_after gated fixes in a row
  kLate,        // older than max_delay
  kNoPosition,  // the target had no local NED position
};
const char* to_string(PadUpdate update);

struct PadEstimate {
  bool initialised = false;
  bool valid = false;
  TimeUs t_us = 0;
  Eigen::Vector2d p_ned_m = Eigen::Vector2d::Zero();    // pad north/east, local NED
  Eigen::Vector2d v_ned_m_s = Eigen::Vector2d::Zero();  // its apparent rate (frame drift)
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  std::optional<TimeUs> fix_age_us;  // since the last fused fix
  int fixes_in_row = 0;              // fused fixes without a gate or a coast timeout between
  PadUpdate last_update = PadUpdate::kNone;
  double last_d2 = 0.0;             // the last fix's Mahalanobis distance², for the log
  double position_sigma_m() const;  // √(largest eigenvalue of the position covariance)
};

struct PadFilterStats {
  std::uint64_t fused = 0, gated = 0, restarts = 0, late = 0, no_position = 0;
  std::uint64_t flow_fused = 0, flow_gated = 0;
};

class PadFilter {
 public:
  explicit PadFilter(const PadFilterOptions& options) : options_(options) {}

  // Advances to t_us with the fix and the flow velocity of this step, if any.
  PadEstimate step(TimeUs t_us, const std::optional<PadMeasurement>& fix,
                   const std::optional<FlowMeasurement>& flow);
  // The state at t_us without changing the filter.
  PadEstimate estimate(TimeUs t_us) const;
  // Back to no estimate (the statistics kept): the next fix starts it again.
  void forget();
  // The local frame moved by d (new − old): the same pad, new coordinates.
  void shift(const Eigen::Vector2d& d_ne_m) { x_.head<2>() += d_ne_m; }
  const PadFilterStats& stats() const { return stats_; }

 private:
  using Vec = Eigen::Vector4d;
  using Mat = Eigen::Matrix4d;
  void predict(double dt_s, Vec& x, Mat& P) const;
  void advance(TimeUs t_us);
  void start(TimeUs t_us, const Eigen::Vector2d& z, const Eigen::Matrix2d& R);
  // The Kalman update of states first, first + 1 (0: position, 2: velocity) by innovation nu.
  void update(int first, const Eigen::Vector2d& nu, const Eigen::Matrix2d& S_inv,
              const Eigen::Matrix2d& R);
  PadUpdate apply_fix(const PadMeasurement& fix);
  void apply_flow(const FlowMeasurement& flow);

  PadFilterOptions options_;
  bool initialised_ = false;
  TimeUs t_us_ = 0;
  Vec x_ = Vec::Zero();
  Mat P_ = Mat::Zero();
  std::optional<TimeUs> last_fix_us_;
  kalman::GatedRun gated_run_;
  int fixes_in_row_ = 0;
  PadUpdate last_update_ = PadUpdate::kNone;
  double last_d2_ = 0.0;
  PadFilterStats stats_;
};

}  // namespace vtol
