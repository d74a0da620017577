#include "vtolpilot/sim/video.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "report_draw.hpp"

namespace vtol {

namespace {

using report_draw::format;
using report_draw::kWhite;
using report_draw::px;
using report_draw::text;

cv::Scalar overlay_colour(bool good) {
  return good ? cv::Scalar(80, 255, 80) : cv::Scalar(60, 200, 255);
}

}  // namespace

Status AnnotatedVideo::open(const std::string& path, cv::Size size, double fps) {
  if (size.width <= 0 || size.height <= 0 || !(fps > 0)) {
    return make_error(ErrorCode::kInvalidArgument, "video " + path + ": bad size or frame rate");
  }
  if (writer_.isOpened()) writer_.release();
  const int fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  try {
    // FFmpeg first (what this machine's OpenCV 4.6 has); the built-in MJPEG AVI writer otherwise.
    if (!writer_.open(path, cv::CAP_FFMPEG, fourcc, fps, size)) {
      writer_.open(path, cv::CAP_OPENCV_MJPEG, fourcc, fps, size);
    }
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kIo, "cannot write video " + path + ": " + e.what());
  }
  if (!writer_.isOpened()) return make_error(ErrorCode::kIo, "cannot write video " + path);
  path_ = path;
  size_ = size;
  frames_ = 0;
  return {};
}

Status AnnotatedVideo::add(const cv::Mat& bgr, const Overlay& o) {
  if (!writer_.isOpened()) return make_error(ErrorCode::kInvalidArgument, "video is not open");
  if (bgr.size() != size_ || (bgr.type() != CV_8UC3 && bgr.type() != CV_8UC1)) {
    return make_error(ErrorCode::kInvalidArgument, "video " + path_ + ": frame is not 8-bit " +
                                                       std::to_string(size_.width) + "x" +
                                                       std::to_string(size_.height));
  }
  cv::Mat frame;
  if (bgr.type() == CV_8UC1) {
    cv::cvtColor(bgr, frame, cv::COLOR_GRAY2BGR);
  } else {
    frame = bgr.clone();
  }
  if (o.pad_px) {
    const cv::Point centre = px(*o.pad_px);
    if (o.pad_radius_px) {
      cv::circle(frame, centre, static_cast<int>(std::lround(*o.pad_radius_px)),
                 cv::Scalar(0, 255, 0), 2, cv::LINE_AA);
    }
    cv::drawMarker(frame, centre, cv::Scalar(0, 255, 0), cv::MARKER_CROSS, 14, 2);
  }
  const Eigen::Vector3d& w = o.wind_ned_m_s;
  const std::string lines[] = {
      format("t %.2f s", o.t_s) + "  " + o.state,
      format("height %.2f m", o.height_m) +
          (o.height_est_m ? format("  est %.2f m", *o.height_est_m) : std::string("  est --")),
      format("tilt %.1f deg", o.tilt_deg),
      format("wind N %.1f", w.x()) + format(" E %.1f", w.y()) + format(" D %.1f m/s", w.z()),
      o.pad_px ? "pad seen" : "pad not seen",
  };
  // A darkened band keeps the text legible on any ground.
  const cv::Rect band(0, 0, std::min(frame.cols, 300), std::min(frame.rows, 20 * 5 + 8));
  frame(band) *= 0.4;
  for (std::size_t i = 0; i < std::size(lines); ++i) {
    const bool pad_line = i + 1 == std::size(lines);
    text(frame, lines[i], {6, 20 + 20 * static_cast<int>(i)}, 0.5,
         pad_line ? overlay_colour(o.pad_px.has_value()) : kWhite);
  }
  writer_.write(frame);
  ++frames_;
  return {};
}

Status AnnotatedVideo::close() {
  if (!writer_.isOpened()) return {};
  writer_.release();
  // VideoWriter::write() reports nothing: an empty or missing file is the only sign of failure.
  std::error_code ec;
  if (frames_ > 0 && std::filesystem::file_size(path_, ec) == 0) {
    return make_error(ErrorCode::kIo, "video " + path_ + ": nothing was written");
  }
  if (ec) return make_error(ErrorCode::kIo, "video " + path_ + ": " + ec.message());
  return {};
}

}  // namespace vtol
