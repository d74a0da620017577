// `vtolpilot flow` over a directory of rendered descent frames, called in-process.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "support/test_support.hpp"
#include "vtolpilot/app/cmd_flow.hpp"
#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/foe.hpp"

namespace vtol {
namespace {

// Renders a 1 m/s descent from 3 m at 10 Hz into dir/NNNNNN.png; returns the true FOE pixel.
Eigen::Vector2d render_descent(const std::string& dir, int frames) {
  const SceneOptions scene;
  const LensOptions lens;
  const CameraMountOptions mount;
  const Eigen::Vector3d v_ned(0.1, 0.05, 1.0);
  for (int i = 0; i < frames; ++i) {
    VehiclePose pose;
    pose.p_ned_m = Eigen::Vector3d(0, 0, -3) + v_ned * (i / 10.0);
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.png", i);
    cv::imwrite(dir + name, render_view(scene, lens, mount, pose));
  }
  const Eigen::Vector3d v_camera = CameraModel::rotation_body_camera(mount).transpose() * v_ned;
  return CameraModel(lens, mount, 640, 480).normalised_to_pixel(v_camera.head<2>() / v_camera.z());
}

struct FlowRun {
  int code;
  std::string out, err;
};

FlowRun run_flow(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = cmd_flow(args, out, err);
  return {code, out.str(), err.str()};
}

double number_after(const std::string& line, const std::string& key) {
  const std::size_t at = line.find("\"" + key + "\":");
  if (at == std::string::npos) return NAN;
  return std::stod(line.substr(at + key.size() + 3));
}

TEST(CmdFlow, JsonLinePerFrameWithBothFoesAndAnnotatedFrames) {
  // GIVEN five frames of a descent and a configuration with the camera at 10 Hz
  test::TempDir tmp;
  const std::string frames = tmp.file("frames");
  std::filesystem::create_directories(frames);
  const Eigen::Vector2d truth = render_descent(frames, 5);
  test::write_file(tmp.file("c.xml"),
                   "<vtolpilot><camera type=\"images\" rate=\"10Hz\"/></vtolpilot>\n");
  // WHEN the command runs with --json and --annotate
  const FlowRun r = run_flow({"--config", tmp.file("c.xml"), "--input", frames, "--json",
                              "--annotate", tmp.file("annotated")});
  // THEN it prints one JSON object per frame with the documented fields
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::vector<std::string> rows;
  for (std::string line; std::getline(lines, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 5u) << r.out;
  EXPECT_NE(rows[0].find("\"frame\":0,\"file\":\"000000.png\""), std::string::npos) << rows[0];
  EXPECT_NE(rows[0].find("\"foe_lsq\":{\"valid\":false"), std::string::npos) << rows[0];
  EXPECT_NE(rows[0].find("\"tau_s\":null"), std::string::npos) << rows[0];
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::string& row = rows[i];
    EXPECT_NE(row.find("\"foe_design\":{\"valid\":true"), std::string::npos) << row;
    ASSERT_NE(row.find("\"foe_lsq\":{\"valid\":true"), std::string::npos) << row;
    const std::string lsq = row.substr(row.find("\"foe_lsq\""));
    EXPECT_NEAR(number_after(lsq, "u"), truth.x(), 3.0) << row;
    EXPECT_NEAR(number_after(lsq, "v"), truth.y(), 3.0) << row;
    EXPECT_GT(number_after(lsq, "inliers"), 100) << row;
    EXPECT_GT(number_after(row, "tracked"), 200) << row;
    EXPECT_EQ(number_after(row, "t_us"), 100000.0 * static_cast<double>(i)) << row;
    // τ = height / descent speed at this frame
    EXPECT_NEAR(number_after(row, "tau_s"), 3.0 - 0.1 * static_cast<double>(i), 0.25) << row;
    EXPECT_GE(number_after(row, "ms"), 0) << row;
  }
  // AND the annotated frames are written under the input names
  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.png", i);
    const cv::Mat a = cv::imread(tmp.file("annotated") + name);
    EXPECT_EQ(a.cols, 640) << name;
  }
}

TEST(CmdFlow, TextOutputAndFramesCsvTimes) {
  // GIVEN three frames with a frames.csv giving their times (50 ms apart)
  test::TempDir tmp;
  const std::string frames = tmp.file("f");
  std::filesystem::create_directories(frames);
  render_descent(frames, 3);
  test::write_file(frames + "/frames.csv",
                   "index,t_us,file\n0,1000000,000000.png\n1,1050000,000001.png\n"
                   "2,1100000,000002.png\n");
  test::write_file(tmp.file("c.xml"), "<vtolpilot/>\n");
  // WHEN run without --json, and with --json
  const FlowRun text = run_flow({"--config", tmp.file("c.xml"), "--input", frames});
  const FlowRun json = run_flow({"--config", tmp.file("c.xml"), "--input", frames, "--json"});
  // THEN the text names every frame and the JSON carries the CSV's times
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("frame 2 000002.png:"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("3 frames"), std::string::npos) << text.out;
  EXPECT_NE(json.out.find("\"t_us\":1050000"), std::string::npos) << json.out;
}

TEST(CmdFlow, BadArgumentsExitTwo) {
  test::TempDir tmp;
  test::write_file(tmp.file("c.xml"), "<vtolpilot/>\n");
  test::write_file(tmp.file("bad.xml"), "<vtolpilot><flow window=\"20\"/></vtolpilot>\n");
  // GIVEN missing options, a missing input, an even LK window  WHEN run  THEN exit code 2
  EXPECT_EQ(run_flow({"--input", tmp.path()}).code, 2);
  EXPECT_EQ(run_flow({"--config", tmp.file("c.xml")}).code, 2);
  const FlowRun missing = run_flow({"--config", tmp.file("c.xml"), "--input", tmp.file("nowhere")});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nowhere"), std::string::npos) << missing.err;
  const FlowRun bad = run_flow({"--config", tmp.file("bad.xml"), "--input", tmp.path()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("window"), std::string::npos) << bad.err;
  EXPECT_EQ(run_flow({"--config", tmp.file("c.xml"), "--input", tmp.path(), "--bogus"}).code, 2);
  // AND a directory without images is a bad --input too
  std::filesystem::create_directories(tmp.file("empty"));
  EXPECT_EQ(run_flow({"--config", tmp.file("c.xml"), "--input", tmp.file("empty")}).code, 2);
}

}  // namespace
}  // namespace vtol
