// The simulator's camera over uneven ground: one 640×480 frame through the SceneRenderer as the
// simulator runs it (baked 2 cm ground, noise bank), over flat ground (the plane's one division
// per pixel), over the default hills and over a 1 m step (every pixel's ray marched against the
// height field), from 5 m above the pad with a little tilt. Prints flat/uneven cost ratios.
// Run: build/bench/sim_render_bench [--benchmark_format=json]
#include <benchmark/benchmark.h>

#include <memory>

#include "bench_support.hpp"
#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/sim/terrain.hpp"

namespace {

void render(benchmark::State& state, const std::string& kind) {
  vtol::SceneOptions scene;
  scene.noise_sigma = 2.0;
  vtol::SimTerrainOptions terrain;
  terrain.kind = kind;
  scene.terrain =
      std::make_shared<const vtol::Terrain>(terrain, scene.pad_ne_m, scene.pad_radius_m, 1);
  const vtol::SceneRenderer renderer(scene, vtol::LensOptions{}, vtol::CameraMountOptions{}, 0.02);
  vtol::VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(1.5, -0.8, -5.0 - scene.terrain->pad_height_m());
  pose.roll_rad = 0.05;
  pose.pitch_rad = -0.08;
  cv::Mat image;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    renderer.render_into(pose, true, seed++, image);
    benchmark::DoNotOptimize(image.data);
  }
}

void BM_RenderFlat(benchmark::State& state) {
  render(state, "flat");
}
void BM_RenderHills(benchmark::State& state) {
  render(state, "hills");
}
void BM_RenderStep(benchmark::State& state) {
  render(state, "step");
}
BENCHMARK(BM_RenderFlat)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderHills)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderStep)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return vtol::bench::run_benchmarks(
      argc, argv, {{"BM_RenderFlat", "BM_RenderHills"}, {"BM_RenderFlat", "BM_RenderStep"}});
}
