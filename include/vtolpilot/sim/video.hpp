// The annotated video of one `vtolpilot sim` run: the simulated camera's frames with the state,
// the true and estimated heights, the tilt, the wind and the detected pad drawn over them.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>

#include "vtolpilot/core/expected.hpp"

namespace vtol {

// The camera view of one run with text overlays, as Motion-JPEG in an AVI (FFmpeg backend,
// else OpenCV's built-in MJPEG writer). Frames of another size are an error; grey frames are
// converted.
class AnnotatedVideo {
 public:
  struct Overlay {
    double t_s = 0;
    std::string state;
    double height_m = 0;
    std::optional<double> height_est_m;
    double tilt_deg = 0;
    Eigen::Vector3d wind_ned_m_s = Eigen::Vector3d::Zero();
    std::optional<cv::Point2d> pad_px;  // the detected pad centre; set = "pad seen"
    std::optional<double> pad_radius_px;
  };

  Status open(const std::string& path, cv::Size size, double fps);
  Status add(const cv::Mat& bgr, const Overlay& overlay);
  Status close();
  int frames_written() const { return frames_; }

 private:
  cv::VideoWriter writer_;
  std::string path_;
  cv::Size size_;
  int frames_ = 0;
};

}  // namespace vtol
