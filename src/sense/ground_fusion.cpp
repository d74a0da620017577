#include "vtolpilot/sense/ground_fusion.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace vtol {

namespace {

// Points closer together than this (standard deviation across a direction) do not span it.
constexpr double kMinSpreadM = 0.02;

// Least squares z = A·coeffs; returns the coefficients, the residual sum of squares and the
// first diagonal element of (AᵀA)⁻¹ (the intercept's variance per unit noise variance).
struct LinearFit {
  Eigen::VectorXd coeffs;
  double rss = 0.0;
  double intercept_gain = 0.0;
};
LinearFit fit_linear(const Eigen::MatrixXd& a, const Eigen::VectorXd& z) {
  const Eigen::MatrixXd normal = a.transpose() * a;
  LinearFit f;
  f.coeffs = normal.ldlt().solve(a.transpose() * z);
  f.rss = (z - a * f.coeffs).squaredNorm();
  f.intercept_gain = normal.inverse()(0, 0);
  return f;
}

}  // namespace

const char* to_string(GroundFit fit) {
  switch (fit) {
    case GroundFit::kNone:
      return "none";
    case GroundFit::kPoint:
      return "point";
    case GroundFit::kLine:
      return "line";
    case GroundFit::kPlane:
      return "plane";
  }
  return "unknown";
}

Eigen::Matrix3d rotation_level_body(double roll_rad, double pitch_rad) {
  return (Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

GroundEstimate fuse_ground(const SonarOptions& options, const std::vector<SonarRange>& ranges,
                           double roll_rad, double pitch_rad) {
  GroundEstimate e;
  const GroundFusionOptions& o = options.fusion;
  const double cos_tilt = std::cos(roll_rad) * std::cos(pitch_rad);
  if (std::acos(std::clamp(cos_tilt, -1.0, 1.0)) > o.max_tilt_rad) return e;

  const Eigen::Matrix3d R_level_body = rotation_level_body(roll_rad, pitch_rad);
  for (std::size_t i = 0; i < ranges.size() && i < options.legs.size(); ++i) {
    if (!ranges[i].valid()) continue;
    const SonarLegOptions& leg = options.legs[i];
    const Eigen::Vector3d beam_end =
        Eigen::Vector3d(leg.x_m, leg.y_m, leg.z_m) + ranges[i].range_m * Eigen::Vector3d::UnitZ();
    e.points_level.push_back(R_level_body * beam_end);
  }
  const int n = static_cast<int>(e.points_level.size());
  e.legs_used = n;
  if (n == 0) return e;
  e.valid = true;

  Eigen::MatrixXd xy(n, 2);
  Eigen::VectorXd z(n);
  for (int k = 0; k < n; ++k) {
    xy.row(k) = e.points_level[static_cast<std::size_t>(k)].head<2>().transpose();
    z(k) = e.points_level[static_cast<std::size_t>(k)].z();
  }
  const Eigen::Vector2d centroid = xy.colwise().mean().transpose();
  const Eigen::MatrixXd centred = xy.rowwise() - centroid.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> spread((centred.transpose() * centred) /
                                                              static_cast<double>(n));
  // Eigenvalues ascending: [0] across the points' main direction, [1] along it.
  const double spread_across_m = std::sqrt(std::max(0.0, spread.eigenvalues()(0)));
  const double spread_along_m = std::sqrt(std::max(0.0, spread.eigenvalues()(1)));
  const double noise2 = o.leg_sigma_m * o.leg_sigma_m;
  const double slope_tan = std::tan(o.unmodelled_slope_rad);

  if (n >= 3 && spread_across_m >= kMinSpreadM) {
    Eigen::MatrixXd a(n, 3);
    a.col(0).setOnes();
    a.rightCols(2) = xy;
    const LinearFit f = fit_linear(a, z);
    const double b = f.coeffs(1), c = f.coeffs(2);
    const double s2 = n > 3 ? std::max(noise2, f.rss / (n - 3)) : noise2;
    e.fit = GroundFit::kPlane;
    e.height_m = f.coeffs(0);
    e.height_sigma_m = std::sqrt(s2 * f.intercept_gain);
    e.plane_valid = true;
    // Body z along the downward normal (-b, -c, 1)/N: pitch = -atan(b), roll = asin(c/N).
    e.ground_pitch_rad = -std::atan(b);
    e.ground_roll_rad = std::atan2(c, std::sqrt(1.0 + b * b));
    e.normal_up_level = Eigen::Vector3d(b, c, -1.0).normalized();
    e.residual_rms_m = std::sqrt(f.rss / n);
    return e;
  }
  if (n >= 2 && spread_along_m >= kMinSpreadM) {
    Eigen::Vector2d axis = spread.eigenvectors().col(1).normalized();
    if (axis.x() < 0 || (axis.x() == 0 && axis.y() < 0)) axis = -axis;  // forward, else right
    Eigen::MatrixXd a(n, 2);
    a.col(0).setOnes();
    a.col(1) = xy * axis;  // coordinate along the line; the centre projects onto 0
    const LinearFit f = fit_linear(a, z);
    const double s2 = n > 2 ? std::max(noise2, f.rss / (n - 2)) : noise2;
    const double centre_from_line_m = std::abs(Eigen::Vector2d(-axis.y(), axis.x()).dot(centroid));
    const double across_m = slope_tan * centre_from_line_m;
    e.fit = GroundFit::kLine;
    e.height_m = f.coeffs(0);
    e.height_sigma_m = std::sqrt(s2 * f.intercept_gain + across_m * across_m);
    e.axis_valid = true;
    e.axis_level = axis;
    e.axis_slope_rad = std::atan(f.coeffs(1));
    e.residual_rms_m = std::sqrt(f.rss / n);
    return e;
  }
  // One point (or several at one spot): its depth, the ground assumed level around it.
  const double lever_m = slope_tan * centroid.norm();
  e.fit = GroundFit::kPoint;
  e.height_m = z.mean();
  e.height_sigma_m = std::sqrt(noise2 / n + lever_m * lever_m);
  return e;
}

}  // namespace vtol
