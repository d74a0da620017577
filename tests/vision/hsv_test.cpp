// HSV thresholds (hue wrap-around) and the calibration that proposes them.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/hsv.hpp"

namespace vtol {
namespace {

cv::Mat hsv_pixel(int h, int s, int v) {
  return cv::Mat(1, 1, CV_8UC3, cv::Scalar(h, s, v));
}

bool passes(const HsvProfile& p, int h, int s, int v) {
  cv::Mat mask;
  hsv_threshold(hsv_pixel(h, s, v), p, mask);
  return mask.at<uchar>(0, 0) == 255;
}

TEST(Hsv, RedWrapsAroundHueZero) {
  // GIVEN a red profile from hue 170 through 0 to 10
  const HsvProfile p{"red", 170, 10, 90, 255, 60, 255};
  // THEN both sides of 0 pass, green and washed-out or dark red do not
  EXPECT_TRUE(passes(p, 175, 200, 200));
  EXPECT_TRUE(passes(p, 3, 200, 200));
  EXPECT_TRUE(passes(p, 179, 200, 200));
  EXPECT_FALSE(passes(p, 60, 200, 200));
  EXPECT_FALSE(passes(p, 12, 200, 200));
  EXPECT_FALSE(passes(p, 0, 50, 200));
  EXPECT_FALSE(passes(p, 0, 200, 30));
}

TEST(Hsv, PlainRangeWithoutWrap) {
  const HsvProfile p{"green", 50, 70, 50, 255, 50, 255};
  EXPECT_TRUE(passes(p, 60, 100, 100));
  EXPECT_FALSE(passes(p, 175, 100, 100));
}

TEST(Hsv, DefaultProfilesAreIndoorAndOutdoor) {
  const std::vector<HsvProfile> profiles = default_hsv_profiles();
  ASSERT_NE(find_hsv_profile(profiles, "indoor"), nullptr);
  ASSERT_NE(find_hsv_profile(profiles, "outdoor"), nullptr);
  EXPECT_EQ(find_hsv_profile(profiles, "sunny"), nullptr);
}

TEST(Hsv, ProfileXmlElement) {
  EXPECT_EQ(hsv_profile_xml(HsvProfile{"sunny", 172, 8, 95, 255, 70, 250}),
            "<hsv_profile name=\"sunny\" h_low=\"172\" h_high=\"8\" s_low=\"95\" s_high=\"255\" "
            "v_low=\"70\" v_high=\"250\"/>");
}

RenderedFrame pad_frame(const cv::Scalar& pad_bgr, double gain) {
  SceneOptions scene;
  scene.pad_bgr = pad_bgr;
  scene.illumination_gain = gain;
  scene.noise_sigma = 3;
  scene.pad_ne_m = Eigen::Vector2d(0.4, -0.3);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  return render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
}

// Fraction of the pad's interior (80 % of its radius) and of the ground the profile accepts.
std::pair<double, double> coverage(const RenderedFrame& f, const HsvProfile& p) {
  cv::Mat hsv, mask;
  cv::cvtColor(f.bgr, hsv, cv::COLOR_BGR2HSV);
  hsv_threshold(hsv, p, mask);
  cv::Mat inside = cv::Mat::zeros(mask.size(), CV_8U);
  cv::circle(inside, cv::Point(static_cast<int>(f.truth.u_px), static_cast<int>(f.truth.v_px)),
             static_cast<int>(0.8 * f.truth.radius_px), cv::Scalar(255), cv::FILLED);
  cv::Mat outside = cv::Mat::zeros(mask.size(), CV_8U);
  cv::circle(outside, cv::Point(static_cast<int>(f.truth.u_px), static_cast<int>(f.truth.v_px)),
             static_cast<int>(1.3 * f.truth.radius_px), cv::Scalar(255), cv::FILLED);
  outside = ~outside;
  const double in = cv::countNonZero(mask & inside) / static_cast<double>(cv::countNonZero(inside));
  const double out =
      cv::countNonZero(mask & outside) / static_cast<double>(cv::countNonZero(outside));
  return {in, out};
}

TEST(Hsv, AutomaticCalibrationFindsThePadColour) {
  // GIVEN frames of an orange-red pad (hue ≈ 5) under dim light, which the indoor profile misses
  const std::vector<cv::Mat> frames = {pad_frame(cv::Scalar(30, 80, 170), 0.6).bgr,
                                       pad_frame(cv::Scalar(30, 80, 170), 0.7).bgr};
  const RenderedFrame check = pad_frame(cv::Scalar(30, 80, 170), 0.65);
  // WHEN thresholds are proposed automatically
  Expected<HsvProfile> p = calibrate_hsv(frames, std::nullopt, "dusk");
  ASSERT_TRUE(p.has_value()) << p.error().message;
  EXPECT_EQ(p->name, "dusk");
  // THEN the profile covers the pad and (almost) none of the ground
  const auto [in, out] = coverage(check, *p);
  EXPECT_GT(in, 0.98);
  EXPECT_LT(out, 0.002);
}

TEST(Hsv, CalibrationInsideARectangle) {
  // GIVEN a frame and a box drawn round the pad
  const RenderedFrame f = pad_frame(cv::Scalar(40, 40, 200), 1.0);
  const int r = static_cast<int>(f.truth.radius_px);
  const cv::Rect box(static_cast<int>(f.truth.u_px) - r, static_cast<int>(f.truth.v_px) - r, 2 * r,
                     2 * r);
  Expected<HsvProfile> p = calibrate_hsv({f.bgr}, box, "lab");
  ASSERT_TRUE(p.has_value());
  // THEN red wraps around hue 0 or sits near it, and the pad is covered
  EXPECT_TRUE(p->h_low > p->h_high || p->h_low < 10 || p->h_high > 170);
  EXPECT_GT(coverage(f, *p).first, 0.98);
  EXPECT_LT(coverage(f, *p).second, 0.002);
}

TEST(Hsv, CalibrationWithoutAPadIsAnError) {
  SceneOptions scene;
  scene.draw_pad = false;
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  EXPECT_FALSE(calibrate_hsv({render_view(scene, LensOptions{}, CameraMountOptions{}, pose)},
                             std::nullopt, "x")
                   .has_value());
}

}  // namespace
}  // namespace vtol
