// Where the pad is relative to the vehicle, as the vision stage measured it at a frame's
// exposure: the line of sight and position in the body frame and, when the vehicle's local
// position was known, in local NED. What LANDING_TARGET carries (vision/pad_geometry.hpp makes it).
#pragma once

#include <optional>

#include <Eigen/Core>

namespace vtol {

struct PadTarget {
  Eigen::Vector3d los_body = Eigen::Vector3d::UnitZ();  // unit line of sight, camera → pad, FRD
  Eigen::Vector3d p_body_m = Eigen::Vector3d::Zero();   // pad centre from the body origin, FRD
  double distance_m = 0.0;                              // |p_body_m|
  // Angles of the line of sight as a downward camera with image x to the right (body y) and
  // image y to the rear (−body x) sees them: the LANDING_TARGET angle_x/angle_y convention
  // (ArduPilot rebuilds the line of sight as (−tan angle_y, tan angle_x, 1)).
  double angle_x_rad = 0.0;
  double angle_y_rad = 0.0;
  std::optional<Eigen::Vector3d> p_ned_m;  // pad centre in local NED, when the position is known
};

}  // namespace vtol
