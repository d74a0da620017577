#include "vtolpilot/vision/camera_model.hpp"

#include <cmath>

#include <Eigen/LU>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "support/vision_test_support.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d ray_at(double theta_rad, double phi_rad) {
  return Eigen::Vector3d(std::sin(theta_rad) * std::cos(phi_rad),
                         std::sin(theta_rad) * std::sin(phi_rad), std::cos(theta_rad));
}

LensOptions kb_lens() {
  return test::kannala_brandt_lens(190);
}

TEST(CameraModel, EquidistantKnownValues) {
  // GIVEN the default lens (k = 203 px/rad, centre 320,240, 175° field of view)
  const CameraModel model(LensOptions{}, CameraMountOptions{}, 640, 480);
  // THEN the axis maps to the principal point
  EXPECT_NEAR((*model.ray_to_pixel({0, 0, 1}) - Eigen::Vector2d(320, 240)).norm(), 0, 1e-12);
  // AND θ = 60° to r = k·π/3
  const Eigen::Vector2d p = *model.ray_to_pixel(ray_at(60 * kDeg, 0));
  EXPECT_NEAR(p.x(), 320 + 203 * M_PI / 3, 1e-9);
  EXPECT_NEAR(p.y(), 240, 1e-9);
  // AND pixel (cx, cy + k·θ) looks along +y at θ
  const Eigen::Vector3d r = *model.pixel_to_ray(320, 240 + 203 * 0.5);
  EXPECT_NEAR((r - ray_at(0.5, M_PI / 2)).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(model.fx_px(), 203);
}

TEST(CameraModel, NinetyDegreesAtKTimesHalfPiWithoutBlowUp) {
  // GIVEN a 190° lens, so that 90° is inside the field of view
  LensOptions lens;
  lens.fov_rad = 190 * kDeg;
  const CameraModel model(lens, CameraMountOptions{}, 640, 480);
  // WHEN the pixel at r = k·π/2 to the right is unprojected
  const auto ray = model.pixel_to_ray(320 + 203 * M_PI / 2, 240);
  // THEN the ray is perpendicular to the axis, exactly, not infinite
  ASSERT_TRUE(ray);
  EXPECT_NEAR((*ray - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  // AND the ray along camera -y projects back to r = k·π/2 above the centre
  const auto p = model.ray_to_pixel({0, -1, 0});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->y(), 240 - 203 * M_PI / 2, 1e-9);
  // AND a ray pointing slightly backwards (θ = 94°) still projects
  EXPECT_TRUE(model.ray_to_pixel(ray_at(94 * kDeg, 1.0)));
}

void expect_round_trips(const CameraModel& model) {
  const double edge = model.max_theta_rad();
  for (int i = 0; i <= 100; ++i) {
    const double theta = edge * i / 100.0;  // up to and including the edge
    for (int j = 0; j < 24; ++j) {
      const Eigen::Vector3d ray = ray_at(theta, j * 15 * kDeg);
      const auto pixel = model.ray_to_pixel(ray);
      ASSERT_TRUE(pixel) << "theta " << theta / kDeg;
      const auto back = model.pixel_to_ray(pixel->x(), pixel->y());
      ASSERT_TRUE(back) << "theta " << theta / kDeg;
      EXPECT_NEAR((*back - ray).norm(), 0, 1e-9) << "theta " << theta / kDeg;
      EXPECT_NEAR(back->norm(), 1, 1e-12);
    }
  }
  // Pixel → ray → pixel over the image, wherever the pixel is within the field of view.
  int inside = 0;
  for (int v = 0; v < model.height_px(); v += 7) {
    for (int u = 0; u < model.width_px(); u += 7) {
      const auto ray = model.pixel_to_ray(u, v);
      if (!ray) continue;
      ++inside;
      EXPECT_TRUE(model.in_fov(*ray));
      const auto p = model.ray_to_pixel(*ray);
      ASSERT_TRUE(p);
      EXPECT_NEAR((*p - Eigen::Vector2d(u, v)).norm(), 0, 1e-8);
    }
  }
  EXPECT_GT(inside, 1000);
}

TEST(CameraModel, EquidistantRoundTripsToTheEdgeOfTheFieldOfView) {
  const CameraModel model(LensOptions{}, CameraMountOptions{}, 640, 480);
  EXPECT_DOUBLE_EQ(model.max_theta_rad(), 87.5 * kDeg);
  expect_round_trips(model);
}

TEST(CameraModel, KannalaBrandtRoundTripsToTheEdgeOfTheFieldOfView) {
  const CameraModel model(kb_lens(), CameraMountOptions{}, 640, 480);
  EXPECT_DOUBLE_EQ(model.max_theta_rad(), 95 * kDeg);  // the polynomial increases up to there
  expect_round_trips(model);
}

TEST(CameraModel, NothingBeyondTheFieldOfView) {
  // GIVEN a 175° lens (edge at 87.5°)
  const CameraModel model(LensOptions{}, CameraMountOptions{}, 640, 480);
  // THEN rays past the edge have no pixel, and pixels past it no ray
  EXPECT_FALSE(model.ray_to_pixel(ray_at(88 * kDeg, 0.3)));
  EXPECT_FALSE(model.in_fov(ray_at(88 * kDeg, 0.3)));
  EXPECT_TRUE(model.in_fov(ray_at(87 * kDeg, 0.3)));
  EXPECT_FALSE(model.pixel_to_ray(320 + 203 * 88 * kDeg, 240));
  EXPECT_TRUE(model.pixel_to_ray(320 + 203 * 87 * kDeg, 240));
  EXPECT_FALSE(model.ray_to_pixel({0, 0, -1}));
  EXPECT_FALSE(model.ray_to_pixel({0, 0, 0}));
  // AND image bounds follow pixel centres at integers
  EXPECT_TRUE(model.in_image({-0.5, -0.5}));
  EXPECT_FALSE(model.in_image({639.5, 10}));
  EXPECT_FALSE(model.in_image({10, -0.6}));
}

TEST(CameraModel, NormalisedCoordinatesAreTheRaysTangentPlaneAndRoundTrip) {
  // GIVEN both lens models
  for (const LensOptions& lens : {LensOptions{}, kb_lens()}) {
    const CameraModel model(lens, CameraMountOptions{}, 640, 480);
    for (double u : {320.0, 100.0, 500.0, 333.3}) {
      for (double v : {240.0, 40.0, 420.0, 251.7}) {
        // WHEN a pixel goes to normalised coordinates and back
        const auto xy = model.pixel_to_normalised(u, v, M_PI);
        const auto ray = model.pixel_to_ray(u, v);
        ASSERT_TRUE(xy && ray);
        // THEN they are x/z, y/z of its ray, and the way back lands on the same pixel
        EXPECT_NEAR(xy->x(), ray->x() / ray->z(), 1e-9);
        EXPECT_NEAR(xy->y(), ray->y() / ray->z(), 1e-9);
        const Eigen::Vector2d back = model.normalised_to_pixel(*xy);
        EXPECT_NEAR(back.x(), u, 1e-6);
        EXPECT_NEAR(back.y(), v, 1e-6);
      }
    }
  }
}

TEST(CameraModel, NormalisedCoordinatesStopAtTheGivenAngleAndShortOfNinetyDegrees) {
  const CameraModel model(LensOptions{}, CameraMountOptions{}, 640, 480);
  EXPECT_TRUE(model.pixel_to_normalised(320 + 203 * 59 * kDeg, 240, 60 * kDeg));
  EXPECT_FALSE(model.pixel_to_normalised(320 + 203 * 61 * kDeg, 240, 60 * kDeg));
  // 89.5° is inside the 175° lens but has no usable tangent-plane coordinates
  const CameraModel wide(kb_lens(), CameraMountOptions{}, 640, 480);
  EXPECT_TRUE(wide.pixel_to_ray(323.7 + 221.0 * wide.distorted_theta(89.5 * kDeg), 236.2));
  EXPECT_FALSE(
      wide.pixel_to_normalised(323.7 + 221.0 * wide.distorted_theta(89.5 * kDeg), 236.2, M_PI));
  // AND a far-off point (a sideways FOE) is extrapolated, not refused
  const Eigen::Vector2d far = model.normalised_to_pixel({1e6, 0});
  EXPECT_NEAR(far.x(), 320 + 203 * M_PI / 2, 1e-3);
}

TEST(CameraModel, KannalaBrandtStopsWhereItsPolynomialTurnsOver) {
  // GIVEN k1 = -0.5: θd = θ - 0.5θ³ peaks at θ = √(2/3)
  LensOptions lens = kb_lens();
  lens.k1 = -0.5;
  lens.k2 = lens.k3 = lens.k4 = 0;
  const CameraModel model(lens, CameraMountOptions{}, 640, 480);
  // THEN the model ends there, not at the nominal 95°
  EXPECT_NEAR(model.max_theta_rad(), std::sqrt(2.0 / 3.0), 1e-9);
  EXPECT_FALSE(model.ray_to_pixel(ray_at(0.9, 0)));
  EXPECT_TRUE(model.ray_to_pixel(ray_at(0.8, 0)));
  // AND a pixel beyond the peak radius has no ray
  const double peak_d = model.distorted_theta(model.max_theta_rad());
  EXPECT_FALSE(model.pixel_to_ray(lens.cx_px + lens.fx_px * (peak_d + 0.01), lens.cy_px));
}

TEST(CameraModel, KannalaBrandtAgreesWithCvFisheyeProjectPoints) {
  // GIVEN the same lens in both
  const LensOptions lens = kb_lens();
  const CameraModel model(lens, CameraMountOptions{}, 640, 480);
  const cv::Matx33d K(lens.fx_px, 0, lens.cx_px, 0, lens.fy_px, lens.cy_px, 0, 0, 1);
  const cv::Vec4d D(lens.k1, lens.k2, lens.k3, lens.k4);
  // cv::fisheye works on x/z, so only in front of the camera (θ < 90°)
  std::vector<cv::Point3d> points;
  for (double theta = 0; theta < 89 * kDeg; theta += 4 * kDeg) {
    for (double phi = 0.1; phi < 2 * M_PI; phi += 0.7) {
      const Eigen::Vector3d r = 2.5 * ray_at(theta, phi);
      points.emplace_back(r.x(), r.y(), r.z());
    }
  }
  std::vector<cv::Point2d> cv_pixels;
  cv::fisheye::projectPoints(points, cv_pixels, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
  // WHEN projected by both THEN the pixels agree
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto p = model.ray_to_pixel({points[i].x, points[i].y, points[i].z});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->x(), cv_pixels[i].x, 1e-6);
    EXPECT_NEAR(p->y(), cv_pixels[i].y, 1e-6);
  }
  // AND cv::fisheye::undistortPoints gives our rays' x/z, y/z
  std::vector<cv::Point2d> normalised;
  cv::fisheye::undistortPoints(
      cv_pixels, normalised, K, D, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-12));
  int compared = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto ray = model.pixel_to_ray(cv_pixels[i].x, cv_pixels[i].y);
    ASSERT_TRUE(ray);
    if (std::acos(ray->z()) > 70 * kDeg) continue;  // x/z loses precision towards 90°
    ++compared;
    EXPECT_NEAR(ray->x() / ray->z(), normalised[i].x, 1e-6);
    EXPECT_NEAR(ray->y() / ray->z(), normalised[i].y, 1e-6);
  }
  EXPECT_GT(compared, 100);
}

TEST(CameraModel, DefaultMountLooksDownWithTheNoseUp) {
  // GIVEN the default mount
  CameraMountOptions mount;
  mount.x_m = 0.1;
  mount.z_m = 0.05;
  const CameraModel model(LensOptions{}, mount, 640, 480);
  const Eigen::Matrix3d R = model.R_body_camera();
  // THEN camera z is body down, camera x body right, camera y body backwards
  EXPECT_NEAR((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_NEAR((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
  EXPECT_NEAR((R * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  EXPECT_NEAR(R.determinant(), 1, 1e-12);
  EXPECT_EQ(model.p_body_camera(), Eigen::Vector3d(0.1, 0, 0.05));
  // AND a point ahead and below appears above the centre, one to the right right of it
  const Eigen::Vector2d ahead = *model.ray_to_pixel(R.transpose() * Eigen::Vector3d(1, 0, 1));
  EXPECT_LT(ahead.y(), 240 - 100);
  EXPECT_NEAR(ahead.x(), 320, 1e-9);
  const Eigen::Vector2d right = *model.ray_to_pixel(R.transpose() * Eigen::Vector3d(0, 1, 1));
  EXPECT_GT(right.x(), 320 + 100);
  EXPECT_NEAR(right.y(), 240, 1e-9);
}

TEST(CameraModel, MountPitchTiltsTheAxisForward) {
  // GIVEN the camera pitched 20° nose-up about body y (its axis tilts towards the nose)
  CameraMountOptions mount;
  mount.pitch_rad = 20 * kDeg;
  const CameraModel model(LensOptions{}, mount, 640, 480);
  // THEN the optical axis in the body frame is (sin 20°, 0, cos 20°)
  const Eigen::Vector3d axis = model.R_body_camera() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR((axis - Eigen::Vector3d(std::sin(20 * kDeg), 0, std::cos(20 * kDeg))).norm(), 0,
              1e-12);
  // AND the point straight below appears 20° below the centre of the image
  const Eigen::Vector2d nadir =
      *model.ray_to_pixel(model.R_body_camera().transpose() * Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(nadir.x(), 320, 1e-9);
  EXPECT_NEAR(nadir.y(), 240 + 203 * 20 * kDeg, 1e-9);
}

TEST(CameraModel, MountYawTurnsTheImage) {
  // GIVEN the camera turned 90° about body z
  CameraMountOptions mount;
  mount.yaw_rad = 90 * kDeg;
  const CameraModel model(LensOptions{}, mount, 640, 480);
  // THEN a point ahead appears left of the centre instead of above it
  const Eigen::Vector2d ahead =
      *model.ray_to_pixel(model.R_body_camera().transpose() * Eigen::Vector3d(1, 0, 1));
  EXPECT_LT(ahead.x(), 320 - 100);
  EXPECT_NEAR(ahead.y(), 240, 1e-9);
}

TEST(CameraModel, RotationNedBodyIsYawPitchRoll) {
  // yaw 90°: body forward points east
  const Eigen::Matrix3d yaw = CameraModel::rotation_ned_body(0, 0, 90 * kDeg);
  EXPECT_NEAR((yaw * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
  // pitch 90° nose up: body forward points up (-down)
  const Eigen::Matrix3d pitch = CameraModel::rotation_ned_body(0, 90 * kDeg, 0);
  EXPECT_NEAR((pitch * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  // roll 90° right wing down: body right points down
  const Eigen::Matrix3d roll = CameraModel::rotation_ned_body(90 * kDeg, 0, 0);
  EXPECT_NEAR((roll * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  // roll applied first, then pitch, then yaw
  const Eigen::Matrix3d all = CameraModel::rotation_ned_body(0.1, 0.2, 0.3);
  EXPECT_NEAR(
      (all - CameraModel::rotation_ned_body(0, 0, 0.3) * CameraModel::rotation_ned_body(0, 0.2, 0) *
                 CameraModel::rotation_ned_body(0.1, 0, 0))
          .norm(),
      0, 1e-12);
}

TEST(PadAppearance, CentredPadIsACircleOfRadiusKAtanROverH) {
  // GIVEN the default camera at 2 m over a 0.75 m pad directly below
  const CameraModel model(LensOptions{}, CameraMountOptions{}, 640, 480);
  const PadAppearance pad = pad_apparent_radius_px(model, 0.75, 2.0, 0.0);
  // THEN the rim is a circle of radius k·atan(R/h) around the centre, all in view
  const double expected = 203 * std::atan(0.75 / 2.0);
  EXPECT_NEAR(pad.mean_radius_px, expected, 1e-9);
  EXPECT_NEAR(pad.min_radius_px, expected, 1e-9);
  EXPECT_NEAR(pad.max_radius_px, expected, 1e-9);
  EXPECT_NEAR((*pad.centre_px - Eigen::Vector2d(320, 240)).norm(), 0, 1e-9);
  EXPECT_TRUE(pad.whole_pad_in_fov);
  EXPECT_TRUE(pad.whole_pad_in_view);
  EXPECT_EQ(pad.rim_px.size(), 180u);
}

TEST(PadAppearance, OffsetPadIsSmallerAheadAndCanLeaveTheImage) {
  const CameraModel model(LensOptions{}, CameraMountOptions{}, 640, 480);
  // GIVEN the pad 5 m ahead at 5 m: it shrinks and moves to the top of the image
  const PadAppearance centred = pad_apparent_radius_px(model, 0.75, 5.0, 0.0);
  const PadAppearance ahead = pad_apparent_radius_px(model, 0.75, 5.0, 5.0);
  EXPECT_LT(ahead.mean_radius_px, centred.mean_radius_px);
  EXPECT_LT(ahead.min_radius_px, ahead.max_radius_px - 1);  // squashed radially
  EXPECT_LT(ahead.centre_px->y(), 240 - 100);
  EXPECT_TRUE(ahead.whole_pad_in_view);
  // AND 10 m ahead at 2 m it is in the field of view but off the sensor (above the image)
  const PadAppearance far = pad_apparent_radius_px(model, 0.75, 2.0, 10.0);
  EXPECT_TRUE(far.whole_pad_in_fov);
  EXPECT_FALSE(far.whole_pad_in_view);
  // AND 50 m ahead at 1 m it is partly beyond the 87.5° edge
  const PadAppearance beyond = pad_apparent_radius_px(model, 0.75, 1.0, 50.0);
  EXPECT_FALSE(beyond.whole_pad_in_fov);
  EXPECT_FALSE(beyond.whole_pad_in_view);
}

TEST(PadAppearance, CameraOffsetOnTheAirframeCounts) {
  // GIVEN the camera 0.5 m forward of the body origin, the pad 0.5 m ahead of the origin
  CameraMountOptions mount;
  mount.x_m = 0.5;
  const CameraModel model(LensOptions{}, mount, 640, 480);
  const PadAppearance pad = pad_apparent_radius_px(model, 0.75, 3.0, 0.5);
  // THEN the pad sits right under the camera
  EXPECT_NEAR((*pad.centre_px - Eigen::Vector2d(320, 240)).norm(), 0, 1e-9);
  EXPECT_NEAR(pad.mean_radius_px, 203 * std::atan(0.75 / 3.0), 1e-9);
}

}  // namespace
}  // namespace vtol
