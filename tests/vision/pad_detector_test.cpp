// Pad detection measured on generated frames against the renderer's ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/core.hpp>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

PadDetector make_detector(const DetectorOptions& options = DetectorOptions{}) {
  Expected<PadDetector> d = PadDetector::create(options, LensOptions{}, CameraMountOptions{});
  EXPECT_TRUE(d.has_value());
  return std::move(d).value();
}

Eigen::Vector3d down_in_camera(const VehiclePose& pose) {
  const Eigen::Matrix3d R_ned_camera =
      CameraModel::rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad) *
      CameraModel::rotation_body_camera(CameraMountOptions{});
  return R_ned_camera.transpose() * Eigen::Vector3d::UnitZ();
}

struct Case {
  SceneOptions scene;
  VehiclePose pose;
  RenderedFrame frame;
  double sonar_height_m = 0;
};

// A random but reproducible frame: height 0.8–7 m, roll/pitch within ±10°, any heading, the
// pad offset laterally (kept inside the detector's ROI when with_pad), varied light, noise,
// blur, vignetting and red distractors.
Case random_case(cv::RNG& rng, bool with_pad, double roi_radius_px) {
  Case c;
  for (int attempt = 0; attempt < 200; ++attempt) {
    c.scene = SceneOptions{};
    c.scene.draw_pad = with_pad;
    c.scene.texture_seed = static_cast<std::uint32_t>(rng.uniform(1, 1000000));
    c.scene.seed = static_cast<std::uint64_t>(rng.uniform(1, 1000000));
    c.scene.illumination_gain = rng.uniform(0.7, 1.3);
    c.scene.illumination_offset = rng.uniform(-20.0, 20.0);
    c.scene.noise_sigma = rng.uniform(0.0, 6.0);
    c.scene.blur_sigma_px = rng.uniform(0.0, 1.5);
    c.scene.vignetting = rng.uniform(0.0, 0.4);
    const double h = rng.uniform(0.8, 7.0);
    c.pose.p_ned_m = Eigen::Vector3d(0, 0, -h);
    c.pose.roll_rad = rng.uniform(-10.0, 10.0) * kDeg;
    c.pose.pitch_rad = rng.uniform(-10.0, 10.0) * kDeg;
    c.pose.yaw_rad = rng.uniform(-M_PI, M_PI);
    const double offset = rng.uniform(0.0, 0.6) * h;
    const double bearing = rng.uniform(-M_PI, M_PI);
    c.scene.pad_ne_m = Eigen::Vector2d(offset * std::cos(bearing), offset * std::sin(bearing));
    add_random_distractors(c.scene, 8, Eigen::Vector2d::Zero(), 1.5 * h + 1.0,
                           static_cast<std::uint64_t>(rng.uniform(1, 1000000)));
    const GroundTruth t = scene_truth(c.scene, LensOptions{}, CameraMountOptions{}, c.pose);
    if (with_pad && !(t.whole_pad_in_view && t.max_rim_offset_px <= roi_radius_px - 2)) continue;
    c.frame = render_with_truth(c.scene, LensOptions{}, CameraMountOptions{}, c.pose);
    c.sonar_height_m = t.height_m * (1.0 + rng.uniform(-0.05, 0.05));  // sonar error
    return c;
  }
  ADD_FAILURE() << "no pose with the pad in view";
  return c;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

TEST(PadDetector, QualityOnGeneratedFramesMeetsTheTargets) {
  // GIVEN 150 frames with the whole pad in view and 100 without it but with red distractors
  PadDetector detector = make_detector();
  cv::RNG rng(2026);
  constexpr int kWithPad = 150, kWithoutPad = 100;
  int found = 0, found_level = 0, false_hits = 0, false_hits_no_height = 0;
  std::vector<double> errors, errors_level, radius_errors;
  for (int i = 0; i < kWithPad; ++i) {
    const Case c = random_case(rng, true, detector.options().roi_radius_px);
    // WHEN each is detected alone (no tracking), with the sonar height and the attitude
    detector.reset_tracking();
    const PadDetection d =
        detector.detect(c.frame.bgr, i * 40'000, c.sonar_height_m, down_in_camera(c.pose));
    detector.reset_tracking();
    const PadDetection level = detector.detect(c.frame.bgr, i * 40'000, c.sonar_height_m);
    if (d.found) {
      ++found;
      errors.push_back(std::hypot(d.u_px - c.frame.truth.u_px, d.v_px - c.frame.truth.v_px));
      radius_errors.push_back(std::abs(d.r_px - c.frame.truth.radius_px));
    }
    if (level.found) {
      ++found_level;
      errors_level.push_back(
          std::hypot(level.u_px - c.frame.truth.u_px, level.v_px - c.frame.truth.v_px));
    }
  }
  for (int i = 0; i < kWithoutPad; ++i) {
    const Case c = random_case(rng, false, detector.options().roi_radius_px);
    detector.reset_tracking();
    false_hits += detector.detect(c.frame.bgr, 0, c.sonar_height_m, down_in_camera(c.pose)).found;
    detector.reset_tracking();
    false_hits_no_height += detector.detect(c.frame.bgr, 0, std::nullopt).found;
  }
  ASSERT_FALSE(errors.empty());
  const double rate = static_cast<double>(found) / kWithPad;
  const double median = percentile(errors, 0.5), p95 = percentile(errors, 0.95);
  const double false_rate = static_cast<double>(false_hits) / kWithoutPad;
  std::printf(
      "[ figures  ] with attitude: detected %d/%d (%.1f %%), centre error median %.2f px, "
      "p95 %.2f px, max %.2f px; radius error median %.2f px\n",
      found, kWithPad, 100.0 * rate, median, p95, percentile(errors, 1.0),
      percentile(radius_errors, 0.5));
  if (!errors_level.empty()) {
    std::printf(
        "[ figures  ] level assumed (no attitude): detected %d/%d, centre error median "
        "%.2f px, p95 %.2f px\n",
        found_level, kWithPad, percentile(errors_level, 0.5), percentile(errors_level, 0.95));
  }
  std::printf(
      "[ figures  ] no pad, red distractors: %d/%d false detections with the sonar "
      "height, %d/%d without a height\n",
      false_hits, kWithoutPad, false_hits_no_height, kWithoutPad);
  // THEN the targets hold
  EXPECT_GE(rate, 0.99);
  EXPECT_LE(median, 1.0);
  EXPECT_LE(p95, 3.0);
  EXPECT_LE(false_rate, 0.01);
}

RenderedFrame pad_at(const Eigen::Vector2d& pad_ne_m, double height_m) {
  SceneOptions scene;
  scene.pad_ne_m = pad_ne_m;
  scene.noise_sigma = 2;
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -height_m);
  return render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
}

TEST(PadDetector, TracksThePadInAWindowAcrossFrames) {
  // GIVEN a pad drifting 5 cm per frame at 3 m
  PadDetector detector = make_detector();
  for (int i = 0; i < 5; ++i) {
    const RenderedFrame f = pad_at(Eigen::Vector2d(0.05 * i, 0.1), 3.0);
    // WHEN consecutive frames are detected
    const PadDetection d = detector.detect(f.bgr, i * 33'000, 3.0);
    // THEN the first is a full-frame search, the others are found in the tracking window
    ASSERT_TRUE(d.found) << i;
    EXPECT_EQ(d.tracked, i > 0) << i;
    EXPECT_NEAR(d.u_px, f.truth.u_px, 1.0);
    EXPECT_NEAR(d.v_px, f.truth.v_px, 1.0);
  }
}

TEST(PadDetector, RejectsAnImplausibleJumpUntilConfirmed) {
  // GIVEN a pad tracked straight below, then suddenly 2 m away (another red disc, a glitch)
  DetectorOptions options;
  options.jump_confirm_frames = 3;
  PadDetector detector = make_detector(options);
  ASSERT_TRUE(detector.detect(pad_at({0, 0}, 3.0).bgr, 0, 3.0).found);
  const RenderedFrame far = pad_at({2.0, 0}, 3.0);
  // WHEN the far pad is seen on the next frames
  const PadDetection first = detector.detect(far.bgr, 33'000, 3.0);
  const PadDetection second = detector.detect(far.bgr, 66'000, 3.0);
  const PadDetection third = detector.detect(far.bgr, 99'000, 3.0);
  // THEN it is rejected twice and believed the third time
  EXPECT_FALSE(first.found);
  EXPECT_TRUE(first.jump_rejected);
  EXPECT_FALSE(second.found);
  ASSERT_TRUE(third.found);
  EXPECT_NEAR(third.v_px, far.truth.v_px, 1.0);
}

TEST(PadDetector, AfterTheTimeoutAFarPadIsAcceptedAtOnce) {
  PadDetector detector = make_detector();
  ASSERT_TRUE(detector.detect(pad_at({0, 0}, 3.0).bgr, 0, 3.0).found);
  EXPECT_TRUE(detector.detect(pad_at({2.0, 0}, 3.0).bgr, 2'000'000, 3.0).found);
}

RenderedFrame pad_and_decoy(const Eigen::Vector2d& pad_ne_m, const Eigen::Vector2d& decoy_ne_m,
                            double height_m) {
  SceneOptions scene;
  scene.pad_ne_m = pad_ne_m;
  scene.noise_sigma = 2;
  RedDistractor decoy;
  decoy.shape = RedDistractor::Shape::kDisc;
  decoy.size_m = scene.pad_radius_m;
  decoy.bgr = scene.pad_bgr;
  decoy.ne_m = decoy_ne_m;
  scene.distractors.push_back(decoy);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -height_m);
  return render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
}

TEST(PadDetector, OfTwoIdenticalPadsTheOneNearestWhereItIsExpectedIsTaken) {
  // GIVEN two identical red discs 3 m apart seen from 4 m, level (the pad and a decoy), and the
  // expected pad's direction near each in turn (1 m off it: the request's GPS error)
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  const Eigen::Matrix3d R_camera_ned = camera.R_body_camera().transpose();
  const RenderedFrame f = pad_and_decoy({1.5, 0.0}, {-1.5, 0.0}, 4.0);
  const RenderedFrame decoy_alone = pad_at({-1.5, 0.0}, 4.0);  // where the decoy's image is
  const Eigen::Vector2d decoy_px(decoy_alone.truth.u_px, decoy_alone.truth.v_px);
  for (const double expected_north_m : {1.0, -0.5}) {
    PadDetector detector = make_detector();
    const Eigen::Vector3d expected =
        (R_camera_ned * Eigen::Vector3d(expected_north_m, 1.0, 4.0)).normalized();
    // WHEN the frame is searched with that expectation
    const PadDetection d =
        detector.detect(f.bgr, 0, 4.0, R_camera_ned * Eigen::Vector3d::UnitZ(), expected);
    // THEN the disc nearer the expectation is the one found
    ASSERT_TRUE(d.found) << expected_north_m;
    const Eigen::Vector2d want_px =
        expected_north_m > 0 ? Eigen::Vector2d(f.truth.u_px, f.truth.v_px) : decoy_px;
    EXPECT_NEAR(d.u_px, want_px.x(), 2.0) << expected_north_m;
    EXPECT_NEAR(d.v_px, want_px.y(), 2.0) << expected_north_m;
  }
}

TEST(PadDetector, AHeightThatDisagreesWithThePadSizeRejectsIt) {
  // GIVEN a pad seen from 3 m but a sonar that says 6 m
  PadDetector detector = make_detector();
  const RenderedFrame f = pad_at({0, 0}, 3.0);
  EXPECT_FALSE(detector.detect(f.bgr, 0, 6.0).found);
  detector.reset_tracking();
  const PadDetection d = detector.detect(f.bgr, 0, std::nullopt);
  ASSERT_TRUE(d.found);
  EXPECT_NEAR(d.height_m, 3.0, 0.15);  // the size implies the height
  EXPECT_GT(d.confidence, 0.5);
}

TEST(PadDetector, APadAtTheFisheyeRimIsOutsideTheRoi) {
  // GIVEN a pad whose image lies beyond the ROI radius
  const RenderedFrame f = pad_at({0, 4.0}, 1.5);
  ASSERT_GT(std::hypot(f.truth.u_px - 320, f.truth.v_px - 240), 240);
  PadDetector detector = make_detector();
  EXPECT_FALSE(detector.detect(f.bgr, 0, 1.5).found);
}

TEST(PadDetector, UnknownProfileIsAnError) {
  DetectorOptions options;
  options.hsv_profile = "moonlight";
  EXPECT_FALSE(PadDetector::create(options, LensOptions{}, CameraMountOptions{}).has_value());
}

}  // namespace
}  // namespace vtol
