#include "vtolpilot/vision/calibration.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "support/test_support.hpp"
#include "support/vision_test_support.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The known fisheye the images are rendered with.
LensOptions truth_lens() {
  return test::kannala_brandt_lens(185);
}

struct BoardPose {
  Eigen::Matrix3d R_camera_board;
  Eigen::Vector3d t_camera_board_m;
};

// The board centre placed along the direction (θ, φ) at distance_m, the board tilted about
// its own axes: a spread of views over the image, like waving a board in front of the lens.
BoardPose pose_towards(const ChessboardSpec& board, double theta_rad, double phi_rad,
                       double distance_m, double tilt_x_rad, double tilt_y_rad, double spin_rad) {
  const Eigen::Vector3d dir(std::sin(theta_rad) * std::cos(phi_rad),
                            std::sin(theta_rad) * std::sin(phi_rad), std::cos(theta_rad));
  // Board facing the camera (its normal back along the line of sight), then tilted.
  const Eigen::Vector3d z = dir;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d facing;
  facing << x, y, z;
  const Eigen::Matrix3d R = facing * Eigen::AngleAxisd(spin_rad, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()) *
                            Eigen::AngleAxisd(tilt_y_rad, Eigen::Vector3d::UnitY());
  const Eigen::Vector3d centre_board(0.5 * (board.cols - 1) * board.square_m,
                                     0.5 * (board.rows - 1) * board.square_m, 0.0);
  return {R, distance_m * dir - R * centre_board};
}

std::vector<BoardPose> poses(const ChessboardSpec& board) {
  std::vector<BoardPose> out;
  out.push_back(pose_towards(board, 0, 0, 0.30, 0, 0, 0));
  out.push_back(pose_towards(board, 0, 0, 0.34, 30 * kDeg, 0, 0.3));
  out.push_back(pose_towards(board, 0, 0, 0.34, 0, -30 * kDeg, -0.2));
  for (int i = 0; i < 8; ++i) {
    const double phi = i * 45 * kDeg;
    const double theta = (i % 2 ? 38 : 30) * kDeg;
    out.push_back(pose_towards(board, theta, phi, 0.30, (i % 3 - 1) * 20 * kDeg,
                               ((i + 1) % 3 - 1) * 20 * kDeg, 0.15 * i));
  }
  out.push_back(pose_towards(board, 50 * kDeg, 0, 0.30, 0, 25 * kDeg, 0));
  out.push_back(pose_towards(board, 50 * kDeg, M_PI, 0.30, 0, -25 * kDeg, 0));
  return out;
}

TEST(Calibration, RecoversAKnownFisheyeFromRenderedChessboards) {
  // GIVEN 13 chessboard views rendered at 640x480 through a known Kannala–Brandt lens
  const ChessboardSpec board{9, 6, 0.03};
  const LensOptions truth = truth_lens();
  const CameraModel model(truth, CameraMountOptions{}, 640, 480);
  const ChessboardRenderer renderer(model, 2);
  std::vector<std::vector<cv::Point2f>> views;
  int rendered = 0;
  for (const BoardPose& p : poses(board)) {
    const cv::Mat image = renderer.render(board, p.R_camera_board, p.t_camera_board_m);
    ++rendered;
    if (auto corners = find_chessboard(image, board)) views.push_back(*corners);
  }
  ASSERT_GE(views.size(), 10u) << "of " << rendered << " views";

  // WHEN the fisheye fit runs on the detected corners
  LensOptions base;
  base.fov_rad = 185 * kDeg;
  Expected<FisheyeCalibration> fit = calibrate_fisheye(views, board, cv::Size(640, 480), base);

  // THEN it finds the truth: focal lengths within 1 %, principal point within 2 px, small RMS
  ASSERT_TRUE(fit) << fit.error().message;
  EXPECT_EQ(fit->lens.model, "kannala-brandt");
  EXPECT_NEAR(fit->lens.fx_px, truth.fx_px, 0.01 * truth.fx_px);
  EXPECT_NEAR(fit->lens.fy_px, truth.fy_px, 0.01 * truth.fy_px);
  EXPECT_NEAR(fit->lens.cx_px, truth.cx_px, 2.0);
  EXPECT_NEAR(fit->lens.cy_px, truth.cy_px, 2.0);
  EXPECT_LT(fit->rms_px, 0.5);
  EXPECT_EQ(fit->views, static_cast<int>(views.size()));
  // AND the fitted lens maps rays where the true one does, out to 60° off axis
  const CameraModel fitted(fit->lens, CameraMountOptions{}, 640, 480);
  for (double theta = 0; theta <= 60 * kDeg; theta += 10 * kDeg) {
    for (double phi = 0; phi < 2 * M_PI; phi += M_PI / 3) {
      const Eigen::Vector3d ray(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta));
      EXPECT_LT((*fitted.ray_to_pixel(ray) - *model.ray_to_pixel(ray)).norm(), 2.0)
          << "theta " << theta / kDeg << " deg";
    }
  }
  std::printf(
      "calibration: %zu/%d views, fx %.3f fy %.3f cx %.3f cy %.3f k %.5f %.5f %.5f %.5f, "
      "RMS %.4f px, max %.4f px\n",
      views.size(), rendered, fit->lens.fx_px, fit->lens.fy_px, fit->lens.cx_px, fit->lens.cy_px,
      fit->lens.k1, fit->lens.k2, fit->lens.k3, fit->lens.k4, fit->rms_px, fit->max_error_px);
}

TEST(Calibration, RefusesTooFewViews) {
  // GIVEN two views only WHEN fitted THEN an error names the minimum
  const ChessboardSpec board{4, 3, 0.03};
  std::vector<std::vector<cv::Point2f>> views(2, std::vector<cv::Point2f>(12));
  Expected<FisheyeCalibration> fit = calibrate_fisheye(views, board, {640, 480}, LensOptions{});
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message.find("at least 3"), std::string::npos);
}

TEST(Calibration, RefusesViewsWithTheWrongCornerCount) {
  const ChessboardSpec board{4, 3, 0.03};
  std::vector<std::vector<cv::Point2f>> views(3, std::vector<cv::Point2f>(11));
  EXPECT_FALSE(calibrate_fisheye(views, board, {640, 480}, LensOptions{}));
}

TEST(Calibration, FindsNoBoardInAnImageWithoutOne) {
  // GIVEN a plain grey image WHEN searched THEN no board
  EXPECT_FALSE(find_chessboard(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), {9, 6, 0.03}));
}

TEST(Calibration, BoardCornersAreRowMajorOnTheSquareGrid) {
  const std::vector<cv::Point3f> c = chessboard_corners_board({3, 2, 0.5});
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[1], cv::Point3f(0.5f, 0, 0));
  EXPECT_EQ(c[3], cv::Point3f(0, 0.5f, 0));
  EXPECT_EQ(c[5], cv::Point3f(1.0f, 0.5f, 0));
}

TEST(Calibration, RendererPutsTheBoardCornersWhereTheModelProjectsThem) {
  // GIVEN a board straight in front of an equidistant camera
  LensOptions lens;
  const CameraModel model(lens, CameraMountOptions{}, 640, 480);
  const ChessboardRenderer renderer(model, 2);
  const ChessboardSpec board{9, 6, 0.03};
  const BoardPose p = pose_towards(board, 0, 0, 0.4, 10 * kDeg, 0, 0);
  // WHEN rendered and searched
  const cv::Mat image = renderer.render(board, p.R_camera_board, p.t_camera_board_m);
  const auto corners = find_chessboard(image, board);
  // THEN every corner lies within a fraction of a pixel of its projection, with no bias (a
  // half-pixel slip in the renderer's pixel convention would show as one)
  ASSERT_TRUE(corners);
  const std::vector<cv::Point3f> grid = chessboard_corners_board(board);
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();
  double worst = 0, sum = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const Eigen::Vector3d pc =
        p.R_camera_board * Eigen::Vector3d(grid[i].x, grid[i].y, 0) + p.t_camera_board_m;
    const Eigen::Vector2d expected = *model.ray_to_pixel(pc);
    // findChessboardCorners may start from either end of a board: compare with the nearer.
    const cv::Point2f a = (*corners)[i], b = (*corners)[grid.size() - 1 - i];
    const Eigen::Vector2d da(a.x - expected.x(), a.y - expected.y());
    const Eigen::Vector2d db(b.x - expected.x(), b.y - expected.y());
    const Eigen::Vector2d d = da.norm() < db.norm() ? da : db;
    bias += d / static_cast<double>(grid.size());
    sum += d.norm();
    worst = std::max(worst, d.norm());
  }
  EXPECT_LT(bias.norm(), 0.1);
  EXPECT_LT(sum / grid.size(), 0.25);
  EXPECT_LT(worst, 0.5);
  std::printf("renderer: corner error mean %.3f px, worst %.3f px, bias %.3f px\n",
              sum / grid.size(), worst, bias.norm());
}

TEST(Calibration, LensXmlLoadsBackThroughTheConfigLoader) {
  // GIVEN a fitted lens written as the camera block
  LensOptions lens = truth_lens();
  const std::string block = camera_lens_xml(lens);
  test::TempDir dir;
  test::write_file(dir.file("c.xml"), "<vtolpilot>\n" + block + "</vtolpilot>\n");
  // WHEN loaded as a configuration
  Expected<SimConfig> config = load_config(dir.file("c.xml"));
  // THEN every value comes back in the loader's units
  ASSERT_TRUE(config) << config.error().message << "\n" << block;
  EXPECT_EQ(config->lens.model, "kannala-brandt");
  EXPECT_NEAR(config->lens.fx_px, lens.fx_px, 1e-4);
  EXPECT_NEAR(config->lens.fy_px, lens.fy_px, 1e-4);
  EXPECT_NEAR(config->lens.cx_px, lens.cx_px, 1e-4);
  EXPECT_NEAR(config->lens.cy_px, lens.cy_px, 1e-4);
  EXPECT_NEAR(config->lens.k1, lens.k1, 1e-9);
  EXPECT_NEAR(config->lens.k4, lens.k4, 1e-9);
  EXPECT_NEAR(config->lens.fov_rad, lens.fov_rad, 1e-6);
}

}  // namespace
}  // namespace vtol
