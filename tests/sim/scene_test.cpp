// The renderer: the pad appears where the lens model says, with the radius r = k·atan(R/h).
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "support/test_support.hpp"
#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/camera_model.hpp"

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

TEST(Scene, KannalaBrandtLensRendersThroughTheModel) {
  // GIVEN a calibrated-style lens with real distortion and the pad 1.5 m east of a vehicle at 3 m
  LensOptions kb;
  kb.model = "kannala-brandt";
  kb.fx_px = 210;
  kb.fy_px = 206;
  kb.k1 = 0.04;
  kb.k2 = -0.01;
  SceneOptions scene;
  scene.pad_ne_m = Eigen::Vector2d(0, 1.5);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  // WHEN it is rendered with its truth
  const RenderedFrame f = render_with_truth(scene, kb, CameraMountOptions{}, pose);
  const GroundTruth eq = scene_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
  // THEN the truth is the model's projection of the pad centre, the pad's colour is there, and
  // the distortion moved it away from where the equidistant lens puts it
  const CameraModel model(kb, CameraMountOptions{}, 640, 480);
  const Eigen::Vector3d centre_body(0.0, 1.5, 3.0);  // from the camera, body axes
  const Eigen::Vector3d ray_camera(centre_body.y(), -centre_body.x(), centre_body.z());
  const Eigen::Vector2d expected = *model.ray_to_pixel(ray_camera);
  EXPECT_NEAR(f.truth.u_px, expected.x(), 1e-6);
  EXPECT_NEAR(f.truth.v_px, expected.y(), 1e-6);
  const cv::Vec3b at_centre = f.bgr.at<cv::Vec3b>(static_cast<int>(std::lround(f.truth.v_px)),
                                                  static_cast<int>(std::lround(f.truth.u_px)));
  EXPECT_GT(at_centre[2], 150);
  EXPECT_LT(at_centre[1], 80);
  EXPECT_GT(std::abs(f.truth.u_px - eq.u_px), 3.0);
}

TEST(Scene, TruthGivesCentreRadiusAndHeight) {
  // GIVEN the pad 1 m east of a level vehicle at 4 m
  SceneOptions scene;
  scene.pad_ne_m = Eigen::Vector2d(0, 1);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -4);
  const GroundTruth t = scene_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
  // THEN the centre lies right of the principal point at k·atan(1/4), fully in view
  EXPECT_NEAR(t.u_px, 320 + 203 * std::atan(0.25), 1e-6);
  EXPECT_NEAR(t.v_px, 240, 1e-6);
  EXPECT_NEAR(t.height_m, 4.0, 1e-12);
  EXPECT_TRUE(t.whole_pad_in_view);
  EXPECT_NEAR(t.radius_px, 203 * std::atan(0.75 / 4), 2.0);
  // AND a pad far ahead is not wholly in view
  scene.pad_ne_m = Eigen::Vector2d(30, 0);  // ahead: beyond the top of the sensor
  EXPECT_FALSE(scene_truth(scene, LensOptions{}, CameraMountOptions{}, pose).whole_pad_in_view);
}

TEST(Scene, PhotometryIsDeterministicGivenTheSeed) {
  SceneOptions scene;
  scene.noise_sigma = 5;
  scene.blur_sigma_px = 1;
  scene.vignetting = 0.3;
  scene.illumination_gain = 0.8;
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  const cv::Mat a = render_view(scene, LensOptions{}, CameraMountOptions{}, pose);
  const cv::Mat b = render_view(scene, LensOptions{}, CameraMountOptions{}, pose);
  scene.seed = 2;
  const cv::Mat c = render_view(scene, LensOptions{}, CameraMountOptions{}, pose);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  // Vignetting darkens the rim relative to the centre.
  scene.noise_sigma = 0;
  scene.draw_pad = false;
  const cv::Mat plain = render_view(SceneOptions{}, LensOptions{}, CameraMountOptions{}, pose);
  const cv::Mat dark = render_view(scene, LensOptions{}, CameraMountOptions{}, pose);
  EXPECT_LT(cv::mean(dark(cv::Rect(0, 200, 60, 80)))[1],
            0.8 * cv::mean(plain(cv::Rect(0, 200, 60, 80)))[1]);
}

TEST(Scene, DistractorsAreRedButNotThePad) {
  // GIVEN no pad and one red rectangle straight below
  SceneOptions scene;
  scene.draw_pad = false;
  RedDistractor d;
  d.size_m = 0.5;
  d.half_width_m = 0.1;
  scene.distractors.push_back(d);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  const RenderedFrame f = render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
  EXPECT_FALSE(f.truth.pad_drawn);
  EXPECT_TRUE(is_pad(f.bgr.at<cv::Vec3b>(240, 320)));
  // The rectangle runs north (image up), not east.
  EXPECT_TRUE(is_pad(f.bgr.at<cv::Vec3b>(240 - 25, 320)));
  EXPECT_FALSE(is_pad(f.bgr.at<cv::Vec3b>(240, 320 + 25)));
  // AND random distractors keep clear of the pad
  SceneOptions with_pad;
  add_random_distractors(with_pad, 10, Eigen::Vector2d::Zero(), 2.0, 7);
  ASSERT_EQ(with_pad.distractors.size(), 10u);
  for (const RedDistractor& r : with_pad.distractors) {
    EXPECT_GT(r.ne_m.norm(), with_pad.pad_radius_m + r.size_m);
  }
}

TEST(Scene, PhotoTextureFromAFile) {
  // GIVEN a two-colour photo on disk
  test::TempDir dir;
  cv::Mat photo(100, 100, CV_8UC3, cv::Scalar(200, 10, 10));
  photo(cv::Rect(0, 0, 50, 100)).setTo(cv::Scalar(10, 200, 10));
  ASSERT_TRUE(cv::imwrite(dir.file("ground.png"), photo));
  SceneOptions scene;
  scene.draw_pad = false;
  scene.texture_path = dir.file("ground.png");
  scene.texture_m_per_px = 0.05;  // 5 m tiles, west half green, east half blue
  ASSERT_TRUE(load_texture(scene).has_value());
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(-1.25, 1.25, -2);
  const cv::Mat img = render_view(scene, LensOptions{}, CameraMountOptions{}, pose);
  EXPECT_EQ(img.at<cv::Vec3b>(240, 320), cv::Vec3b(10, 200, 10));  // east 1.25 m: green half
  scene.texture_path = dir.file("missing.png");
  EXPECT_FALSE(load_texture(scene).has_value());
}

TEST(Scene, WritesFramesAndTruth) {
  test::TempDir dir;
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  const RenderedFrame f =
      render_with_truth(SceneOptions{}, LensOptions{}, CameraMountOptions{}, pose);
  ASSERT_TRUE(write_frame_set(dir.path(), {f, f}).has_value());
  const std::string csv = test::read_file(dir.file("truth.csv"));
  EXPECT_EQ(csv.rfind("frame,file,pad,whole_pad_in_view,u_px,v_px,radius_px,height_m\n", 0), 0u);
  EXPECT_NE(csv.find("1,frame_000001.png,1,1,320.0000,240.0000,"), std::string::npos);
  EXPECT_FALSE(cv::imread(dir.file("frame_000001.png")).empty());
}

}  // namespace
}  // namespace vtol
