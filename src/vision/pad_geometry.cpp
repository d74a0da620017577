#include "vtolpilot/vision/pad_geometry.hpp"

#include <cmath>

namespace vtol {

std::optional<PadTarget> pad_target(const CameraModel& camera, double u_px, double v_px,
                                    const AttitudeSample& attitude, double camera_height_m,
                                    const std::optional<LocalPositionSample>& local) {
  if (!(camera_height_m > 0)) return std::nullopt;
  const std::optional<Eigen::Vector3d> ray_camera = camera.pixel_to_ray(u_px, v_px);
  if (!ray_camera) return std::nullopt;
  const Eigen::Matrix3d R_ned_body =
      CameraModel::rotation_ned_body(attitude.roll_rad, attitude.pitch_rad, attitude.yaw_rad);
  const Eigen::Vector3d los_body = camera.R_body_camera() * *ray_camera;
  const Eigen::Vector3d los_ned = R_ned_body * los_body;
  if (!(los_ned.z() > 1e-3)) return std::nullopt;  // the ground is never reached
  // Camera → pad along the ray until it has come down camera_height_m.
  const double range_m = camera_height_m / los_ned.z();
  PadTarget t;
  t.los_body = los_body;
  t.p_body_m = camera.p_body_camera() + range_m * los_body;
  t.distance_m = t.p_body_m.norm();
  t.angle_x_rad = std::atan2(los_body.y(), los_body.z());
  t.angle_y_rad = std::atan2(-los_body.x(), los_body.z());
  if (local) t.p_ned_m = local->p_ned_m + R_ned_body * t.p_body_m;
  return t;
}

}  // namespace vtol
