// Associating two trajectories in time and aligning one onto the other.
//
// Association (as evo does): every pose of the shorter trajectory is paired with the nearest in
// time of the longer one, the estimate's times shifted by offset_s; pairs further apart than
// max_diff_s are dropped. The time offset can also be estimated: the offset in
// [−range, +range] that minimises the aligned APE's RMSE, found on a grid of 41 and refined
// twice around the best by a factor of 10 (the reference interpolated linearly at the shifted
// estimate times, so that the error is continuous in the offset).
//
// Alignment (Umeyama 1991): the similarity (R, t, s) minimising Σ|ref_i − (s·R·est_i + t)|² is
//   μ_e, μ_r the means, σ_e² = mean |est_i − μ_e|², Σ = mean (ref_i − μ_r)(est_i − μ_e)ᵀ,
//   Σ = U D Vᵀ (SVD), S = diag(1, 1, det(U)·det(V)), R = U S Vᵀ, s = tr(D S) / σ_e²,
//   t = μ_r − s·R·μ_e;  SE(3) is the same with s = 1.
// It needs points spanning a plane at least (the second singular value of Σ above 1e-12 of the
// first). Modes: none; se3; sim3; origin (the first estimate pose put on the first reference
// pose, rotation included when both have orientations); translation (only the mean offset:
// for estimates on a line or in a plane, such as a height); first_n limits se3/sim3 to the first
// N pairs.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/evaluate/trajectory.hpp"

namespace vtol::evaluate {

struct AssociationOptions {
  double max_diff_s = 0.01;
  double offset_s = 0.0;  // added to the estimate's times
};

struct Association {
  std::vector<std::size_t> ref_index;  // pairs: ref.poses[ref_index[k]] ~ est.poses[est_index[k]]
  std::vector<std::size_t> est_index;
};

Association associate(const Trajectory& ref, const Trajectory& est,
                      const AssociationOptions& options);
// Pose k with pose k, for k < n (two trajectories sampled at the same times).
Association one_to_one(std::size_t n);

// est ↦ s·R·est + t (orientations: R·q).
struct Similarity {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double s = 1.0;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return s * (R * p) + t; }
};

// Umeyama's least-squares similarity taking `from` onto `to` (equal sizes, at least 3 points).
Expected<Similarity> umeyama(const std::vector<Eigen::Vector3d>& from,
                             const std::vector<Eigen::Vector3d>& to, bool with_scale);

enum class AlignMode { kNone, kSe3, kSim3, kOrigin, kTranslation };
Expected<AlignMode> parse_align_mode(const std::string& name);
const char* to_string(AlignMode mode);

struct AlignOptions {
  AlignMode mode = AlignMode::kNone;
  std::size_t first_n = 0;  // se3/sim3 on the first N pairs only; 0 all
};

// The transform for the associated pairs.
Expected<Similarity> align(const Trajectory& ref, const Trajectory& est, const Association& pairs,
                           const AlignOptions& options);

// The estimate with the transform applied to every pose.
Trajectory transformed(const Trajectory& est, const Similarity& T);

}  // namespace vtol::evaluate
