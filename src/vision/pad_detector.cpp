#include "vtolpilot/vision/pad_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "pad_fit.hpp"

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, DetectorOptions& o) {
  s.text("hsv", o.hsv_profile, "Name of the active <hsv_profile>");
  s.list("hsv_profile", "Named colour thresholds (vtolpilot calibrate hsv writes them)", 1, 32,
         config::list_of(o.hsv_profiles,
                         [](config::Schema& item, HsvProfile& p) { describe(item, p); }));
  s.number("pad_radius", o.pad_radius_m, Dimension::kLength, 0.05, 10, "Radius of the red pad");
  s.number("roi_radius", o.roi_radius_px, Dimension::kPixels, 10, 8192,
           "Circular region of interest around the principal point (rejects the fisheye rim)");
  s.number("min_height", o.min_height_m, Dimension::kLength, 0.1, 100,
           "Lowest plausible camera height when none is known");
  s.number("max_height", o.max_height_m, Dimension::kLength, 0.2, 200,
           "Highest plausible camera height when none is known");
  s.require(o.min_height_m < o.max_height_m, "min_height must be below max_height");
  s.number("height_tolerance", o.height_tolerance, Dimension::kRatio, 0.01, 1,
           "Relative disagreement allowed between a known height and the pad's apparent size");
  s.integer("morph_kernel", o.morph_kernel_px, 1, 31, "Morphology kernel size (px, odd)");
  s.number("min_fill", o.min_fill, Dimension::kRatio, 0, 1,
           "Fraction of the predicted pad outline (the fitted ground circle through the lens) "
           "the colour mask must cover");
  s.number("max_fit_residual", o.max_fit_residual, Dimension::kRatio, 0.001, 1,
           "Largest RMS residual of the circle fitted to the blob outline on the ground, "
           "relative to its radius");
  s.number("level_prior_tilt", o.level_prior_tilt_rad, Dimension::kAngle, 0, 0.7,
           "Without an attitude: largest angle between the camera's down estimated from the pad "
           "outline and the mount's down (else the mount's down is used)");
  s.number("min_confidence", o.min_confidence, Dimension::kRatio, 0, 1,
           "Detections below this confidence are not reported");
  s.number("track_window", o.track_window_radii, Dimension::kRatio, 1, 20,
           "Half-size of the tracking window, in apparent pad radii (plus 20 px)");
  s.number("max_jump", o.max_jump_px, Dimension::kPixels, 1, 8192,
           "Largest plausible move of the pad between tracked frames");
  s.integer("jump_confirm", o.jump_confirm_frames, 1, 100,
            "Frames running a jumped-to pad must be seen before it is believed");
  s.duration("track_timeout", o.track_timeout_us, 1'000, 60'000'000,
             "Tracking is dropped after this long without a detection");
  s.flag("near_ground", o.near_ground,
         "Near-ground fallback when the pad fills the view (needs the height and attitude)");
  s.number("near_ground_max_height", o.near_ground_max_height_m, Dimension::kLength, 0.05, 100,
           "The near-ground fallback is not tried above this camera height");
  s.integer("near_ground_step", o.near_ground_step_px, 1, 32,
            "Near-ground fallback: spacing of the sampled pixel grid (px)");
  s.number("fill_min_fraction", o.fill_min_fraction, Dimension::kRatio, 0.01, 1,
           "Near-ground fallback: fraction of the usable view that must be red");
  s.number("near_ground_min_iou", o.near_ground_min_iou, Dimension::kRatio, 0, 1,
           "Near-ground fallback: least intersection over union of the red samples and the "
           "fitted pad disc");
  s.number("near_ground_max_rim_residual", o.near_ground_max_rim_residual, Dimension::kRatio, 0.001,
           1, "Near-ground fallback: largest RMS rim-fit residual, relative to the pad radius");
  bool known = false;
  for (const HsvProfile& p : o.hsv_profiles) known = known || p.name == o.hsv_profile;
  s.require(known, "detector hsv='" + o.hsv_profile + "' names no <hsv_profile>");
}

namespace {

using pad_geometry::clamp01;
using pad_geometry::virtual_level_camera;

struct CircleFit {
  bool ok = false;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double rms_residual = 0.0;
};

// Algebraic (Kåsa) circle fit: x² + y² + D·x + E·y + F = 0 in the least-squares sense.
CircleFit fit_circle(const std::vector<Eigen::Vector2d>& pts) {
  CircleFit fit;
  if (pts.size() < 8) return fit;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  for (const auto& p0 : pts) {
    const Eigen::Vector2d p = p0 - mean;  // centred for conditioning
    const Eigen::Vector3d row(p.x(), p.y(), 1.0);
    A += row * row.transpose();
    b -= row * p.squaredNorm();
  }
  const Eigen::Vector3d x = A.ldlt().solve(b);
  const Eigen::Vector2d c(-0.5 * x(0), -0.5 * x(1));
  const double r2 = c.squaredNorm() - x(2);
  if (!(r2 > 0)) return fit;
  fit.radius = std::sqrt(r2);
  fit.centre = c + mean;
  double ss = 0;
  for (const auto& p : pts) {
    const double e = (p - fit.centre).norm() - fit.radius;
    ss += e * e;
  }
  fit.rms_residual = std::sqrt(ss / static_cast<double>(pts.size()));
  fit.ok = true;
  return fit;
}

// Outline points this close to the ROI's edge lie on it; a blob with more than this fraction
// of them is cut by the ROI.
constexpr double kRoiEdgeMarginPx = 2.0;
constexpr double kMaxRoiEdgeFraction = 0.05;

}  // namespace

Expected<PadDetector> PadDetector::create(const DetectorOptions& options, const LensOptions& lens,
                                          const CameraMountOptions& mount, int width_px,
                                          int height_px) {
  const HsvProfile* profile = find_hsv_profile(options.hsv_profiles, options.hsv_profile);
  if (profile == nullptr) {
    return make_error(ErrorCode::kInvalidArgument,
                      "detector: no hsv_profile named '" + options.hsv_profile + "'");
  }
  if (width_px <= 0 || height_px <= 0) {
    return make_error(ErrorCode::kInvalidArgument, "detector: bad image size");
  }
  return PadDetector(options, *profile, CameraModel(lens, mount, width_px, height_px));
}

PadDetector::PadDetector(const DetectorOptions& options, const HsvProfile& profile,
                         const CameraModel& camera)
    : options_(options), profile_(profile), camera_(camera) {
  const int w = camera_.width_px(), h = camera_.height_px();
  const double cx = camera_.lens().cx_px, cy = camera_.lens().cy_px;
  const double r = options_.roi_radius_px;
  roi_mask_ = cv::Mat::zeros(h, w, CV_8U);
  cv::circle(roi_mask_,
             cv::Point(static_cast<int>(std::lround(cx)), static_cast<int>(std::lround(cy))),
             static_cast<int>(std::lround(r)), cv::Scalar(255), cv::FILLED);
  roi_rect_ =
      cv::Rect(static_cast<int>(std::floor(cx - r)), static_cast<int>(std::floor(cy - r)),
               static_cast<int>(std::ceil(2 * r)) + 2, static_cast<int>(std::ceil(2 * r)) + 2) &
      cv::Rect(0, 0, w, h);

  const int step = std::max(1, options_.near_ground_step_px);
  const int gw = (w + step - 1) / step, gh = (h + step - 1) / step;
  grid_usable_ = cv::Mat::zeros(gh, gw, CV_8U);
  grid_rays_.assign(static_cast<std::size_t>(gw) * gh, Eigen::Vector3d::Zero());
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      if (roi_mask_.at<uchar>(gy * step, gx * step) == 0) continue;
      const std::optional<Eigen::Vector3d> ray = camera_.pixel_to_ray(gx * step, gy * step);
      if (!ray) continue;
      grid_usable_.at<uchar>(gy, gx) = 255;
      grid_rays_[static_cast<std::size_t>(gy) * gw + gx] = *ray;
    }
  }
}

void PadDetector::region_mask(const cv::Mat& bgr, const cv::Rect& region, cv::Mat& mask) const {
  cv::Mat hsv;
  cv::cvtColor(bgr(region), hsv, cv::COLOR_BGR2HSV);  // only the searched part
  hsv_threshold(hsv, profile_, mask);
  cv::bitwise_and(mask, roi_mask_(region), mask);
  const int k = std::max(1, options_.morph_kernel_px | 1);
  if (k > 1) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
  }
}

cv::Mat PadDetector::mask(const cv::Mat& bgr) const {
  cv::Mat full = cv::Mat::zeros(bgr.size(), CV_8U);
  if (bgr.empty() || bgr.size() != roi_mask_.size() || roi_rect_.area() == 0) return full;
  cv::Mat part;
  region_mask(bgr, roi_rect_, part);
  part.copyTo(full(roi_rect_));
  return full;
}

namespace {

// The two planes whose sections of the cone of rays through a closed outline are circles:
// the cone xᵀQx = 0 is fitted to the rays (a conic in the normalised coordinates of a camera
// looking along their mean, scaled for conditioning), and with Q's eigenvalues ordered
// λ1 ≥ λ2 > 0 > λ3 (eigenvectors e1, e2, e3), Q − λ2·I factors into two planes
// √(λ1−λ2)·e1·x = ±√(λ2−λ3)·e3·x; a plane parallel to either cuts the cone in a circle (on it
// |x|² is linear in x). Their normals, pointed away from the camera, are the candidates for
// "down" of a disc on the ground; one is the truth, the other its mirror about the line of sight.
struct ConeNormals {
  bool ok = false;
  std::array<Eigen::Vector3d, 2> normal;
};

ConeNormals circle_plane_normals(const std::vector<Eigen::Vector3d>& rays) {
  ConeNormals out;
  if (rays.size() < 8) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& r : rays) mean += r;
  if (mean.norm() < 1e-9) return out;
  const Eigen::Matrix3d R_cam_mean = virtual_level_camera(mean);
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(rays.size());
  double ss = 0;
  for (const Eigen::Vector3d& r : rays) {
    const Eigen::Vector3d v = R_cam_mean.transpose() * r;
    if (v.z() < 0.05) return out;
    xy.emplace_back(v.x() / v.z(), v.y() / v.z());
    ss += xy.back().squaredNorm();
  }
  const double s = std::sqrt(ss / static_cast<double>(xy.size()));
  if (!(s > 1e-9)) return out;
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  for (const Eigen::Vector2d& p0 : xy) {
    const Eigen::Vector2d p = p0 / s;
    Eigen::Matrix<double, 6, 1> row;
    row << p.x() * p.x(), p.x() * p.y(), p.y() * p.y(), p.x(), p.y(), 1.0;
    M += row * row.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> conic(M);
  const Eigen::Matrix<double, 6, 1> q = conic.eigenvectors().col(0);
  Eigen::Matrix3d Q;
  Q << q(0), 0.5 * q(1), 0.5 * q(3), 0.5 * q(1), q(2), 0.5 * q(4), 0.5 * q(3), 0.5 * q(4), q(5);
  const Eigen::DiagonalMatrix<double, 3> unscale(1.0 / s, 1.0 / s, 1.0);
  const Eigen::Matrix3d Q_cam = R_cam_mean * (unscale * Q * unscale) * R_cam_mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Q_cam);  // ascending
  Eigen::Vector3d l = eig.eigenvalues();
  Eigen::Matrix3d V = eig.eigenvectors();
  // Two eigenvalues of one sign, one of the other; make the pair positive.
  int e1 = 2, e3 = 0;
  if (l(1) < 0) {
    l = -l;
    e1 = 0;
    e3 = 2;
  }
  const double l1 = l(e1), l2 = l(1), l3 = l(e3);
  if (!(l2 > 0 && l3 < 0 && l1 >= l2)) return out;
  const double a = std::sqrt(l1 - l2), b = std::sqrt(l2 - l3);
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector3d n = a * V.col(e1) + (i == 0 ? b : -b) * V.col(e3);
    n.normalize();
    if (n.dot(mean) < 0) n = -n;
    out.normal[static_cast<std::size_t>(i)] = n;
  }
  out.ok = true;
  return out;
}

// Points sampled on the predicted outline (the fitted ground circle seen through the lens).
constexpr int kOutlineSamples = 64;
// Largest allowed outline residual in pixels whatever the relative limit: the mask's outline
// is quantised to whole pixels, which a small or squeezed disc feels.
constexpr double kMinResidualPx = 0.45;
// Candidate blobs validated per search, largest first.
constexpr std::size_t kMaxCandidates = 10;

}  // namespace

PadDetector::Candidate PadDetector::validate(const cv::Mat& mask, const cv::Rect& region,
                                             const std::vector<cv::Point>& blob,
                                             const std::optional<double>& height_m,
                                             const Eigen::Vector3d& prior_down,
                                             bool attitude_known) const {
  Candidate out;
  // A blob cut by the ROI's edge has that edge for part of its outline, not the pad's rim: a
  // circle fitted to it is off (a pad filling the view would fit the ROI itself). The
  // near-ground fallback takes such views.
  const double roi_cx = std::round(camera_.lens().cx_px), roi_cy = std::round(camera_.lens().cy_px);
  const double edge_r = options_.roi_radius_px - kRoiEdgeMarginPx;
  std::size_t on_edge = 0;
  for (const cv::Point& p : blob) {
    on_edge += std::hypot(p.x + region.x - roi_cx, p.y + region.y - roi_cy) >= edge_r;
  }
  if (on_edge > kMaxRoiEdgeFraction * static_cast<double>(blob.size())) return out;

  std::vector<Eigen::Vector3d> rays;
  rays.reserve(blob.size());
  for (const cv::Point& p : blob) {
    const std::optional<Eigen::Vector3d> ray = camera_.pixel_to_ray(p.x + region.x, p.y + region.y);
    if (ray) rays.push_back(*ray);
  }
  if (rays.size() < 0.9 * static_cast<double>(blob.size())) return out;

  // "Down": the attitude's when given; else the circle-section normal of the outline's cone
  // nearest the mount's down, if within the level prior (the outline itself says how the
  // ground is tilted: what keeps a big, near pad's centre unbiased without an attitude).
  Eigen::Vector3d down = prior_down.normalized();
  if (!attitude_known) {
    const ConeNormals cone = circle_plane_normals(rays);
    if (cone.ok) {
      const Eigen::Vector3d& n =
          cone.normal[0].dot(down) >= cone.normal[1].dot(down) ? cone.normal[0] : cone.normal[1];
      if (n.dot(down) >= std::cos(options_.level_prior_tilt_rad)) down = n;
    }
  }

  // The outline seen by a virtual camera looking straight down: the pad is a circle there, of
  // radius R / h in its normalised coordinates (the ground plane scaled by the height).
  const Eigen::Matrix3d R_cam_virtual = virtual_level_camera(down);
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(rays.size());
  for (const Eigen::Vector3d& ray : rays) {
    const Eigen::Vector3d rv = R_cam_virtual.transpose() * ray;
    if (rv.z() < 0.05) continue;
    pts.emplace_back(rv.x() / rv.z(), rv.y() / rv.z());
  }
  if (pts.size() < 0.9 * static_cast<double>(blob.size())) return out;
  const CircleFit fit = fit_circle(pts);
  if (!fit.ok) return out;

  // The predicted outline: the fitted ground circle through the lens.
  std::vector<cv::Point> outline;
  outline.reserve(kOutlineSamples);
  for (int i = 0; i < kOutlineSamples; ++i) {
    const double a = 2.0 * M_PI * i / kOutlineSamples;
    const Eigen::Vector2d g = fit.centre + fit.radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    const std::optional<Eigen::Vector2d> px =
        camera_.ray_to_pixel(R_cam_virtual * Eigen::Vector3d(g.x(), g.y(), 1.0));
    if (!px) return out;
    outline.emplace_back(static_cast<int>(std::lround(px->x() - region.x)),
                         static_cast<int>(std::lround(px->y() - region.y)));
  }
  const double outline_area = std::abs(cv::contourArea(outline));
  // Circularity on the ground, with a floor for pixel quantisation of small or squeezed discs.
  const double r_equiv_px = std::sqrt(outline_area / M_PI);
  const double residual = fit.rms_residual / fit.radius;
  const double max_residual =
      std::max(options_.max_fit_residual, kMinResidualPx / std::max(1.0, r_equiv_px));
  if (residual > max_residual) return out;

  // Size: in the virtual image the pad's radius is R / h.
  const double implied_h = options_.pad_radius_m / fit.radius;
  double size_score = 1.0;
  if (height_m && *height_m > 0) {
    const double err = std::abs(implied_h - *height_m) / *height_m;
    if (err > options_.height_tolerance) return out;
    size_score = 1.0 - 0.5 * err / options_.height_tolerance;
  } else if (implied_h < options_.min_height_m || implied_h > options_.max_height_m) {
    return out;
  }

  // Colour fill of the predicted outline (a ring, a hollow or a broken blob is not the pad).
  const cv::Rect box = cv::boundingRect(outline) & cv::Rect(0, 0, mask.cols, mask.rows);
  if (box.area() == 0) return out;
  cv::Mat inside = cv::Mat::zeros(box.size(), CV_8U);
  cv::fillPoly(inside, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(255), cv::LINE_8, 0,
               -box.tl());
  const int inside_n = cv::countNonZero(inside);
  if (inside_n == 0) return out;
  cv::bitwise_and(inside, mask(box), inside);
  const double fill = static_cast<double>(cv::countNonZero(inside)) / inside_n;
  if (fill < options_.min_fill) return out;

  const std::optional<Eigen::Vector2d> centre =
      camera_.ray_to_pixel(R_cam_virtual * Eigen::Vector3d(fit.centre.x(), fit.centre.y(), 1.0));
  if (!centre) return out;
  out.u_px = centre->x();
  out.v_px = centre->y();
  double sum_r = 0;
  out.contour.reserve(blob.size());
  for (const cv::Point& p : blob) {
    const cv::Point q(p.x + region.x, p.y + region.y);
    out.contour.push_back(q);
    sum_r += std::hypot(q.x - out.u_px, q.y - out.v_px);
  }
  out.r_px = sum_r / static_cast<double>(blob.size());
  out.height_m = implied_h;
  const double fill_score = clamp01((fill - options_.min_fill) / (1.0 - options_.min_fill + 1e-9));
  out.confidence =
      clamp01((0.5 + 0.5 * fill_score) * (1.0 - 0.5 * residual / max_residual) * size_score);
  out.ok = out.confidence >= options_.min_confidence;
  return out;
}

std::pair<double, double> PadDetector::blob_area_bounds_px(double min_height_m,
                                                           double max_height_m) const {
  const double k = camera_.scale_px();
  const double R = options_.pad_radius_m;
  // Largest: straight below at the lowest height; smallest: at the ROI's edge at the highest,
  // where the fisheye shrinks the disc radially by cos²θ and tangentially by θ·cosθ/sinθ.
  const double r_near = k * std::atan(R / min_height_m);
  const double theta = std::min(1.45, options_.roi_radius_px / k);
  const double c = std::cos(theta);
  const double squeeze = c * c * theta * c / std::sin(theta);
  const double r_far = k * std::atan(R / max_height_m);
  return {std::max(12.0, 0.5 * M_PI * r_far * r_far * squeeze), 1.5 * M_PI * r_near * r_near};
}

PadDetector::Candidate PadDetector::search(const cv::Mat& bgr, const cv::Rect& region,
                                           const std::optional<double>& height_m,
                                           const Eigen::Vector3d& down_camera, bool attitude_known,
                                           const std::optional<Eigen::Vector3d>& expected) const {
  Candidate best;
  if (region.width < 8 || region.height < 8) return best;
  cv::Mat mask;
  region_mask(bgr, region, mask);
  if (cv::countNonZero(mask) < 12) return best;  // nothing red

  const bool known = height_m && *height_m > 0;
  const double tol = options_.height_tolerance;
  const auto [a_min, a_max] =
      known ? blob_area_bounds_px(*height_m * (1.0 - tol), *height_m * (1.0 + tol))
            : blob_area_bounds_px(options_.min_height_m, options_.max_height_m);

  // Candidates: the mask's blobs of a plausible area, whatever their shape in the image (off
  // axis the disc is an egg-shaped ellipse); the shape is judged on the ground.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<std::pair<double, std::size_t>> blobs;
  for (std::size_t i = 0; i < contours.size(); ++i) {
    if (contours[i].size() < 8) continue;
    const double a = cv::contourArea(contours[i]);
    if (a >= a_min && a <= a_max) blobs.emplace_back(a, i);
  }
  std::sort(blobs.begin(), blobs.end(),
            [](const auto& x, const auto& y) { return x.first > y.first; });
  // Where a ray meets the ground, at unit height along down: every candidate lies on the same
  // ground, so these footprints compare ground distances whatever the height.
  const auto footprint =
      [&down_camera](const Eigen::Vector3d& ray) -> std::optional<Eigen::Vector3d> {
    const double cos_down = ray.dot(down_camera);
    if (cos_down < 1e-3) return std::nullopt;
    return Eigen::Vector3d(ray / cos_down);
  };
  const std::optional<Eigen::Vector3d> expected_on_ground =
      expected ? footprint(*expected) : std::nullopt;
  // The candidate that agrees best (with a height), else the nearest-looking one: every
  // candidate lies on the same ground, and there the pad is the largest red disc. And, when
  // the pad's place is expected, the one whose ground point is nearest it.
  Candidate nearest;
  // Ground points (unit height) of best and nearest; NaN where the ray has none.
  const Eigen::Vector3d none = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d best_on_ground = none, nearest_on_ground = none;
  double nearest_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < blobs.size() && i < kMaxCandidates; ++i) {
    Candidate c =
        validate(mask, region, contours[blobs[i].second], height_m, down_camera, attitude_known);
    if (!c.ok) continue;
    Eigen::Vector3d on_ground = none;
    if (expected_on_ground) {
      if (const std::optional<Eigen::Vector3d> ray = camera_.pixel_to_ray(c.u_px, c.v_px)) {
        on_ground = footprint(*ray).value_or(none);
      }
      const double distance = on_ground.allFinite() ? (on_ground - *expected_on_ground).norm()
                                                    : std::numeric_limits<double>::infinity();
      if (!nearest.ok || distance < nearest_distance) {
        nearest = c;
        nearest_on_ground = on_ground;
        nearest_distance = distance;
      }
    }
    const bool better =
        !best.ok || (known ? c.confidence > best.confidence : c.height_m < best.height_m);
    if (better) {
      best = std::move(c);
      best_on_ground = on_ground;
    }
  }
  // Two pad-like discs more than a pad's diameter apart on the ground are two pads (a decoy):
  // the one nearest where the pad is expected, whatever their confidences. Pieces of one pad
  // are judged as before.
  if (nearest.ok && best_on_ground.allFinite() && nearest_on_ground.allFinite()) {
    const double h_m = known ? *height_m : best.height_m;
    if ((nearest_on_ground - best_on_ground).norm() * h_m > 2.0 * options_.pad_radius_m) {
      return nearest;
    }
  }
  return best;
}

PadDetection PadDetector::detect(const cv::Mat& bgr, TimeUs t_us,
                                 const std::optional<double>& height_m,
                                 const std::optional<Eigen::Vector3d>& down_camera,
                                 const std::optional<Eigen::Vector3d>& expected_ray_camera) {
  PadDetection result;
  result.t_us = t_us;
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.size() != roi_mask_.size()) return result;
  // Without an attitude, "down" is the body's down seen through the mount.
  const Eigen::Vector3d down =
      down_camera ? *down_camera : camera_.R_body_camera().transpose() * Eigen::Vector3d::UnitZ();

  const bool tracking = track_.active && t_us - track_.t_us <= options_.track_timeout_us;
  Candidate c;
  bool tracked = false;
  bool searched_roi = false;  // the tracking window covered the whole ROI: no second search
  if (tracking) {
    const double half = options_.track_window_radii * track_.r_px + 20.0;
    const cv::Rect window(static_cast<int>(std::floor(track_.u_px - half)),
                          static_cast<int>(std::floor(track_.v_px - half)),
                          static_cast<int>(std::ceil(2 * half)) + 1,
                          static_cast<int>(std::ceil(2 * half)) + 1);
    const cv::Rect region = window & roi_rect_;
    c = search(bgr, region, height_m, down, down_camera.has_value(), expected_ray_camera);
    searched_roi = region == roi_rect_;
    tracked =
        c.ok && std::hypot(c.u_px - track_.u_px, c.v_px - track_.v_px) <= options_.max_jump_px;
    if (!tracked && !searched_roi) c = Candidate{};
  }
  if (!tracked && !searched_roi) {
    c = search(bgr, roi_rect_, height_m, down, down_camera.has_value(), expected_ray_camera);
  }
  if (!c.ok && options_.near_ground && height_m && down_camera && *height_m > 0 &&
      *height_m <= options_.near_ground_max_height_m) {
    c = near_ground(bgr, *height_m, *down_camera);
  }
  if (!c.ok) return result;

  // A near-ground fix is not held to the jump rule: it needs the pad to fill the view at the
  // measured height, and the pad's image moves fast that close.
  if (!c.near_ground && tracking && !tracked &&
      std::hypot(c.u_px - track_.u_px, c.v_px - track_.v_px) > options_.max_jump_px) {
    // A pad far from the tracked one: believe it only once it has been seen there repeatedly.
    const bool same =
        track_.jump_count > 0 &&
        std::hypot(c.u_px - track_.jump_u_px, c.v_px - track_.jump_v_px) <= options_.max_jump_px;
    track_.jump_count = same ? track_.jump_count + 1 : 1;
    track_.jump_u_px = c.u_px;
    track_.jump_v_px = c.v_px;
    if (track_.jump_count < options_.jump_confirm_frames) {
      result.jump_rejected = true;
      return result;
    }
  }
  track_ = Track{true, t_us, c.u_px, c.v_px, c.r_px, 0, 0, 0};
  result.found = true;
  result.method =
      c.near_ground ? PadDetection::Method::kNearGround : PadDetection::Method::kCircleFit;
  result.tracked = tracked;
  result.u_px = c.u_px;
  result.v_px = c.v_px;
  result.r_px = c.r_px;
  result.confidence = c.confidence;
  result.height_m = c.height_m;
  result.contour = std::move(c.contour);
  return result;
}

}  // namespace vtol
