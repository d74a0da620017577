// The errors of an estimate against a reference (docs/evaluate.md has every formula):
// - APE: per associated pair after alignment, the translation error |p_ref − p_est| and, when
//   both have orientations, the rotation error angle(R_refᵀ·R_est) in degrees;
// - RPE: over pose pairs (i, j), j the first pose after i at which the reference has travelled
//   `delta` metres (or `delta` seconds have passed), then i = j: with orientations
//   E = (P_ref,i⁻¹ P_ref,j)⁻¹ (P_est,i⁻¹ P_est,j), |trans(E)| and angle(E); without them
//   |(p_est,j − p_est,i) − (p_ref,j − p_ref,i)|;
// - statistics: RMSE, mean, median (the mean of the middle two for an even count), standard
//   deviation (population), min, max, SSE;
// - the APE against the reference's speed and acceleration (finite differences over ±window),
//   in bins of fixed width, and per cell of a north/east (x/y) grid of the reference position.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/evaluate/align.hpp"
#include "vtolpilot/evaluate/trajectory.hpp"

namespace vtol::evaluate {

struct ErrorStats {
  std::size_t n = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
};
ErrorStats stats_of(std::vector<double> errors);

enum class RpeUnit { kMetres, kSeconds };

struct EvaluateOptions {
  AssociationOptions association;
  double offset_search_s = 0.0;  // > 0: estimate the time offset within ±this
  AlignOptions align;
  double rpe_delta = 1.0;
  RpeUnit rpe_unit = RpeUnit::kMetres;
  double diff_window_s = 0.1;  // speed and acceleration: finite differences over ±window
  double speed_bin_m_s = 0.5;
  double accel_bin_m_s2 = 1.0;
  double cell_m = 0.5;
};

struct PairError {
  double t_s = 0;  // the reference's time
  Eigen::Vector3d p_ref_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_est_m = Eigen::Vector3d::Zero();  // aligned
  double trans_m = 0;
  std::optional<double> rot_deg;
  double speed_m_s = 0, accel_m_s2 = 0;  // of the reference
};

struct Bin {
  double lo = 0, hi = 0;
  ErrorStats stats;
};

struct GridCell {
  double x0_m = 0, y0_m = 0;  // the cell's lower corner
  ErrorStats stats;
};

struct Evaluation {
  std::string ref_name, est_name;
  std::size_t ref_poses = 0, est_poses = 0;
  double offset_s = 0;
  bool offset_estimated = false;
  AlignOptions align;
  Similarity transform;
  std::vector<PairError> pairs;
  ErrorStats ape_trans_m;
  std::optional<ErrorStats> ape_rot_deg;
  double rpe_delta = 0;
  RpeUnit rpe_unit = RpeUnit::kMetres;
  ErrorStats rpe_trans_m;
  std::optional<ErrorStats> rpe_rot_deg;
  std::vector<Bin> by_speed, by_accel;
  double cell_m = 0;
  std::vector<GridCell> grid;
};

// kInvalidArgument when no pair associates or the alignment is impossible.
Expected<Evaluation> evaluate(const Trajectory& ref, const Trajectory& est,
                              const EvaluateOptions& options);

}  // namespace vtol::evaluate
