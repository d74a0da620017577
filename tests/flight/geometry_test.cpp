// Where the pad is, from its pixel, against hand-computed cases: straight below, off-axis, with
// roll and with pitch, at the edge of the field of view; and the fix's noise model (the pad
// filter's R) on the same cases.
#include <gtest/gtest.h>

#include <cmath>

#include "vtolpilot/flight/pad_filter.hpp"
#include "vtolpilot/vision/camera_model.hpp"
#include "vtolpilot/vision/pad_geometry.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kK = 203.0;           // px/rad, the source design's lens
constexpr double kSigma = 0.5 * kDeg;  // PadFilterOptions::los_sigma_rad

const CameraModel& camera() {
  static const CameraModel model(LensOptions{}, CameraMountOptions{}, 640, 480);
  return model;
}

AttitudeSample attitude(double roll_deg, double pitch_deg, double yaw_deg) {
  AttitudeSample a;
  a.roll_rad = roll_deg * kDeg;
  a.pitch_rad = pitch_deg * kDeg;
  a.yaw_rad = yaw_deg * kDeg;
  return a;
}

PadMeasurement measurement(const PadTarget& target, const AttitudeSample& att,
                           double height_sigma_m) {
  PadMeasurement m;
  m.target = target;
  m.attitude = att;
  m.height_sigma_m = height_sigma_m;
  return m;
}

TEST(Geometry, PadStraightBelow) {
  // GIVEN a level vehicle at (1, 2, −5) heading 30°, the pad at the principal point
  const AttitudeSample att = attitude(0, 0, 30);
  const LocalPositionSample local{Eigen::Vector3d(1, 2, -5), Eigen::Vector3d::Zero()};
  const auto t = pad_target(camera(), 320, 240, att, 5.0, local);
  // THEN it is 5 m below the body origin, on the ground under the vehicle
  ASSERT_TRUE(t);
  EXPECT_NEAR((t->p_body_m - Eigen::Vector3d(0, 0, 5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((*t->p_ned_m - Eigen::Vector3d(1, 2, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(t->angle_x_rad, 0.0, 1e-12);
  EXPECT_NEAR(t->angle_y_rad, 0.0, 1e-12);
  // AND its noise is round: 5 m × σθ on each axis, the height error does not move it
  const Eigen::Matrix2d R = pad_fix_covariance(measurement(*t, att, 0.3), kSigma);
  const double s = 5 * kSigma;
  EXPECT_NEAR(R(0, 0), s * s, 1e-12);
  EXPECT_NEAR(R(1, 1), s * s, 1e-12);
  EXPECT_NEAR(R(0, 1), 0.0, 1e-12);
}

TEST(Geometry, PadOffAxisAhead) {
  // GIVEN level, heading north, the pad 2 m ahead of a vehicle 5 m up: θ = atan(2/5), image
  // up = forward, so v = 240 − k·θ
  const double theta = std::atan(0.4);
  const AttitudeSample att = attitude(0, 0, 0);
  const LocalPositionSample local{Eigen::Vector3d(0, 0, -5), Eigen::Vector3d::Zero()};
  const auto t = pad_target(camera(), 320, 240 - kK * theta, att, 5.0, local);
  ASSERT_TRUE(t);
  EXPECT_NEAR((*t->p_ned_m - Eigen::Vector3d(2, 0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(t->distance_m, std::sqrt(29.0), 1e-9);
  EXPECT_NEAR(t->angle_y_rad, -theta, 1e-9);  // LANDING_TARGET angle_y: image y is to the rear
  // AND its noise: radial (north) 5/cos²θ·σθ = 5.8·σθ with tanθ·σh = 0.4·0.1 m, across
  // (east) 5/cosθ·σθ = √29·σθ
  const Eigen::Matrix2d R = pad_fix_covariance(measurement(*t, att, 0.1), kSigma);
  EXPECT_NEAR(R(0, 0), std::pow(5.8 * kSigma, 2) + std::pow(0.04, 2), 1e-9);
  EXPECT_NEAR(R(1, 1), 29.0 * kSigma * kSigma, 1e-9);
  EXPECT_NEAR(R(0, 1), 0.0, 1e-12);
  // AND heading east, the same pixel is 2 m east, with the radial noise along east
  const auto east = pad_target(camera(), 320, 240 - kK * theta, attitude(0, 0, 90), 5.0, local);
  EXPECT_NEAR((*east->p_ned_m - Eigen::Vector3d(0, 2, 0)).norm(), 0.0, 1e-9);
  const Eigen::Matrix2d Re =
      pad_fix_covariance(measurement(*east, attitude(0, 0, 90), 0.1), kSigma);
  EXPECT_NEAR(Re(1, 1), R(0, 0), 1e-9);
  EXPECT_NEAR(Re(0, 0), R(1, 1), 1e-9);
}

TEST(Geometry, RollAndPitchMoveThePixelNotThePad) {
  // GIVEN a vehicle 4 m up, the pad straight below it along gravity
  const LocalPositionSample local{Eigen::Vector3d(0, 0, -4), Eigen::Vector3d::Zero()};
  // Rolled 10° right: body y leans down, the pad appears 10° to the right of the axis
  // (camera x = body y): u = 320 + k·10°
  const AttitudeSample rolled = attitude(10, 0, 0);
  const auto r = pad_target(camera(), 320 + kK * 10 * kDeg, 240, rolled, 4.0, local);
  ASSERT_TRUE(r);
  EXPECT_NEAR((*r->p_ned_m - Eigen::Vector3d(0, 0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(r->p_body_m.y(), 4 * std::sin(10 * kDeg), 1e-9);
  // Pitched 10° nose up: the pad appears behind the axis (camera y = −body x): v = 240 + k·10°
  const AttitudeSample pitched = attitude(0, 10, 0);
  const auto p = pad_target(camera(), 320, 240 + kK * 10 * kDeg, pitched, 4.0, local);
  ASSERT_TRUE(p);
  EXPECT_NEAR((*p->p_ned_m - Eigen::Vector3d(0, 0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(p->p_body_m.x(), -4 * std::sin(10 * kDeg), 1e-9);
  // AND the noise of a pad straight below along gravity is round whatever the tilt
  const Eigen::Matrix2d R = pad_fix_covariance(measurement(*r, rolled, 0.3), kSigma);
  EXPECT_NEAR(R(0, 0), std::pow(4 * kSigma, 2), 1e-9);
  EXPECT_NEAR(R(1, 1), std::pow(4 * kSigma, 2), 1e-9);
}

TEST(Geometry, AtTheEdgeOfTheFieldOfView) {
  // GIVEN level at 0.5 m, the pad seen 80° off the axis to the right: u = 320 + k·80°
  const AttitudeSample att = attitude(0, 0, 0);
  const LocalPositionSample local{Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d::Zero()};
  const auto t = pad_target(camera(), 320 + kK * 80 * kDeg, 240, att, 0.5, local);
  // THEN it is 0.5·tan 80° = 2.836 m east
  ASSERT_TRUE(t);
  EXPECT_NEAR((*t->p_ned_m - Eigen::Vector3d(0, 0.5 * std::tan(80 * kDeg), 0)).norm(), 0.0, 1e-9);
  // AND its radial noise is dominated by the height's: tan 80°·σh against 0.5/cos²80°·σθ
  const Eigen::Matrix2d R = pad_fix_covariance(measurement(*t, att, 0.05), kSigma);
  const double c = std::cos(80 * kDeg);
  EXPECT_NEAR(R(1, 1),
              std::pow(0.5 * kSigma / (c * c), 2) + std::pow(std::tan(80 * kDeg) * 0.05, 2), 1e-9);
  EXPECT_NEAR(R(0, 0), std::pow(0.5 * kSigma / c, 2), 1e-9);
  EXPECT_GT(std::sqrt(R(1, 1)), 0.3);
  // AND 88° is beyond the 175° lens: no target
  EXPECT_FALSE(pad_target(camera(), 320 + kK * 88 * kDeg, 240, att, 0.5, local));
  // AND rolled 10° left, 80° to the right is 90° from the vertical: never reaches the ground
  EXPECT_FALSE(pad_target(camera(), 320 + kK * 80 * kDeg, 240, attitude(-10, 0, 0), 0.5, local));
}

}  // namespace
}  // namespace vtol
