// FOE, divergence and ground velocity on synthetic flow fields with exact geometry, noise and
// outliers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/foe.hpp"

namespace vtol {
namespace {

// A camera at height h over a frontal plane, moving with t_camera (m/s) for dt: the exact
// projections of a grid of ground points, with pixel noise and a share of random outliers.
// The default lens and mount, the configuration's defaults.
CameraModel default_camera() {
  return CameraModel(LensOptions{}, CameraMountOptions{}, 640, 480);
}

std::vector<FlowVector> synthetic_field(const CameraModel& camera, const Eigen::Vector3d& t_camera,
                                        double height_m, double dt_s, double noise_px,
                                        double outlier_share, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_px);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<FlowVector> out;
  for (int v = 40; v < 440; v += 16) {
    for (int u = 120; u < 520; u += 16) {
      FlowVector f;
      const auto x0 = camera.pixel_to_normalised(u, v, 60 * M_PI / 180);
      if (!x0) continue;
      f.x0 = *x0;
      const Eigen::Vector3d p0(f.x0.x() * height_m, f.x0.y() * height_m, height_m);
      const Eigen::Vector3d p1 = p0 - t_camera * dt_s;
      f.x1 = p1.head<2>() / p1.z();
      f.p0_px = camera.normalised_to_pixel(f.x0);
      f.p1_px = camera.normalised_to_pixel(f.x1) + Eigen::Vector2d(noise(rng), noise(rng));
      if (unit(rng) < outlier_share)
        f.p1_px += Eigen::Vector2d(8 * unit(rng) - 4, 8 * unit(rng) - 4);
      const auto x1 = camera.pixel_to_normalised(f.p1_px.x(), f.p1_px.y(), M_PI);
      EXPECT_TRUE(x1.has_value());
      if (x1) f.x1 = *x1;
      out.push_back(f);
    }
  }
  return out;
}

TEST(Foe, BothMethodsFindTheFocusOfANoisyFieldWithOutliers) {
  // GIVEN a descent at 0.5 m/s with drift from 3 m at 20 Hz, 0.1 px noise and 15 % outliers
  const CameraModel camera = default_camera();
  const FoeOptions options;
  const Eigen::Vector3d t(0.08, -0.05, 0.5);
  const std::vector<FlowVector> field = synthetic_field(camera, t, 3.0, 0.05, 0.1, 0.15, 7);
  const Eigen::Vector2d truth = camera.normalised_to_pixel(t.head<2>() / t.z());
  // WHEN the FOE is estimated both ways
  const FoeEstimate lsq = foe_least_squares(field, camera, options);
  const FoeEstimate design = foe_design(field, camera, options);
  const double lsq_err = (Eigen::Vector2d(lsq.u_px, lsq.v_px) - truth).norm();
  const double design_err = (Eigen::Vector2d(design.u_px, design.v_px) - truth).norm();
  std::printf(
      "synthetic FOE (truth %.1f, %.1f): lsq err %.2f px (%d/%d inliers, rms %.2f px), "
      "design err %.1f px (%d cells, solidity %.2f, circularity %.2f)\n",
      truth.x(), truth.y(), lsq_err, lsq.inliers, lsq.candidates, lsq.residual_px, design_err,
      design.inliers, design.solidity, design.circularity);
  // THEN both are valid and close, the least-squares one to a pixel
  ASSERT_TRUE(lsq.valid);
  ASSERT_TRUE(design.valid);
  EXPECT_LT(lsq_err, 3.0);  // measured 1.5 px: 0.1 px noise on ~1.7 px flow
  EXPECT_LT(design_err, 12.0);
  EXPECT_GT(lsq.inliers, 0.7 * lsq.candidates);
}

TEST(Foe, SidewaysMotionHasNoLeastSquaresFocus) {
  // GIVEN a purely sideways motion: all flow vectors parallel
  const CameraModel camera = default_camera();
  const std::vector<FlowVector> field =
      synthetic_field(camera, Eigen::Vector3d(0.5, 0.2, 0), 3.0, 0.05, 0.05, 0, 3);
  // WHEN / THEN the least-squares FOE is not valid (it is at infinity)
  const FoeEstimate lsq = foe_least_squares(field, camera, FoeOptions{});
  std::printf("sideways: lsq valid %d at (%.0f, %.0f), %d inliers\n", lsq.valid, lsq.u_px, lsq.v_px,
              lsq.inliers);
  EXPECT_FALSE(lsq.valid);
}

TEST(Foe, TooLittleFlowIsNotValid) {
  // GIVEN a hover: flow is noise only
  const CameraModel camera = default_camera();
  const std::vector<FlowVector> field =
      synthetic_field(camera, Eigen::Vector3d(0, 0, 0), 3.0, 0.05, 0.03, 0, 5);
  // WHEN / THEN neither method claims a focus
  const FoeEstimate lsq = foe_least_squares(field, camera, FoeOptions{});
  const FoeEstimate design = foe_design(field, camera, FoeOptions{});
  std::printf("hover: lsq valid %d, %d/%d inliers; design valid %d\n", lsq.valid, lsq.inliers,
              lsq.candidates, design.valid);
  EXPECT_FALSE(lsq.valid);
  EXPECT_FALSE(design.valid);
}

TEST(Divergence, TimeToContactOfAFrontalPlane) {
  // GIVEN 0.8 m/s towards a plane 2.4 m away, at 30 Hz, noise 0.05 px and 10 % outliers
  const CameraModel camera = default_camera();
  const Eigen::Vector3d t(0.05, 0.02, 0.8);
  const double dt = 1.0 / 30;
  const std::vector<FlowVector> field = synthetic_field(camera, t, 2.4, dt, 0.05, 0.1, 11);
  // WHEN the divergence is fitted about the true FOE
  const DivergenceEstimate d =
      estimate_divergence(field, t.head<2>() / t.z(), dt, camera, FoeOptions{});
  // THEN τ is the time to reach the plane at the current frame: (2.4 − 0.8·dt) / 0.8
  const double truth = (2.4 - 0.8 * dt) / 0.8;
  std::printf("divergence %.4f /s, tau %.3f s (truth %.3f), %d inliers\n", d.divergence_per_s,
              d.tau_s, truth, d.inliers);
  ASSERT_TRUE(d.valid);
  EXPECT_NEAR(d.tau_s, truth, 0.03 * truth);
  EXPECT_NEAR(d.divergence_per_s, 2 / truth, 0.03 * 2 / truth);
}

TEST(GroundVelocity, RecoversTheCameraVelocityOfAnExactField) {
  // GIVEN the exact field of a camera moving (0.3, −0.4, 0.2) m/s at 2 m, level, default mount
  const CameraModel camera = default_camera();
  const Eigen::Vector3d t_camera(0.3, -0.4, 0.2);
  const double dt = 0.05, h0 = 2.0;
  const std::vector<FlowVector> field = synthetic_field(camera, t_camera, h0, dt, 0, 0, 1);
  // WHEN estimated with the current height
  const GroundVelocity v =
      estimate_ground_velocity(field, dt, h0 - t_camera.z() * dt, 0, 0, camera);
  // THEN it is the camera velocity in the body frame (camera x = body y, camera y = −body x)
  ASSERT_TRUE(v.valid);
  EXPECT_NEAR(v.v_body_m_s.x(), 0.4, 1e-6);
  EXPECT_NEAR(v.v_body_m_s.y(), 0.3, 1e-6);
  EXPECT_NEAR(v.v_body_m_s.z(), 0.2, 1e-6);
}

}  // namespace
}  // namespace vtol
