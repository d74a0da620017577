// The pad detector's near-ground fallback (PadDetector::near_ground; steps a–d of
// pad_detector.hpp): with the pad filling the view there is no whole outline to fit, so a sparse
// grid of the colour mask is put on the ground plane (each pixel's ray to the given height along
// "down"), the red/non-red boundaries there are the visible rim, and a circle of the pad's radius
// is fitted to them (Gauss–Newton with a prior on the radius, one pass of outlier rejection),
// started from the red points' centroid, which is the answer when too little rim is visible.
// Accepted when the fit's residual is small, its radius agrees with the height, and the red grid
// points are the fitted disc (intersection over union).
#include "vtolpilot/vision/pad_detector.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "pad_fit.hpp"

namespace vtol {

namespace {

using pad_geometry::clamp01;
using pad_geometry::virtual_level_camera;

// Near-ground rays more than ~84° from down meet the ground too far away (and too obliquely)
// to be worth anything.
constexpr double kMinRayDown = 0.1;
constexpr std::size_t kMinRimPoints = 12;

// Circle fit to the rim points (Gauss–Newton on the radial residuals) with a prior on the
// radius: the ground points scale with the given height, which may be off by some per cent.
// A long arc fixes the radius itself; a short one leans on the prior, which keeps the centre
// from sliding along the arc.
constexpr double kRimPointSigma = 0.02;    // rim point scatter / pad radius (grid quantisation)
constexpr double kRadiusPriorSigma = 0.1;  // relative uncertainty of the apparent radius

struct RimFit {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double rms_residual = 0.0;
};
RimFit fit_rim(const std::vector<Eigen::Vector2d>& pts, double radius,
               const Eigen::Vector2d& start) {
  RimFit fit;
  fit.centre = start;
  fit.radius = radius;
  const double w_prior = std::pow(kRimPointSigma / kRadiusPriorSigma, 2);  // data weight 1
  for (int iter = 0; iter < 20; ++iter) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const auto& p : pts) {
      const Eigen::Vector2d d = fit.centre - p;
      const double n = d.norm();
      if (n < 1e-9) continue;
      const Eigen::Vector3d g(d.x() / n, d.y() / n, -1.0);
      A += g * g.transpose();
      b += g * (n - fit.radius);
    }
    A(2, 2) += w_prior;
    b(2) += w_prior * (fit.radius - radius);
    const Eigen::Vector3d step = -A.ldlt().solve(b);
    if (!step.allFinite()) break;
    fit.centre += step.head<2>();
    fit.radius = std::max(0.1 * radius, fit.radius + step.z());
    if (step.norm() < 1e-6 * radius) break;
  }
  double ss = 0;
  for (const auto& p : pts) {
    const double e = (p - fit.centre).norm() - fit.radius;
    ss += e * e;
  }
  fit.rms_residual = pts.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(pts.size()));
  return fit;
}

}  // namespace

PadDetector::Candidate PadDetector::near_ground(const cv::Mat& bgr, double height_m,
                                                const Eigen::Vector3d& down_camera) const {
  Candidate out;
  const int step = std::max(1, options_.near_ground_step_px);
  const int gw = grid_usable_.cols, gh = grid_usable_.rows;
  // The sampled pixels as a small image, thresholded like the full mask.
  cv::Mat small(gh, gw, CV_8UC3);
  for (int gy = 0; gy < gh; ++gy) {
    const cv::Vec3b* src = bgr.ptr<cv::Vec3b>(gy * step);
    cv::Vec3b* dst = small.ptr<cv::Vec3b>(gy);
    for (int gx = 0; gx < gw; ++gx) dst[gx] = src[gx * step];
  }
  cv::Mat hsv, red;
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
  hsv_threshold(hsv, profile_, red);

  // Every usable sample's ray meets the ground at height_m along down; points in a level frame
  // (x, y on the ground, z = down) whose origin is the camera.
  const Eigen::Matrix3d R_cam_ground = virtual_level_camera(down_camera);
  std::vector<Eigen::Vector2d> ground(grid_rays_.size(), Eigen::Vector2d::Zero());
  cv::Mat usable = cv::Mat::zeros(gh, gw, CV_8U);
  for (int gy = 0; gy < gh; ++gy) {
    const uchar* grid = grid_usable_.ptr<uchar>(gy);
    uchar* use = usable.ptr<uchar>(gy);
    for (int gx = 0; gx < gw; ++gx) {
      if (grid[gx] == 0) continue;
      const std::size_t i = static_cast<std::size_t>(gy) * gw + gx;
      const Eigen::Vector3d rg = R_cam_ground.transpose() * grid_rays_[i];
      if (rg.z() <= kMinRayDown) continue;
      ground[i] = (height_m / rg.z()) * rg.head<2>();
      use[gx] = 255;
    }
  }
  cv::bitwise_and(red, usable, red);
  // Noise specks are neither pad nor rim.
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::morphologyEx(red, red, cv::MORPH_OPEN, kernel);
  cv::morphologyEx(red, red, cv::MORPH_CLOSE, kernel);
  cv::bitwise_and(red, usable, red);

  long n_usable = 0, n_red = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> rim;
  for (int gy = 0; gy < gh; ++gy) {
    const uchar* use = usable.ptr<uchar>(gy);
    const uchar* r = red.ptr<uchar>(gy);
    const uchar* use_below = gy + 1 < gh ? usable.ptr<uchar>(gy + 1) : nullptr;
    const uchar* r_below = gy + 1 < gh ? red.ptr<uchar>(gy + 1) : nullptr;
    for (int gx = 0; gx < gw; ++gx) {
      if (use[gx] == 0) continue;
      const std::size_t i = static_cast<std::size_t>(gy) * gw + gx;
      ++n_usable;
      if (r[gx] != 0) {
        ++n_red;
        centroid += ground[i];
      }
      // A colour change between two usable neighbours is the pad's rim (the edge of the view
      // is not).
      if (gx + 1 < gw && use[gx + 1] != 0 && (r[gx] != 0) != (r[gx + 1] != 0))
        rim.push_back(0.5 * (ground[i] + ground[i + 1]));
      if (use_below != nullptr && use_below[gx] != 0 && (r[gx] != 0) != (r_below[gx] != 0))
        rim.push_back(0.5 * (ground[i] + ground[i + gw]));
    }
  }
  if (n_usable == 0 || n_red < options_.fill_min_fraction * static_cast<double>(n_usable))
    return out;
  centroid /= static_cast<double>(n_red);

  // The centroid of the visible part is pulled towards the camera when the view cuts the disc;
  // the rim, where visible, places the disc itself.
  Eigen::Vector2d centre = centroid;
  double R = options_.pad_radius_m;  // the disc's radius on the ground at the given height
  const bool rim_fit = rim.size() >= kMinRimPoints;
  double residual = 0.0;
  if (rim_fit) {
    RimFit fit = fit_rim(rim, R, centroid);
    const double gate = std::max(3.0 * fit.rms_residual, kRimPointSigma * R);
    std::vector<Eigen::Vector2d> kept;
    kept.reserve(rim.size());
    for (const auto& p : rim) {
      if (std::abs((p - fit.centre).norm() - fit.radius) <= gate) kept.push_back(p);
    }
    if (kept.size() >= kMinRimPoints && kept.size() < rim.size())
      fit = fit_rim(kept, R, fit.centre);
    residual = fit.rms_residual / fit.radius;
    if (residual > options_.near_ground_max_rim_residual) return out;
    // The fitted size is the height's check, as for the circle fit.
    if (std::abs(fit.radius / R - 1.0) > options_.height_tolerance) return out;
    centre = fit.centre;
    R = fit.radius;
  }

  // The red samples must be the fitted disc, as far as the view shows it.
  long inter = 0, uni = 0;
  for (int gy = 0; gy < gh; ++gy) {
    const uchar* use = usable.ptr<uchar>(gy);
    const uchar* r = red.ptr<uchar>(gy);
    for (int gx = 0; gx < gw; ++gx) {
      if (use[gx] == 0) continue;
      const bool inside =
          (ground[static_cast<std::size_t>(gy) * gw + gx] - centre).squaredNorm() < R * R;
      inter += inside && r[gx] != 0;
      uni += inside || r[gx] != 0;
    }
  }
  const double iou = uni > 0 ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
  if (iou < options_.near_ground_min_iou) return out;

  const std::optional<Eigen::Vector2d> pixel =
      camera_.ray_to_pixel(R_cam_ground * Eigen::Vector3d(centre.x(), centre.y(), height_m));
  if (!pixel) return out;
  out.u_px = pixel->x();
  out.v_px = pixel->y();
  // The fitted rim through the lens: its apparent radius (where within the field of view) and,
  // where on the sensor, the outline.
  constexpr int kRimSamples = 72;
  double sum_r = 0;
  int n_r = 0;
  for (int k = 0; k < kRimSamples; ++k) {
    const double a = 2.0 * M_PI * k / kRimSamples;
    const Eigen::Vector2d g = centre + R * Eigen::Vector2d(std::cos(a), std::sin(a));
    const std::optional<Eigen::Vector2d> q =
        camera_.ray_to_pixel(R_cam_ground * Eigen::Vector3d(g.x(), g.y(), height_m));
    if (!q) continue;
    sum_r += (*q - *pixel).norm();
    ++n_r;
    if (camera_.in_image(*q)) {
      out.contour.emplace_back(static_cast<int>(std::lround(q->x())),
                               static_cast<int>(std::lround(q->y())));
    }
  }
  out.r_px = n_r > 0 ? sum_r / n_r : 0.0;
  out.height_m = height_m;
  out.near_ground = true;
  const double iou_score =
      clamp01((iou - options_.near_ground_min_iou) / (1.0 - options_.near_ground_min_iou + 1e-9));
  // Without a rim the centre is only known to lie where the whole view stays inside the disc.
  const double rim_score =
      rim_fit ? 1.0 - 0.5 * residual / options_.near_ground_max_rim_residual : 0.8;
  out.confidence = clamp01((0.5 + 0.5 * iou_score) * rim_score);
  out.ok = out.confidence >= options_.min_confidence;
  return out;
}

}  // namespace vtol
