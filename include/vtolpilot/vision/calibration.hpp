// Fisheye (Kannala–Brandt) calibration from chessboard images: corner detection, the
// cv::fisheye fit, the <camera><lens .../></camera> block it produces, and a renderer of
// chessboard views through a known model so that the fit can be checked against the truth.
// Pure: images and corners in, results out.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/vision/camera_model.hpp"
#include "vtolpilot/vision/camera_options.hpp"

namespace vtol {

// A chessboard by its inner corners (OpenCV's pattern size): cols × rows corners, so
// (cols + 1) × (rows + 1) squares of square_m.
struct ChessboardSpec {
  int cols = 9;
  int rows = 6;
  double square_m = 0.03;
};

// Inner corners in the board frame (x along a row, y down the columns, z = 0), row by row:
// corner (a, b) is at (a·square, b·square). The order findChessboardCorners reports.
std::vector<cv::Point3f> chessboard_corners_board(const ChessboardSpec& board);

// Inner corners of the board in a grey or BGR image, refined to sub-pixel; nullopt when the
// whole board is not found.
std::optional<std::vector<cv::Point2f>> find_chessboard(const cv::Mat& image,
                                                        const ChessboardSpec& board);

struct FisheyeCalibration {
  LensOptions lens;     // model "kannala-brandt" with the fit; other fields from the base
  double rms_px = 0.0;  // RMS reprojection error over every corner of every view
  double max_error_px = 0.0;
  int views = 0;
  cv::Size image_size;
};

// cv::fisheye::calibrate over the detected views (at least 3; skew fixed at zero). `base`
// supplies the field of view and everything the fit does not estimate.
Expected<FisheyeCalibration> calibrate_fisheye(
    const std::vector<std::vector<cv::Point2f>>& image_corners, const ChessboardSpec& board,
    cv::Size image_size, const LensOptions& base);

// The configuration block for a fitted lens: <camera><lens model="kannala-brandt" .../></camera>,
// with the units the config loader expects.
std::string camera_lens_xml(const LensOptions& lens);

// Renders chessboard views through a camera model: grey background, a white margin of one
// square around the board, black and white squares, `supersample`² rays per pixel averaged
// (the rays are computed once, the views are cheap). Pixels outside the field of view are black.
class ChessboardRenderer {
 public:
  ChessboardRenderer(const CameraModel& model, int supersample);
  // The board's pose: a board-frame point p is at R_camera_board·p + t_camera_board_m.
  cv::Mat render(const ChessboardSpec& board, const Eigen::Matrix3d& R_camera_board,
                 const Eigen::Vector3d& t_camera_board_m) const;

 private:
  int width_px_, height_px_, supersample_;
  std::vector<float> rays_;  // x, y, z per sample, row-major; z = -2: outside the FOV
};

}  // namespace vtol
