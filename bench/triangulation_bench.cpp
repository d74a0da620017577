// Ground points from tracks (vision/track_triangulation.hpp): TrackTriangulator::add_frame with
// 300 tracks a frame, on synthetic flow — random ground points projected through the fisheye
// model from a forward flight at 2 m/s and 3 m at 30 Hz with roll/pitch wobble, 0.3 px noise,
// a point that leaves the tracker's 60° cone replaced by a new one (a new track) — so that the
// figure is the steady state: every track observed, the due ones triangulated and checked.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "bench_support.hpp"
#include "vtolpilot/vision/track_triangulation.hpp"

namespace {

using namespace vtol;

struct Frame {
  FlowResult flow;
  Eigen::Matrix3d R_ned_body;
  Eigen::Vector3d p_ned_m;
};

std::vector<Frame> make_frames(int tracks, int frames) {
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  std::mt19937 gen(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double min_cos = std::cos(60.0 * M_PI / 180.0);
  struct Point {
    Eigen::Vector3d p_ned_m;
    std::uint64_t id;
    Eigen::Vector2d last_px;
    bool fresh;
  };
  std::vector<Point> points(static_cast<std::size_t>(tracks));
  std::uint64_t next_id = 1;
  std::vector<Frame> out;
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    Frame frame;
    frame.R_ned_body = CameraModel::rotation_ned_body(0.05 * std::sin(4.4 * t),
                                                      -0.07 + 0.035 * std::sin(3.1 * t), 0.2);
    frame.p_ned_m = Eigen::Vector3d(2.0 * t, 0.0, -3.0);
    frame.flow.t_us = s_to_us(t);
    frame.flow.has_flow = f > 0;
    const Eigen::Matrix3d R_camera_ned = (frame.R_ned_body * camera.R_body_camera()).transpose();
    for (Point& p : points) {
      for (int attempt = 0;; ++attempt) {
        const Eigen::Vector3d ray = R_camera_ned * (p.p_ned_m - frame.p_ned_m);
        const std::optional<Eigen::Vector2d> px = camera.ray_to_pixel(ray);
        if (p.id != 0 && px && ray.normalized().z() >= min_cos) {
          const Eigen::Vector2d seen = *px + Eigen::Vector2d(noise(gen), noise(gen));
          if (!p.fresh) {
            FlowVector v;
            v.p0_px = p.last_px;
            v.p1_px = seen;
            v.id = p.id;
            frame.flow.vectors.push_back(v);
          }
          p.fresh = false;
          p.last_px = seen;
          break;
        }
        // A new ground point somewhere in the view (ahead, below or behind).
        const double r = 5.0 * std::sqrt(unit(gen)), a = 2 * M_PI * unit(gen);
        p = Point{frame.p_ned_m + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 3.0), next_id++,
                  Eigen::Vector2d::Zero(), true};
        if (attempt > 100) break;
      }
    }
    frame.flow.tracked = static_cast<int>(frame.flow.vectors.size());
    out.push_back(std::move(frame));
  }
  return out;
}

void BM_TrackTriangulatorAddFrame(benchmark::State& state) {
  const int tracks = static_cast<int>(state.range(0));
  const std::vector<Frame> frames = make_frames(tracks, 600);
  TrackTriangulator triangulator(TriangulationOptions{},
                                 CameraModel(LensOptions{}, CameraMountOptions{}, 640, 480));
  std::size_t n = 0;
  std::int64_t emitted = 0, vectors = 0;
  for (auto _ : state) {
    if (n == frames.size()) {  // start again (frame 0 has no flow: forgets every track)
      n = 0;
    }
    const Frame& f = frames[n++];
    const std::vector<TriangulatedPoint> points =
        triangulator.add_frame(f.flow, f.flow.t_us, f.R_ned_body, f.p_ned_m);
    emitted += static_cast<std::int64_t>(points.size());
    vectors += f.flow.tracked;
    benchmark::DoNotOptimize(points.data());
  }
  state.counters["vectors"] =
      benchmark::Counter(static_cast<double>(vectors), benchmark::Counter::kAvgIterations);
  state.counters["points_out"] =
      benchmark::Counter(static_cast<double>(emitted), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_TrackTriangulatorAddFrame)->ArgName("tracks")->Arg(300)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return vtol::bench::run_benchmarks(argc, argv, {});
}
