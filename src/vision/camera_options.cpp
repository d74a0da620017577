#include "vtolpilot/vision/camera_options.hpp"

#include <cmath>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, LensOptions& o) {
  s.choice("model", o.model, {"equidistant", "kannala-brandt"}, "Lens projection model");
  s.number("k", o.k_px_per_rad, Dimension::kPixelsPerRadian, 10, 5000,
           "Equidistant scale k in r = k·θ (203 px/rad for the source design's lens at 640×480)");
  s.number("cx", o.cx_px, Dimension::kPixels, 0, 8192, "Principal point, horizontal");
  s.number("cy", o.cy_px, Dimension::kPixels, 0, 8192, "Principal point, vertical");
  s.number("fx", o.fx_px, Dimension::kPixels, 10, 5000, "Kannala–Brandt focal length x");
  s.number("fy", o.fy_px, Dimension::kPixels, 10, 5000, "Kannala–Brandt focal length y");
  s.number("k1", o.k1, Dimension::kRatio, -10, 10, "Kannala–Brandt θ³ coefficient");
  s.number("k2", o.k2, Dimension::kRatio, -10, 10, "Kannala–Brandt θ⁵ coefficient");
  s.number("k3", o.k3, Dimension::kRatio, -10, 10, "Kannala–Brandt θ⁷ coefficient");
  s.number("k4", o.k4, Dimension::kRatio, -10, 10, "Kannala–Brandt θ⁹ coefficient");
  s.number("fov", o.fov_rad, Dimension::kAngle, 10 * M_PI / 180, 240 * M_PI / 180,
           "Full field of view");
}

void describe(config::Schema& s, CameraMountOptions& o) {
  const double limit = M_PI;
  s.number("roll", o.roll_rad, Dimension::kAngle, -limit, limit, "Mount rotation about body x");
  s.number("pitch", o.pitch_rad, Dimension::kAngle, -limit, limit, "Mount rotation about body y");
  s.number("yaw", o.yaw_rad, Dimension::kAngle, -limit, limit, "Mount rotation about body z");
  s.number("x", o.x_m, Dimension::kLength, -5, 5, "Optical centre, body x (forward)");
  s.number("y", o.y_m, Dimension::kLength, -5, 5, "Optical centre, body y (right)");
  s.number("z", o.z_m, Dimension::kLength, -5, 5, "Optical centre, body z (down)");
}

}  // namespace vtol
