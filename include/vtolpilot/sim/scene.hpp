// Renders what the downward camera sees: a textured ground plane with the landing pad, from a
// given vehicle pose, through the configured lens. Pure (pose and options in, image out); the
// test sets, benchmarks and synthetic flights all come from here.
//
// World frame NED with the ground at z = 0 (the vehicle flies at negative z). Body frame FRD.
// Camera frame: x = image right, y = image down, z = optical axis; the default mount looks
// straight down with image up towards the nose (camera x = body y, camera y = -body x).
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/vision/camera_options.hpp"

namespace vtol {

struct VehiclePose {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();  // body origin in NED
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

struct SceneOptions {
  int width_px = 640;
  int height_px = 480;
  Eigen::Vector2d pad_ne_m = Eigen::Vector2d::Zero();  // pad centre on the ground (north, east)
  double pad_radius_m = 0.75;
  cv::Scalar pad_bgr{40, 40, 200};  // the source design's red disc
  double texture_scale_m = 0.15;    // size of the ground texture's finest blobs
  std::uint32_t texture_seed = 1;
};

// Rotation taking body-frame vectors into NED (Z-Y-X yaw, pitch, roll).
Eigen::Matrix3d rotation_ned_body(double roll_rad, double pitch_rad, double yaw_rad);
// Rotation taking camera-frame vectors into the body frame, mount angles included.
Eigen::Matrix3d rotation_body_camera(const CameraMountOptions& mount);

// Unit ray in the camera frame for pixel (u, v) under the equidistant model r = k·θ, without
// tan(θ), valid to the edge of the field of view; false beyond it. Pixel centres sit at
// integer coordinates (the OpenCV convention).
bool equidistant_ray(const LensOptions& lens, double u_px, double v_px,
                     Eigen::Vector3d& ray_camera);

// The BGR image the camera sees. Pixels outside the field of view are black.
cv::Mat render_view(const SceneOptions& scene, const LensOptions& lens,
                    const CameraMountOptions& mount, const VehiclePose& pose);

}  // namespace vtol
