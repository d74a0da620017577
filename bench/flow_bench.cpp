// The optical-flow stage on the benchmark descent's 640×480 frames: the tracker per frame, its
// parts (pyramid + forward–backward Lucas–Kanade, Shi–Tomasi, the FOEs), and the source design's
// dense Farnebäck baseline (bench_support.hpp), with the baseline / tracker ratio.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "bench_support.hpp"
#include "vtolpilot/vision/optical_flow.hpp"

namespace {

using namespace vtol;
using namespace vtol::bench;

void BM_FlowTracker(benchmark::State& state) {
  const bool bgr = state.range(0) != 0;
  std::vector<cv::Mat> grey(descent_frames().size());
  for (std::size_t i = 0; i < grey.size(); ++i)
    cv::cvtColor(descent_frames()[i], grey[i], cv::COLOR_BGR2GRAY);
  auto input = [&](std::int64_t n) -> const cv::Mat& {
    const cv::Mat& f = descent_frame(n);
    return bgr ? f : grey[static_cast<std::size_t>(&f - descent_frames().data())];
  };
  FlowTracker tracker(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  std::int64_t n = 0;
  (void)tracker.track(input(n), descent_time_us(n), BodyRates{});
  std::int64_t tracked = 0, lsq_valid = 0;
  for (auto _ : state) {
    ++n;
    const FlowResult r = tracker.track(input(n), descent_time_us(n), BodyRates{});
    tracked += r.tracked;
    lsq_valid += r.foe_lsq.valid;
    benchmark::DoNotOptimize(r.foe_lsq.u_px);
  }
  state.counters["points"] =
      benchmark::Counter(static_cast<double>(tracked), benchmark::Counter::kAvgIterations);
  state.counters["lsq_valid"] =
      benchmark::Counter(static_cast<double>(lsq_valid), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_FlowTracker)->ArgName("bgr")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// Pyramids (buffers reused, as the tracker does) and forward–backward LK of its points.
void BM_PyramidAndLucasKanadeForwardBackward(benchmark::State& state) {
  cv::Mat a, b;
  cv::cvtColor(descent_frame(0), a, cv::COLOR_BGR2GRAY);
  cv::cvtColor(descent_frame(1), b, cv::COLOR_BGR2GRAY);
  const FlowOptions options;
  FlowTracker seeder(options, LensOptions{}, CameraMountOptions{});
  (void)seeder.track(a, 0, std::nullopt);
  const std::vector<cv::Point2f> points = seeder.points();
  const cv::Size window(options.window_px, options.window_px);
  std::vector<cv::Mat> pa, pb;
  cv::buildOpticalFlowPyramid(a, pa, window, options.pyramid_levels, true);
  std::vector<cv::Point2f> next, back;
  std::vector<uchar> st, st2;
  std::vector<float> err;
  for (auto _ : state) {
    cv::buildOpticalFlowPyramid(b, pb, window, options.pyramid_levels, true);
    back = points;
    cv::calcOpticalFlowPyrLK(pa, pb, points, next, st, err, window, options.pyramid_levels);
    cv::calcOpticalFlowPyrLK(
        pb, pa, next, back, st2, err, window, options.pyramid_levels,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.03),
        cv::OPTFLOW_USE_INITIAL_FLOW);
    benchmark::DoNotOptimize(back.data());
  }
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_PyramidAndLucasKanadeForwardBackward)->Unit(benchmark::kMillisecond);

// As the tracker calls it when re-seeding: over the bounding box of the 60° cone (424×424).
void BM_ShiTomasiConeBox(benchmark::State& state) {
  cv::Mat grey;
  cv::cvtColor(descent_frame(0), grey, cv::COLOR_BGR2GRAY);
  const cv::Mat box = grey(cv::Rect(108, 28, 424, 424));
  for (auto _ : state) {
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(box, corners, 100, 0.01, 10, cv::noArray(), 5);
    benchmark::DoNotOptimize(corners.data());
  }
}
BENCHMARK(BM_ShiTomasiConeBox)->Unit(benchmark::kMillisecond);

void BM_FoeBothAndDivergence(benchmark::State& state) {
  FlowTracker tracker(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  (void)tracker.track(descent_frame(0), descent_time_us(0), BodyRates{});
  const FlowResult r = tracker.track(descent_frame(1), descent_time_us(1), BodyRates{});
  const FoeOptions options;
  const CameraModel& camera = tracker.camera();
  for (auto _ : state) {
    const FoeEstimate d = foe_design(r.vectors, camera, options);
    const FoeEstimate l = foe_least_squares(r.vectors, camera, options);
    const DivergenceEstimate div = estimate_divergence(r.vectors, l.xy, r.dt_s, camera, options);
    benchmark::DoNotOptimize(d.u_px + l.u_px + div.tau_s);
  }
  state.counters["vectors"] = static_cast<double>(r.vectors.size());
}
BENCHMARK(BM_FoeBothAndDivergence)->Unit(benchmark::kMillisecond);

void BM_BaselineDenseFarneback(benchmark::State& state) {
  cv::Mat prev, flow;
  std::int64_t n = 0;
  baseline_flow(descent_frame(n++), prev, flow);
  for (auto _ : state) {
    baseline_flow(descent_frame(n++), prev, flow);
    benchmark::DoNotOptimize(flow.data);
  }
}
BENCHMARK(BM_BaselineDenseFarneback)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return run_benchmarks(argc, argv, {{"BM_BaselineDenseFarneback", "BM_FlowTracker/bgr:1"}});
}
