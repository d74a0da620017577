#include "vtolpilot/vision/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace vtol {

namespace {

// Slack on the field-of-view edge so that a ray exactly on it survives a round trip.
constexpr double kEdgeSlackRad = 1e-9;

}  // namespace

Eigen::Matrix3d CameraModel::rotation_body_camera(const CameraMountOptions& mount) {
  Eigen::Matrix3d looking_down;
  // Columns: camera x, y, z expressed in the body frame.
  looking_down << 0, -1, 0,  //
      1, 0, 0,               //
      0, 0, 1;
  return rotation_ned_body(mount.roll_rad, mount.pitch_rad, mount.yaw_rad) * looking_down;
}

CameraModel::CameraModel(const LensOptions& lens, const CameraMountOptions& mount, int width_px,
                         int height_px)
    : lens_(lens),
      mount_(mount),
      width_px_(width_px),
      height_px_(height_px),
      projection_(lens.model == "kannala-brandt" ? Projection::kKannalaBrandt
                                                 : Projection::kEquidistant),
      fx_px_(projection_ == Projection::kKannalaBrandt ? lens.fx_px : lens.k_px_per_rad),
      fy_px_(projection_ == Projection::kKannalaBrandt ? lens.fy_px : lens.k_px_per_rad),
      cx_px_(lens.cx_px),
      cy_px_(lens.cy_px),
      max_theta_rad_(0.5 * lens.fov_rad),
      max_theta_d_(0.0),
      R_body_camera_(rotation_body_camera(mount)),
      p_body_camera_(mount.x_m, mount.y_m, mount.z_m) {
  if (projection_ == Projection::kKannalaBrandt) {
    // θd(θ) must increase for the inverse to exist: stop where its slope first reaches zero.
    auto slope = [this](double t) {
      const double t2 = t * t;
      return 1 +
             t2 * (3 * lens_.k1 + t2 * (5 * lens_.k2 + t2 * (7 * lens_.k3 + t2 * 9 * lens_.k4)));
    };
    constexpr int kSteps = 2000;
    const double step = max_theta_rad_ / kSteps;
    for (int i = 1; i <= kSteps; ++i) {
      if (slope(i * step) > 0) continue;
      double lo = (i - 1) * step, hi = i * step;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (slope(mid) > 0 ? lo : hi) = mid;
      }
      max_theta_rad_ = lo;
      break;
    }
  }
  max_theta_d_ = distorted_theta(max_theta_rad_);
}

double CameraModel::distorted_theta(double theta_rad) const {
  if (projection_ == Projection::kEquidistant) return theta_rad;
  const double t2 = theta_rad * theta_rad;
  return theta_rad * (1 + t2 * (lens_.k1 + t2 * (lens_.k2 + t2 * (lens_.k3 + t2 * lens_.k4))));
}

std::optional<double> CameraModel::undistort_theta(double theta_d) const {
  if (theta_d > max_theta_d_ + kEdgeSlackRad) return std::nullopt;
  if (projection_ == Projection::kEquidistant) return std::min(theta_d, max_theta_rad_);
  // Newton kept inside a bracket: θd(θ) increases on [0, max_theta], so bisection always works
  // where a Newton step would leave it.
  double lo = 0.0, hi = max_theta_rad_;
  double theta = std::min(theta_d, hi);
  for (int i = 0; i < 50; ++i) {
    const double f = distorted_theta(theta) - theta_d;
    if (std::abs(f) < 1e-14) break;
    (f > 0 ? hi : lo) = theta;
    const double t2 = theta * theta;
    const double df =
        1 + t2 * (3 * lens_.k1 + t2 * (5 * lens_.k2 + t2 * (7 * lens_.k3 + t2 * 9 * lens_.k4)));
    double next = df > 0 ? theta - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - theta) < 1e-15) {
      theta = next;
      break;
    }
    theta = next;
  }
  return theta;
}

std::optional<Eigen::Vector3d> CameraModel::pixel_to_ray(double u_px, double v_px) const {
  // Normalised coordinates: (mx, my) = θd·(x, y)/ρ.
  const double mx = (u_px - cx_px_) / fx_px_;
  const double my = (v_px - cy_px_) / fy_px_;
  const double theta_d = std::hypot(mx, my);
  const std::optional<double> theta = undistort_theta(theta_d);
  if (!theta) return std::nullopt;
  if (theta_d < 1e-15) return Eigen::Vector3d::UnitZ();
  const double s = std::sin(*theta) / theta_d;
  return Eigen::Vector3d(s * mx, s * my, std::cos(*theta));
}

std::optional<Eigen::Vector2d> CameraModel::ray_to_pixel(const Eigen::Vector3d& ray_camera) const {
  const double rho = std::hypot(ray_camera.x(), ray_camera.y());
  if (rho == 0.0 && !(ray_camera.z() > 0)) return std::nullopt;  // zero, or straight back
  const double theta = std::atan2(rho, ray_camera.z());
  if (theta > max_theta_rad_ + kEdgeSlackRad) return std::nullopt;
  if (rho == 0.0) return Eigen::Vector2d(cx_px_, cy_px_);
  const double scale = distorted_theta(theta) / rho;
  return Eigen::Vector2d(cx_px_ + fx_px_ * scale * ray_camera.x(),
                         cy_px_ + fy_px_ * scale * ray_camera.y());
}

std::optional<Eigen::Vector2d> CameraModel::pixel_to_normalised(double u_px, double v_px,
                                                                double max_theta_rad) const {
  const std::optional<Eigen::Vector3d> ray = pixel_to_ray(u_px, v_px);
  if (!ray) return std::nullopt;
  // cos θ of the limit, kept short of 90° where x/z and y/z blow up.
  const double min_cos = std::cos(std::min(max_theta_rad, 89.0 * M_PI / 180.0));
  if (!(ray->z() >= min_cos - kEdgeSlackRad)) return std::nullopt;
  return Eigen::Vector2d(ray->x() / ray->z(), ray->y() / ray->z());
}

Eigen::Vector2d CameraModel::normalised_to_pixel(const Eigen::Vector2d& xy) const {
  const double rho = xy.norm();
  if (rho < 1e-15) return Eigen::Vector2d(cx_px_, cy_px_);
  const double scale = distorted_theta(std::atan(rho)) / rho;
  return Eigen::Vector2d(cx_px_ + fx_px_ * scale * xy.x(), cy_px_ + fy_px_ * scale * xy.y());
}

bool CameraModel::in_fov(const Eigen::Vector3d& ray_camera) const {
  const double rho = std::hypot(ray_camera.x(), ray_camera.y());
  if (rho == 0.0) return ray_camera.z() > 0;
  return std::atan2(rho, ray_camera.z()) <= max_theta_rad_ + kEdgeSlackRad;
}

bool CameraModel::in_image(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= -0.5 && pixel.x() < width_px_ - 0.5 && pixel.y() >= -0.5 &&
         pixel.y() < height_px_ - 0.5;
}

}  // namespace vtol

namespace vtol {

PadAppearance pad_apparent_radius_px(const CameraModel& model, double pad_radius_m, double height_m,
                                     double lateral_offset_m, int samples) {
  PadAppearance out;
  out.rim_samples = std::max(samples, 3);
  // Level vehicle: the ground is the body plane z = height_m (body z points down).
  const Eigen::Matrix3d R_camera_body = model.R_body_camera().transpose();
  auto project = [&](double x_body_m, double y_body_m) {
    const Eigen::Vector3d p_body(x_body_m, y_body_m, height_m);
    return model.ray_to_pixel(R_camera_body * (p_body - model.p_body_camera()));
  };
  out.centre_px = project(lateral_offset_m, 0.0);
  bool all_in_image = true;
  for (int i = 0; i < out.rim_samples; ++i) {
    const double phi = 2 * M_PI * i / out.rim_samples;
    const std::optional<Eigen::Vector2d> px =
        project(lateral_offset_m + pad_radius_m * std::cos(phi), pad_radius_m * std::sin(phi));
    if (!px) continue;
    all_in_image = all_in_image && model.in_image(*px);
    out.rim_px.push_back(*px);
  }
  out.whole_pad_in_fov = static_cast<int>(out.rim_px.size()) == out.rim_samples;
  out.whole_pad_in_view = out.whole_pad_in_fov && all_in_image;
  if (out.rim_px.size() < 3) return out;
  for (const Eigen::Vector2d& p : out.rim_px) out.rim_centroid_px += p;
  out.rim_centroid_px /= static_cast<double>(out.rim_px.size());
  out.min_radius_px = std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (const Eigen::Vector2d& p : out.rim_px) {
    const double r = (p - out.rim_centroid_px).norm();
    sum += r;
    out.min_radius_px = std::min(out.min_radius_px, r);
    out.max_radius_px = std::max(out.max_radius_px, r);
  }
  out.mean_radius_px = sum / static_cast<double>(out.rim_px.size());
  return out;
}

}  // namespace vtol
