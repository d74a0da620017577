// Landing-pad detection: a red disc on the ground seen by the downward fisheye.
//   1. search region: a window around the last detection (tracking) or the circular ROI;
//   2. HSV threshold (hue wrap-around for red) ∧ circular ROI around the principal point (the
//      rim of the fisheye is rejected), morphological open + close;
//   3. candidates: the mask's connected blobs (outer contours) whose area is plausible for the
//      pad anywhere in the ROI at the known height (else the whole min–max height range),
//      largest first. No shape is assumed in the image: off axis the fisheye squeezes the disc
//      into an egg-shaped ellipse (radial/tangential ≈ cos θ · θ / sin θ, 0.6 at 60°);
//   4. "down" for each blob: the attitude's when given; else the outline's own ground tilt —
//      the normal of the circular sections of the cone of its rays (a conic fit, two mirror
//      solutions), the one nearest the mount's down, used if within level_prior_tilt of it;
//   5. the outline on the ground: the blob's contour turned into rays and seen by a virtual
//      camera looking along down (the ground plane scaled by 1/h, where the pad is an exact
//      circle), fitted with a circle; validated against the predicted outline, that circle
//      projected back through the lens: the fit's residual (circularity on the ground), the
//      implied height R/ρ against the given one (or the plausible range) and the colour fill of
//      the predicted outline; the centre is the fitted ground centre projected back;
//   6. the best candidate: with a height the most confident, without one the one implying the
//      lowest height (all candidates lie on one ground, and there the pad is the largest red
//      disc); but when the caller says where the pad is expected (a ray) and the nearest
//      candidate to it lies more than a pad's diameter from that best one (two pads, one a
//      decoy, not pieces of one), the nearest; tracking window with jump rejection as before.
// Near the ground (standing on the pad, the last metre of a landing) the pad fills the view and
// has no whole outline; when the above finds nothing and both a height and "down" are given, a
// fallback works on the ground plane instead (pad_near_ground.cpp):
//   a. the colour mask on a sparse pixel grid (every near_ground_step_px) within the ROI;
//   b. if red covers at least fill_min_fraction of the grid, each grid ray is intersected with
//      the ground (the given height along down); the red/non-red boundaries inside the view are
//      points of the pad's rim;
//   c. the centre: a fit of a circle of the pad's radius to the rim points, started from the
//      red points' centroid (the centroid alone, biased towards the camera when the disc is cut
//      by the edge of the view, when fewer than a dozen rim points are visible);
//   d. accepted when the rim fit's residual is small and the red grid points agree with the
//      fitted disc (intersection over union), i.e. the red is a disc of the pad's size.
// Pure: image, time stamp, optional height and attitude in; a result out (the caller measures
// how long it took). The tracking state is the only memory.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/vision/camera_model.hpp"
#include "vtolpilot/vision/hsv.hpp"

namespace vtol {

struct DetectorOptions {
  std::string hsv_profile = "indoor";  // the active profile, by name
  std::vector<HsvProfile> hsv_profiles = default_hsv_profiles();
  double pad_radius_m = 0.75;
  double roi_radius_px = 235.0;  // circular ROI around the principal point
  double min_height_m = 0.5;     // plausible heights when none is given
  double max_height_m = 10.0;
  double height_tolerance = 0.3;  // fraction: given height → radius bounds and consistency
  int morph_kernel_px = 5;
  double min_fill = 0.8;                 // fraction of the predicted outline covered by the mask
  double max_fit_residual = 0.06;        // RMS ground-circle fit residual / radius (circularity)
  double level_prior_tilt_rad = 0.2618;  // no attitude: how far down may be from the mount's
  double min_confidence = 0.5;
  double track_window_radii = 2.5;  // tracking window half-size, in pad radii (+ 20 px)
  double max_jump_px = 60.0;        // larger moves between tracked frames are rejected...
  int jump_confirm_frames = 3;      // ...unless seen this many frames running
  TimeUs track_timeout_us = 500'000;
  // Near-ground fallback (only with a known height and down direction).
  bool near_ground = true;
  double near_ground_max_height_m = 2.0;       // not tried above this camera height
  int near_ground_step_px = 4;                 // grid spacing of the sampled pixels
  double fill_min_fraction = 0.3;              // red fraction of the usable grid samples needed
  double near_ground_min_iou = 0.8;            // red samples vs the fitted disc (within the view)
  double near_ground_max_rim_residual = 0.06;  // RMS rim-fit residual / pad radius
};
void describe(config::Schema& s, DetectorOptions& o);

struct PadDetection {
  enum class Method {
    kNone,        // not found
    kCircleFit,   // the pad's whole outline fitted with a circle on the ground
    kNearGround,  // the near-ground fallback: the pad fills the view
  };
  bool found = false;
  Method method = Method::kNone;
  double u_px = 0.0, v_px = 0.0;  // pad centre (projection of the pad's centre point)
  // Mean distance of the blob contour from (u, v); near the ground: of the fitted rim's
  // projection, over the part within the field of view (larger than the image can show).
  double r_px = 0.0;
  double confidence = 0.0;  // 0..1
  // Height implied by the fitted size (0 when not found); near the ground: the given height.
  double height_m = 0.0;
  bool tracked = false;        // found in the tracking window
  bool jump_rejected = false;  // a candidate was found but rejected as a jump
  TimeUs t_us = 0;
  // The pad's mask outline (full-image coordinates); near the ground: the fitted rim's
  // projection, where it falls on the sensor.
  std::vector<cv::Point> contour;
};

class PadDetector {
 public:
  // Fails when the active profile is not among the profiles.
  static Expected<PadDetector> create(const DetectorOptions& options, const LensOptions& lens,
                                      const CameraMountOptions& mount, int width_px = 640,
                                      int height_px = 480);

  // height_m: camera height above the ground, when known (sonar). down_camera: the gravity
  // direction in the camera frame (from the attitude), else the mount's straight down.
  // expected_ray_camera: the direction in the camera frame where the pad should be, when known;
  // of two pad-like discs more than a pad's diameter apart the one nearest it on the ground.
  PadDetection detect(const cv::Mat& bgr, TimeUs t_us, const std::optional<double>& height_m,
                      const std::optional<Eigen::Vector3d>& down_camera = std::nullopt,
                      const std::optional<Eigen::Vector3d>& expected_ray_camera = std::nullopt);

  // The colour ∧ ROI mask of the whole frame after morphology (for annotation and tools).
  cv::Mat mask(const cv::Mat& bgr) const;
  void reset_tracking() { track_ = Track{}; }

  // Area bounds in px² of the pad's blob for a height range, anywhere within the ROI.
  std::pair<double, double> blob_area_bounds_px(double min_height_m, double max_height_m) const;

  const DetectorOptions& options() const { return options_; }
  const HsvProfile& profile() const { return profile_; }
  const CameraModel& camera() const { return camera_; }

 private:
  PadDetector(const DetectorOptions& options, const HsvProfile& profile, const CameraModel& camera);

  struct Candidate {
    bool ok = false;
    double u_px = 0, v_px = 0, r_px = 0, confidence = 0, height_m = 0;
    bool near_ground = false;
    std::vector<cv::Point> contour;
  };
  Candidate search(const cv::Mat& bgr, const cv::Rect& region,
                   const std::optional<double>& height_m, const Eigen::Vector3d& down_camera,
                   bool attitude_known, const std::optional<Eigen::Vector3d>& expected) const;
  void region_mask(const cv::Mat& bgr, const cv::Rect& region, cv::Mat& mask) const;
  Candidate validate(const cv::Mat& mask, const cv::Rect& region,
                     const std::vector<cv::Point>& blob, const std::optional<double>& height_m,
                     const Eigen::Vector3d& prior_down, bool attitude_known) const;
  Candidate near_ground(const cv::Mat& bgr, double height_m,
                        const Eigen::Vector3d& down_camera) const;

  struct Track {
    bool active = false;
    TimeUs t_us = 0;
    double u_px = 0, v_px = 0, r_px = 0;
    int jump_count = 0;
    double jump_u_px = 0, jump_v_px = 0;
  };

  DetectorOptions options_;
  HsvProfile profile_;
  CameraModel camera_;
  cv::Mat roi_mask_;  // full frame, 255 inside the circular ROI
  cv::Rect roi_rect_;
  // The near-ground grid: pixel (x·step, y·step) for grid cell (x, y); its unit ray, zero where
  // outside the ROI or the field of view.
  cv::Mat grid_usable_;  // CV_8U, 255 where usable
  std::vector<Eigen::Vector3d> grid_rays_;
  Track track_;
};

}  // namespace vtol
