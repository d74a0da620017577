// Formatting and drawing shared by the simulator's report (report.cpp), its plots (plots.cpp)
// and its annotated video (video.cpp). Private to src/sim.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace vtol::report_draw {

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// One number printed with a printf format.
inline std::string format(const char* fmt, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, value);
  return buf;
}

// "1 run", "3 runs".
inline std::string plural(int count, const char* one, const char* many) {
  return std::to_string(count) + " " + (count == 1 ? one : many);
}

// Rounded to a pixel; far-off or non-finite points (a fly-away, a NaN) are pinned well outside
// the image so that the int conversion stays defined and drawing clips them.
inline cv::Point px(const cv::Point2d& p) {
  auto pixel = [](double v) {
    return static_cast<int>(std::lround(std::isfinite(v) ? std::clamp(v, -1e6, 1e6) : -1e6));
  };
  return {pixel(p.x), pixel(p.y)};
}

inline void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
                 const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

}  // namespace vtol::report_draw
