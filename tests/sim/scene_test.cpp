// The renderer: the pad appears where the lens model says, with the radius r = k·atan(R/h).
#include <gtest/gtest.h>

#include <cmath>

#include "vtolpilot/sim/scene.hpp"

namespace vtol {
namespace {

bool is_pad(const cv::Vec3b& px) {
  return px[2] > 150 && px[1] < 80 && px[0] < 80;
}

TEST(Scene, PadStraightBelowIsCentredWithTheModelRadius) {
  // GIVEN the vehicle level 5 m above the pad centre
  SceneOptions scene;
  LensOptions lens;
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -5);
  const cv::Mat img = render_view(scene, lens, CameraMountOptions{}, pose);
  // WHEN the red pixels along the centre row are measured
  int first = -1, last = -1;
  for (int u = 0; u < img.cols; ++u) {
    if (is_pad(img.at<cv::Vec3b>(240, u))) {
      if (first < 0) first = u;
      last = u;
    }
  }
  // THEN the disc is centred on the principal point with radius k·atan(0.75/5) ≈ 30.1 px
  const double expected_r = lens.k_px_per_rad * std::atan(0.75 / 5.0);
  EXPECT_NEAR(0.5 * (first + last), 320.0, 1.0);
  EXPECT_NEAR(0.5 * (last - first + 1), expected_r, 1.0);
}

TEST(Scene, PadAheadAppearsTowardsTheTopOfTheImage) {
  // GIVEN the pad 2 m north (ahead) of a level vehicle at 3 m, heading north
  SceneOptions scene;
  scene.pad_ne_m = Eigen::Vector2d(2, 0);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  const cv::Mat img = render_view(scene, LensOptions{}, CameraMountOptions{}, pose);
  // THEN its centre lies straight above the principal point at r = k·atan(2/3)
  const int v_expected = static_cast<int>(std::lround(240 - 203 * std::atan(2.0 / 3.0)));
  EXPECT_TRUE(is_pad(img.at<cv::Vec3b>(v_expected, 320)));
  EXPECT_FALSE(is_pad(img.at<cv::Vec3b>(240, 320)));
}

TEST(Scene, OutsideTheFieldOfViewIsBlack) {
  const cv::Mat img =
      render_view(SceneOptions{}, LensOptions{}, CameraMountOptions{}, VehiclePose{});
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));  // corner: θ > 87.5°
}

TEST(Scene, RayHasUnitLengthUpToTheEdge) {
  LensOptions lens;
  Eigen::Vector3d ray;
  ASSERT_TRUE(equidistant_ray(lens, 320 + 203 * 1.5, 240, ray));  // θ = 1.5 rad ≈ 86°
  EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
  EXPECT_NEAR(std::acos(ray.z()), 1.5, 1e-12);
  EXPECT_FALSE(equidistant_ray(lens, 320 + 203 * 1.6, 240, ray));  // beyond 87.5°
}

}  // namespace
}  // namespace vtol
