// Pad detection on the benchmark descent's 640×480 frames: the detector from a cold start (full
// ROI search, with and without a known height), tracked (window search), its mask stage, and the
// source design's baseline (bench_support.hpp), with the baseline / detector ratios.
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace {

using namespace vtol;
using namespace vtol::bench;

PadDetector make_detector() {
  return PadDetector::create(DetectorOptions{}, LensOptions{}, CameraMountOptions{}).value();
}

void BM_DetectFullSearch(benchmark::State& state) {
  PadDetector d = make_detector();
  const cv::Mat& frame = descent_frame(0);
  const std::optional<double> h =
      state.range(0) ? std::optional<double>(descent_height_m(0)) : std::nullopt;
  for (auto _ : state) {
    d.reset_tracking();
    benchmark::DoNotOptimize(d.detect(frame, 0, h));
  }
  if (!d.detect(frame, 0, h).found) state.SkipWithError("pad not found");
}
BENCHMARK(BM_DetectFullSearch)
    ->ArgName("height_known")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);

void BM_DetectTracked(benchmark::State& state) {
  PadDetector d = make_detector();
  std::int64_t n = 0;
  (void)d.detect(descent_frame(n), descent_time_us(n), descent_height_m(n));
  bool tracked = true;
  for (auto _ : state) {
    ++n;
    const PadDetection r = d.detect(descent_frame(n), descent_time_us(n), descent_height_m(n));
    tracked = tracked && r.tracked;
    benchmark::DoNotOptimize(r);
  }
  if (!tracked) state.SkipWithError("tracking lost");
}
BENCHMARK(BM_DetectTracked)->Unit(benchmark::kMillisecond);

// The colour ∧ ROI mask of the whole frame with morphology: the cold search's first stage.
void BM_StageMask(benchmark::State& state) {
  PadDetector d = make_detector();
  for (auto _ : state) benchmark::DoNotOptimize(d.mask(descent_frame(0)));
}
BENCHMARK(BM_StageMask)->Unit(benchmark::kMillisecond);

void BM_BaselineDetect(benchmark::State& state) {
  const HsvProfile profile = default_hsv_profiles().front();
  std::int64_t found = 0, n = 0;
  for (auto _ : state) found += baseline_detect(descent_frame(n++), profile);
  state.counters["found"] =
      benchmark::Counter(static_cast<double>(found), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_BaselineDetect)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return run_benchmarks(argc, argv,
                        {{"BM_BaselineDetect", "BM_DetectFullSearch/height_known:1"},
                         {"BM_BaselineDetect", "BM_DetectFullSearch/height_known:0"},
                         {"BM_BaselineDetect", "BM_DetectTracked"}});
}
