#include "bench_support.hpp"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/camera_options.hpp"

namespace vtol::bench {

namespace {

constexpr int kDescentFrames = 12;
constexpr double kDescentSpeedMS = 0.6;

std::int64_t walk_index(std::int64_t n) {
  const std::int64_t period = 2 * (kDescentFrames - 1);
  const std::int64_t k = n % period;
  return k < kDescentFrames ? k : period - k;
}

// Forwards to the reporter the flags asked for and remembers each run's real time in ms.
class RecordingReporter : public benchmark::BenchmarkReporter {
 public:
  explicit RecordingReporter(std::unique_ptr<benchmark::BenchmarkReporter> inner)
      : inner_(std::move(inner)) {}
  bool ReportContext(const Context& context) override { return inner_->ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const double to_ms = r.time_unit == benchmark::kMillisecond   ? 1.0
                           : r.time_unit == benchmark::kMicrosecond ? 1e-3
                                                                    : 1e-6;
      real_ms_[r.benchmark_name()] = r.GetAdjustedRealTime() * to_ms;
    }
    inner_->ReportRuns(runs);
  }
  void Finalize() override { inner_->Finalize(); }
  const std::map<std::string, double>& real_ms() const { return real_ms_; }

 private:
  std::unique_ptr<benchmark::BenchmarkReporter> inner_;
  std::map<std::string, double> real_ms_;
};

}  // namespace

const std::vector<cv::Mat>& descent_frames() {
  static const std::vector<cv::Mat> frames = [] {
    SceneOptions scene;
    scene.pad_ne_m = Eigen::Vector2d(0.4, -0.3);
    scene.noise_sigma = 3;
    scene.blur_sigma_px = 0.8;
    scene.vignetting = 0.2;
    add_random_distractors(scene, 8, Eigen::Vector2d::Zero(), 5.0, 11);
    std::vector<cv::Mat> out;
    for (int i = 0; i < kDescentFrames; ++i) {
      VehiclePose pose;
      pose.p_ned_m = Eigen::Vector3d(0.05, -0.03, kDescentSpeedMS) * (i / kDescentRateHz) +
                     Eigen::Vector3d(0, 0, -kDescentStartHeightM);
      pose.roll_rad = 0.03;
      pose.yaw_rad = 0.2;
      out.push_back(render_view(scene, LensOptions{}, CameraMountOptions{}, pose));
    }
    return out;
  }();
  return frames;
}

const cv::Mat& descent_frame(std::int64_t n) {
  return descent_frames()[static_cast<std::size_t>(walk_index(n))];
}

TimeUs descent_time_us(std::int64_t n) {
  return s_to_us(static_cast<double>(n) / kDescentRateHz);
}

double descent_height_m(std::int64_t n) {
  return kDescentStartHeightM -
         kDescentSpeedMS * static_cast<double>(walk_index(n)) / kDescentRateHz;
}

bool baseline_detect(const cv::Mat& bgr, const HsvProfile& profile) {
  const double k = LensOptions{}.k_px_per_rad;
  // Every radius from a 0.75 m pad at 10 m to one at 0.5 m.
  const int r_min = static_cast<int>(0.8 * k * std::atan(0.75 / 10.0));
  const int r_max = static_cast<int>(1.15 * k * std::atan(0.75 / 0.5));
  cv::Mat hsv, mask;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);  // whole frame, rim included
  hsv_threshold(hsv, profile, mask);
  cv::GaussianBlur(mask, mask, cv::Size(9, 9), 2.0);
  std::vector<cv::Vec3f> circles;  // full resolution accumulator
  cv::HoughCircles(mask, circles, cv::HOUGH_GRADIENT, 1.0, 20, 100, 30, r_min, r_max);
  return !circles.empty();
}

void baseline_flow(const cv::Mat& bgr, cv::Mat& prev_grey, cv::Mat& flow) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  if (!prev_grey.empty())
    cv::calcOpticalFlowFarneback(prev_grey, grey, flow, 0.5, 3, 15, 3, 5, 1.2, 0);
  prev_grey = grey;
}

int run_benchmarks(int argc, char** argv, const std::vector<Ratio>& ratios) {
  cv::setNumThreads(1);  // the target is per core
  std::string format = "console";
  for (int i = 1; i < argc; ++i) {
    const char* prefix = "--benchmark_format=";
    if (std::strncmp(argv[i], prefix, std::strlen(prefix)) == 0)
      format = argv[i] + std::strlen(prefix);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (format != "json" && format != "console") {  // other formats: the library's own, no ratio
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
  }
  std::unique_ptr<benchmark::BenchmarkReporter> inner;
  if (format == "json") {
    inner = std::make_unique<benchmark::JSONReporter>();
  } else {
    // Colour only on a terminal, so that a redirected run stays plain text.
    const int colour = isatty(STDOUT_FILENO) ? benchmark::ConsoleReporter::OO_Color : 0;
    inner = std::make_unique<benchmark::ConsoleReporter>(
        static_cast<benchmark::ConsoleReporter::OutputOptions>(
            benchmark::ConsoleReporter::OO_Tabular | colour));
  }
  RecordingReporter reporter(std::move(inner));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::ostream& to = format == "console" ? std::cout : std::cerr;
  const auto& ms = reporter.real_ms();
  for (const Ratio& r : ratios) {
    const auto base = ms.find(r.baseline), subject = ms.find(r.subject);
    if (base == ms.end() || subject == ms.end() || !(subject->second > 0)) continue;
    char line[256];
    std::snprintf(line, sizeof line, "ratio: %s %.3f ms / %s %.3f ms = %.1fx\n", r.baseline.c_str(),
                  base->second, r.subject.c_str(), subject->second, base->second / subject->second);
    to << line;
  }
  return 0;
}

}  // namespace vtol::bench
