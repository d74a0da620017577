#include "vtolpilot/app/cmd_padsize.hpp"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "support/test_support.hpp"

namespace vtol {
namespace {

struct PadsizeRun {
  int code;
  std::string out, err;
};

PadsizeRun run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = cmd_padsize(args, out, err);
  return {code, out.str(), err.str()};
}

// The row "height offset radius ..." of the table, or empty.
std::vector<double> row(const std::string& table, double height_m, double offset_m) {
  std::istringstream in(table);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<double> v(7);
    std::string in_view;
    if (!(fields >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] >> v[6] >> in_view)) continue;
    if (std::abs(v[0] - height_m) < 1e-9 && std::abs(v[1] - offset_m) < 1e-9) {
      v.push_back(in_view == "yes" ? 1 : 0);
      return v;
    }
  }
  return {};
}

TEST(CmdPadsize, DefaultTableHasEveryHeightAndOffset) {
  // GIVEN no configuration (the source design's 203 px/rad lens) WHEN run with defaults
  const PadsizeRun r = run({});
  // THEN 3 × 3 rows, the centred pad at 2 m being k·atan(0.75/2) px and in view
  ASSERT_EQ(r.code, 0) << r.err;
  for (double h : {2.0, 5.0, 7.0}) {
    for (double x : {0.0, 5.0, 10.0}) EXPECT_FALSE(row(r.out, h, x).empty()) << h << " " << x;
  }
  const std::vector<double> centred = row(r.out, 2, 0);
  ASSERT_FALSE(centred.empty());
  EXPECT_NEAR(centred[2], 203 * std::atan(0.375), 0.06);
  EXPECT_EQ(centred[7], 1);
  // AND 10 m ahead at 2 m the pad is off the sensor; the far pads look smaller
  EXPECT_EQ(row(r.out, 2, 10)[7], 0);
  EXPECT_LT(row(r.out, 7, 0)[2], row(r.out, 5, 0)[2]);
  EXPECT_LT(row(r.out, 5, 5)[2], row(r.out, 5, 0)[2]);
}

TEST(CmdPadsize, UsesTheConfiguredLensAndRadius) {
  // GIVEN a configuration with k = 100 px/rad
  test::TempDir dir;
  test::write_file(dir.file("c.xml"),
                   "<vtolpilot><camera><lens model=\"equidistant\" k=\"100px/rad\"/></camera>"
                   "</vtolpilot>\n");
  // WHEN asked for a 1 m pad at 4 m
  const PadsizeRun r =
      run({"--config", dir.file("c.xml"), "--radius", "1", "--heights", "4", "--offsets", "0"});
  // THEN the radius is 100·atan(1/4)
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<double> v = row(r.out, 4, 0);
  ASSERT_FALSE(v.empty()) << r.out;
  EXPECT_NEAR(v[2], 100 * std::atan(0.25), 0.06);
}

TEST(CmdPadsize, RendersTheReprojectedOutline) {
  // GIVEN a render of the centred pad at 2 m
  test::TempDir dir;
  const std::string png = dir.file("pad.png");
  const PadsizeRun r = run({"--render", png, "--height", "2", "--offset", "0"});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_EQ(image.size(), cv::Size(640, 480));
  // THEN the rim is drawn red at r = k·atan(0.375) right of the centre, grey elsewhere
  const int u = static_cast<int>(std::lround(320 + 203 * std::atan(0.375)));
  int red = 0;
  for (int du = -1; du <= 1; ++du) {
    const cv::Vec3b p = image.at<cv::Vec3b>(240, u + du);
    if (p[2] > 180 && p[0] < 110) ++red;
  }
  EXPECT_GE(red, 1);
  EXPECT_EQ(image.at<cv::Vec3b>(240, 360), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(image.at<cv::Vec3b>(400, 100), cv::Vec3b(128, 128, 128));
}

TEST(CmdPadsize, DrawsOnAGivenImage) {
  test::TempDir dir;
  cv::imwrite(dir.file("in.png"), cv::Mat(480, 640, CV_8UC3, cv::Scalar(10, 20, 30)));
  const PadsizeRun r = run({"--render", dir.file("out.png"), "--image", dir.file("in.png")});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat image = cv::imread(dir.file("out.png"), cv::IMREAD_COLOR);
  EXPECT_EQ(image.at<cv::Vec3b>(470, 320), cv::Vec3b(10, 20, 30));
  // a wrong size is refused
  cv::imwrite(dir.file("small.png"), cv::Mat(48, 64, CV_8UC3, cv::Scalar(0, 0, 0)));
  EXPECT_EQ(run({"--render", dir.file("o2.png"), "--image", dir.file("small.png")}).code, 2);
}

TEST(CmdPadsize, BadArgumentsAreUsageErrors) {
  EXPECT_EQ(run({"--heights", "2,x"}).code, 2);
  EXPECT_EQ(run({"--heights", "0"}).code, 2);
  EXPECT_EQ(run({"--radius", "-1"}).code, 2);
  EXPECT_EQ(run({"--height", "3"}).code, 2);  // only with --render
  EXPECT_EQ(run({"--bogus"}).code, 2);
  EXPECT_EQ(run({"--config", "/nonexistent/c.xml"}).code, 2);
  test::TempDir dir;
  EXPECT_EQ(run({"--render", dir.file("no/such/dir/x.png")}).code, 1);
}

}  // namespace
}  // namespace vtol
