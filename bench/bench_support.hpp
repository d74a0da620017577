// What the vision benchmarks share: a rendered 640×480 descent over the pad, the source design's
// baselines (full-frame colour mask + full-resolution Hough; dense Farnebäck flow), and a main
// that runs on one core and prints baseline/subject ratios after the run (on stderr with
// --benchmark_format=json, so that stdout stays valid JSON).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "vtolpilot/core/time.hpp"
#include "vtolpilot/vision/hsv.hpp"

namespace vtol::bench {

constexpr double kDescentRateHz = 30.0;
constexpr double kDescentStartHeightM = 3.0;

// A 0.6 m/s descent with drift from 3 m at 30 Hz, slight roll and yaw, the pad offset and in
// view, eight red distractors, noise, blur and vignetting. Rendered once.
const std::vector<cv::Mat>& descent_frames();
// Frame n of a back-and-forth walk through the descent (the motion never jumps), its time and
// the camera's height then.
const cv::Mat& descent_frame(std::int64_t n);
TimeUs descent_time_us(std::int64_t n);
double descent_height_m(std::int64_t n);

// The source design's detection: the whole frame to HSV, the colour mask, Hough circles on the
// blurred mask at full resolution over every plausible radius; true when a circle is found.
bool baseline_detect(const cv::Mat& bgr, const HsvProfile& profile);
// The source design's flow: the whole frame to grey and dense Farnebäck flow against the last.
void baseline_flow(const cv::Mat& bgr, cv::Mat& prev_grey, cv::Mat& flow);

struct Ratio {
  std::string baseline;  // benchmark names as reported, e.g. "BM_Baseline"
  std::string subject;
};

// Initialises Google Benchmark with the arguments, pins OpenCV to one thread (the target is
// per core), runs the selected benchmarks and prints each ratio whose two runs happened.
int run_benchmarks(int argc, char** argv, const std::vector<Ratio>& ratios);

}  // namespace vtol::bench
