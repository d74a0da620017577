// The annotated video of one `vtolpilot sim` run: the simulated camera's frames with the state,
// the true and estimated heights, the tilt, the wind and the detected pad drawn over them.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/ordered_workers.hpp"
#include "vtolpilot/sim/mjpeg_avi.hpp"

namespace vtol {

// The camera view of one run with text overlays, as Motion-JPEG in an AVI (sim/mjpeg_avi.hpp,
// JPEG quality kJpegQuality). Frames of another size are an error; grey frames are converted.
// add() returns once the frame is queued; close() waits for all to be written and reports the
// first failure.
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
  static constexpr int kJpegQuality = 85;
  MjpegAviWriter writer_;  // used by the encoder's thread between open and close
  std::optional<Error> error_;
  std::string path_;
  cv::Size size_;
  int frames_ = 0;
  bool open_ = false;  // the caller's own flag: the writer belongs to the encoder's thread
  // Frames are drawn and encoded off the caller's thread, in order (one thread, 3 queued).
  // Last, so that it is stopped (every queued frame written) before the writer goes.
  std::unique_ptr<OrderedWorkers> encoder_ = std::make_unique<OrderedWorkers>(1, 3);
};

}  // namespace vtol
