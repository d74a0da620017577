#include "vtolpilot/app/cmd_calibrate_camera.hpp"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "support/test_support.hpp"
#include "support/vision_test_support.hpp"
#include "vtolpilot/sim/sim_config.hpp"
#include "vtolpilot/vision/calibration.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct CalibrateRun {
  int code;
  std::string out, err;
};

CalibrateRun run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = cmd_calibrate_camera(args, out, err);
  return {code, out.str(), err.str()};
}

LensOptions truth_lens() {
  return test::kannala_brandt_lens();
}

// Writes `count` views of a 9x6 board (30 mm squares) seen through the truth lens, spread over
// the image, as 00.png, 01.png, ...
void write_views(const std::string& folder, int count) {
  const ChessboardSpec board{9, 6, 0.03};
  const CameraModel model(truth_lens(), CameraMountOptions{}, 640, 480);
  const ChessboardRenderer renderer(model, 2);
  const Eigen::Vector3d centre(0.12, 0.075, 0);
  for (int i = 0; i < count; ++i) {
    const double phi = i * 2 * M_PI / count, theta = (i == 0 ? 0 : 35) * kDeg;
    const Eigen::Vector3d dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                              std::cos(theta));
    // Facing the camera, then tilted a little about the board's axes.
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(dir).normalized();
    Eigen::Matrix3d facing;
    facing << x, dir.cross(x), dir;
    const Eigen::Matrix3d R =
        facing * Eigen::AngleAxisd((i % 3 - 1) * 20 * kDeg, Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(((i + 1) % 3 - 1) * 20 * kDeg, Eigen::Vector3d::UnitY());
    const cv::Mat image = renderer.render(board, R, 0.3 * dir - R * centre);
    char name[16];
    std::snprintf(name, sizeof name, "/%02d.png", i);
    cv::imwrite(folder + name, image);
  }
}

TEST(CmdCalibrateCamera, RecoversTheLensAndWritesALoadableCameraBlock) {
  // GIVEN 8 rendered chessboard views and a non-board image in a folder
  test::TempDir dir;
  write_views(dir.path(), 8);
  cv::imwrite(dir.file("zz-blank.png"), cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)));
  // WHEN calibrated into a file
  const CalibrateRun r = run({"--images", dir.path(), "--board", "9x6", "--square", "0.03", "--out",
                              dir.file("lens.xml")});
  // THEN it reports the views, the RMS and the parameters
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("zz-blank.png: no board"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("views: 8 of 9 images"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RMS reprojection error"), std::string::npos);
  // AND the block loads as a configuration with the truth within 1 % / 2 px
  test::write_file(dir.file("c.xml"),
                   "<vtolpilot>\n" + test::read_file(dir.file("lens.xml")) + "</vtolpilot>\n");
  Expected<SimConfig> config = load_config(dir.file("c.xml"));
  ASSERT_TRUE(config) << config.error().message;
  const LensOptions truth = truth_lens();
  EXPECT_EQ(config->lens.model, "kannala-brandt");
  EXPECT_NEAR(config->lens.fx_px, truth.fx_px, 0.01 * truth.fx_px);
  EXPECT_NEAR(config->lens.fy_px, truth.fy_px, 0.01 * truth.fy_px);
  EXPECT_NEAR(config->lens.cx_px, truth.cx_px, 2);
  EXPECT_NEAR(config->lens.cy_px, truth.cy_px, 2);
  std::printf("%s", r.out.c_str());
}

TEST(CmdCalibrateCamera, PrintsTheBlockWithoutOut) {
  test::TempDir dir;
  write_views(dir.path(), 4);
  const CalibrateRun r = run({"--images", dir.path(), "--board", "9x6", "--square", "0.03"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("<lens model=\"kannala-brandt\" fx=\""), std::string::npos) << r.out;
}

TEST(CmdCalibrateCamera, TooFewBoardsFails) {
  // GIVEN two views only THEN the command ran and failed
  test::TempDir dir;
  write_views(dir.path(), 2);
  const CalibrateRun r = run({"--images", dir.path(), "--board", "9x6", "--square", "0.03"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("at least 3"), std::string::npos) << r.err;
}

TEST(CmdCalibrateCamera, BadArgumentsAreUsageErrors) {
  test::TempDir dir;
  EXPECT_EQ(run({"--images", dir.path(), "--square", "0.03"}).code, 2);  // no --board
  EXPECT_EQ(run({"--images", dir.path(), "--board", "9by6", "--square", "0.03"}).code, 2);
  EXPECT_EQ(run({"--images", dir.path(), "--board", "9x6", "--square", "-1"}).code, 2);
  EXPECT_EQ(run({"--images", dir.file("none"), "--board", "9x6", "--square", "0.03"}).code, 2);
  EXPECT_EQ(run({"--images", dir.path(), "--board", "9x6", "--square", "0.03"}).code, 2);  // empty
}

}  // namespace
}  // namespace vtol
