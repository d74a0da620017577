// Detection and flow over real aerial photographs as the ground (Debian's opencv-doc examples,
// installed by tools/install-deps.sh): textures the procedural generator does not make — roads,
// roofs, strong edges, reddish patches.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/optical_flow.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;
const char* const kPhotoDir = "/usr/share/doc/opencv-doc/examples/data";

SceneOptions photo_scene(const std::string& photo) {
  SceneOptions scene;
  scene.texture_path = std::string(kPhotoDir) + "/" + photo;
  scene.texture_m_per_px = 0.02;  // a 640×480 photo covers 12.8 m × 9.6 m, tiled
  const Status loaded = load_texture(scene);
  EXPECT_TRUE(loaded.has_value()) << scene.texture_path
                                  << " missing: tools/install-deps.sh installs opencv-doc";
  return scene;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

Eigen::Vector3d down_in_camera(const VehiclePose& pose) {
  return (CameraModel::rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad) *
          CameraModel::rotation_body_camera(CameraMountOptions{}))
             .transpose() *
         Eigen::Vector3d::UnitZ();
}

class PhotoGround : public ::testing::TestWithParam<const char*> {};

TEST_P(PhotoGround, PadIsDetectedAndNothingElseIs) {
  // GIVEN the photo as the ground, 40 random poses (0.8–7 m, ±10°, any heading) with the whole
  // pad inside the ROI, and 40 without the pad
  const SceneOptions base = photo_scene(GetParam());
  PadDetector detector =
      PadDetector::create(DetectorOptions{}, LensOptions{}, CameraMountOptions{}).value();
  cv::RNG rng(7);
  std::vector<double> errors;
  int with_pad = 0, found = 0, false_hits = 0;
  for (int i = 0; i < 80; ++i) {
    const bool pad = i < 40;
    SceneOptions scene = base;
    scene.draw_pad = pad;
    scene.noise_sigma = rng.uniform(0.0, 4.0);
    scene.illumination_gain = rng.uniform(0.8, 1.2);
    VehiclePose pose;
    const double h = rng.uniform(0.8, 7.0);
    pose.p_ned_m = Eigen::Vector3d(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), -h);
    pose.roll_rad = rng.uniform(-10.0, 10.0) * kDeg;
    pose.pitch_rad = rng.uniform(-10.0, 10.0) * kDeg;
    pose.yaw_rad = rng.uniform(-M_PI, M_PI);
    const double offset = rng.uniform(0.0, 0.5) * h, bearing = rng.uniform(-M_PI, M_PI);
    scene.pad_ne_m = pose.p_ned_m.head<2>() +
                     Eigen::Vector2d(offset * std::cos(bearing), offset * std::sin(bearing));
    const GroundTruth truth = scene_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
    if (pad && !(truth.whole_pad_in_view &&
                 truth.max_rim_offset_px <= detector.options().roi_radius_px - 2))
      continue;
    // WHEN each frame is detected alone with the sonar height and the attitude
    const cv::Mat bgr = render_view(scene, LensOptions{}, CameraMountOptions{}, pose);
    detector.reset_tracking();
    const PadDetection d = detector.detect(bgr, 0, truth.height_m, down_in_camera(pose));
    if (pad) {
      ++with_pad;
      if (d.found) {
        ++found;
        errors.push_back(std::hypot(d.u_px - truth.u_px, d.v_px - truth.v_px));
      }
    } else {
      false_hits += d.found;
    }
  }
  ASSERT_GE(with_pad, 20);
  ASSERT_FALSE(errors.empty());
  std::printf(
      "[ figures  ] %s: detected %d/%d, centre error median %.2f px p95 %.2f px; %d/40 false\n",
      GetParam(), found, with_pad, percentile(errors, 0.5), percentile(errors, 0.95), false_hits);
  // THEN the generated-set targets hold on photographs too
  EXPECT_EQ(found, with_pad);
  EXPECT_LE(percentile(errors, 0.5), 1.0);
  EXPECT_LE(percentile(errors, 0.95), 3.0);
  EXPECT_EQ(false_hits, 0);
}

TEST_P(PhotoGround, DescentGivesTheFocusOfExpansionAndTimeToContact) {
  // GIVEN a level 0.5 m/s descent with 0.1 m/s drift from 3 m at 10 Hz over the photo
  const SceneOptions scene = photo_scene(GetParam());
  FlowTracker tracker(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  const Eigen::Vector3d v_ned(0.1, 0.0, 0.5);
  const Eigen::Vector3d v_camera =
      CameraModel::rotation_body_camera(CameraMountOptions{}).transpose() * v_ned;
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  const Eigen::Vector2d foe_truth = camera.normalised_to_pixel(v_camera.head<2>() / v_camera.z());
  std::vector<double> foe_errors, tau_errors;
  for (int i = 0; i < 8; ++i) {
    VehiclePose pose;
    pose.p_ned_m = Eigen::Vector3d(1.0, 2.0, -3.0) + v_ned * (i / 10.0);
    // WHEN the frames are tracked
    const FlowResult r = tracker.track(
        render_view(scene, LensOptions{}, CameraMountOptions{}, pose), i * 100'000, BodyRates{});
    if (!r.has_flow) continue;
    ASSERT_TRUE(r.foe_lsq.valid) << "frame " << i;
    ASSERT_TRUE(r.divergence.valid) << "frame " << i;
    foe_errors.push_back((Eigen::Vector2d(r.foe_lsq.u_px, r.foe_lsq.v_px) - foe_truth).norm());
    const double height_m = -pose.p_ned_m.z();
    tau_errors.push_back(std::abs(r.divergence.tau_s - height_m / v_ned.z()) /
                         (height_m / v_ned.z()));
  }
  std::printf(
      "[ figures  ] %s descent: lsq FOE error median %.2f px max %.2f px; tau relative "
      "error median %.3f max %.3f\n",
      GetParam(), percentile(foe_errors, 0.5), percentile(foe_errors, 1.0),
      percentile(tau_errors, 0.5), percentile(tau_errors, 1.0));
  // THEN the FOE is within a few pixels and τ within 5 %
  EXPECT_LE(percentile(foe_errors, 0.5), 2.0);
  EXPECT_LE(percentile(tau_errors, 1.0), 0.05);
}

INSTANTIATE_TEST_SUITE_P(OpencvDocAerialPhotos, PhotoGround,
                         ::testing::Values("aero1.jpg", "aero3.jpg"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::filesystem::path(info.param).stem().string();
                         });

}  // namespace
}  // namespace vtol
