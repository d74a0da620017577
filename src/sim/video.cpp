#include "vtolpilot/sim/video.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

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

void draw_overlay(cv::Mat& frame, const AnnotatedVideo::Overlay& o) {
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
}

}  // namespace

Status AnnotatedVideo::open(const std::string& path, cv::Size size, double fps) {
  if (size.width <= 0 || size.height <= 0 || !(fps > 0)) {
    return make_error(ErrorCode::kInvalidArgument, "video " + path + ": bad size or frame rate");
  }
  if (Status closed = close(); !closed) return closed;
  if (Status opened = writer_.open(path, size, fps, kJpegQuality); !opened) return opened;
  open_ = true;
  path_ = path;
  size_ = size;
  frames_ = 0;
  error_.reset();
  return {};
}

Status AnnotatedVideo::add(const cv::Mat& bgr, const Overlay& o) {
  if (!open_) return make_error(ErrorCode::kInvalidArgument, "video is not open");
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
  // Drawn and encoded on the video's own thread, in order (one thread); the first failure is
  // kept for close().
  encoder_->submit([this, frame, o]() mutable {
    draw_overlay(frame, o);
    if (Status written = writer_.write(frame); !written && !error_) error_ = written.error();
  });
  ++frames_;
  return {};
}

Status AnnotatedVideo::close() {
  encoder_->wait_idle();  // error_ and writer_ are the caller's again
  if (!open_) return {};
  open_ = false;
  Status closed = writer_.close();
  if (error_) return *error_;
  return closed;
}

}  // namespace vtol
