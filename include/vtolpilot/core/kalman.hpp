// The steps the project's Kalman filters share (flight/pad_filter, sense/height_filter), written
// once: a state x of N values with covariance P (fixed-size Eigen), measurements of M values.
//   catch-up  a measurement newer than the filter is applied after predicting to its time; one
//             older by up to max_delay at the filter's time (no retrodiction); older ones are
//             dropped
//   predict   x ← F·x, P ← F·P·Fᵀ + Q; for a constant-velocity axis driven by white acceleration
//             of density q², Q = q²·[[dt³/3, dt²/2], [dt²/2, dt]]
//   gate      the innovation ν with covariance S is rejected when νᵀS⁻¹ν > χ² (scalar: ν² > χ²·s,
//             no division, so that a tiny s cannot overflow it)
//   update    x ← x + K·ν, P ← (I − K·H)·P·(I − K·H)ᵀ + K·R·Kᵀ (Joseph form: P stays symmetric
//             positive semi-definite whatever K's rounding)
//   reset     reset_after gated measurements in a row mean the model lost the truth (the pad was
//             re-detected elsewhere, the terrain stepped): the filter restarts at the measurement
//   fresh     the estimate is trusted while the last accepted measurement is at most timeout old
// Each filter builds its own F, Q, H and K (exploiting their structure); the operations here are
// the ones they had, in the same order, so that their results are the same to the bit.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "vtolpilot/core/time.hpp"

namespace vtol::kalman {

template <int Rows, int Cols>
using Mat = Eigen::Matrix<double, Rows, Cols>;
template <int N>
using Vec = Eigen::Matrix<double, N, 1>;

// Brings a filter at filter_us to a measurement at measurement_us: when the measurement is newer,
// predict(dt_s) to it and the filter's time moves there; false (drop it) when it is older than
// max_delay. Otherwise it is applied at the filter's time.
template <class Predict>
bool catch_up(TimeUs& filter_us, TimeUs measurement_us, TimeUs max_delay_us, Predict&& predict) {
  if (measurement_us > filter_us) {
    predict(us_to_s(measurement_us - filter_us));
    filter_us = measurement_us;
    return true;
  }
  return filter_us - measurement_us <= max_delay_us;
}

// One constant-velocity axis's process noise over dt_s for white acceleration of density q2:
// position, position–velocity and velocity terms.
struct WhiteAcceleration {
  double pp = 0, pv = 0, vv = 0;
};
inline WhiteAcceleration white_acceleration(double q2, double dt_s) {
  return {q2 * dt_s * dt_s * dt_s / 3.0, q2 * dt_s * dt_s / 2.0, q2 * dt_s};
}

template <int N>
void propagate(const Mat<N, N>& F, const Mat<N, N>& Q, Vec<N>& x, Mat<N, N>& P) {
  x = F * x;
  P = F * P * F.transpose() + Q;
}

// νᵀS⁻¹ν, the squared Mahalanobis distance of the innovation.
template <int M>
double mahalanobis2(const Vec<M>& nu, const Mat<M, M>& S_inv) {
  return nu.dot(S_inv * nu);
}
// A scalar innovation nu of variance s outside the gate chi2 (= gate_sigma²).
inline bool outside_gate(double nu, double s, double chi2) {
  return nu * nu > chi2 * s;
}

template <int N, int M>
void joseph_update(const Mat<N, M>& K, const Mat<M, N>& H, const Vec<M>& nu, const Mat<M, M>& R,
                   Vec<N>& x, Mat<N, N>& P) {
  x += K * nu;
  const Mat<N, N> IKH = Mat<N, N>::Identity() - K * H;
  P = IKH * P * IKH.transpose() + K * R * K.transpose();
}
// The same for a scalar measurement (innovation nu, noise variance r): no 1×1 matrices.
template <int N>
void joseph_update(const Vec<N>& K, const Mat<1, N>& H, double nu, double r, Vec<N>& x,
                   Mat<N, N>& P) {
  x += K * nu;
  const Mat<N, N> IKH = Mat<N, N>::Identity() - K * H;
  P = IKH * P * IKH.transpose() + K * r * K.transpose();
}

// Gated measurements in a row, for the reset.
class GatedRun {
 public:
  // Counts one more; true once reset_after are in a row (the caller restarts and clears).
  bool restart_due(int reset_after) { return ++run_ >= reset_after; }
  void clear() { run_ = 0; }

 private:
  int run_ = 0;
};

// Whether the last accepted measurement, age_us ago (none: never), is recent enough.
inline bool fresh(const std::optional<TimeUs>& age_us, TimeUs timeout_us) {
  return age_us && *age_us <= timeout_us;
}

}  // namespace vtol::kalman
