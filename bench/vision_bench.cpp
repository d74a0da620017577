// Pad detection on 640×480 generated frames: the detector from a cold start (full ROI search),
// tracked (window search), and a baseline built the way the source design first did it
// (full-frame colour conversion, full-resolution Hough on the grey image, no ROI, no tracking).
// The baseline / detector ratio goes to stderr at the end, so --benchmark_format=json stays
// valid JSON on stdout.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace {

using namespace vtol;

struct Fixture {
  cv::Mat frame;
  double height_m = 3.0;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    SceneOptions scene;
    scene.pad_ne_m = Eigen::Vector2d(0.4, -0.3);
    scene.noise_sigma = 3;
    scene.blur_sigma_px = 0.8;
    scene.vignetting = 0.2;
    add_random_distractors(scene, 8, Eigen::Vector2d::Zero(), 5.0, 11);
    VehiclePose pose;
    pose.p_ned_m = Eigen::Vector3d(0, 0, -x.height_m);
    pose.roll_rad = 0.05;
    pose.pitch_rad = -0.08;
    x.frame = render_view(scene, LensOptions{}, CameraMountOptions{}, pose);
    return x;
  }();
  return f;
}

PadDetector make_detector() {
  return PadDetector::create(DetectorOptions{}, LensOptions{}, CameraMountOptions{}).value();
}

void BM_DetectFullSearch(benchmark::State& state) {
  PadDetector d = make_detector();
  const Fixture& f = fixture();
  const std::optional<double> h = state.range(0) ? std::optional<double>(f.height_m) : std::nullopt;
  for (auto _ : state) {
    d.reset_tracking();
    benchmark::DoNotOptimize(d.detect(f.frame, 0, h));
  }
  if (!d.detect(f.frame, 0, h).found) state.SkipWithError("pad not found");
}
BENCHMARK(BM_DetectFullSearch)
    ->ArgName("height_known")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);

void BM_DetectTracked(benchmark::State& state) {
  PadDetector d = make_detector();
  const Fixture& f = fixture();
  TimeUs t_us = 0;
  (void)d.detect(f.frame, t_us, f.height_m);
  bool tracked = true;
  for (auto _ : state) {
    t_us += 33'000;
    const PadDetection r = d.detect(f.frame, t_us, f.height_m);
    tracked = tracked && r.tracked;
    benchmark::DoNotOptimize(r);
  }
  if (!tracked) state.SkipWithError("tracking lost");
}
BENCHMARK(BM_DetectTracked)->Unit(benchmark::kMillisecond);

// Stages of the cold-start search, for where the time goes.
void BM_StageMask(benchmark::State& state) {
  PadDetector d = make_detector();
  for (auto _ : state) benchmark::DoNotOptimize(d.mask(fixture().frame));
}
BENCHMARK(BM_StageMask)->Unit(benchmark::kMillisecond);

void BM_Baseline(benchmark::State& state) {
  const Fixture& f = fixture();
  const HsvProfile profile = default_hsv_profiles().front();
  const double k = LensOptions{}.k_px_per_rad;
  const int r_min = static_cast<int>(0.8 * k * std::atan(0.75 / 10.0) * 0.5);
  const int r_max = static_cast<int>(1.15 * k * std::atan(0.75 / 0.5));
  int found = 0;
  for (auto _ : state) {
    cv::Mat hsv, mask, grey;
    cv::cvtColor(f.frame, hsv, cv::COLOR_BGR2HSV);  // whole frame, rim included
    hsv_threshold(hsv, profile, mask);
    cv::cvtColor(f.frame, grey, cv::COLOR_BGR2GRAY);
    cv::GaussianBlur(grey, grey, cv::Size(9, 9), 2.0);
    std::vector<cv::Vec3f> circles;  // full resolution, every plausible radius
    cv::HoughCircles(grey, circles, cv::HOUGH_GRADIENT, 1.0, 20, 100, 40, r_min, r_max);
    for (const cv::Vec3f& c : circles) {  // first circle whose centre is red
      const cv::Point p(cvRound(c[0]), cvRound(c[1]));
      if (p.inside(cv::Rect(0, 0, mask.cols, mask.rows)) && mask.at<uchar>(p) != 0) {
        ++found;
        break;
      }
    }
    benchmark::DoNotOptimize(circles);
  }
  state.counters["found_fraction"] =
      static_cast<double>(found) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Baseline)->Unit(benchmark::kMillisecond);

// Records each run's time, then reports as the chosen format would.
template <class Base>
class Capturing : public Base {
 public:
  void ReportRuns(const std::vector<benchmark::BenchmarkReporter::Run>& runs) override {
    for (const auto& r : runs) times_ms[r.benchmark_name()] = r.GetAdjustedRealTime();
    Base::ReportRuns(runs);
  }
  std::map<std::string, double> times_ms;
};

template <class Reporter>
int run(Reporter& reporter) {
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  const auto& t = reporter.times_ms;
  auto ratio = [&t](const char* name) {
    const auto base = t.find("BM_Baseline"), it = t.find(name);
    if (base == t.end() || it == t.end() || it->second <= 0) return;
    std::fprintf(stderr, "baseline / %s = %.1f× (%.3f ms vs %.3f ms)\n", name,
                 base->second / it->second, base->second, it->second);
  };
  ratio("BM_DetectFullSearch/height_known:1");
  ratio("BM_DetectFullSearch/height_known:0");
  ratio("BM_DetectTracked");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the target
  bool json = false;
  for (int i = 1; i < argc; ++i)
    json = json || std::strcmp(argv[i], "--benchmark_format=json") == 0;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (json) {
    Capturing<benchmark::JSONReporter> reporter;
    return run(reporter);
  }
  Capturing<benchmark::ConsoleReporter> reporter;
  return run(reporter);
}
