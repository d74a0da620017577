// Lenses the vision tests share.
#pragma once

#include <cmath>

#include "vtolpilot/vision/camera_options.hpp"

namespace vtol::test {

// A calibrated-style fisheye: Kannala–Brandt with mild polynomial terms, fx ≠ fy and an
// off-centre principal point, as a real calibration would give.
inline LensOptions kannala_brandt_lens(double fov_deg = 175.0) {
  LensOptions lens;
  lens.model = "kannala-brandt";
  lens.fx_px = 221.0;
  lens.fy_px = 218.5;
  lens.cx_px = 323.7;
  lens.cy_px = 236.2;
  lens.k1 = 0.035;
  lens.k2 = -0.012;
  lens.k3 = 0.004;
  lens.k4 = -0.0007;
  lens.fov_rad = fov_deg * M_PI / 180.0;
  return lens;
}

}  // namespace vtol::test
