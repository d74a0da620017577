// The flow tracker on frames rendered from known poses: FOE of both methods against the
// projection of the true velocity, time-to-contact, ground velocity, derotation, re-seeding.
// Figures are printed; the bounds are the measured ones with a margin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Geometry>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/optical_flow.hpp"

namespace vtol {
namespace {

struct Truth {
  bool foe_visible = false;
  Eigen::Vector2d foe_px = Eigen::Vector2d::Zero();
  double tau_s = 0;
  Eigen::Vector3d v_body_m_s = Eigen::Vector3d::Zero();
  double height_m = 0;
};

Truth truth_for(const LensOptions& lens, const CameraMountOptions& mount, const VehiclePose& pose,
                const Eigen::Vector3d& v_ned_m_s) {
  Truth t;
  const Eigen::Matrix3d r_nb =
      CameraModel::rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad);
  const Eigen::Vector3d v_camera =
      (r_nb * CameraModel::rotation_body_camera(mount)).transpose() * v_ned_m_s;
  if (v_camera.z() > 1e-9) {
    t.foe_visible = true;
    t.foe_px =
        CameraModel(lens, mount, 640, 480).normalised_to_pixel(v_camera.head<2>() / v_camera.z());
  }
  t.height_m = -pose.p_ned_m.z();
  t.tau_s = v_ned_m_s.z() > 0 ? t.height_m / v_ned_m_s.z() : 0;
  t.v_body_m_s = r_nb.transpose() * v_ned_m_s;
  return t;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

struct DescentFigures {
  int frames = 0;  // frames with flow
  int design_valid = 0, lsq_valid = 0, tau_valid = 0;
  std::vector<double> design_err_px, lsq_err_px, tau_rel_err;
};

// Descent at `speed` from 3 m with a small lateral drift and a constant attitude.
DescentFigures run_descent(double speed_m_s, double rate_hz, int frames) {
  const SceneOptions scene;
  const LensOptions lens;
  const CameraMountOptions mount;
  const FlowOptions options;
  FlowTracker tracker(options, lens, mount);
  const Eigen::Vector3d v_ned(0.04, -0.03, speed_m_s);
  DescentFigures fig;
  for (int i = 0; i < frames; ++i) {
    const double t_s = i / rate_hz;
    VehiclePose pose;
    pose.p_ned_m = Eigen::Vector3d(0.3, -0.2, -3.0) + v_ned * t_s;
    pose.roll_rad = 0.05;
    pose.pitch_rad = -0.035;
    pose.yaw_rad = 0.4;
    const cv::Mat frame = render_view(scene, lens, mount, pose);
    const FlowResult r = tracker.track(frame, s_to_us(t_s), BodyRates{});
    if (!r.has_flow) continue;
    const Truth truth = truth_for(lens, mount, pose, v_ned);
    ++fig.frames;
    if (r.foe_design.valid) {
      ++fig.design_valid;
      fig.design_err_px.push_back(
          (Eigen::Vector2d(r.foe_design.u_px, r.foe_design.v_px) - truth.foe_px).norm());
    }
    if (r.foe_lsq.valid) {
      ++fig.lsq_valid;
      fig.lsq_err_px.push_back(
          (Eigen::Vector2d(r.foe_lsq.u_px, r.foe_lsq.v_px) - truth.foe_px).norm());
    }
    if (r.divergence.valid) {
      ++fig.tau_valid;
      fig.tau_rel_err.push_back(std::abs(r.divergence.tau_s - truth.tau_s) / truth.tau_s);
    }
  }
  std::printf(
      "descent %.1f m/s at %2.0f Hz: %d frames | design FOE valid %d, err median %.1f px p95 %.1f "
      "| lsq FOE valid %d, err median %.2f px p95 %.2f | tau valid %d, rel err median %.3f p95 "
      "%.3f\n",
      speed_m_s, rate_hz, fig.frames, fig.design_valid, percentile(fig.design_err_px, 0.5),
      percentile(fig.design_err_px, 0.95), fig.lsq_valid, percentile(fig.lsq_err_px, 0.5),
      percentile(fig.lsq_err_px, 0.95), fig.tau_valid, percentile(fig.tau_rel_err, 0.5),
      percentile(fig.tau_rel_err, 0.95));
  return fig;
}

TEST(FlowTracker, DescentsFocusOfExpansionAndTimeToContact) {
  // GIVEN descents at 0.3–1 m/s from 3 m with drift and attitude, at 10 and 30 Hz
  for (double speed : {0.3, 0.6, 1.0}) {
    for (double rate : {10.0, 30.0}) {
      // WHEN the tracker runs over them
      const DescentFigures fig = run_descent(speed, rate, 10);
      // THEN both FOEs are found on most frames, near the projected velocity, and τ is close
      ASSERT_EQ(fig.frames, 9);
      EXPECT_GE(fig.lsq_valid, 9) << speed << " m/s " << rate << " Hz";
      EXPECT_GE(fig.design_valid, 8) << speed << " m/s " << rate << " Hz";
      // Measured (Release): lsq median 0.14–1.5 px, p95 ≤ 2 px; design median 5–10 px, p95
      // ≤ 15 px; τ relative error median ≤ 2 %, p95 ≤ 5 % (the 0.3 m/s, 30 Hz case is the worst:
      // 0.7 px of flow at 200 px from the FOE).
      EXPECT_LE(percentile(fig.lsq_err_px, 0.5), 2.0);
      EXPECT_LE(percentile(fig.lsq_err_px, 0.95), 3.0);
      EXPECT_LE(percentile(fig.design_err_px, 0.5), 15.0);
      EXPECT_LE(percentile(fig.design_err_px, 0.95), 25.0);
      EXPECT_GE(fig.tau_valid, 9);
      EXPECT_LE(percentile(fig.tau_rel_err, 0.5), 0.05);
      EXPECT_LE(percentile(fig.tau_rel_err, 0.95), 0.10);
    }
  }
}

// Euler angles (Z-Y-X) of a body-to-NED rotation, for render_view.
VehiclePose pose_from_rotation(const Eigen::Matrix3d& r, const Eigen::Vector3d& p) {
  VehiclePose pose;
  pose.p_ned_m = p;
  pose.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  pose.pitch_rad = -std::asin(std::clamp(r(2, 0), -1.0, 1.0));
  pose.roll_rad = std::atan2(r(2, 1), r(2, 2));
  return pose;
}

TEST(FlowTracker, PureRotationGivesNearZeroDerotatedFlow) {
  // GIVEN a hover at 3 m turning at a constant body rate, seen at 30 Hz
  const SceneOptions scene;
  const LensOptions lens;
  const CameraMountOptions mount;
  const Eigen::Vector3d w_body(0.3, -0.25, 0.5);  // rad/s
  const Eigen::Matrix3d r0 = CameraModel::rotation_ned_body(0.02, -0.03, 0.3);
  FlowTracker with_rates(FlowOptions{}, lens, mount);
  FlowTracker without(FlowOptions{}, lens, mount);
  std::vector<double> derotated_px, raw_px;
  for (int i = 0; i < 6; ++i) {
    const double t_s = i / 30.0;
    const Eigen::Matrix3d r =
        r0 * Eigen::AngleAxisd(w_body.norm() * t_s, w_body.normalized()).toRotationMatrix();
    const cv::Mat frame =
        render_view(scene, lens, mount, pose_from_rotation(r, Eigen::Vector3d(0, 0, -3)));
    const BodyRates rates{w_body.x(), w_body.y(), w_body.z()};
    // WHEN it runs with the body rates, and without them
    const FlowResult a = with_rates.track(frame, s_to_us(t_s), rates);
    const FlowResult b = without.track(frame, s_to_us(t_s), std::nullopt);
    for (const FlowVector& f : a.vectors)
      derotated_px.push_back(f.flow().norm() * lens.k_px_per_rad);
    for (const FlowVector& f : b.vectors) raw_px.push_back(f.flow().norm() * lens.k_px_per_rad);
    if (i > 0) {
      EXPECT_TRUE(a.derotated && !b.derotated);
    }
  }
  // THEN the derotated flow is near zero while the raw flow is several pixels
  const double der_med = percentile(derotated_px, 0.5), der_p95 = percentile(derotated_px, 0.95);
  const double raw_med = percentile(raw_px, 0.5);
  std::printf(
      "pure rotation |w| %.2f rad/s at 30 Hz: raw flow median %.2f px (normalised·k), "
      "derotated median %.3f px p95 %.3f px, %zu vectors\n",
      w_body.norm(), raw_med, der_med, der_p95, derotated_px.size());
  ASSERT_GT(derotated_px.size(), 500u);
  EXPECT_GT(raw_med, 3.0);
  EXPECT_LT(der_med, 0.1);
  EXPECT_LT(der_p95, 0.3);
}

TEST(FlowTracker, GroundVelocityOfALateralTranslation) {
  // GIVEN a lateral translation (0.5 m/s north, 0.2 m/s east) at 3 m, yawed 0.5 rad, at 20 Hz
  const SceneOptions scene;
  const LensOptions lens;
  const CameraMountOptions mount;
  const Eigen::Vector3d v_ned(0.5, 0.2, 0.0);
  FlowTracker tracker(FlowOptions{}, lens, mount);
  std::vector<double> err_m_s;
  for (int i = 0; i < 6; ++i) {
    const double t_s = i / 20.0;
    VehiclePose pose;
    pose.p_ned_m = Eigen::Vector3d(0, 0, -3) + v_ned * t_s;
    pose.roll_rad = 0.04;
    pose.pitch_rad = -0.06;
    pose.yaw_rad = 0.5;
    const FlowResult r =
        tracker.track(render_view(scene, lens, mount, pose), s_to_us(t_s), BodyRates{});
    if (!r.has_flow) continue;
    // WHEN the velocity is estimated from the flow, the height and the attitude
    const GroundVelocity v = estimate_ground_velocity(r.vectors, r.dt_s, 3.0, pose.roll_rad,
                                                      pose.pitch_rad, tracker.camera());
    const Truth truth = truth_for(lens, mount, pose, v_ned);
    ASSERT_TRUE(v.valid);
    err_m_s.push_back((v.v_body_m_s - truth.v_body_m_s).norm());
    std::printf(
        "ground velocity: estimated body (%.3f, %.3f, %.3f) m/s, truth (%.3f, %.3f, %.3f), "
        "%d inliers, residual %.3f px\n",
        v.v_body_m_s.x(), v.v_body_m_s.y(), v.v_body_m_s.z(), truth.v_body_m_s.x(),
        truth.v_body_m_s.y(), truth.v_body_m_s.z(), v.inliers, v.residual_px);
    // A sideways motion has its FOE at infinity: the least-squares FOE must not claim one.
    EXPECT_FALSE(r.foe_lsq.valid && r.foe_lsq.u_px > 0 && r.foe_lsq.u_px < 640 &&
                 r.foe_lsq.v_px > 0 && r.foe_lsq.v_px < 480);
  }
  // THEN it matches the truth within a few cm/s
  ASSERT_EQ(err_m_s.size(), 5u);
  std::printf("ground velocity error: median %.4f m/s, max %.4f m/s\n", percentile(err_m_s, 0.5),
              percentile(err_m_s, 1.0));
  EXPECT_LT(percentile(err_m_s, 1.0), 0.03);
}

TEST(FlowTracker, ForwardBackwardCheckDropsPointsOnAnUnrelatedFrameAndReseeds) {
  // GIVEN a tracker following a hover, then a frame of a different ground
  const LensOptions lens;
  const CameraMountOptions mount;
  SceneOptions scene;
  FlowTracker tracker(FlowOptions{}, lens, mount);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  const FlowResult first = tracker.track(render_view(scene, lens, mount, pose), 0, std::nullopt);
  EXPECT_FALSE(first.has_flow);
  const int max_points = FlowOptions{}.max_points;
  EXPECT_GT(first.seeded, max_points * 3 / 4);
  const FlowResult steady =
      tracker.track(render_view(scene, lens, mount, pose), 33'000, std::nullopt);
  scene.texture_seed = 99;
  // WHEN the unrelated frame arrives
  const FlowResult jump =
      tracker.track(render_view(scene, lens, mount, pose), 66'000, std::nullopt);
  std::printf("steady: %d tracked %d lost; unrelated frame: %d tracked %d lost %d re-seeded\n",
              steady.tracked, steady.lost, jump.tracked, jump.lost, jump.seeded);
  // THEN nearly every point is dropped by the check and the tracker seeds afresh
  EXPECT_GT(steady.tracked, max_points * 3 / 4);
  EXPECT_LT(steady.lost, steady.tracked / 15);  // grid nodes on flat texture fail LK
  EXPECT_LT(jump.tracked, steady.tracked / 5);
  EXPECT_GT(jump.seeded, max_points / 2);
  EXPECT_GT(static_cast<int>(tracker.points().size()), max_points * 3 / 4);
}

TEST(FlowTracker, LongGapOrRepeatedTimeRestartsTheTracks) {
  // GIVEN two frames too far apart, then one with the same time
  const LensOptions lens;
  const CameraMountOptions mount;
  const SceneOptions scene;
  FlowTracker tracker(FlowOptions{}, lens, mount);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -2);
  const cv::Mat frame = render_view(scene, lens, mount, pose);
  (void)tracker.track(frame, 0, std::nullopt);
  // WHEN tracked  THEN no flow is claimed across the gap or a repeated time, and it resumes after
  EXPECT_FALSE(tracker.track(frame, 2 * kUsPerSecond, std::nullopt).has_flow);
  EXPECT_FALSE(tracker.track(frame, 2 * kUsPerSecond, std::nullopt).has_flow);
  const FlowResult resumed = tracker.track(frame, 2 * kUsPerSecond + 50'000, std::nullopt);
  EXPECT_TRUE(resumed.has_flow);
  EXPECT_NEAR(resumed.dt_s, 0.05, 1e-9);
}

}  // namespace
}  // namespace vtol
