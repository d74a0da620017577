// Fusion of the valid sonar legs into the height above the ground at the vehicle centre and the
// ground's slope. Pure: the legs' readings and the attitude in, the estimate out.
//
// Each beam runs along body z from its leg's position. With the attitude (roll, pitch; yaw does
// not matter) the leg position p and the beam end p + r·e_z are rotated into the level frame L:
// origin at the body origin, x forward along the heading, y right, z down along gravity. The
// beam ends are ground points; a plane z = a + b·x + c·y through them gives the height at the
// centre, a (vertical distance from the body origin down to the ground), and the slope.
//
// Degradation with the number of valid legs n:
//   n ≥ 4  least-squares plane; the residual's RMS is reported and widens the height's sigma
//   n = 3  the exact plane through the three points
//   n = 2  (or n ≥ 3 on one line) the line through the points: the height where the line passes
//          closest to the centre (the mean of the two for legs symmetric about the centre), the
//          slope along that line only; across it the ground is assumed level, with
//          unmodelled_slope × the centre's distance from the line added to the sigma
//   n = 1  that point's depth, ground assumed level, no slope
//   n = 0  (or tilt beyond max_tilt) no estimate
#pragma once

#include <vector>

#include <Eigen/Core>

#include "vtolpilot/sense/sonar.hpp"

namespace vtol {

enum class GroundFit { kNone, kPoint, kLine, kPlane };
const char* to_string(GroundFit fit);

struct GroundEstimate {
  bool valid = false;  // a height is known
  int legs_used = 0;
  GroundFit fit = GroundFit::kNone;
  double height_m = 0.0;        // body origin above the ground along gravity
  double height_sigma_m = 0.0;  // its 1σ from leg noise, plane residual and unmodelled slope
  // kPlane: the attitude the vehicle would have standing on the ground (roll: right side lower,
  // pitch: nose higher, as FRD Euler angles) and the ground's upward normal in L.
  bool plane_valid = false;
  double ground_roll_rad = 0.0;
  double ground_pitch_rad = 0.0;
  Eigen::Vector3d normal_up_level = -Eigen::Vector3d::UnitZ();
  double residual_rms_m = 0.0;  // n ≥ 4: RMS distance (vertical) of the points from the plane
  // kLine: the horizontal direction of the legs' line in L and the ground's inclination along
  // it (positive: the ground falls away, i.e. lies deeper, towards +axis).
  bool axis_valid = false;
  Eigen::Vector2d axis_level = Eigen::Vector2d::UnitX();
  double axis_slope_rad = 0.0;
  std::vector<Eigen::Vector3d> points_level;  // the ground points used, in L
};

// Rotation from the body frame (FRD) to the level frame L for roll and pitch (ZYX, yaw 0).
Eigen::Matrix3d rotation_level_body(double roll_rad, double pitch_rad);

// ranges in the order of options.legs (SonarFilter output); only valid() legs are used.
GroundEstimate fuse_ground(const SonarOptions& options, const std::vector<SonarRange>& ranges,
                           double roll_rad, double pitch_rad);

}  // namespace vtol
