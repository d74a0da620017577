// Ground points from tracks (issue 13): the triangulator on synthetic tracks (known 3-D ground
// points projected through the fisheye model from a known trajectory, with tracking noise), and
// the track identity of the real FlowTracker and the two together on frames rendered here from an
// aerial photograph laid on the ground (flat, or with a 1 m step) — a ray cast per pixel through
// the camera model, so this file needs nothing of the simulator. Figures are printed; bounds are
// the measured ones with a margin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/random.hpp"
#include "vtolpilot/vision/optical_flow.hpp"
#include "vtolpilot/vision/track_triangulation.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kRateHz = 30.0;
const char* const kAero1 = "/usr/share/doc/opencv-doc/examples/data/aero1.jpg";

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// Ground height as NED z (negative = higher than the datum).
using Terrain = std::function<double(double x_m, double y_m)>;
double flat(double, double) {
  return 0.0;
}
constexpr double kStepX_m = 5.0;  // a 1 m step up, 5 m north
double step(double x_m, double) {
  return x_m >= kStepX_m ? -1.0 : 0.0;
}
double slope(double x_m, double) {
  return -0.1 * x_m;
}  // rising 10 % northwards

struct Pose {
  Eigen::Matrix3d R_ned_body;
  Eigen::Vector3d p_ned_m;
};

// Forward flight north at 2 m/s, 3 m over the datum, yawed 0.2 rad, with roll/pitch wobble.
Pose forward_pose(int frame, double speed_m_s = 2.0, double wobble = 1.0) {
  const double t = frame / kRateHz;
  const double roll = wobble * 3 * kDeg * std::sin(2 * M_PI * 0.7 * t);
  const double pitch = -4 * kDeg + wobble * 2 * kDeg * std::sin(2 * M_PI * 0.5 * t + 1.0);
  return Pose{CameraModel::rotation_ned_body(roll, pitch, 0.2),
              Eigen::Vector3d(speed_m_s * t, 0.0, -3.0)};
}

// ---------------------------------------------------------------------------------------------
// Synthetic tracks: ground points projected through the model, visible within the tracker's
// 60° cone and on the sensor; a point leaving the view loses its track (a new id if it comes
// back). Noise: white per observation plus a random walk per track (LK drift).
struct SyntheticRun {
  std::vector<Eigen::Vector3d> ground;  // index = point
  std::map<std::uint64_t, int> id_to_point;
  std::vector<TriangulatedPoint> points;  // every emission
  std::vector<int> emitted_frame;         // parallel to points
  std::uint64_t rejected = 0;
};

struct SyntheticSetup {
  Terrain terrain = flat;
  int frames = 90;
  int ground_points = 600;
  double white_px = 0.3;
  double walk_px = 0.05;
  std::function<Pose(int)> pose = [](int f) { return forward_pose(f); };
  std::vector<Eigen::Vector3d> fixed_points;  // placed first (indices 0…), before the random ones
  // Optional per-observation pixel offset (point index, frame) -> px, for outliers.
  std::function<Eigen::Vector2d(int, int)> offset;
};

SyntheticRun run_synthetic(const SyntheticSetup& setup, const TriangulationOptions& options,
                           unsigned seed = 13) {
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  test::Rng rng(seed);
  SyntheticRun run;
  run.ground = setup.fixed_points;
  for (int i = 0; i < setup.ground_points; ++i) {
    const double x = rng.uniform(-3.0, 16.0), y = rng.uniform(-6.0, 6.0);
    run.ground.emplace_back(x, y, setup.terrain(x, y));
  }
  TrackTriangulator triangulator(options, camera);
  std::vector<std::uint64_t> id(run.ground.size(), 0);  // 0: not tracked now
  std::vector<Eigen::Vector2d> walk(run.ground.size(), Eigen::Vector2d::Zero());
  std::vector<Eigen::Vector2d> last_px(run.ground.size());
  std::uint64_t next_id = 1;
  const double min_cos = std::cos(60 * kDeg);
  for (int f = 0; f < setup.frames; ++f) {
    const Pose pose = setup.pose(f);
    const Eigen::Matrix3d R_ned_camera = pose.R_ned_body * camera.R_body_camera();
    FlowResult flow;
    flow.t_us = s_to_us(f / kRateHz);
    flow.has_flow = f > 0;
    for (std::size_t i = 0; i < run.ground.size(); ++i) {
      const Eigen::Vector3d ray = R_ned_camera.transpose() * (run.ground[i] - pose.p_ned_m);
      const std::optional<Eigen::Vector2d> px = camera.ray_to_pixel(ray);
      const bool visible =
          px && camera.in_image(*px) && ray.normalized().z() >= min_cos && ray.z() > 0;
      if (!visible) {
        id[i] = 0;
        continue;
      }
      walk[i] += Eigen::Vector2d(rng.normal(setup.walk_px), rng.normal(setup.walk_px));
      Eigen::Vector2d seen =
          *px + walk[i] + Eigen::Vector2d(rng.normal(setup.white_px), rng.normal(setup.white_px));
      if (setup.offset) seen += setup.offset(static_cast<int>(i), f);
      if (id[i] != 0 && flow.has_flow) {
        FlowVector v;
        v.p0_px = last_px[i];
        v.p1_px = seen;
        v.id = id[i];
        flow.vectors.push_back(v);
      } else {
        id[i] = next_id++;  // seeded on this frame
        run.id_to_point[id[i]] = static_cast<int>(i);
        walk[i].setZero();
      }
      last_px[i] = seen;
    }
    flow.tracked = static_cast<int>(flow.vectors.size());
    for (const TriangulatedPoint& p :
         triangulator.add_frame(flow, flow.t_us, pose.R_ned_body, pose.p_ned_m)) {
      run.points.push_back(p);
      run.emitted_frame.push_back(f);
    }
  }
  run.rejected = triangulator.rejected();
  return run;
}

TEST(TrackTriangulator, ForwardFlightErrorsAreWithinTheReportedSigma) {
  // GIVEN 600 ground points over a 1 m step 5 m ahead, seen from a forward flight at 2 m/s and 3 m
  // with roll/pitch wobble at 30 Hz for 3 s, tracked with 0.3 px white noise and a 0.05 px/frame
  // walk
  const TriangulationOptions options;
  SyntheticSetup setup;
  setup.terrain = step;
  // WHEN the tracks are triangulated
  const SyntheticRun run = run_synthetic(setup, options);
  // THEN there are points, most within 3σ of the truth, accurate, some well ahead of the vehicle
  std::vector<double> err_m, ratio, sigma_m;
  int within = 0, ahead = 0;
  std::map<std::uint64_t, int> last_frame;
  int too_soon = 0;
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  for (std::size_t k = 0; k < run.points.size(); ++k) {
    const TriangulatedPoint& p = run.points[k];
    const Eigen::Vector3d truth =
        run.ground[static_cast<std::size_t>(run.id_to_point.at(p.track_id))];
    const double e = (p.p_ned_m - truth).norm();
    err_m.push_back(e);
    sigma_m.push_back(p.sigma_m);
    ratio.push_back(e / p.sigma_m);
    within += e <= 3 * p.sigma_m;
    EXPECT_LE(p.reprojection_px, options.max_reprojection_px);
    EXPECT_GE(p.parallax_rad, options.min_parallax_rad);
    EXPECT_GE(p.views, options.min_views);
    EXPECT_LE(p.sigma_m, options.max_sigma_m);
    const Pose pose = forward_pose(run.emitted_frame[k]);
    // Off-axis angle of the point from the camera at emission.
    const Eigen::Vector3d ray =
        (pose.R_ned_body * camera.R_body_camera()).transpose() * (truth - pose.p_ned_m);
    if (std::acos(ray.normalized().z()) > 35 * kDeg && truth.x() > pose.p_ned_m.x() + 1.5) ++ahead;
    auto [it, first] = last_frame.try_emplace(p.track_id, run.emitted_frame[k]);
    if (!first) {
      too_soon += run.emitted_frame[k] - it->second < options.refine_every_frames;
      it->second = run.emitted_frame[k];
    }
  }
  const double coverage = static_cast<double>(within) / static_cast<double>(run.points.size());
  std::printf(
      "synthetic forward flight, 1 m step: %zu points from %zu tracks, error median %.3f m p95 "
      "%.3f m, sigma median %.3f m, error/sigma median %.2f p95 %.2f, within 3 sigma %.1f %%, "
      "%d ahead (>35 deg off-axis, >1.5 m ahead), %llu rejected\n",
      run.points.size(), last_frame.size(), percentile(err_m, 0.5), percentile(err_m, 0.95),
      percentile(sigma_m, 0.5), percentile(ratio, 0.5), percentile(ratio, 0.95), 100 * coverage,
      ahead, static_cast<unsigned long long>(run.rejected));
  ASSERT_GE(run.points.size(), 300u);
  EXPECT_GE(last_frame.size(), 150u);
  EXPECT_GE(coverage, 0.9);
  // σ is not uselessly large either: the errors use a fair part of it.
  EXPECT_GE(percentile(ratio, 0.5), 0.1);
  EXPECT_LE(percentile(err_m, 0.5), 0.08);
  EXPECT_GE(ahead, 20);
  EXPECT_EQ(too_soon, 0);  // refinements at most every refine_every frames
}

// The latest point of each track.
std::map<std::uint64_t, TriangulatedPoint> latest(const SyntheticRun& run) {
  std::map<std::uint64_t, TriangulatedPoint> out;
  for (const TriangulatedPoint& p : run.points) out[p.track_id] = p;
  return out;
}

TEST(TrackTriangulator, StepAndSlopeAreRecovered) {
  // GIVEN the forward flight over a 1 m step (5 m north: passed over at 2.5 s), and over a 10 %
  // slope
  SyntheticSetup on_step;
  on_step.terrain = step;
  SyntheticSetup on_slope;
  on_slope.terrain = slope;
  // WHEN their tracks are triangulated
  const auto step_points = latest(run_synthetic(on_step, TriangulationOptions{}, 21));
  const auto slope_points = latest(run_synthetic(on_slope, TriangulationOptions{}, 22));
  // THEN the points below and on top of the step are at their heights, away from its edge
  std::vector<double> low_z, high_z;
  for (const auto& [id, p] : step_points) {
    if (p.p_ned_m.x() < kStepX_m - 0.5) low_z.push_back(p.p_ned_m.z());
    if (p.p_ned_m.x() > kStepX_m + 0.5) high_z.push_back(p.p_ned_m.z());
  }
  // ... and a line z = a·x + b through the slope's points has the slope's gradient
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (const auto& [id, p] : slope_points) {
    const Eigen::Vector2d row(p.p_ned_m.x(), 1.0);
    A += row * row.transpose();
    b += row * p.p_ned_m.z();
  }
  const Eigen::Vector2d line = A.ldlt().solve(b);
  std::printf(
      "step: %zu points below (median z %.3f m), %zu on top (median z %.3f m); slope: %zu points, "
      "gradient %.4f (true -0.1), offset %.3f m\n",
      low_z.size(), percentile(low_z, 0.5), high_z.size(), percentile(high_z, 0.5),
      slope_points.size(), line.x(), line.y());
  ASSERT_GE(low_z.size(), 50u);
  ASSERT_GE(high_z.size(), 10u);
  EXPECT_NEAR(percentile(low_z, 0.5), 0.0, 0.03);
  EXPECT_NEAR(percentile(high_z, 0.5), -1.0, 0.05);
  EXPECT_LE(percentile(low_z, 0.9), 0.15);
  EXPECT_GE(percentile(high_z, 0.1), -1.15);
  ASSERT_GE(slope_points.size(), 50u);
  EXPECT_NEAR(line.x(), -0.1, 0.01);
  EXPECT_NEAR(line.y(), 0.0, 0.05);
}

TEST(TrackTriangulator, HoverGivesNoPoints) {
  // GIVEN a hover at 3 m with the same roll/pitch wobble and 1 cm of position jitter
  SyntheticSetup hover;
  hover.pose = [](int f) {
    Pose p = forward_pose(f, 0.0);
    p.p_ned_m += 0.01 * Eigen::Vector3d(std::sin(0.9 * f), std::cos(1.3 * f), std::sin(0.4 * f));
    return p;
  };
  // WHEN its tracks are triangulated
  const SyntheticRun run = run_synthetic(hover, TriangulationOptions{});
  // THEN nothing comes out: there is no parallax
  EXPECT_EQ(run.points.size(), 0u);
}

TEST(TrackTriangulator, TrackThatJumpsIsRejectedByReprojection) {
  // GIVEN the forward flight with a ground point 3 m ahead (in view all along: 45° ahead to 45°
  // behind), whose track slides 4 px on frame 10 (LK jumping to a neighbouring feature) and stays
  // there, and the same flight without the jump
  SyntheticSetup clean;
  clean.terrain = flat;
  clean.fixed_points = {Eigen::Vector3d(3.0, 0.2, 0.0)};
  SyntheticSetup jumped = clean;
  constexpr int kJump = 10;
  jumped.offset = [](int point, int frame) {
    return point == 0 && frame >= kJump ? Eigen::Vector2d(4.0, -1.0) : Eigen::Vector2d::Zero();
  };
  // WHEN both are triangulated (same seed: the same noise)
  const SyntheticRun control = run_synthetic(clean, TriangulationOptions{}, 31);
  const SyntheticRun outlier = run_synthetic(jumped, TriangulationOptions{}, 31);
  // Emissions of point 0 before and from the jump's frame.
  auto emissions = [](const SyntheticRun& run, bool after) {
    int n = 0;
    for (std::size_t k = 0; k < run.points.size(); ++k) {
      n += run.id_to_point.at(run.points[k].track_id) == 0 &&
           (run.emitted_frame[k] >= kJump) == after;
    }
    return n;
  };
  // THEN after the jump the clean track goes on giving its point and the jumped one gives none
  // (it is rejected), the rest of the scene being the same
  std::printf(
      "jump: control %d + %d emissions of the point (before + after frame %d), %llu tracks "
      "rejected; with the jump %d + %d, %llu rejected\n",
      emissions(control, false), emissions(control, true), kJump,
      static_cast<unsigned long long>(control.rejected), emissions(outlier, false),
      emissions(outlier, true), static_cast<unsigned long long>(outlier.rejected));
  EXPECT_GE(emissions(control, true), 3);
  EXPECT_EQ(emissions(outlier, true), 0);
  EXPECT_EQ(emissions(outlier, false), emissions(control, false));
  EXPECT_EQ(outlier.rejected, control.rejected + 1);
}

TEST(TrackTriangulator, RestartForgetsTracks) {
  // GIVEN the forward flight, with a frame without flow (a tracker restart) half way
  TriangulationOptions options;
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  TrackTriangulator triangulator(options, camera);
  FlowResult flow;
  flow.has_flow = true;
  FlowVector v;
  v.id = 7;
  v.p0_px = v.p1_px = Eigen::Vector2d(320, 240);
  flow.vectors = {v};
  const Pose pose = forward_pose(0);
  (void)triangulator.add_frame(flow, 0, pose.R_ned_body, pose.p_ned_m);
  EXPECT_EQ(triangulator.tracks(), 1u);
  // WHEN a frame without flow comes
  (void)triangulator.add_frame(FlowResult{}, 1000, pose.R_ned_body, pose.p_ned_m);
  // THEN every track is forgotten; a frame without the track forgets it too
  EXPECT_EQ(triangulator.tracks(), 0u);
  (void)triangulator.add_frame(flow, 2000, pose.R_ned_body, pose.p_ned_m);
  flow.vectors.clear();
  (void)triangulator.add_frame(flow, 3000, pose.R_ned_body, pose.p_ned_m);
  EXPECT_EQ(triangulator.tracks(), 0u);
}

// ---------------------------------------------------------------------------------------------
// Rendered frames: the photo laid on the ground (north up, `m_per_px` metres a pixel, mirrored
// beyond its edges), on flat ground or with the 1 m step at kStepX_m (its face textured too).
class GroundRenderer {
 public:
  GroundRenderer(const cv::Mat& photo_grey, double m_per_px, bool with_step)
      : photo_(photo_grey),
        m_per_px_(m_per_px),
        with_step_(with_step),
        camera_(LensOptions{}, CameraMountOptions{}, 640, 480) {
    rays_.resize(640 * 480);
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const auto r = camera_.pixel_to_ray(u, v);
        rays_[static_cast<std::size_t>(v * 640 + u)] = r ? *r : Eigen::Vector3d::Zero();
      }
  }

  cv::Mat render(const Pose& pose) const {
    cv::Mat map_x(480, 640, CV_32F, cv::Scalar(-1e6)), map_y(480, 640, CV_32F, cv::Scalar(-1e6));
    const Eigen::Matrix3d R = pose.R_ned_body * camera_.R_body_camera();
    const Eigen::Vector3d& c = pose.p_ned_m;
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const Eigen::Vector3d& r = rays_[static_cast<std::size_t>(v * 640 + u)];
        if (r.z() == 0 && r.squaredNorm() == 0) continue;
        const Eigen::Vector3d d = R * r;
        if (!(d.z() > 1e-3)) continue;
        const Eigen::Vector2d tex = hit(c, d);
        map_x.at<float>(v, u) = static_cast<float>(tex.x() / m_per_px_ + photo_.cols / 2.0);
        map_y.at<float>(v, u) = static_cast<float>(tex.y() / m_per_px_ + photo_.rows / 2.0);
      }
    cv::Mat out;
    cv::remap(photo_, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
    return out;
  }

  const CameraModel& camera() const { return camera_; }

 private:
  // Texture coordinates (m) of the surface the ray from c along d (downwards) meets: east and
  // south on the ground, and on the step's face east and depth below its top.
  Eigen::Vector2d hit(const Eigen::Vector3d& c, const Eigen::Vector3d& d) const {
    auto at_z = [&](double z) { return c + d * ((z - c.z()) / d.z()); };
    if (with_step_) {
      const Eigen::Vector3d top = at_z(-1.0);
      if (top.x() >= kStepX_m) return Eigen::Vector2d(top.y(), -top.x());
      const Eigen::Vector3d bottom = at_z(0.0);
      if (bottom.x() < kStepX_m) return Eigen::Vector2d(bottom.y(), -bottom.x());
      const Eigen::Vector3d face = c + d * ((kStepX_m - c.x()) / d.x());
      return Eigen::Vector2d(face.y(), -kStepX_m + (face.z() + 1.0));
    }
    const Eigen::Vector3d g = at_z(0.0);
    return Eigen::Vector2d(g.y(), -g.x());
  }

  cv::Mat photo_;
  double m_per_px_;
  bool with_step_;
  CameraModel camera_;
  std::vector<Eigen::Vector3d> rays_;
};

cv::Mat aero_grey() {
  const cv::Mat photo = cv::imread(kAero1, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(photo.empty()) << kAero1 << " missing: tools/install-deps.sh installs opencv-doc";
  return photo;
}

// Where the ray through pixel `px` from `pose` meets the flat ground (z = 0).
Eigen::Vector3d on_ground(const CameraModel& camera, const Pose& pose, const Eigen::Vector2d& px) {
  const Eigen::Vector3d d =
      pose.R_ned_body * camera.R_body_camera() * *camera.pixel_to_ray(px.x(), px.y());
  return pose.p_ned_m + d * (-pose.p_ned_m.z() / d.z());
}

TEST(FlowTrackerIdentity, IdsFollowOneGroundFeatureOverFrames) {
  // GIVEN frames of the forward flight over aero1.jpg (3 cm a pixel) rendered through the lens
  const cv::Mat photo = aero_grey();
  ASSERT_FALSE(photo.empty());
  const GroundRenderer renderer(photo, 0.03, false);
  FlowTracker tracker(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  std::map<std::uint64_t, Eigen::Vector3d> first_ground;  // where each track started
  std::map<std::uint64_t, TimeUs> first_seen;
  std::vector<double> drift_m;
  std::uint64_t max_id = 0;
  int checked = 0;
  std::vector<std::uint64_t> prev_ids;
  std::vector<cv::Point2f> prev_points;
  Pose prev_pose = forward_pose(0);
  for (int f = 0; f < 20; ++f) {
    const Pose pose = forward_pose(f);
    const TimeUs t_us = s_to_us(f / kRateHz);
    // WHEN the tracker runs over them
    const FlowResult r = tracker.track(renderer.render(pose), t_us, std::nullopt);
    // THEN every vector continues a point of the previous frame under the same id, from where
    // that point was, one frame older, with its seeding time unchanged
    std::set<std::uint64_t> seen;
    for (const FlowVector& v : r.vectors) {
      ASSERT_NE(v.id, 0u);
      EXPECT_TRUE(seen.insert(v.id).second) << "id " << v.id << " twice";
      const auto k = std::find(prev_ids.begin(), prev_ids.end(), v.id);
      ASSERT_NE(k, prev_ids.end()) << "id " << v.id << " not tracked on the previous frame";
      const cv::Point2f& p0 = prev_points[static_cast<std::size_t>(k - prev_ids.begin())];
      EXPECT_EQ(v.p0_px, Eigen::Vector2d(p0.x, p0.y));
      const Eigen::Vector3d g0 = on_ground(renderer.camera(), prev_pose, v.p0_px);
      if (first_ground.count(v.id) == 0) {
        first_ground[v.id] = g0;
        first_seen[v.id] = v.first_seen_us;
        EXPECT_EQ(v.age_frames, 1);
        EXPECT_EQ(v.first_seen_us, s_to_us((f - 1) / kRateHz));  // seeded on the previous frame
      }
      EXPECT_EQ(first_seen[v.id], v.first_seen_us);
      // ... and the point stays on one ground feature
      drift_m.push_back((on_ground(renderer.camera(), pose, v.p1_px) - first_ground[v.id]).norm());
      ++checked;
    }
    // ... the parallel vectors are parallel, and new ids are larger than any before
    ASSERT_EQ(tracker.ids().size(), tracker.points().size());
    ASSERT_EQ(tracker.first_seen_us().size(), tracker.points().size());
    ASSERT_EQ(tracker.ages_frames().size(), tracker.points().size());
    std::uint64_t frame_max = max_id;
    for (std::size_t i = 0; i < tracker.ids().size(); ++i) {
      if (tracker.ages_frames()[i] == 0) {
        EXPECT_GT(tracker.ids()[i], max_id);
        EXPECT_EQ(tracker.first_seen_us()[i], t_us);
      }
      frame_max = std::max(frame_max, tracker.ids()[i]);
    }
    for (std::size_t i = 0; i < r.vectors.size(); ++i) EXPECT_EQ(tracker.ids()[i], r.vectors[i].id);
    max_id = frame_max;
    prev_ids = tracker.ids();
    prev_points = tracker.points();
    prev_pose = pose;
  }
  int long_tracks = 0;
  for (const auto& [id, g] : first_ground) {
    (void)g;
    long_tracks += first_seen[id] == 0;
  }
  std::printf(
      "tracker ids over 20 rendered frames: %d vectors checked, %zu tracks, %d from the first "
      "frame; ground drift of a track median %.3f m p95 %.3f m\n",
      checked, first_ground.size(), long_tracks, percentile(drift_m, 0.5),
      percentile(drift_m, 0.95));
  EXPECT_GE(checked, 2000);
  EXPECT_GE(long_tracks, 100);
  EXPECT_LE(percentile(drift_m, 0.95), 0.05);
}

// The real tracker and the triangulator on rendered frames.
struct RenderedFigures {
  std::vector<double> err_m, ratio, z_low, z_high;
  std::size_t points = 0;
  std::size_t tracks = 0;
  int within = 0;
};

RenderedFigures run_rendered(bool with_step, int frames) {
  const cv::Mat photo = aero_grey();
  RenderedFigures fig;
  if (photo.empty()) return fig;
  const GroundRenderer renderer(photo, 0.03, with_step);
  FlowTracker tracker(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  TrackTriangulator triangulator(TriangulationOptions{}, tracker.camera());
  std::map<std::uint64_t, TriangulatedPoint> last;
  for (int f = 0; f < frames; ++f) {
    const Pose pose = forward_pose(f);
    const TimeUs t_us = s_to_us(f / kRateHz);
    const FlowResult r = tracker.track(renderer.render(pose), t_us, std::nullopt);
    for (const TriangulatedPoint& p :
         triangulator.add_frame(r, t_us, pose.R_ned_body, pose.p_ned_m)) {
      ++fig.points;
      last[p.track_id] = p;
      // Truth: the surface the ray from the newest camera through the point meets.
      const double ground_z = with_step ? step(p.p_ned_m.x(), 0) : 0.0;
      if (with_step && std::abs(p.p_ned_m.x() - kStepX_m) < 0.5) continue;  // the edge
      const double e = std::abs(p.p_ned_m.z() - ground_z);
      fig.err_m.push_back(e);
      fig.ratio.push_back(e / p.sigma_m);
      fig.within += e <= 3 * p.sigma_m;
    }
  }
  fig.tracks = last.size();
  for (const auto& [id, p] : last) {
    if (p.p_ned_m.x() < kStepX_m - 0.5) fig.z_low.push_back(p.p_ned_m.z());
    if (p.p_ned_m.x() > kStepX_m + 0.5) fig.z_high.push_back(p.p_ned_m.z());
  }
  return fig;
}

TEST(TrackTriangulatorRendered, RealTrackerOverPhotoGround) {
  // GIVEN 60 frames (2 s) of the forward flight over aero1.jpg laid flat, and over it with a 1 m
  // step 5 m ahead (its top in view for the last second), rendered through the lens, tracked by the
  // FlowTracker (not derotated)
  for (bool with_step : {false, true}) {
    // WHEN its tracks are triangulated with the true poses
    const RenderedFigures fig = run_rendered(with_step, 60);
    const double coverage =
        fig.err_m.empty() ? 0.0
                          : static_cast<double>(fig.within) / static_cast<double>(fig.err_m.size());
    std::printf(
        "rendered %s: %zu points from %zu tracks, height error median %.3f m p95 %.3f m, "
        "error/sigma median %.2f, within 3 sigma %.1f %%; last point per track: %zu below "
        "(median z %.3f), %zu on top (median z %.3f)\n",
        with_step ? "1 m step" : "flat", fig.points, fig.tracks, percentile(fig.err_m, 0.5),
        percentile(fig.err_m, 0.95), percentile(fig.ratio, 0.5), 100 * coverage, fig.z_low.size(),
        percentile(fig.z_low, 0.5), fig.z_high.size(), percentile(fig.z_high, 0.5));
    // THEN the heights are those of the ground, within the reported uncertainty
    ASSERT_GE(fig.points, 200u);
    EXPECT_LE(percentile(fig.err_m, 0.5), 0.05);
    EXPECT_LE(percentile(fig.err_m, 0.95), 0.3);
    EXPECT_GE(coverage, 0.85);
    EXPECT_NEAR(percentile(fig.z_low, 0.5), 0.0, 0.05);
    if (with_step) {
      ASSERT_GE(fig.z_high.size(), 10u);
      EXPECT_NEAR(percentile(fig.z_high, 0.5), -1.0, 0.08);
    }
  }
}

TEST(TrackTriangulatorRendered, TwoWarpedPhotoViewsGiveTheirDepth) {
  // GIVEN two views of the photo laid flat 3 m below, 0.3 m apart (camera-frame homography of a
  // plane, applied through the fisheye model by the per-pixel ray cast), a track needing only
  // these two views
  const cv::Mat photo = aero_grey();
  ASSERT_FALSE(photo.empty());
  const GroundRenderer renderer(photo, 0.03, false);
  FlowTracker tracker(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  TriangulationOptions options;
  options.min_views = 2;
  options.min_parallax_rad = 3 * kDeg;
  TrackTriangulator triangulator(options, tracker.camera());
  std::vector<double> z;
  for (int f = 0; f < 2; ++f) {
    const Pose pose{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3 * f, 0.1 * f, -3.0)};
    const FlowResult r = tracker.track(renderer.render(pose), s_to_us(f * 0.1), std::nullopt);
    // WHEN the tracker's flow between them is triangulated
    for (const TriangulatedPoint& p :
         triangulator.add_frame(r, s_to_us(f * 0.1), pose.R_ned_body, pose.p_ned_m))
      z.push_back(p.p_ned_m.z());
  }
  // THEN the points lie on the ground plane
  std::printf("two warped views: %zu points, z median %.3f m, p10 %.3f p90 %.3f\n", z.size(),
              percentile(z, 0.5), percentile(z, 0.1), percentile(z, 0.9));
  ASSERT_GE(z.size(), 50u);
  EXPECT_NEAR(percentile(z, 0.5), 0.0, 0.03);
  EXPECT_NEAR(percentile(z, 0.1), 0.0, 0.15);
  EXPECT_NEAR(percentile(z, 0.9), 0.0, 0.15);
}

}  // namespace
}  // namespace vtol
