// Geometry both of the pad detector's fits use: the circle fit of a whole outline
// (pad_detector.cpp) and the near-ground fit (pad_near_ground.cpp). Private to src/vision.
#pragma once

#include <algorithm>

#include <Eigen/Dense>

namespace vtol::pad_geometry {

// Rotation whose columns are the axes of a virtual camera looking along `down` (in camera
// coordinates): virtual → camera.
inline Eigen::Matrix3d virtual_level_camera(const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = down.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z.x() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - z.y() * z;
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

// A score clamped to 0..1 (NaN → 0).
inline double clamp01(double x) {
  return std::min(1.0, std::max(0.0, x));
}

}  // namespace vtol::pad_geometry
