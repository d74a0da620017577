// Lens model and mounting of the camera, as configured. Body frame is FRD (x forward, y right,
// z down); the mount rotation takes camera-frame vectors into the body frame (R_body_camera).
#pragma once

#include <string>

#include "vtolpilot/config/schema.hpp"

namespace vtol {

struct LensOptions {
  std::string model = "equidistant";  // equidistant (r = k·θ) | kannala-brandt (cv::fisheye)
  double k_px_per_rad = 203.0;        // equidistant scale: image radius per radian off-axis
  double cx_px = 320.0;               // principal point
  double cy_px = 240.0;
  double fx_px = 203.0;  // kannala-brandt focal lengths
  double fy_px = 203.0;
  double k1 = 0.0, k2 = 0.0, k3 = 0.0, k4 = 0.0;  // kannala-brandt distortion coefficients
  double fov_rad = 175.0 * 3.14159265358979323846 / 180.0;  // full field of view
};
void describe(config::Schema& s, LensOptions& o);

struct CameraMountOptions {
  // Camera looking straight down with image "up" towards the nose: camera x = body y (right),
  // camera y = -body x, camera z = body z. Extra rotation about the body axes on top of that.
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  double x_m = 0.0;  // optical centre in the body frame
  double y_m = 0.0;
  double z_m = 0.0;
};
void describe(config::Schema& s, CameraMountOptions& o);

}  // namespace vtol
