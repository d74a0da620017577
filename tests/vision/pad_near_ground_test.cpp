// The near-ground fallback of the pad detector, measured on rendered frames: standing on the pad
// before take-off and in the last metre of a landing the pad fills the view.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

PadDetector make_detector() {
  Expected<PadDetector> d =
      PadDetector::create(DetectorOptions{}, LensOptions{}, CameraMountOptions{});
  EXPECT_TRUE(d.has_value());
  return std::move(d).value();
}

Eigen::Matrix3d R_ned_camera(const VehiclePose& pose) {
  return CameraModel::rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad) *
         CameraModel::rotation_body_camera(CameraMountOptions{});
}

Eigen::Vector3d down_in_camera(const VehiclePose& pose) {
  return R_ned_camera(pose).transpose() * Eigen::Vector3d::UnitZ();
}

// Where the loop puts the pad: the ray through (u, v) down to the ground at the camera height,
// in NED (the camera sits at the body origin).
Eigen::Vector2d implied_pad_ne_m(const PadDetector& detector, const PadDetection& d,
                                 const VehiclePose& pose) {
  const std::optional<Eigen::Vector3d> ray = detector.camera().pixel_to_ray(d.u_px, d.v_px);
  EXPECT_TRUE(ray.has_value());
  if (!ray) return Eigen::Vector2d::Constant(1e9);
  const Eigen::Vector3d ray_ned = R_ned_camera(pose) * *ray;
  const double h = -pose.p_ned_m.z();
  EXPECT_GT(ray_ned.z(), 0.0);
  const Eigen::Vector3d p = pose.p_ned_m + ray_ned * (h / ray_ned.z());
  return p.head<2>();
}

VehiclePose pose_at(const Eigen::Vector2d& ne_m, double height_m, double roll_rad = 0.0,
                    double pitch_rad = 0.0, double yaw_rad = 0.0) {
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(ne_m.x(), ne_m.y(), -height_m);
  pose.roll_rad = roll_rad;
  pose.pitch_rad = pitch_rad;
  pose.yaw_rad = yaw_rad;
  return pose;
}

SceneOptions noisy_scene(std::uint32_t seed) {
  SceneOptions scene;
  scene.noise_sigma = 3;
  scene.texture_seed = seed;
  scene.seed = seed;
  return scene;
}

struct SweepResult {
  int frames = 0;
  int near_ground = 0;
  std::vector<double> errors_m;
};

// Vehicle offsets 0–0.4 m from the pad centre in several directions, level and with 5° of roll
// and/or pitch, at one camera height; the detector told height_scale × the true height.
SweepResult sweep(double height_m, int n_attitudes = 4, double height_scale = 1.0) {
  PadDetector detector = make_detector();
  const std::vector<Eigen::Vector2d> offsets = {
      {0, 0}, {0.2, 0}, {0.4, 0}, {0, -0.4}, {-0.28, 0.28}};
  const std::vector<std::pair<double, double>> attitudes = {
      {0, 0}, {-5 * kDeg, 5 * kDeg}, {5 * kDeg, 0}, {0, -5 * kDeg}};
  SweepResult out;
  std::uint32_t seed = 1;
  for (const Eigen::Vector2d& offset : offsets) {
    for (int a = 0; a < n_attitudes; ++a) {
      const auto [roll, pitch] = attitudes[static_cast<std::size_t>(a)];
      const VehiclePose pose = pose_at(offset, height_m, roll, pitch, 0.3 * seed);
      const RenderedFrame f =
          render_with_truth(noisy_scene(seed++), LensOptions{}, CameraMountOptions{}, pose);
      detector.reset_tracking();
      const PadDetection d =
          detector.detect(f.bgr, 0, height_scale * f.truth.height_m, down_in_camera(pose));
      ++out.frames;
      EXPECT_TRUE(d.found) << "h " << height_m << " offset " << offset.transpose() << " roll "
                           << roll << " pitch " << pitch;
      if (!d.found) continue;
      out.near_ground += d.method == PadDetection::Method::kNearGround;
      out.errors_m.push_back(implied_pad_ne_m(detector, d, pose).norm());
    }
  }
  std::sort(out.errors_m.begin(), out.errors_m.end());
  std::printf(
      "[ figures  ] %.1f m (height x %.2f): found %zu/%d (near-ground %d), ground error median "
      "%.1f cm, "
      "max %.1f cm\n",
      height_m, height_scale, out.errors_m.size(), out.frames, out.near_ground,
      out.errors_m.empty() ? 0.0 : 100 * out.errors_m[out.errors_m.size() / 2],
      out.errors_m.empty() ? 0.0 : 100 * out.errors_m.back());
  return out;
}

TEST(PadNearGround, StandingOnThePadAt30CmFindsItToAFewCentimetres) {
  // GIVEN the camera 0.3 m above the pad, up to 0.4 m off its centre, level or tilted by 5°
  // WHEN each frame is detected with the height and the attitude
  const SweepResult r = sweep(0.3);
  // THEN every frame is a near-ground fix whose implied ground position is within 3 cm
  // (measured: median 0.2 cm, max 1.7 cm)
  EXPECT_EQ(r.near_ground, r.frames);
  ASSERT_EQ(r.errors_m.size(), static_cast<std::size_t>(r.frames));
  EXPECT_LE(r.errors_m.back(), 0.03);
}

TEST(PadNearGround, ASonarHeight10PercentOffStillPlacesThePad) {
  for (const double scale : {0.9, 1.1}) {
    // GIVEN the frames at 0.3 m, level and tilted, but a height 10 % off
    // WHEN detected
    const SweepResult r = sweep(0.3, 2, scale);
    // THEN the rim fit's own radius absorbs the scale: still within 3 cm (measured max 1.9 cm)
    EXPECT_EQ(r.near_ground, r.frames) << scale;
    ASSERT_EQ(r.errors_m.size(), static_cast<std::size_t>(r.frames)) << scale;
    EXPECT_LE(r.errors_m.back(), 0.03) << scale;
  }
}

TEST(PadNearGround, HalfAMetreUpThePadIsFoundOneWayOrTheOther) {
  // GIVEN the camera 0.5 m up, where a pad off to one side is cut by the edge of the view
  // WHEN detected
  const SweepResult r = sweep(0.5);
  // THEN found every time, the cut views by the fallback, within 1 cm (measured max 0.3 cm)
  ASSERT_EQ(r.errors_m.size(), static_cast<std::size_t>(r.frames));
  EXPECT_GT(r.near_ground, 0);
  EXPECT_LE(r.errors_m.back(), 0.01);
}

TEST(PadNearGround, AtAMetreTheCircleFitStillDoesIt) {
  for (const double h : {0.7, 1.0}) {
    // GIVEN the whole pad within the view
    // WHEN detected
    const SweepResult r = sweep(h, 2);
    // THEN the ordinary circle fit finds it (the fallback is not needed), within 1 cm
    ASSERT_EQ(r.errors_m.size(), static_cast<std::size_t>(r.frames)) << h;
    EXPECT_EQ(r.near_ground, 0) << h;
    EXPECT_LE(r.errors_m.back(), 0.01) << h;
  }
}

TEST(PadNearGround, AtThreeMetresTheCircleFitWins) {
  // GIVEN the pad 0.5 m off at 3 m
  PadDetector detector = make_detector();
  const VehiclePose pose = pose_at({0.5, 0.2}, 3.0, 3 * kDeg, -2 * kDeg);
  const RenderedFrame f =
      render_with_truth(noisy_scene(7), LensOptions{}, CameraMountOptions{}, pose);
  // WHEN detected with the height and attitude
  const PadDetection d = detector.detect(f.bgr, 0, 3.0, down_in_camera(pose));
  // THEN by the circle fit
  ASSERT_TRUE(d.found);
  EXPECT_EQ(d.method, PadDetection::Method::kCircleFit);
  EXPECT_LE(implied_pad_ne_m(detector, d, pose).norm(), 0.02);
}

TEST(PadNearGround, PlainGroundIsNoPad) {
  PadDetector detector = make_detector();
  for (const double h : {0.3, 1.0}) {
    // GIVEN textured ground without the pad, seen from low
    SceneOptions scene = noisy_scene(3);
    scene.draw_pad = false;
    const VehiclePose pose = pose_at({0, 0}, h, 2 * kDeg, 0);
    const RenderedFrame f = render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
    // WHEN detected
    const PadDetection d = detector.detect(f.bgr, 0, h, down_in_camera(pose));
    // THEN nothing is found
    EXPECT_FALSE(d.found) << h;
  }
}

TEST(PadNearGround, ABigRedRectangleIsNotThePad) {
  PadDetector detector = make_detector();
  for (const double h : {0.3, 0.6, 1.0}) {
    // GIVEN a 3 m × 0.5 m red tarpaulin under the camera instead of the pad
    SceneOptions scene = noisy_scene(5);
    scene.draw_pad = false;
    RedDistractor tarp;
    tarp.shape = RedDistractor::Shape::kRectangle;
    tarp.size_m = 1.5;
    tarp.half_width_m = 0.25;
    tarp.angle_rad = 0.4;
    scene.distractors.push_back(tarp);
    const VehiclePose pose = pose_at({0.05, -0.1}, h);
    const RenderedFrame f = render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
    // WHEN detected
    const PadDetection d = detector.detect(f.bgr, 0, h, down_in_camera(pose));
    // THEN it is not taken for the pad
    EXPECT_FALSE(d.found) << h;
  }
}

TEST(PadNearGround, ClimbingOffThePadHandsOverToTheCircleFit) {
  // GIVEN a take-off 0.3 m beside the pad's centre, climbing 10 cm a frame to 2 m
  PadDetector detector = make_detector();
  const SceneOptions scene = noisy_scene(9);
  bool saw_near_ground = false, saw_circle = false;
  int i = 0;
  for (double h = 0.3; h <= 2.0 + 1e-9; h += 0.1, ++i) {
    const VehiclePose pose = pose_at({0.3, 0.1}, h, 0, 2 * kDeg);
    const RenderedFrame f = render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
    // WHEN each frame is detected in turn (tracking on)
    const PadDetection d = detector.detect(f.bgr, i * 33'000, h, down_in_camera(pose));
    // THEN every frame has a fix (no jump rejection at the hand-over), each well placed
    ASSERT_TRUE(d.found) << h;
    EXPECT_FALSE(d.jump_rejected) << h;
    EXPECT_LE(implied_pad_ne_m(detector, d, pose).norm(), 0.03) << h;
    saw_near_ground |= d.method == PadDetection::Method::kNearGround;
    saw_circle |= d.method == PadDetection::Method::kCircleFit;
  }
  EXPECT_TRUE(saw_near_ground);
  EXPECT_TRUE(saw_circle);
}

TEST(PadNearGround, WithoutAnAttitudeTheFallbackIsNotTried) {
  // GIVEN the frame standing on the pad
  PadDetector detector = make_detector();
  const VehiclePose pose = pose_at({0.1, 0}, 0.3);
  const RenderedFrame f =
      render_with_truth(noisy_scene(11), LensOptions{}, CameraMountOptions{}, pose);
  // WHEN detected without the down direction, or without the height
  // THEN no fix (the ROI-filling blob is not taken for the pad's outline)
  EXPECT_FALSE(detector.detect(f.bgr, 0, 0.3).found);
  EXPECT_FALSE(detector.detect(f.bgr, 0, std::nullopt, down_in_camera(pose)).found);
  // ...and with both, a near-ground fix
  const PadDetection d = detector.detect(f.bgr, 0, 0.3, down_in_camera(pose));
  ASSERT_TRUE(d.found);
  EXPECT_EQ(d.method, PadDetection::Method::kNearGround);
  EXPECT_DOUBLE_EQ(d.height_m, 0.3);
  EXPECT_GT(d.confidence, 0.5);
}

}  // namespace
}  // namespace vtol
