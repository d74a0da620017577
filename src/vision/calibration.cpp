#include "vtolpilot/vision/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace vtol {

std::vector<cv::Point3f> chessboard_corners_board(const ChessboardSpec& board) {
  std::vector<cv::Point3f> corners;
  corners.reserve(static_cast<std::size_t>(board.cols * board.rows));
  for (int b = 0; b < board.rows; ++b) {
    for (int a = 0; a < board.cols; ++a) {
      corners.emplace_back(static_cast<float>(a * board.square_m),
                           static_cast<float>(b * board.square_m), 0.0f);
    }
  }
  return corners;
}

std::optional<std::vector<cv::Point2f>> find_chessboard(const cv::Mat& image,
                                                        const ChessboardSpec& board) {
  if (image.empty() || board.cols < 2 || board.rows < 2) return std::nullopt;
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = image;
  }
  std::vector<cv::Point2f> corners;
  const cv::Size pattern(board.cols, board.rows);
  if (!cv::findChessboardCorners(grey, pattern, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return std::nullopt;
  }
  // The refinement window must stay inside one square: fisheye views shrink the outer ones.
  double spacing = std::numeric_limits<double>::infinity();
  for (int b = 0; b < board.rows; ++b) {
    for (int a = 0; a + 1 < board.cols; ++a) {
      const cv::Point2f d = corners[b * board.cols + a + 1] - corners[b * board.cols + a];
      spacing = std::min(spacing, static_cast<double>(std::hypot(d.x, d.y)));
    }
  }
  for (int b = 0; b + 1 < board.rows; ++b) {
    for (int a = 0; a < board.cols; ++a) {
      const cv::Point2f d = corners[(b + 1) * board.cols + a] - corners[b * board.cols + a];
      spacing = std::min(spacing, static_cast<double>(std::hypot(d.x, d.y)));
    }
  }
  const int half = std::clamp(static_cast<int>(spacing * 0.4), 2, 11);
  cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-4));
  return corners;
}

Expected<FisheyeCalibration> calibrate_fisheye(
    const std::vector<std::vector<cv::Point2f>>& image_corners, const ChessboardSpec& board,
    cv::Size image_size, const LensOptions& base) {
  if (image_corners.size() < 3) {
    return make_error(ErrorCode::kInvalidArgument,
                      "a fisheye calibration needs at least 3 views of the board, got " +
                          std::to_string(image_corners.size()));
  }
  const std::vector<cv::Point3f> board_points = chessboard_corners_board(board);
  std::vector<std::vector<cv::Point3d>> object_points;
  std::vector<std::vector<cv::Point2d>> image_points;
  for (const auto& view : image_corners) {
    if (view.size() != board_points.size()) {
      return make_error(ErrorCode::kInvalidArgument, "a view has " + std::to_string(view.size()) +
                                                         " corners, the board " +
                                                         std::to_string(board_points.size()));
    }
    object_points.emplace_back(board_points.begin(), board_points.end());
    image_points.emplace_back(view.begin(), view.end());
  }
  cv::Matx33d K;
  cv::Vec4d D;
  std::vector<cv::Vec3d> rvecs, tvecs;
  try {
    cv::fisheye::calibrate(
        object_points, image_points, image_size, K, D, rvecs, tvecs,
        cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kInvalidArgument,
                      std::string("cv::fisheye::calibrate failed: ") + e.what());
  }
  FisheyeCalibration out;
  out.lens = base;
  out.lens.model = "kannala-brandt";
  out.lens.fx_px = K(0, 0);
  out.lens.fy_px = K(1, 1);
  out.lens.cx_px = K(0, 2);
  out.lens.cy_px = K(1, 2);
  out.lens.k1 = D[0];
  out.lens.k2 = D[1];
  out.lens.k3 = D[2];
  out.lens.k4 = D[3];
  out.views = static_cast<int>(image_corners.size());
  out.image_size = image_size;
  // Our own RMS (per corner, Euclidean), so the figure means the same whatever OpenCV reports.
  double sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < object_points.size(); ++i) {
    std::vector<cv::Point2d> projected;
    cv::fisheye::projectPoints(object_points[i], projected, rvecs[i], tvecs[i], K, D);
    for (std::size_t j = 0; j < projected.size(); ++j) {
      const cv::Point2d d = projected[j] - image_points[i][j];
      const double e2 = d.dot(d);
      sum2 += e2;
      out.max_error_px = std::max(out.max_error_px, std::sqrt(e2));
      ++n;
    }
  }
  out.rms_px = std::sqrt(sum2 / static_cast<double>(n));
  if (!std::isfinite(out.rms_px) || !(K(0, 0) > 0) || !(K(1, 1) > 0)) {
    return make_error(ErrorCode::kInvalidArgument, "the fisheye fit diverged");
  }
  return out;
}

std::string camera_lens_xml(const LensOptions& lens) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer,
                "<camera>\n"
                "  <lens model=\"kannala-brandt\" fx=\"%.4fpx\" fy=\"%.4fpx\" cx=\"%.4fpx\" "
                "cy=\"%.4fpx\"\n"
                "        k1=\"%.8g\" k2=\"%.8g\" k3=\"%.8g\" k4=\"%.8g\" fov=\"%.6gdeg\"/>\n"
                "</camera>\n",
                lens.fx_px, lens.fy_px, lens.cx_px, lens.cy_px, lens.k1, lens.k2, lens.k3, lens.k4,
                lens.fov_rad * 180.0 / M_PI);
  return buffer;
}

ChessboardRenderer::ChessboardRenderer(const CameraModel& model, int supersample)
    : width_px_(model.width_px()),
      height_px_(model.height_px()),
      supersample_(std::max(supersample, 1)) {
  const int n = supersample_;
  rays_.reserve(static_cast<std::size_t>(width_px_) * height_px_ * n * n * 3);
  for (int v = 0; v < height_px_; ++v) {
    for (int u = 0; u < width_px_; ++u) {
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          // Sample centres spread evenly over the pixel's square around (u, v).
          const double su = u - 0.5 + (i + 0.5) / n, sv = v - 0.5 + (j + 0.5) / n;
          const std::optional<Eigen::Vector3d> ray = model.pixel_to_ray(su, sv);
          const Eigen::Vector3d r = ray ? *ray : Eigen::Vector3d(0, 0, -2);
          rays_.push_back(static_cast<float>(r.x()));
          rays_.push_back(static_cast<float>(r.y()));
          rays_.push_back(static_cast<float>(r.z()));
        }
      }
    }
  }
}

cv::Mat ChessboardRenderer::render(const ChessboardSpec& board,
                                   const Eigen::Matrix3d& R_camera_board,
                                   const Eigen::Vector3d& t_camera_board_m) const {
  constexpr float kBlack = 25, kWhite = 230, kBackground = 110;
  cv::Mat image(height_px_, width_px_, CV_8UC1);
  // Plain floats in the inner loop: it runs millions of times per view, in Debug builds too.
  float R[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R[r][c] = static_cast<float>(R_camera_board(r, c));
  }
  const float t[3] = {static_cast<float>(t_camera_board_m.x()),
                      static_cast<float>(t_camera_board_m.y()),
                      static_cast<float>(t_camera_board_m.z())};
  const float n[3] = {R[0][2], R[1][2], R[2][2]};  // board normal in the camera frame
  const float normal_t = n[0] * t[0] + n[1] * t[1] + n[2] * t[2];
  const float s = static_cast<float>(board.square_m);
  // Squares span [-s, cols·s] × [-s, rows·s]; one more square of white margin around them.
  const float x_min = -s, x_max = board.cols * s, y_min = -s, y_max = board.rows * s;
  const int samples = supersample_ * supersample_;
  const float* ray = rays_.data();
  for (int v = 0; v < height_px_; ++v) {
    auto* row = image.ptr<uchar>(v);
    for (int u = 0; u < width_px_; ++u) {
      float sum = 0;
      for (int k = 0; k < samples; ++k, ray += 3) {
        if (ray[2] < -1.5f) continue;  // outside the field of view: black
        const float along = n[0] * ray[0] + n[1] * ray[1] + n[2] * ray[2];
        const float lambda = std::abs(along) > 1e-9f ? normal_t / along : -1.0f;
        if (!(lambda > 0)) {
          sum += kBackground;
          continue;
        }
        // Board coordinates: Rᵀ(λ·ray − t).
        const float d[3] = {lambda * ray[0] - t[0], lambda * ray[1] - t[1], lambda * ray[2] - t[2]};
        const float x = R[0][0] * d[0] + R[1][0] * d[1] + R[2][0] * d[2];
        const float y = R[0][1] * d[0] + R[1][1] * d[1] + R[2][1] * d[2];
        if (x < x_min - s || x > x_max + s || y < y_min - s || y > y_max + s) {
          sum += kBackground;
        } else if (x < x_min || x > x_max || y < y_min || y > y_max) {
          sum += kWhite;
        } else {
          const int parity = static_cast<int>(std::floor(x / s) + std::floor(y / s)) & 1;
          sum += parity ? kWhite : kBlack;
        }
      }
      row[u] = cv::saturate_cast<uchar>(sum / samples);
    }
  }
  return image;
}

}  // namespace vtol
