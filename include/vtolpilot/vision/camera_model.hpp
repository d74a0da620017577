// The fisheye camera: pixel ↔ unit ray in the camera frame, and where the camera sits on the
// airframe. Two projections, both written in the off-axis angle θ so that they hold up to and
// past 90° (no tan θ anywhere):
//   equidistant      r = k·θ around (cx, cy)                      (the source design's lens)
//   kannala-brandt   θd = θ(1 + k1θ² + k2θ⁴ + k3θ⁶ + k4θ⁸),        (cv::fisheye, no skew)
//                    u = fx·θd·x/ρ + cx,  v = fy·θd·y/ρ + cy,  ρ = √(x² + y²)
// Camera frame: x = image right, y = image down, z = optical axis. Pixel centres sit at integer
// coordinates (the OpenCV convention). Body frame FRD, world NED.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/core/rotation.hpp"
#include "vtolpilot/vision/camera_options.hpp"

namespace vtol {

class CameraModel {
 public:
  enum class Projection { kEquidistant, kKannalaBrandt };

  // lens.model "kannala-brandt" selects the polynomial, anything else (the config only allows
  // "equidistant") the equidistant model.
  CameraModel(const LensOptions& lens, const CameraMountOptions& mount, int width_px,
              int height_px);

  // Unit ray in the camera frame through pixel (u, v); nullopt beyond the field of view (or,
  // for Kannala–Brandt, beyond the angle where its polynomial stops increasing). Pixels outside
  // the image are not refused: the lens does not know where the sensor ends.
  std::optional<Eigen::Vector3d> pixel_to_ray(double u_px, double v_px) const;
  // Pixel of a camera-frame direction (any length > 0); nullopt beyond the field of view.
  std::optional<Eigen::Vector2d> ray_to_pixel(const Eigen::Vector3d& ray_camera) const;

  // Normalised coordinates (x/z, y/z) of the ray through a pixel, as the flow code uses them;
  // nullopt when the ray is more than max_theta_rad off the axis (or beyond the field of view,
  // or at 90° where they do not exist).
  std::optional<Eigen::Vector2d> pixel_to_normalised(double u_px, double v_px,
                                                     double max_theta_rad) const;
  // Pixel of normalised coordinates. Defined for any finite (x, y): a point beyond the field of
  // view (a far-off focus of expansion) is extrapolated along the model, not refused.
  Eigen::Vector2d normalised_to_pixel(const Eigen::Vector2d& xy) const;

  // The direction is within the field of view (θ ≤ max_theta_rad()).
  bool in_fov(const Eigen::Vector3d& ray_camera) const;
  // The pixel lies on the sensor: [-0.5, width - 0.5) × [-0.5, height - 0.5).
  bool in_image(const Eigen::Vector2d& pixel) const;

  // Largest off-axis angle the model maps: half the field of view, or less where the
  // Kannala–Brandt polynomial turns over.
  double max_theta_rad() const { return max_theta_rad_; }
  // Normalised radial distance θd(θ) (equals θ for the equidistant model).
  double distorted_theta(double theta_rad) const;

  // Rotation taking camera-frame vectors into the body frame, and the optical centre in the
  // body frame (both from the mount options).
  const Eigen::Matrix3d& R_body_camera() const { return R_body_camera_; }
  const Eigen::Vector3d& p_body_camera() const { return p_body_camera_; }

  Projection projection() const { return projection_; }
  const LensOptions& lens() const { return lens_; }
  const CameraMountOptions& mount() const { return mount_; }
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  // Focal lengths in use (k, k for the equidistant model).
  double fx_px() const { return fx_px_; }
  double fy_px() const { return fy_px_; }
  // Pixels per normalised unit (or radian) near the optical axis: the mean focal length.
  double scale_px() const { return 0.5 * (fx_px_ + fy_px_); }

  // Rotation taking body-frame vectors into NED (core/rotation.hpp, here for the lens users).
  static Eigen::Matrix3d rotation_ned_body(double roll_rad, double pitch_rad, double yaw_rad) {
    return vtol::rotation_ned_body(roll_rad, pitch_rad, yaw_rad);
  }
  // Rotation taking camera-frame vectors into the body frame: the default downward mount
  // (camera x = body y, camera y = -body x, camera z = body z) followed by the mount's extra
  // roll, pitch and yaw about the body axes.
  static Eigen::Matrix3d rotation_body_camera(const CameraMountOptions& mount);

 private:
  // θ for a normalised radius θd (Newton on the polynomial); nullopt if out of range.
  std::optional<double> undistort_theta(double theta_d) const;

  LensOptions lens_;
  CameraMountOptions mount_;
  int width_px_;
  int height_px_;
  Projection projection_;
  double fx_px_, fy_px_, cx_px_, cy_px_;
  double max_theta_rad_;
  double max_theta_d_;  // θd(max_theta_rad_)
  Eigen::Matrix3d R_body_camera_;
  Eigen::Vector3d p_body_camera_;
};

// How the landing pad (a disc on flat ground) looks from a level vehicle whose body origin is
// height_m above the ground, the pad's centre lateral_offset_m ahead of it along body x. The rim
// is sampled at `samples` points and projected through the model (mount rotation and offset
// included); radii are distances of the projected rim points from their centroid (where a
// circle fit would put the centre), over the points within the field of view.
struct PadAppearance {
  std::vector<Eigen::Vector2d> rim_px;  // projected rim points within the field of view, in order
  int rim_samples = 0;
  Eigen::Vector2d rim_centroid_px = Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> centre_px;  // projection of the pad's centre itself
  double mean_radius_px = 0.0;
  double min_radius_px = 0.0;
  double max_radius_px = 0.0;
  bool whole_pad_in_fov = false;   // every rim sample within the field of view
  bool whole_pad_in_view = false;  // ... and on the sensor
};
PadAppearance pad_apparent_radius_px(const CameraModel& model, double pad_radius_m, double height_m,
                                     double lateral_offset_m, int samples = 180);

}  // namespace vtol
