#include "vtolpilot/vision/optical_flow.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, FlowOptions& o) {
  s.integer("grid_step", o.grid_step_px, 4, 200, "Mesh spacing of the seed grid, pixels");
  s.integer("max_points", o.max_points, 10, 5000,
            "Points tracked at most; Shi–Tomasi corners top the grid up to this");
  s.integer("min_distance", o.min_distance_px, 2, 100,
            "Smallest spacing of seeds, pixels (Shi–Tomasi minDistance; 1 is pathologically slow)");
  s.number("corner_quality", o.corner_quality, Dimension::kRatio, 0.0001, 1,
           "Shi–Tomasi quality level");
  s.number("reseed_fraction", o.reseed_fraction, Dimension::kRatio, 0, 1,
           "Search for corners only when fewer than this fraction of max_points remain");
  s.integer("window", o.window_px, 5, 101, "Lucas–Kanade window size, pixels");
  s.integer("pyramid_levels", o.pyramid_levels, 0, 8,
            "Lucas–Kanade pyramid levels above the image");
  s.number("fb_max", o.fb_max_px, Dimension::kPixels, 0.01, 20,
           "Largest forward–backward disagreement of a kept point");
  s.number("max_ray_angle", o.max_ray_angle_rad, Dimension::kAngle, 1 * M_PI / 180, 85 * M_PI / 180,
           "Points are tracked only within this angle off the optical axis");
  s.duration("max_interval", o.max_interval_us, 1000, 10 * kUsPerSecond,
             "A longer gap between frames restarts the tracks");
  s.require(o.window_px % 2 == 1, "window must be odd");
  s.child("foe", "Focus of expansion and time-to-contact",
          [&o](config::Schema& f) { describe(f, o.foe); });
}

FlowTracker::FlowTracker(const FlowOptions& options, const LensOptions& lens,
                         const CameraMountOptions& mount)
    : options_(options),
      camera_(lens, mount, 0, 0),
      r_camera_body_(camera_.R_body_camera().transpose()) {}

void FlowTracker::reset() {
  prev_pyramid_.clear();
  points_.clear();
  ids_.clear();
  first_seen_us_.clear();
  ages_frames_.clear();
  has_prev_ = false;
  prev_t_us_ = 0;
}

void FlowTracker::build_usable_mask(cv::Size size) {
  camera_ = CameraModel(camera_.lens(), camera_.mount(), size.width, size.height);
  usable_mask_ = cv::Mat(size, CV_8U, cv::Scalar(0));
  const int border = options_.window_px / 2 + 2;  // LK needs its window inside the image
  for (int v = border; v < size.height - border; ++v) {
    auto* row = usable_mask_.ptr<uchar>(v);
    for (int u = border; u < size.width - border; ++u) {
      if (camera_.pixel_to_normalised(u, v, options_.max_ray_angle_rad)) row[u] = 255;
    }
  }
  usable_rect_ = cv::boundingRect(usable_mask_);
  if (usable_rect_.empty()) usable_rect_ = cv::Rect(0, 0, size.width, size.height);
}

void FlowTracker::seed(const cv::Mat& grey, TimeUs t_us, FlowResult& result) {
  const int max_points = options_.max_points;
  if (static_cast<int>(points_.size()) >= max_points) return;
  cv::Mat& free = free_;
  usable_mask_.copyTo(free);  // into the kept buffer: fresh pages cost more than the copy
  const int spacing = options_.min_distance_px;
  for (const cv::Point2f& p : points_) cv::circle(free, p, spacing, cv::Scalar(0), cv::FILLED);
  const std::size_t before = points_.size();
  // The grid first: it covers the cone evenly, which both FOE methods need.
  const int step = options_.grid_step_px;
  for (int v = step / 2; v < free.rows; v += step) {
    for (int u = step / 2; u < free.cols; u += step) {
      if (static_cast<int>(points_.size()) >= max_points) break;
      if (!free.at<uchar>(v, u)) continue;
      const cv::Point2f p(static_cast<float>(u), static_cast<float>(v));
      points_.push_back(p);
      cv::circle(free, p, spacing, cv::Scalar(0), cv::FILLED);
    }
  }
  // Then corners, which track better than grid nodes on weak texture, when the grid left room.
  const int wanted = max_points - static_cast<int>(points_.size());
  if (wanted > 0 && points_.size() < options_.reseed_fraction * max_points) {
    // Only over the cone's bounding box: the corner response of the rest is wasted work.
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(grey(usable_rect_), corners, wanted, options_.corner_quality, spacing,
                            free(usable_rect_), 5);
    const cv::Point2f offset(static_cast<float>(usable_rect_.x),
                             static_cast<float>(usable_rect_.y));
    for (const cv::Point2f& c : corners) points_.push_back(c + offset);
  }
  // Identities of the new points, in seeding order.
  for (std::size_t i = before; i < points_.size(); ++i) {
    ids_.push_back(next_id_++);
    first_seen_us_.push_back(t_us);
    ages_frames_.push_back(0);
  }
  result.seeded = static_cast<int>(points_.size() - before);
}

FlowResult FlowTracker::track(const cv::Mat& grey_or_bgr, TimeUs t_us,
                              const std::optional<BodyRates>& rates) {
  FlowResult result;
  result.t_us = t_us;
  if (grey_or_bgr.empty()) {
    reset();
    return result;
  }
  // Buffers are kept across frames: allocating a frame's worth of fresh pages each time costs
  // page faults that showed as a third of the tracker's time.
  cv::Mat grey;
  if (grey_or_bgr.channels() == 3) {
    cv::cvtColor(grey_or_bgr, grey_, cv::COLOR_BGR2GRAY);
    grey = grey_;
  } else if (grey_or_bgr.channels() == 4) {
    cv::cvtColor(grey_or_bgr, grey_, cv::COLOR_BGRA2GRAY);
    grey = grey_;
  } else {
    grey = grey_or_bgr;
  }
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  if (usable_mask_.size() != grey.size()) {
    reset();
    build_usable_mask(grey.size());
  }

  const cv::Size window(options_.window_px, options_.window_px);
  std::vector<cv::Mat>& pyramid = pyramid_;
  // Only the usable cone's bounding box: nothing outside it is ever tracked, and it is ~60 % of
  // the frame at 60°. Tracking runs in its coordinates; points_ stay in the image's.
  // Level 0 is copied (no reuse of the input): the input's buffer, grey_ included, is rewritten
  // by the next frame while these levels serve as the previous ones.
  cv::buildOpticalFlowPyramid(grey(usable_rect_), pyramid, window, options_.pyramid_levels, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
  const cv::Point2f origin(static_cast<float>(usable_rect_.x), static_cast<float>(usable_rect_.y));

  const bool continuous = has_prev_ && t_us > prev_t_us_ &&
                          t_us - prev_t_us_ <= options_.max_interval_us && !points_.empty();
  if (!continuous) {
    points_.clear();
    ids_.clear();
    first_seen_us_.clear();
    ages_frames_.clear();
  }
  if (continuous) {
    result.dt_s = us_to_s(t_us - prev_t_us_);
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.03);
    std::vector<cv::Point2f> local(points_.size()), next, back;
    for (std::size_t i = 0; i < points_.size(); ++i) local[i] = points_[i] - origin;
    back = local;
    std::vector<uchar> status, status_back;
    std::vector<float> error;
    cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid, local, next, status, error, window,
                             options_.pyramid_levels, criteria);
    cv::calcOpticalFlowPyrLK(pyramid, prev_pyramid_, next, back, status_back, error, window,
                             options_.pyramid_levels, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
    for (cv::Point2f& p : next) p += origin;
    for (cv::Point2f& p : back) p += origin;

    // The rotation over the interval, in the camera frame: a static point's ray turns by
    // exp(−[ω]× dt), so rotating the previous ray that way leaves only translational flow.
    Eigen::Matrix3d derotate = Eigen::Matrix3d::Identity();
    if (rates) {
      const Eigen::Vector3d w_camera =
          r_camera_body_ * Eigen::Vector3d(rates->roll_rad_s, rates->pitch_rad_s, rates->yaw_rad_s);
      const double angle = w_camera.norm() * result.dt_s;
      if (angle > 0) derotate = Eigen::AngleAxisd(-angle, w_camera.normalized()).toRotationMatrix();
      result.derotated = true;
    }

    std::vector<cv::Point2f> kept;
    kept.reserve(points_.size());
    std::vector<std::uint64_t> kept_ids;
    std::vector<TimeUs> kept_first_seen_us;
    std::vector<int> kept_ages_frames;
    kept_ids.reserve(points_.size());
    kept_first_seen_us.reserve(points_.size());
    kept_ages_frames.reserve(points_.size());
    result.vectors.reserve(points_.size());
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const cv::Point2f& p0 = points_[i];
      const cv::Point2f& p1 = next[i];
      const bool ok = status[i] && status_back[i] && cv::norm(back[i] - p0) <= options_.fb_max_px;
      const int u = static_cast<int>(std::lround(p1.x)), v = static_cast<int>(std::lround(p1.y));
      const bool inside =
          ok && u >= 0 && v >= 0 && u < grey.cols && v < grey.rows && usable_mask_.at<uchar>(v, u);
      FlowVector f;
      f.p0_px = Eigen::Vector2d(p0.x, p0.y);
      f.p1_px = Eigen::Vector2d(p1.x, p1.y);
      const auto x0 = inside ? camera_.pixel_to_normalised(p0.x, p0.y, M_PI) : std::nullopt;
      const auto x1 = inside ? camera_.pixel_to_normalised(p1.x, p1.y, M_PI) : std::nullopt;
      if (!x0 || !x1) {
        ++result.lost;
        continue;
      }
      f.x0 = *x0;
      f.x1 = *x1;
      if (rates) {
        const Eigen::Vector3d ray = derotate * Eigen::Vector3d(f.x0.x(), f.x0.y(), 1);
        if (!(ray.z() > 0.02)) {  // turned past 89°: no normalised coordinates
          ++result.lost;
          continue;
        }
        f.x0 = ray.head<2>() / ray.z();
      }
      f.id = ids_[i];
      f.age_frames = ages_frames_[i] + 1;
      f.first_seen_us = first_seen_us_[i];
      result.vectors.push_back(f);
      kept.push_back(p1);
      kept_ids.push_back(f.id);
      kept_first_seen_us.push_back(f.first_seen_us);
      kept_ages_frames.push_back(f.age_frames);
    }
    points_ = std::move(kept);
    ids_ = std::move(kept_ids);
    first_seen_us_ = std::move(kept_first_seen_us);
    ages_frames_ = std::move(kept_ages_frames);
    result.has_flow = true;
    result.tracked = static_cast<int>(result.vectors.size());

    const FoeOptions& fo = options_.foe;
    result.foe_design = foe_design(result.vectors, camera_, fo);
    result.foe_lsq = foe_least_squares(result.vectors, camera_, fo);
    const FoeEstimate* foe = result.foe_lsq.valid      ? &result.foe_lsq
                             : result.foe_design.valid ? &result.foe_design
                                                       : nullptr;
    if (foe)
      result.divergence = estimate_divergence(result.vectors, foe->xy, result.dt_s, camera_, fo);
  }

  seed(grey, t_us, result);
  std::swap(prev_pyramid_, pyramid_);  // this frame's levels become the previous ones
  prev_t_us_ = t_us;
  has_prev_ = true;
  return result;
}

}  // namespace vtol
