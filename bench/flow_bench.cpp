// The optical-flow stage on 640×480 frames of a rendered descent: the tracker per frame, its
// parts, and, as the source design's baseline, dense Farnebäck flow over the full frame. The
// ratio baseline / tracker is printed after the run (stderr with --benchmark_format=json, so
// that stdout stays valid JSON).
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/vision/optical_flow.hpp"

namespace {

using namespace vtol;

constexpr int kFrames = 12;
constexpr double kRateHz = 30.0;

// A 0.6 m/s descent from 3 m with drift, rendered once.
const std::vector<cv::Mat>& descent_frames() {
  static const std::vector<cv::Mat> frames = [] {
    std::vector<cv::Mat> out;
    const SceneOptions scene;
    const LensOptions lens;
    const CameraMountOptions mount;
    for (int i = 0; i < kFrames; ++i) {
      VehiclePose pose;
      pose.p_ned_m = Eigen::Vector3d(0.05, -0.03, 0.6) * (i / kRateHz) + Eigen::Vector3d(0, 0, -3);
      pose.roll_rad = 0.03;
      pose.yaw_rad = 0.2;
      out.push_back(render_view(scene, lens, mount, pose));
    }
    return out;
  }();
  return frames;
}

// Frame n of a back-and-forth walk through the sequence, so the motion never jumps.
const cv::Mat& frame_at(std::int64_t n, const std::vector<cv::Mat>& frames) {
  const std::int64_t period = 2 * (kFrames - 1);
  const std::int64_t k = n % period;
  return frames[static_cast<std::size_t>(k < kFrames ? k : period - k)];
}

void BM_FlowTracker(benchmark::State& state) {
  const auto& frames = descent_frames();
  std::vector<cv::Mat> grey(frames.size());
  const bool bgr = state.range(0) != 0;
  for (std::size_t i = 0; i < frames.size(); ++i)
    cv::cvtColor(frames[i], grey[i], cv::COLOR_BGR2GRAY);
  const auto& input = bgr ? frames : grey;
  FlowTracker tracker(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  std::int64_t n = 0;
  (void)tracker.track(frame_at(n++, input), 0, BodyRates{});
  std::int64_t tracked = 0, lsq_valid = 0;
  for (auto _ : state) {
    const FlowResult r = tracker.track(frame_at(n, input), s_to_us(n / kRateHz), BodyRates{});
    tracked += r.tracked;
    lsq_valid += r.foe_lsq.valid;
    ++n;
    benchmark::DoNotOptimize(r.foe_lsq.u_px);
  }
  state.counters["points"] =
      benchmark::Counter(static_cast<double>(tracked), benchmark::Counter::kAvgIterations);
  state.counters["lsq_valid"] =
      benchmark::Counter(static_cast<double>(lsq_valid), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_FlowTracker)->ArgName("bgr")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// Parts of the tracker, to see where the time goes.
void BM_PyramidAndLucasKanadeForwardBackward(benchmark::State& state) {
  const auto& frames = descent_frames();
  cv::Mat a, b;
  cv::cvtColor(frames[0], a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(frames[1], b, cv::COLOR_BGR2GRAY);
  FlowTracker seeder(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  (void)seeder.track(a, 0, std::nullopt);
  const std::vector<cv::Point2f> points = seeder.points();
  const cv::Size window(15, 15);
  std::vector<cv::Mat> pa;
  cv::buildOpticalFlowPyramid(a, pa, window, 3, true);
  for (auto _ : state) {
    std::vector<cv::Mat> pb;
    cv::buildOpticalFlowPyramid(b, pb, window, 3, true);
    std::vector<cv::Point2f> next, back = points;
    std::vector<uchar> st, st2;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(pa, pb, points, next, st, err, window, 3);
    cv::calcOpticalFlowPyrLK(
        pb, pa, next, back, st2, err, window, 3,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.03),
        cv::OPTFLOW_USE_INITIAL_FLOW);
    benchmark::DoNotOptimize(back.data());
  }
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_PyramidAndLucasKanadeForwardBackward)->Unit(benchmark::kMillisecond);

// As the tracker calls it: over the bounding box of the 60° cone (424×424 of the 640×480 frame).
void BM_ShiTomasiConeBox(benchmark::State& state) {
  cv::Mat grey;
  cv::cvtColor(descent_frames()[0], grey, cv::COLOR_BGR2GRAY);
  const cv::Mat box = grey(cv::Rect(108, 28, 424, 424));
  for (auto _ : state) {
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(box, corners, 100, 0.01, 10, cv::noArray(), 5);
    benchmark::DoNotOptimize(corners.data());
  }
}
BENCHMARK(BM_ShiTomasiConeBox)->Unit(benchmark::kMillisecond);

void BM_FoeBothAndDivergence(benchmark::State& state) {
  const auto& frames = descent_frames();
  FlowTracker tracker(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  (void)tracker.track(frames[0], 0, BodyRates{});
  const FlowResult r = tracker.track(frames[1], 33'333, BodyRates{});
  const FoeOptions options;
  const LensOptions lens;
  for (auto _ : state) {
    const FoeEstimate d = foe_design(r.vectors, lens, cv::Size(640, 480), options);
    const FoeEstimate l = foe_least_squares(r.vectors, lens, options);
    const DivergenceEstimate div = estimate_divergence(r.vectors, l.xy, r.dt_s, lens, options);
    benchmark::DoNotOptimize(d.u_px + l.u_px + div.tau_s);
  }
  state.counters["vectors"] = static_cast<double>(r.vectors.size());
}
BENCHMARK(BM_FoeBothAndDivergence)->Unit(benchmark::kMillisecond);

// The source design's way: convert the full colour frame and compute dense flow everywhere.
void BM_BaselineDenseFarneback(benchmark::State& state) {
  const auto& frames = descent_frames();
  cv::Mat prev;
  cv::cvtColor(frames[0], prev, cv::COLOR_BGR2GRAY);
  std::int64_t n = 1;
  for (auto _ : state) {
    cv::Mat grey, flow;
    cv::cvtColor(frame_at(n++, frames), grey, cv::COLOR_BGR2GRAY);
    cv::calcOpticalFlowFarneback(prev, grey, flow, 0.5, 3, 15, 3, 5, 1.2, 0);
    prev = grey;
    benchmark::DoNotOptimize(flow.data);
  }
}
BENCHMARK(BM_BaselineDenseFarneback)->Unit(benchmark::kMillisecond);

// Forwards everything to the reporter the flags asked for, remembering each run's time.
class RecordingReporter : public benchmark::BenchmarkReporter {
 public:
  explicit RecordingReporter(std::unique_ptr<benchmark::BenchmarkReporter> inner)
      : inner_(std::move(inner)) {}
  bool ReportContext(const Context& context) override { return inner_->ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        real_ms_[r.benchmark_name()] =
            r.GetAdjustedRealTime() * (r.time_unit == benchmark::kMillisecond ? 1.0 : 1e-6);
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

int main(int argc, char** argv) {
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
  const auto& ms = reporter.real_ms();
  const auto tracker = ms.find("BM_FlowTracker/bgr:1");
  const auto dense = ms.find("BM_BaselineDenseFarneback");
  if (tracker != ms.end() && dense != ms.end() && tracker->second > 0) {
    std::ostream& to = format == "console" ? std::cout : std::cerr;
    char line[200];
    std::snprintf(line, sizeof line,
                  "ratio: dense Farneback baseline %.2f ms / sparse tracker %.2f ms per frame = "
                  "%.1fx\n",
                  dense->second, tracker->second, dense->second / tracker->second);
    to << line;
  }
  return 0;
}
