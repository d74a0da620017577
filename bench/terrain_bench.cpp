// Costs of the terrain map on 50 000 points over 100 m × 100 m: the incremental map's radius
// query and height estimate (3 m, each method), a tick's insertion (100 points) with pruning,
// and a whole tick against the source design's, which rebuilds a static k-d tree
// (nanoflann::KDTreeSingleIndexAdaptor) over every point each tick, then takes the mean.
// Run: build/bench/terrain_bench [--benchmark_format=json]
#include <benchmark/benchmark.h>

// nanoflann 1.4 copies a bounding box it has not filled yet; GCC flags it inside the library.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <nanoflann.hpp>
#pragma GCC diagnostic pop

#include <cmath>
#include <cstdint>
#include <deque>
#include <random>
#include <vector>

#include "bench_support.hpp"
#include "vtolpilot/terrain/terrain_map.hpp"

namespace {

using vtol::TerrainMap;
using vtol::TerrainMapOptions;
using vtol::TerrainPoint;
using vtol::TimeUs;

constexpr int kPoints = 50'000;
constexpr int kBatch = 100;
constexpr TimeUs kTickUs = 33'333;  // 30 Hz
// 50 000 points at 100 a tick: 500 ticks of history.
constexpr TimeUs kMaxAgeUs = (kPoints / kBatch) * kTickUs;
constexpr double kSideM = 100.0;

double ground_z(double n, double e) {
  return 2.0 * std::sin(0.11 * n) * std::cos(0.07 * e) + 0.2 * n * 0.05;
}

// Tick k's batch: 100 points anywhere in the area (the camera's footprint wanders), 3 cm noise.
std::vector<TerrainPoint> batch(std::mt19937& rng, TimeUs t_us) {
  std::uniform_real_distribution<double> pos(0.0, kSideM);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::vector<TerrainPoint> out(kBatch);
  for (TerrainPoint& p : out) {
    const double n = pos(rng), e = pos(rng);
    p.p_ned_m = Eigen::Vector3d(n, e, ground_z(n, e) + noise(rng));
    p.sigma_m = 0.05;
    p.t_us = t_us;
  }
  return out;
}

TerrainMapOptions options(const char* method) {
  TerrainMapOptions o;
  o.method = method;
  o.radius_m = 3.0;
  o.max_age_us = kMaxAgeUs;
  o.max_points = 60'000;
  return o;
}

// A map after 500 ticks: 50 000 points; returns the time of the last tick.
TimeUs fill(TerrainMap& map, std::mt19937& rng) {
  TimeUs t_us = 0;
  for (int k = 0; k < kPoints / kBatch; ++k) {
    t_us += kTickUs;
    map.add(batch(rng, t_us));
  }
  return t_us;
}

// 256 batches made before the timed loop, handed out in turn restamped to the tick's time with
// the timer paused, so that only the map's work is timed.
class TickBatches {
 public:
  explicit TickBatches(std::mt19937& rng) {
    for (int k = 0; k < 256; ++k) batches_.push_back(batch(rng, 0));
  }
  std::vector<TerrainPoint> next(benchmark::State& state, TimeUs t_us) {
    state.PauseTiming();
    std::vector<TerrainPoint> b = batches_[k_++ % batches_.size()];
    for (TerrainPoint& p : b) p.t_us = t_us;
    state.ResumeTiming();
    return b;
  }

 private:
  std::vector<std::vector<TerrainPoint>> batches_;
  std::size_t k_ = 0;
};

std::vector<Eigen::Vector2d> queries(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(5.0, kSideM - 5.0);
  std::vector<Eigen::Vector2d> out(1024);
  for (auto& q : out) q = Eigen::Vector2d(pos(rng), pos(rng));
  return out;
}

void BM_RadiusQuery(benchmark::State& state) {
  std::mt19937 rng(1);
  TerrainMap map(options("plane"));
  fill(map, rng);
  const auto qs = queries(rng);
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const auto idx = map.radius_query(qs[i++ % qs.size()], 3.0);
    found += idx.size();
    benchmark::DoNotOptimize(idx.data());
  }
  state.counters["points"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RadiusQuery)->Unit(benchmark::kMicrosecond);

void BM_Estimate(benchmark::State& state, const char* method) {
  std::mt19937 rng(1);
  TerrainMap map(options(method));
  const TimeUs now_us = fill(map, rng);
  const auto qs = queries(rng);
  std::size_t i = 0;
  for (auto _ : state) {
    const vtol::TerrainHeight h = map.estimate(qs[i++ % qs.size()], now_us);
    benchmark::DoNotOptimize(h.ground_z_ned_m);
  }
}
BENCHMARK_CAPTURE(BM_Estimate, mean, "mean")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Estimate, median, "median")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Estimate, plane, "plane")->Unit(benchmark::kMicrosecond);

// A tick's batch in, the points older than max_age out: the map stays at 50 000.
void BM_AddBatchAndPrune(benchmark::State& state) {
  std::mt19937 rng(1);
  TerrainMap map(options("plane"));
  TimeUs t_us = fill(map, rng);
  TickBatches batches(rng);
  for (auto _ : state) {
    t_us += kTickUs;
    map.add(batches.next(state, t_us));
    map.prune(t_us);
  }
  state.counters["size"] = static_cast<double>(map.size());
}
BENCHMARK(BM_AddBatchAndPrune)->Unit(benchmark::kMicrosecond);

// A whole tick of the incremental map: the batch in, pruning, the estimate under the vehicle.
void BM_IncrementalTick(benchmark::State& state, const char* method) {
  std::mt19937 rng(1);
  TerrainMap map(options(method));
  TimeUs t_us = fill(map, rng);
  TickBatches batches(rng);
  const auto qs = queries(rng);
  std::size_t k = 0;
  for (auto _ : state) {
    t_us += kTickUs;
    map.add(batches.next(state, t_us));
    map.prune(t_us);
    const vtol::TerrainHeight h = map.estimate(qs[k++ % qs.size()], t_us);
    benchmark::DoNotOptimize(h.ground_z_ned_m);
  }
}
BENCHMARK_CAPTURE(BM_IncrementalTick, mean, "mean")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_IncrementalTick, plane, "plane")->Unit(benchmark::kMicrosecond);

// The source design's tick: the points in a window (the batch in, the oldest batch out), a
// static k-d tree rebuilt over all of them, the radius search and the mean of z.
struct FlatCloud {
  std::deque<TerrainPoint> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return points[i].p_ned_m[static_cast<Eigen::Index>(dim)];
  }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }
};
using StaticTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, FlatCloud, double, std::uint32_t>, FlatCloud, 2,
    std::uint32_t>;

void BM_BaselineRebuildTick(benchmark::State& state) {
  std::mt19937 rng(1);
  FlatCloud cloud;
  TimeUs t_us = 0;
  for (int k = 0; k < kPoints / kBatch; ++k) {
    t_us += kTickUs;
    for (const TerrainPoint& p : batch(rng, t_us)) cloud.points.push_back(p);
  }
  TickBatches batches(rng);
  const auto qs = queries(rng);
  std::vector<std::pair<std::uint32_t, double>> matches;
  std::size_t k = 0;
  for (auto _ : state) {
    t_us += kTickUs;
    for (const TerrainPoint& p : batches.next(state, t_us)) cloud.points.push_back(p);
    while (!cloud.points.empty() && cloud.points.front().t_us < t_us - kMaxAgeUs)
      cloud.points.pop_front();
    StaticTree tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    const Eigen::Vector2d& q = qs[k++ % qs.size()];
    const double query[2] = {q.x(), q.y()};
    tree.radiusSearch(query, 3.0 * 3.0, matches, nanoflann::SearchParams(32, 0.0F, false));
    double sum = 0;
    for (const auto& m : matches) sum += cloud.points[m.first].p_ned_m.z();
    benchmark::DoNotOptimize(sum / static_cast<double>(std::max<std::size_t>(1, matches.size())));
  }
  state.counters["size"] = static_cast<double>(cloud.points.size());
}
BENCHMARK(BM_BaselineRebuildTick)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return vtol::bench::run_benchmarks(argc, argv,
                                     {{"BM_BaselineRebuildTick", "BM_IncrementalTick/mean"},
                                      {"BM_BaselineRebuildTick", "BM_IncrementalTick/plane"}});
}
