// The whole vision pipeline per 640×480 frame, as the loop runs it: pad detection (tracked, the
// sonar height known) and optical flow with both FOEs, divergence and time-to-contact, on the
// benchmark descent; against the source design's way of doing both (full-frame HSV mask +
// full-resolution Hough, dense Farnebäck). The target is ≤ 3 ms per frame on one core.
#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "vtolpilot/vision/optical_flow.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace {

using namespace vtol;
using namespace vtol::bench;

void BM_Pipeline(benchmark::State& state) {
  PadDetector detector =
      PadDetector::create(DetectorOptions{}, LensOptions{}, CameraMountOptions{}).value();
  FlowTracker flow(FlowOptions{}, LensOptions{}, CameraMountOptions{});
  std::int64_t n = 0, found = 0, foe_valid = 0, tau_valid = 0;
  (void)detector.detect(descent_frame(n), descent_time_us(n), descent_height_m(n));
  (void)flow.track(descent_frame(n), descent_time_us(n), BodyRates{});
  for (auto _ : state) {
    ++n;
    const cv::Mat& frame = descent_frame(n);
    const PadDetection pad = detector.detect(frame, descent_time_us(n), descent_height_m(n));
    const FlowResult f = flow.track(frame, descent_time_us(n), BodyRates{});
    found += pad.found;
    foe_valid += f.foe_lsq.valid;
    tau_valid += f.divergence.valid;
    benchmark::DoNotOptimize(pad.u_px + f.divergence.tau_s);
  }
  auto per_frame = [](std::int64_t count) {
    return benchmark::Counter(static_cast<double>(count), benchmark::Counter::kAvgIterations);
  };
  state.counters["found"] = per_frame(found);
  state.counters["foe_valid"] = per_frame(foe_valid);
  state.counters["tau_valid"] = per_frame(tau_valid);
}
BENCHMARK(BM_Pipeline)->Unit(benchmark::kMillisecond);

void BM_PipelineBaseline(benchmark::State& state) {
  const HsvProfile profile = default_hsv_profiles().front();
  cv::Mat prev, flow;
  std::int64_t n = 0, found = 0;
  baseline_flow(descent_frame(n), prev, flow);
  for (auto _ : state) {
    ++n;
    found += baseline_detect(descent_frame(n), profile);
    baseline_flow(descent_frame(n), prev, flow);
    benchmark::DoNotOptimize(flow.data);
  }
  state.counters["found"] =
      benchmark::Counter(static_cast<double>(found), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PipelineBaseline)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return run_benchmarks(argc, argv, {{"BM_PipelineBaseline", "BM_Pipeline"}});
}
