// `vtolpilot calibrate hsv` proposes a profile that the detector then uses.
#include <gtest/gtest.h>

#include <sstream>

#include "support/test_support.hpp"
#include "vtolpilot/app/cmd_calibrate_hsv.hpp"
#include "vtolpilot/sim/scene.hpp"

namespace vtol {
namespace {

void write_orange_pad_frames(const std::string& dir) {
  std::vector<RenderedFrame> frames;
  for (int i = 0; i < 2; ++i) {
    SceneOptions scene;
    scene.pad_bgr = cv::Scalar(30, 80, 170);  // orange-red under dim light: indoor misses it
    scene.illumination_gain = 0.6;
    scene.noise_sigma = 2;
    scene.seed = static_cast<std::uint64_t>(i + 1);
    scene.pad_ne_m = Eigen::Vector2d(0.2 * i, 0);
    VehiclePose pose;
    pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
    frames.push_back(render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose));
  }
  ASSERT_TRUE(write_frame_set(dir, frames).has_value());
}

TEST(CmdCalibrateHsv, PrintsAProfileTheDetectorFindsThePadWith) {
  // GIVEN frames of a pad the default profile does not match
  test::TempDir dir;
  write_orange_pad_frames(dir.path());
  // WHEN calibrating automatically with the sim configuration
  std::ostringstream out, err;
  const int rc = cmd_calibrate_hsv({"--input", dir.path(), "--profile", "dusk", "--config",
                                    test::source_dir() + "/config/synth.xml"},
                                   out, err);
  ASSERT_EQ(rc, 0) << err.str();
  // THEN the element is printed and the detector finds the pad in every frame with it
  EXPECT_EQ(out.str().rfind("<hsv_profile name=\"dusk\" h_low=\"", 0), 0u) << out.str();
  EXPECT_NE(out.str().find("pad found with profile 'dusk' in 2 of 2 frames"), std::string::npos)
      << out.str();
}

TEST(CmdCalibrateHsv, WritesTheElementToAFileWithARoi) {
  test::TempDir dir;
  write_orange_pad_frames(dir.path());
  std::ostringstream out, err;
  ASSERT_EQ(cmd_calibrate_hsv({"--input", dir.path(), "--profile", "box", "--roi", "290,210,60,60",
                               "--out", dir.file("profile.xml")},
                              out, err),
            0)
      << err.str();
  EXPECT_EQ(test::read_file(dir.file("profile.xml")).rfind("<hsv_profile name=\"box\"", 0), 0u);
}

TEST(CmdCalibrateHsv, BadArguments) {
  test::TempDir dir;
  std::ostringstream out, err;
  EXPECT_EQ(cmd_calibrate_hsv({"--input", dir.path()}, out, err), 2);  // no --profile
  EXPECT_EQ(
      cmd_calibrate_hsv({"--input", dir.path(), "--profile", "p", "--roi", "1,2,3"}, out, err), 2);
  // A directory without images.
  EXPECT_EQ(cmd_calibrate_hsv({"--input", dir.path(), "--profile", "p"}, out, err), 2);
}

}  // namespace
}  // namespace vtol
