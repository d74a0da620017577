// Where the pad is relative to the vehicle, from its pixel, the lens, the attitude at the
// frame's exposure and the camera's height above the (flat) ground: the line of sight in the
// body frame, the pad's position in the body frame and, with the vehicle's local position at the
// same time, in local NED. These are what LANDING_TARGET carries to PX4 (local NED x, y, z) and to
// ArduPilot (body FRD x, y, z or angle_x/angle_y + distance). Pure.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "vtolpilot/loop/history.hpp"
#include "vtolpilot/vision/camera_model.hpp"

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

// nullopt when the pixel has no ray, or the ray does not reach the ground (at or above the
// horizon), or the height is not positive.
std::optional<PadTarget> pad_target(const CameraModel& camera, double u_px, double v_px,
                                    const AttitudeSample& attitude, double camera_height_m,
                                    const std::optional<LocalPositionSample>& local);

}  // namespace vtol
