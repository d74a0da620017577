#include "vtolpilot/sim/scene.hpp"

#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace vtol {

Eigen::Matrix3d rotation_ned_body(double roll_rad, double pitch_rad, double yaw_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d rotation_body_camera(const CameraMountOptions& mount) {
  Eigen::Matrix3d looking_down;
  // Columns: camera x, y, z expressed in the body frame.
  looking_down << 0, -1, 0,  //
      1, 0, 0,               //
      0, 0, 1;
  return rotation_ned_body(mount.roll_rad, mount.pitch_rad, mount.yaw_rad) * looking_down;
}

bool equidistant_ray(const LensOptions& lens, double u_px, double v_px,
                     Eigen::Vector3d& ray_camera) {
  const double dx = u_px - lens.cx_px;
  const double dy = v_px - lens.cy_px;
  const double r = std::hypot(dx, dy);
  const double theta = r / lens.k_px_per_rad;
  if (theta > 0.5 * lens.fov_rad) return false;
  if (r < 1e-12) {
    ray_camera = Eigen::Vector3d::UnitZ();
    return true;
  }
  const double s = std::sin(theta) / r;
  ray_camera = Eigen::Vector3d(s * dx, s * dy, std::cos(theta));
  return true;
}

namespace {

// Integer hash → [0, 1): deterministic value noise without any global generator.
double hash01(std::int64_t x, std::int64_t y, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL ^
                    (static_cast<std::uint64_t>(seed) << 32);
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDULL;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ULL;
  h ^= h >> 33;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double value_noise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = hash01(ix, iy, seed), b = hash01(ix + 1, iy, seed);
  const double c = hash01(ix, iy + 1, seed), d = hash01(ix + 1, iy + 1, seed);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

// Grass-and-soil ground: three octaves of value noise, greenish grey.
cv::Vec3b ground_colour(double north_m, double east_m, const SceneOptions& scene) {
  double n = 0, amplitude = 0.5, scale = 1.0 / scene.texture_scale_m;
  for (int octave = 0; octave < 3; ++octave) {
    n += amplitude * value_noise(north_m * scale, east_m * scale,
                                 scene.texture_seed + static_cast<std::uint32_t>(octave));
    amplitude *= 0.5;
    scale *= 2.3;
  }
  const double level = 60 + 110 * n;  // 60..~156
  return cv::Vec3b(cv::saturate_cast<uchar>(level * 0.75), cv::saturate_cast<uchar>(level * 1.05),
                   cv::saturate_cast<uchar>(level * 0.85));
}

}  // namespace

cv::Mat render_view(const SceneOptions& scene, const LensOptions& lens,
                    const CameraMountOptions& mount, const VehiclePose& pose) {
  cv::Mat image(scene.height_px, scene.width_px, CV_8UC3, cv::Scalar(0, 0, 0));
  const Eigen::Matrix3d R_ned_camera =
      rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad) * rotation_body_camera(mount);
  const Eigen::Vector3d p_camera_ned =
      pose.p_ned_m + rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad) *
                         Eigen::Vector3d(mount.x_m, mount.y_m, mount.z_m);
  const double r2_pad = scene.pad_radius_m * scene.pad_radius_m;
  const cv::Vec3b pad(static_cast<uchar>(scene.pad_bgr[0]), static_cast<uchar>(scene.pad_bgr[1]),
                      static_cast<uchar>(scene.pad_bgr[2]));
  for (int v = 0; v < image.rows; ++v) {
    auto* row = image.ptr<cv::Vec3b>(v);
    for (int u = 0; u < image.cols; ++u) {
      Eigen::Vector3d ray_camera;
      if (!equidistant_ray(lens, u, v, ray_camera)) continue;
      const Eigen::Vector3d ray_ned = R_ned_camera * ray_camera;
      if (ray_ned.z() <= 1e-6) continue;  // at or above the horizon: sky, left black
      const double t = -p_camera_ned.z() / ray_ned.z();
      const double north = p_camera_ned.x() + t * ray_ned.x();
      const double east = p_camera_ned.y() + t * ray_ned.y();
      const double dn = north - scene.pad_ne_m.x(), de = east - scene.pad_ne_m.y();
      row[u] = dn * dn + de * de <= r2_pad ? pad : ground_colour(north, east, scene);
    }
  }
  return image;
}

}  // namespace vtol
