// The pad's position from its pixel: back through the renderer's geometry for a tilted, turned
// vehicle, and the angle convention ArduPilot rebuilds the line of sight with.
#include "vtolpilot/vision/pad_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "vtolpilot/sim/scene.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(PadTarget, RecoversThePadPositionTheRendererUsed) {
  // GIVEN a vehicle at (10, −4, −3.2) NED, rolled 7°, pitched −5°, heading 120°, a camera 5 cm
  // ahead of the body origin, and the pad 1.1 m north, 0.6 m west of the vehicle
  CameraMountOptions mount;
  mount.x_m = 0.05;
  const CameraModel camera(LensOptions{}, mount, 640, 480);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(10, -4, -3.2);
  pose.roll_rad = 7 * kDeg;
  pose.pitch_rad = -5 * kDeg;
  pose.yaw_rad = 120 * kDeg;
  SceneOptions scene;
  scene.pad_ne_m = Eigen::Vector2d(11.1, -4.6);
  const GroundTruth truth = scene_truth(scene, LensOptions{}, mount, pose);
  ASSERT_TRUE(truth.centre_in_view);
  // WHEN the target is computed from the truth pixel, the attitude and the camera's height
  AttitudeSample att{pose.roll_rad, pose.pitch_rad, pose.yaw_rad, Eigen::Vector3d::Zero()};
  LocalPositionSample local{pose.p_ned_m, Eigen::Vector3d::Zero()};
  const std::optional<PadTarget> t =
      pad_target(camera, truth.u_px, truth.v_px, att, truth.height_m, local);
  // THEN its local NED position is the pad's, on the ground
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->p_ned_m);
  EXPECT_NEAR(t->p_ned_m->x(), 11.1, 1e-6);
  EXPECT_NEAR(t->p_ned_m->y(), -4.6, 1e-6);
  EXPECT_NEAR(t->p_ned_m->z(), 0.0, 1e-6);
  EXPECT_NEAR(t->distance_m, t->p_body_m.norm(), 1e-12);
  // AND the angles rebuild the line of sight the way ArduPilot does
  Eigen::Vector3d rebuilt(-std::tan(t->angle_y_rad), std::tan(t->angle_x_rad), 1.0);
  rebuilt.normalize();
  EXPECT_NEAR((rebuilt - t->los_body).norm(), 0.0, 1e-9);
}

TEST(PadTarget, NoTargetAboveTheHorizonOrWithoutHeight) {
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  AttitudeSample level;
  // 87° off the axis of a camera pitched 10° up: the ray points above the horizon
  AttitudeSample pitched_up = level;
  pitched_up.pitch_rad = 10 * kDeg;
  const double v_px = 240 - 203 * 87 * kDeg;  // image up = forward
  EXPECT_FALSE(pad_target(camera, 320, v_px, pitched_up, 3.0, std::nullopt));
  EXPECT_TRUE(pad_target(camera, 320, 240, level, 3.0, std::nullopt));
  EXPECT_FALSE(pad_target(camera, 320, 240, level, 0.0, std::nullopt));
  // AND without a local position there is no NED position
  EXPECT_FALSE(pad_target(camera, 320, 240, level, 3.0, std::nullopt)->p_ned_m);
}

}  // namespace
}  // namespace vtol
