// The soak: one hour of the loop on replayed time, time-accelerated — 10 Hz frames (the sample
// flight's 640×480 frames, decoded once and cycled: pad detection and flow at work), the ADC,
// a hovering PX4 sending attitude and position on every read, and a land request every 5
// minutes that the pilot ends two minutes later by a mode switch (engage, search, stand down:
// the flight logic's buffers too). After a 10-minute
// warm-up the process's resident memory may grow by at most 1 MB, its open files not at all.
// It prints RSS, open files and CPU per tick (README, Tests → Soak). Release only (tools/test.sh:
// under the sanitizers their own shadow memory is what grows).
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "loop/loop_rig.hpp"
#include "vtolpilot/core/resources.hpp"

namespace vtol {
namespace {

using test::kFramePeriodUs;
using test::kStartUs;

// Frames cycled from a decoded set, `count` in all, at the rig's 10 Hz.
class CyclingCamera final : public Camera {
 public:
  CyclingCamera(std::vector<cv::Mat> images, std::int64_t count)
      : Camera("camera", HealthOptions{}), images_(std::move(images)), count_(count) {}
  Expected<Frame> grab() override {
    if (next_ >= count_) return make_error(ErrorCode::kEndOfStream, "no more frames");
    Frame f;
    f.image = images_[static_cast<std::size_t>(next_) % images_.size()];
    f.t_capture_us = kStartUs + next_ * kFramePeriodUs;
    f.sequence = static_cast<std::uint64_t>(next_++);
    mutable_health().on_success(f.t_capture_us);
    return f;
  }

 protected:
  Status do_open() override { return ok_status(); }

 private:
  std::vector<cv::Mat> images_;
  std::int64_t count_;
  std::int64_t next_ = 0;
};

mavlink::CommandLong land_request() {
  mavlink::CommandLong c;
  c.command = mavlink::kMavCmdNavLand;
  c.target_system = 1;
  c.target_component = 191;
  return c;
}

TEST(LoopSoak, AnHourOfTicksKeepsMemoryAndOpenFilesFlat) {
  // GIVEN the loop over the sample flight's frames, a hovering PX4 and a land request every 5 min
  constexpr std::int64_t kTicks = 3600 * 10;  // one hour at 10 Hz
  constexpr std::int64_t kWarmUpTicks = 600 * 10;
  std::vector<cv::Mat> images;
  const std::string frames = test::data_dir() + "/flights/sample/frames/";
  for (int i = 0; i < 41; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.jpg", i);
    images.push_back(cv::imread(frames + name, cv::IMREAD_COLOR));
    ASSERT_FALSE(images.back().empty()) << name;
  }
  test::Rig rig(0);
  rig.config.camera.width_px = images[0].cols;
  rig.config.camera.height_px = images[0].rows;
  CyclingCamera camera(images, kTicks);
  rig.serial.keep_written = false;
  rig.serial.telemetry = true;
  rig.serial.armed = true;
  rig.serial.custom_mode =
      mavlink::custom_mode_of(mavlink::Autopilot::kPx4, mavlink::FlightMode::kHold);
  rig.serial.follow_mode_requests = true;
  for (TimeUs t = kStartUs + 60 * kUsPerSecond; t < kStartUs + kTicks * kFramePeriodUs;
       t += 300 * kUsPerSecond)
    rig.serial.inject_from_gcs(t, land_request());
  NeverStop never;
  std::size_t log_lines = 0;
  int engaged = 0;
  std::string trace;      // RSS every 5 simulated minutes
  NoneStatusLight light;  // the rig's memory light keeps every transition: the fake would grow
  Loop loop(rig.config, LoopDevices{camera, rig.adc, rig.serial, light},
            LoopTime{rig.clock, &rig.clock, rig.profiler, {}},
            LoopServices{rig.notifier, never, nullptr, [&](const std::string& l) {
                           if (l.find("landing engaged") != std::string::npos) ++engaged;
                           if (++log_lines <= 12) std::printf("  %s\n", l.c_str());
                         }});
  loop.start();
  // WHEN it runs an hour of ticks, sampled every simulated minute
  double rss_warm_mb = 0, rss_max_mb = 0, cpu_warm_s = 0;
  int fds_warm = 0, fds_max = 0;
  std::int64_t ticks = 0;
  const std::uint32_t position_mode =
      mavlink::custom_mode_of(mavlink::Autopilot::kPx4, mavlink::FlightMode::kPosition);
  while (loop.tick()) {
    ++ticks;
    // Two minutes into each landing (the scripted vehicle never moves: it would search for
    // ever) the pilot takes over, so the next request engages again.
    if ((ticks - 600) % 3000 == 1200) {
      rig.serial.pilot_mode = position_mode;
      rig.serial.pilot_switch_us = rig.clock.now_us();
    }
    if (ticks == kWarmUpTicks) {
      const ProcessResources r = process_resources();
      rss_warm_mb = rss_max_mb = r.rss_mb;
      fds_warm = fds_max = r.open_files;
      cpu_warm_s = r.cpu_s;
    } else if (ticks > kWarmUpTicks && ticks % 600 == 0) {
      const ProcessResources r = process_resources();
      rss_max_mb = std::max(rss_max_mb, r.rss_mb);
      fds_max = std::max(fds_max, r.open_files);
      if (ticks % 3000 == 0) {
        char sample[32];
        std::snprintf(sample, sizeof sample, " %.2f", r.rss_mb);
        trace += sample;
      }
    }
  }
  const ProcessResources end = process_resources();
  const double rss_end_mb = end.rss_mb;
  rss_max_mb = std::max(rss_max_mb, rss_end_mb);
  const double cpu_ms_per_tick = (end.cpu_s - cpu_warm_s) * 1e3 / double(ticks - kWarmUpTicks);
  std::printf(
      "soak: %lld ticks (%.0f min at 10 Hz), RSS after warm-up %.2f MB, max %.2f MB, end %.2f "
      "MB (growth %+.3f MB); open files %d -> max %d; CPU %.3f ms per tick; %zu log lines\n"
      "soak: RSS every 5 min after warm-up (MB):%s\n",
      static_cast<long long>(ticks), double(ticks) / 600.0, rss_warm_mb, rss_max_mb, rss_end_mb,
      rss_max_mb - rss_warm_mb, fds_warm, fds_max, cpu_ms_per_tick, log_lines, trace.c_str());
  // THEN every tick ran, the memory stayed within 1 MB of the warm-up and no file was left open
  EXPECT_EQ(ticks, kTicks);
  EXPECT_LE(rss_max_mb - rss_warm_mb, 1.0);
  EXPECT_EQ(fds_max, fds_warm);
  // AND the requests were flown (twelve of them, each engaging), not ignored
  EXPECT_GE(loop.summary().link.frames_from_fc, static_cast<std::uint64_t>(kTicks));
  EXPECT_EQ(engaged, 12);
}

}  // namespace
}  // namespace vtol
