// `vtolpilot detect` over a generated directory of frames.
#include <gtest/gtest.h>

#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "support/test_support.hpp"
#include "vtolpilot/app/cmd_detect.hpp"
#include "vtolpilot/sim/scene.hpp"

namespace vtol {
namespace {

std::string sim_config() {
  return test::source_dir() + "/config/synth.xml";
}

// Frames 0 and 1 show the pad, frame 2 only ground.
std::vector<RenderedFrame> write_frames(const std::string& dir) {
  std::vector<RenderedFrame> frames;
  for (int i = 0; i < 3; ++i) {
    SceneOptions scene;
    scene.draw_pad = i < 2;
    scene.pad_ne_m = Eigen::Vector2d(0.1 * i, 0.2);
    VehiclePose pose;
    pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
    frames.push_back(render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose));
  }
  EXPECT_TRUE(write_frame_set(dir, frames).has_value());
  return frames;
}

TEST(CmdDetect, OneJsonLinePerFrameInNameOrder) {
  // GIVEN three frames in a directory
  test::TempDir dir;
  const std::vector<RenderedFrame> frames = write_frames(dir.path());
  // WHEN detect runs with --json and --annotate
  std::ostringstream out, err;
  const int rc = cmd_detect({"--config", sim_config(), "--input", dir.path(), "--json",
                             "--annotate", dir.file("annotated")},
                            out, err);
  ASSERT_EQ(rc, 0) << err.str();
  std::istringstream lines(out.str());
  std::vector<std::string> l;
  for (std::string s; std::getline(lines, s);) l.push_back(s);
  ASSERT_EQ(l.size(), 3u);
  // THEN each line carries the frame, its file, the result and the time
  EXPECT_EQ(l[0].rfind("{\"frame\":0,\"file\":\"frame_000000.png\",\"found\":true,\"u\":", 0), 0u)
      << l[0];
  EXPECT_NE(l[1].find("\"frame\":1,\"file\":\"frame_000001.png\",\"found\":true"),
            std::string::npos);
  EXPECT_NE(l[1].find("\"tracked\":true"), std::string::npos);  // tracked from frame 0
  EXPECT_NE(l[2].find("\"found\":false,\"u\":null"), std::string::npos) << l[2];
  for (const std::string& s : l) {
    EXPECT_NE(s.find("\"confidence\":"), std::string::npos);
    EXPECT_NE(s.find("\"ms\":"), std::string::npos);
  }
  // AND the u value is the pad centre to within a pixel
  const auto u_pos = l[0].find("\"u\":") + 4;
  EXPECT_NEAR(std::stod(l[0].substr(u_pos)), frames[0].truth.u_px, 1.0);
  // AND annotated frames were written with the drawing on them
  const cv::Mat a = cv::imread(dir.file("annotated/frame_000000.png"));
  ASSERT_FALSE(a.empty());
  EXPECT_GT(cv::norm(a, frames[0].bgr, cv::NORM_L1), 0.0);
}

TEST(CmdDetect, UsesTheAttitudeAndHeightColumnsOfFramesCsv) {
  // GIVEN a big, near pad (1 m) seen from a vehicle rolled 8° and pitched -6°, with a
  // frames.csv giving that attitude and the height, and the same frame with a height of 3 m
  test::TempDir dir, wrong;
  SceneOptions scene;
  scene.pad_ne_m = Eigen::Vector2d(0.3, -0.2);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -1.0);
  pose.roll_rad = 8.0 * M_PI / 180.0;
  pose.pitch_rad = -6.0 * M_PI / 180.0;
  const RenderedFrame f = render_with_truth(scene, LensOptions{}, CameraMountOptions{}, pose);
  for (const std::string& d : {dir.path(), wrong.path()}) {
    ASSERT_TRUE(cv::imwrite(d + "/0.png", f.bgr));
  }
  const std::string row = "0,1000,0.png," + std::to_string(pose.roll_rad) + "," +
                          std::to_string(pose.pitch_rad) + ",0,";
  test::write_file(dir.file("frames.csv"), "index,t_us,file,roll,pitch,yaw,height\n" + row +
                                               std::to_string(f.truth.height_m) + "\n");
  test::write_file(wrong.file("frames.csv"),
                   "index,t_us,file,roll,pitch,yaw,height\n" + row + "3\n");
  // WHEN detect runs over both
  std::ostringstream out, err, out_wrong;
  ASSERT_EQ(cmd_detect({"--config", sim_config(), "--input", dir.path(), "--json"}, out, err), 0)
      << err.str();
  ASSERT_EQ(
      cmd_detect({"--config", sim_config(), "--input", wrong.path(), "--json"}, out_wrong, err), 0);
  // THEN the pad is found at the truth with the columns, and a height that disagrees with its
  // size rejects it (the column is used)
  ASSERT_NE(out.str().find("\"found\":true"), std::string::npos) << out.str();
  const auto u_pos = out.str().find("\"u\":") + 4, v_pos = out.str().find("\"v\":") + 4;
  EXPECT_NEAR(std::stod(out.str().substr(u_pos)), f.truth.u_px, 0.5);
  EXPECT_NEAR(std::stod(out.str().substr(v_pos)), f.truth.v_px, 0.5);
  EXPECT_NE(out_wrong.str().find("\"found\":false"), std::string::npos) << out_wrong.str();
}

TEST(CmdDetect, TextOutputAndErrors) {
  test::TempDir dir;
  write_frames(dir.path());
  std::ostringstream out, err;
  ASSERT_EQ(
      cmd_detect({"--config", sim_config(), "--input", dir.path(), "--height", "3"}, out, err), 0);
  EXPECT_NE(out.str().find("0 frame_000000.png: pad at ("), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("2 frame_000002.png: no pad"), std::string::npos);
  std::ostringstream o2, e2;
  EXPECT_EQ(cmd_detect({"--input", dir.path()}, o2, e2), 2);
  EXPECT_EQ(cmd_detect({"--config", sim_config(), "--input", dir.file("nothing")}, o2, e2), 2);
  EXPECT_EQ(cmd_detect({"--config", sim_config(), "--input", dir.path(), "--height", "-1"}, o2, e2),
            2);
  EXPECT_EQ(cmd_detect({"--help"}, o2, e2), 0);
  EXPECT_NE(o2.str().find("usage: vtolpilot detect"), std::string::npos);
}

}  // namespace
}  // namespace vtol
