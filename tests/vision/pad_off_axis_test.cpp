// Pad detection across the whole view (issue 11 parts 2 and 3): pads placed uniformly over the
// off-axis angle up to the ROI's edge, where the fisheye squeezes the disc into an ellipse, over
// procedural ground and the opencv-doc aerial photographs, with red distractors. Figures per
// off-axis band are printed (the README quotes them); the targets are asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;
const char* const kPhotoDir = "/usr/share/doc/opencv-doc/examples/data";

// Off-axis bands of the pad centre (degrees from the optical axis); the last ends at the ROI.
constexpr std::array<double, 8> kBandEdgesDeg = {0, 10, 20, 30, 40, 50, 60, 90};
constexpr int kBands = static_cast<int>(kBandEdgesDeg.size()) - 1;

int band_of(double theta_deg) {
  for (int b = 0; b < kBands; ++b) {
    if (theta_deg < kBandEdgesDeg[b + 1]) return b;
  }
  return kBands - 1;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

Eigen::Matrix3d ned_camera(const VehiclePose& pose) {
  return CameraModel::rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad) *
         CameraModel::rotation_body_camera(CameraMountOptions{});
}

Eigen::Vector3d down_in_camera(const VehiclePose& pose) {
  return ned_camera(pose).transpose() * Eigen::Vector3d::UnitZ();
}

// The three grounds, cycled: procedural, aero1.jpg, aero3.jpg.
struct Grounds {
  std::array<SceneOptions, 3> base;
  Grounds() {
    for (int i = 1; i < 3; ++i) {
      base[i].texture_path = std::string(kPhotoDir) + (i == 1 ? "/aero1.jpg" : "/aero3.jpg");
      base[i].texture_m_per_px = 0.02;
      const Status loaded = load_texture(base[i]);
      EXPECT_TRUE(loaded.has_value())
          << base[i].texture_path << " missing: tools/install-deps.sh installs opencv-doc";
    }
  }
};

struct Case {
  RenderedFrame frame;
  VehiclePose pose;
  double theta_deg = 0;  // the pad centre's off-axis angle (truth)
};

// A random pose (height 0.8–7 m, roll and pitch ±10°, any heading, anywhere over the ground)
// and, with a pad, the pad where a ray θ off the optical axis meets the ground, θ uniform up to
// the ROI's edge (poses whose whole pad is not 3 px inside the ROI are drawn again: the detector
// takes an outline running along the ROI's edge for a cut one); ten red
// distractors over the footprint; light, noise, blur and vignetting varied.
Case random_case(cv::RNG& rng, const SceneOptions& ground, bool with_pad, double roi_px) {
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  const double theta_roi = roi_px / camera.fx_px();
  Case c;
  for (int attempt = 0; attempt < 500; ++attempt) {
    SceneOptions scene = ground;
    scene.draw_pad = with_pad;
    scene.texture_seed = static_cast<std::uint32_t>(rng.uniform(1, 1000000));
    scene.seed = static_cast<std::uint64_t>(rng.uniform(1, 1000000));
    scene.illumination_gain = rng.uniform(0.75, 1.25);
    scene.illumination_offset = rng.uniform(-15.0, 15.0);
    scene.noise_sigma = rng.uniform(0.0, 5.0);
    scene.blur_sigma_px = rng.uniform(0.0, 1.2);
    scene.vignetting = rng.uniform(0.0, 0.3);
    const double h = rng.uniform(0.8, 7.0);
    c.pose.p_ned_m = Eigen::Vector3d(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), -h);
    c.pose.roll_rad = rng.uniform(-10.0, 10.0) * kDeg;
    c.pose.pitch_rad = rng.uniform(-10.0, 10.0) * kDeg;
    c.pose.yaw_rad = rng.uniform(-M_PI, M_PI);
    const double theta = rng.uniform(0.0, theta_roi), azimuth = rng.uniform(-M_PI, M_PI);
    const Eigen::Vector3d ray =
        ned_camera(c.pose) * Eigen::Vector3d(std::sin(theta) * std::cos(azimuth),
                                             std::sin(theta) * std::sin(azimuth), std::cos(theta));
    if (ray.z() < 0.1) continue;
    scene.pad_ne_m = c.pose.p_ned_m.head<2>() + ray.head<2>() * (h / ray.z());
    const double reach = h * std::tan(std::min(theta_roi, 80.0 * kDeg)) + 1.0;
    add_random_distractors(scene, 10, c.pose.p_ned_m.head<2>(), reach,
                           static_cast<std::uint64_t>(rng.uniform(1, 1000000)));
    const GroundTruth t = scene_truth(scene, LensOptions{}, CameraMountOptions{}, c.pose);
    if (with_pad && !(t.whole_pad_in_view && t.max_rim_offset_px <= roi_px - 3)) continue;
    c.frame = render_with_truth(scene, LensOptions{}, CameraMountOptions{}, c.pose);
    c.theta_deg = std::hypot(t.u_px - camera.lens().cx_px, t.v_px - camera.lens().cy_px) /
                  camera.fx_px() / kDeg;
    return c;
  }
  ADD_FAILURE() << "no pose with the pad in the ROI";
  return c;
}

struct Band {
  int frames = 0, found = 0;
  std::vector<double> errors;
  void add(bool hit, double error_px) {
    ++frames;
    if (!hit) return;
    ++found;
    errors.push_back(error_px);
  }
};

struct Tally {
  std::array<Band, kBands> bands;
  int no_pad = 0, false_hits = 0;
  Band over(double max_deg) const {
    Band all;
    for (int b = 0; b < kBands; ++b) {
      if (kBandEdgesDeg[b] >= max_deg) break;
      all.frames += bands[b].frames;
      all.found += bands[b].found;
      all.errors.insert(all.errors.end(), bands[b].errors.begin(), bands[b].errors.end());
    }
    return all;
  }
  void print(const char* what) const {
    std::printf("[ figures  ] %s\n", what);
    for (int b = 0; b < kBands; ++b) {
      const Band& x = bands[b];
      if (x.frames == 0) continue;
      std::printf(
          "[ figures  ]   %2.0f-%2.0f deg: found %3d/%3d (%5.1f %%), centre error median %.2f px "
          "p95 %.2f px\n",
          kBandEdgesDeg[b], b + 1 == kBands ? 66.0 : kBandEdgesDeg[b + 1], x.found, x.frames,
          100.0 * x.found / x.frames, percentile(x.errors, 0.5), percentile(x.errors, 0.95));
    }
    const Band all = over(90);
    std::printf(
        "[ figures  ]   all: found %d/%d (%.1f %%), median %.2f px p95 %.2f px; no pad: %d/%d "
        "false\n",
        all.found, all.frames, 100.0 * all.found / std::max(1, all.frames),
        percentile(all.errors, 0.5), percentile(all.errors, 0.95), false_hits, no_pad);
  }
};

double error_px(const PadDetection& d, const GroundTruth& t) {
  return std::hypot(d.u_px - t.u_px, d.v_px - t.v_px);
}

PadDetector make_detector() {
  return PadDetector::create(DetectorOptions{}, LensOptions{}, CameraMountOptions{}).value();
}

TEST(PadOffAxis, WholeViewWithAttitudeAndHeightMeetsTheTargets) {
  // GIVEN 360 frames (seed 1111) with the whole pad in the ROI, uniform over the off-axis angle,
  // a third each over procedural ground, aero1.jpg and aero3.jpg, and 120 without the pad, all
  // with red distractors (rectangles and small discs)
  const Grounds grounds;
  PadDetector detector = make_detector();
  cv::RNG rng(1111);
  Tally with_attitude, level_prior;
  constexpr int kWithPad = 360, kWithoutPad = 120;
  for (int i = 0; i < kWithPad + kWithoutPad; ++i) {
    const bool pad = i < kWithPad;
    const Case c = random_case(rng, grounds.base[i % 3], pad, detector.options().roi_radius_px);
    const double sonar_m = c.frame.truth.height_m * (1.0 + rng.uniform(-0.05, 0.05));
    // WHEN each is detected alone with the sonar height, with the attitude and without it
    detector.reset_tracking();
    const PadDetection d = detector.detect(c.frame.bgr, 0, sonar_m, down_in_camera(c.pose));
    detector.reset_tracking();
    const PadDetection level = detector.detect(c.frame.bgr, 0, sonar_m);
    if (pad) {
      const int b = band_of(c.theta_deg);
      with_attitude.bands[b].add(d.found, error_px(d, c.frame.truth));
      level_prior.bands[b].add(level.found, error_px(level, c.frame.truth));
    } else {
      ++with_attitude.no_pad;
      ++level_prior.no_pad;
      with_attitude.false_hits += d.found;
      level_prior.false_hits += level.found;
    }
  }
  with_attitude.print("whole view, sonar height and attitude given:");
  level_prior.print("whole view, sonar height, no attitude (level +-10 deg prior):");
  // THEN ≥ 98 % are found within 60°, ≥ 95 % up to the ROI's edge, the centre is within
  // 0.5 px (median) and 1.5 px (p95), and at most 1 % of the empty frames give a pad
  const Band within60 = with_attitude.over(60), all = with_attitude.over(90);
  EXPECT_GE(within60.found, 0.98 * within60.frames);
  EXPECT_GE(all.found, 0.95 * all.frames);
  EXPECT_LE(percentile(all.errors, 0.5), 0.5);
  EXPECT_LE(percentile(all.errors, 0.95), 1.5);
  EXPECT_LE(with_attitude.false_hits, 0.01 * kWithoutPad);
  EXPECT_LE(level_prior.false_hits, 0.01 * kWithoutPad);
}

TEST(PadOffAxis, IndependentPhotosWithoutAttitudeOrHeight) {
  // GIVEN 300 independent frames 2 s apart (seed 2222: no tracking carries over), the whole pad
  // in the ROI at 0.8–7 m, ±10° tilt, over procedural ground and the aerial photographs, with red
  // distractors, and 60 without the pad
  const Grounds grounds;
  PadDetector detector = make_detector();
  cv::RNG rng(2222);
  Tally tally;
  constexpr int kWithPad = 300, kWithoutPad = 60;
  for (int i = 0; i < kWithPad + kWithoutPad; ++i) {
    const bool pad = i < kWithPad;
    const Case c = random_case(rng, grounds.base[i % 3], pad, detector.options().roi_radius_px);
    // WHEN each is detected as `vtolpilot detect` does without frames.csv attitude columns: no
    // height, no attitude
    const PadDetection d = detector.detect(c.frame.bgr, i * 2'000'000, std::nullopt);
    if (pad) {
      tally.bands[band_of(c.theta_deg)].add(d.found, error_px(d, c.frame.truth));
    } else {
      ++tally.no_pad;
      tally.false_hits += d.found;
    }
  }
  tally.print("independent photos, no height, no attitude:");
  // THEN ≥ 99 % are found with the centre within 3 px (p95)
  const Band all = tally.over(90);
  EXPECT_GE(all.found, 0.99 * all.frames);
  EXPECT_LE(percentile(all.errors, 0.95), 3.0);
}

}  // namespace
}  // namespace vtol
