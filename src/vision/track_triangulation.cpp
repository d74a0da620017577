#include "vtolpilot/vision/track_triangulation.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, TriangulationOptions& o) {
  s.number("min_parallax", o.min_parallax_rad, Dimension::kAngle, 0.1 * M_PI / 180, 60 * M_PI / 180,
           "A track is triangulated once its oldest and newest rays are this far apart");
  s.number("max_reprojection", o.max_reprojection_px, Dimension::kPixels, 0.05, 50,
           "Largest reprojection error of a point in any of its views");
  s.integer("max_track_frames", o.max_track_frames, 2, 1000,
            "Observations kept per track (the newest); the window the parallax builds up over");
  s.integer("min_views", o.min_views, 2, 1000, "Observations a track needs to be triangulated");
  s.number("min_baseline", o.min_baseline_m, Dimension::kLength, 0, 100,
           "Smallest distance between the camera centres of the oldest and newest views");
  s.number("max_range", o.max_range_m, Dimension::kLength, 0.1, 1000,
           "Points farther than this from the newest camera centre are not given out");
  s.number("max_ray_angle", o.max_ray_angle_rad, Dimension::kAngle, 1 * M_PI / 180, 89 * M_PI / 180,
           "Observations more than this off the optical axis are not used");
  s.number("pixel_sigma", o.pixel_sigma_px, Dimension::kPixels, 0.01, 20,
           "Tracking error of one observation (1σ), for the points' uncertainty");
  s.number("max_sigma", o.max_sigma_m, Dimension::kLength, 0.001, 100,
           "Points with a larger uncertainty (1σ) are not given out");
  s.integer("refine_every", o.refine_every_frames, 1, 10000,
            "A track's point is given out again, refined, at most every this many frames");
  s.require(o.min_views <= o.max_track_frames, "min_views must not exceed max_track_frames");
}

TrackTriangulator::TrackTriangulator(const TriangulationOptions& options, const CameraModel& camera)
    : options_(options),
      camera_(camera),
      min_cos_ray_(std::cos(std::clamp(options.max_ray_angle_rad, 0.0, M_PI))) {}

void TrackTriangulator::reset() {
  tracks_.clear();
  prev_pose_.reset();
}

std::optional<TrackTriangulator::Observation> TrackTriangulator::observe(
    const Eigen::Vector2d& pixel_px, const Pose& pose) const {
  const std::optional<Eigen::Vector3d> ray = camera_.pixel_to_ray(pixel_px.x(), pixel_px.y());
  if (!ray || ray->z() < min_cos_ray_) return std::nullopt;
  // The angle a pixel spans here: the larger of the two image directions' (radial and
  // tangential differ off-axis, and fx ≠ fy).
  double rad_per_px = 0.0;
  for (const Eigen::Vector2d& step : {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)}) {
    const std::optional<Eigen::Vector3d> next =
        camera_.pixel_to_ray(pixel_px.x() + step.x(), pixel_px.y() + step.y());
    const std::optional<Eigen::Vector3d> prev =
        camera_.pixel_to_ray(pixel_px.x() - step.x(), pixel_px.y() - step.y());
    if (!next || !prev) return std::nullopt;  // at the edge of the field of view
    rad_per_px =
        std::max(rad_per_px, 0.5 * std::atan2(next->cross(*prev).norm(), next->dot(*prev)));
  }
  Observation o;
  o.pixel_px = pixel_px;
  o.d_ned = (pose.R_ned_camera * *ray).normalized();
  o.c_ned_m = pose.c_ned_m;
  o.R_ned_camera = pose.R_ned_camera;
  o.rad_per_px = rad_per_px;
  return o;
}

namespace {

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

bool TrackTriangulator::triangulate(const Track& track, TriangulatedPoint& out,
                                    bool& reprojection_failed) const {
  reprojection_failed = false;
  const auto& views = track.views;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const Observation& o : views) {
      double w = 1.0;
      if (pass > 0) {
        const double r = (p - o.c_ned_m).norm() * o.rad_per_px;
        if (!(r > 1e-12)) return false;
        w = 1.0 / (r * r);
      }
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - o.d_ned * o.d_ned.transpose();
      A += w * P;
      b += w * (P * o.c_ned_m);
    }
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return false;
    p = ldlt.solve(b);
    if (!p.allFinite()) return false;
  }

  const Observation& oldest = views.front();
  const Observation& newest = views.back();
  // In front of every view along its ray, and below every camera centre.
  for (const Observation& o : views) {
    if (!((p - o.c_ned_m).dot(o.d_ned) > 0) || !(p.z() > o.c_ned_m.z())) return false;
  }
  const double range_new_m = (p - newest.c_ned_m).norm();
  if (range_new_m > options_.max_range_m) return false;

  double worst_px = 0.0;
  for (const Observation& o : views) {
    const std::optional<Eigen::Vector2d> px =
        camera_.ray_to_pixel(o.R_ned_camera.transpose() * (p - o.c_ned_m));
    const double e = px ? (*px - o.pixel_px).norm() : INFINITY;
    worst_px = std::max(worst_px, e);
  }
  if (!(worst_px <= options_.max_reprojection_px)) {
    reprojection_failed = true;
    return false;
  }

  const double parallax = angle_between(oldest.d_ned, newest.d_ned);
  const double range_old_m = (p - oldest.c_ned_m).norm();
  const double a_old = range_old_m * oldest.rad_per_px, a_new = range_new_m * newest.rad_per_px;
  const double sigma_depth = options_.pixel_sigma_px * std::sqrt(a_old * a_old + a_new * a_new) /
                             std::max(std::sin(parallax), 1e-9);
  const double sigma_lateral = options_.pixel_sigma_px * a_new;
  const double sigma = std::hypot(sigma_depth, sigma_lateral);
  if (!(sigma <= options_.max_sigma_m)) return false;

  out.p_ned_m = p;
  out.sigma_m = sigma;
  out.parallax_rad = parallax;
  out.reprojection_px = worst_px;
  out.views = static_cast<int>(views.size());
  return true;
}

std::vector<TriangulatedPoint> TrackTriangulator::add_frame(const FlowResult& flow,
                                                            TimeUs t_exposure_us,
                                                            const Eigen::Matrix3d& R_ned_body,
                                                            const Eigen::Vector3d& p_ned_body_m) {
  std::vector<TriangulatedPoint> out;
  const Pose pose{R_ned_body * camera_.R_body_camera(),
                  p_ned_body_m + R_ned_body * camera_.p_body_camera()};
  if (!flow.has_flow) {  // the tracker's first frame or a restart: every track is new
    tracks_.clear();
    prev_pose_ = pose;
    return out;
  }
  ++frame_;
  const std::size_t window = static_cast<std::size_t>(std::max(options_.max_track_frames, 2));
  for (const FlowVector& f : flow.vectors) {
    if (f.id == 0) continue;  // no identity: cannot be followed
    auto [it, is_new] = tracks_.try_emplace(f.id);
    Track& track = it->second;
    track.seen_frame = frame_;
    if (track.rejected) continue;
    if (is_new && prev_pose_) {
      if (std::optional<Observation> o = observe(f.p0_px, *prev_pose_)) track.views.push_back(*o);
    }
    if (std::optional<Observation> o = observe(f.p1_px, pose)) {
      track.views.push_back(*o);
      while (track.views.size() > window) track.views.pop_front();
    }
    ++track.frames_since_emitted;

    // Due: enough views and parallax, and not given out within refine_every frames.
    if (static_cast<int>(track.views.size()) < options_.min_views) continue;
    if (track.emitted && track.frames_since_emitted < options_.refine_every_frames) continue;
    const Observation& oldest = track.views.front();
    const Observation& newest = track.views.back();
    if (angle_between(oldest.d_ned, newest.d_ned) < options_.min_parallax_rad) continue;
    if ((newest.c_ned_m - oldest.c_ned_m).norm() < options_.min_baseline_m) continue;

    TriangulatedPoint point;
    bool reprojection_failed = false;
    if (!triangulate(track, point, reprojection_failed)) {
      if (reprojection_failed) {
        track.rejected = true;
        track.views.clear();
        ++rejected_;
      }
      continue;
    }
    point.t_us = t_exposure_us;
    point.track_id = f.id;
    out.push_back(point);
    track.emitted = true;
    track.frames_since_emitted = 0;
  }
  // Lost tracks: not in this frame's vectors.
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    it = it->second.seen_frame == frame_ ? std::next(it) : tracks_.erase(it);
  }
  prev_pose_ = pose;
  return out;
}

}  // namespace vtol
