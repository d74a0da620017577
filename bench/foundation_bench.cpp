// Costs of the foundation's hot paths on this machine: MAVLink parsing and encoding, the
// configuration loader, and the scene renderer that feeds the replay and simulator frames.
// Run: build/bench/foundation_bench [--benchmark_format=json]
#include <benchmark/benchmark.h>

#include <random>

#include "vtolpilot/config/xml.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace {

// A second of a PX4-like stream: 50 ATTITUDE and 1 HEARTBEAT frames.
std::vector<std::uint8_t> one_second_of_telemetry() {
  vtol::mavlink::Encoder fc(1, 1);
  std::vector<std::uint8_t> bytes;
  for (int i = 0; i < 50; ++i) {
    vtol::mavlink::Attitude att;
    att.time_boot_ms = static_cast<std::uint32_t>(i * 20);
    att.roll_rad = 0.01f * static_cast<float>(i);
    const auto f = fc.encode(vtol::mavlink::kMsgIdAttitude, vtol::mavlink::pack(att));
    bytes.insert(bytes.end(), f.begin(), f.end());
  }
  const auto hb =
      fc.encode(vtol::mavlink::kMsgIdHeartbeat, vtol::mavlink::pack(vtol::mavlink::Heartbeat{}));
  bytes.insert(bytes.end(), hb.begin(), hb.end());
  return bytes;
}

void BM_ParseTelemetrySecond(benchmark::State& state) {
  const auto bytes = one_second_of_telemetry();
  std::vector<vtol::mavlink::Frame> frames;
  for (auto _ : state) {
    vtol::mavlink::Parser parser;
    frames.clear();
    parser.push(bytes.data(), bytes.size(), frames);
    benchmark::DoNotOptimize(frames.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["frames"] = static_cast<double>(frames.size());
}
BENCHMARK(BM_ParseTelemetrySecond);

void BM_ParseWithGarbage(benchmark::State& state) {
  // The same stream with one random byte in twenty replaced: the resynchronising path.
  auto bytes = one_second_of_telemetry();
  std::mt19937 rng(7);
  for (std::size_t i = 0; i < bytes.size(); i += 20) bytes[i] = static_cast<std::uint8_t>(rng());
  std::vector<vtol::mavlink::Frame> frames;
  for (auto _ : state) {
    vtol::mavlink::Parser parser;
    frames.clear();
    parser.push(bytes.data(), bytes.size(), frames);
    benchmark::DoNotOptimize(frames.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK(BM_ParseWithGarbage);

void BM_EncodeStatustext(benchmark::State& state) {
  vtol::mavlink::Encoder encoder(1, 191);
  vtol::mavlink::Statustext text;
  text.text = "vtolpilot degraded: camera timeout";
  for (auto _ : state) {
    auto frame = encoder.encode(vtol::mavlink::kMsgIdStatustext, vtol::mavlink::pack(text));
    benchmark::DoNotOptimize(frame.data());
  }
}
BENCHMARK(BM_EncodeStatustext);

void BM_LoadAndPrintConfig(benchmark::State& state) {
  vtol::SimConfig defaults;
  const std::string xml = vtol::print_config(defaults);
  for (auto _ : state) {
    vtol::SimConfig c;
    vtol::Status s =
        vtol::config::load_xml_text(xml, "bench.xml", "/", vtol::kConfigRoot,
                                    [&c](vtol::config::Schema& schema) { describe(schema, c); });
    benchmark::DoNotOptimize(s.has_value());
  }
}
BENCHMARK(BM_LoadAndPrintConfig);

void BM_RenderView640x480(benchmark::State& state) {
  vtol::VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0.3, -0.2, -3.0);
  pose.roll_rad = 0.05;
  for (auto _ : state) {
    cv::Mat img = vtol::render_view(vtol::SceneOptions{}, vtol::LensOptions{},
                                    vtol::CameraMountOptions{}, pose);
    benchmark::DoNotOptimize(img.data);
  }
}
BENCHMARK(BM_RenderView640x480)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
