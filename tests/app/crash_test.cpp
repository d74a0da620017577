// Logs that survive a crash: `run --record` killed with SIGKILL at random moments of its flight
// leaves a flight directory whose every file reads back — flight.xml and config.xml whole,
// frames.csv naming only whole images, decisions.jsonl complete lines up to at most
// flush_interval (plus a tick or two) before the kill, a tlog that dumps, and the whole directory
// replays. The moments are pet counts on a fake notify socket (the loop pets every 10 ms
// here, at most every other tick: kills up to about 5 s into a 9 s flight), drawn from a fixed
// seed: no sleeps.
#include <gtest/gtest.h>

#include <time.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "app/daemon_process.hpp"
#include "vtolpilot/hal/camera_backends.hpp"
#include "vtolpilot/record/flight_dir.hpp"

namespace vtol {
namespace {

constexpr TimeUs kFlushIntervalUs = 200'000;

TimeUs monotonic_now_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeUs>(ts.tv_sec) * kUsPerSecond + ts.tv_nsec / 1000;
}

// 1000 frames cycling the sample flight's images (about 9 s of `run` here: it reads them as fast as
// it can).
std::string write_long_frames(const test::TempDir& dir) {
  std::filesystem::create_directories(dir.file("frames"));
  test::write_file(dir.file("frames/frames.csv"), test::cycled_frames_csv(1000));
  return dir.file("frames");
}

// The t_us of every complete decision line; every complete line must be one JSON object.
std::vector<TimeUs> decision_times_us(const std::string& text, std::string& problem) {
  std::vector<TimeUs> times;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = text.substr(start, end - start);
    if (line.empty() || line.front() != '{' || line.back() != '}') {
      problem = "a complete line that is not one object: " + line.substr(0, 80);
      return times;
    }
    const std::size_t at = line.find("\"t_us\":");
    if (at == std::string::npos) {
      problem = "a line without t_us";
      return times;
    }
    times.push_back(std::stoll(line.substr(at + 7)));
  }
  return times;
}

TEST(CrashSafety, AKill9AtAnyMomentLeavesAFlightThatReadsBackAndReplays) {
  test::TempDir dir;
  const std::string frames = write_long_frames(dir);
  test::write_file(dir.file("run.xml"),
                   test::sample_config(frames, "<loop flush_interval=\"200ms\"/>"));
  std::mt19937 rng(20261225);
  std::uniform_int_distribution<int> pets_before_kill(2, 300);
  for (int run = 0; run < 6; ++run) {
    // GIVEN a recording daemon, WHEN it is killed with SIGKILL after N pets (N random)
    const int n = pets_before_kill(rng);
    const std::string flight = dir.file("flight-" + std::to_string(run));
    test::TempDir run_dir;
    test::NotifySocket notify(run_dir.file("notify"));
    ASSERT_TRUE(notify.bound());
    test::DaemonProcess daemon(run_dir,
                               {"run", "--config", dir.file("run.xml"), "--record", flight},
                               {"NOTIFY_SOCKET=" + run_dir.file("notify"), "WATCHDOG_USEC=40000"});
    ASSERT_TRUE(daemon.spawned());
    int pets = 0;
    for (int waited = 0; pets < n && waited < 20'000; waited += 50) {
      if (notify.next(50).find("WATCHDOG=1") != std::string::npos) ++pets;
    }
    ASSERT_EQ(pets, n) << daemon.err();
    const TimeUs t_kill_us = monotonic_now_us();
    daemon.signal(SIGKILL);
    daemon.wait();
    SCOPED_TRACE("run " + std::to_string(run) + ", killed after " + std::to_string(n) + " pets");

    // THEN its metadata and configuration read back whole
    ASSERT_TRUE(read_flight_meta(flight));
    EXPECT_NE(test::read_file(flight + "/config.xml").find("</vtolpilot>"), std::string::npos);
    // AND frames.csv names only images that are there and decode
    Expected<std::vector<FrameRecord>> rows =
        parse_frames_csv(test::read_file(flight + "/frames/frames.csv"), "frames.csv");
    ASSERT_TRUE(rows) << rows.error().message;
    for (const FrameRecord& r : *rows)
      EXPECT_FALSE(cv::imread(flight + "/frames/" + r.file).empty()) << r.file;
    // AND the decisions are complete lines up to at most flush_interval and a tick (the longest
    // seen: a sanitizer build ticks slower) before the kill; a cut last line is the only damage
    std::string problem;
    const std::vector<TimeUs> times =
        decision_times_us(test::read_file(flight + "/decisions.jsonl"), problem);
    EXPECT_TRUE(problem.empty()) << problem;
    ASSERT_FALSE(times.empty());
    TimeUs longest_tick_us = 0;
    for (std::size_t i = 1; i < times.size(); ++i)
      longest_tick_us = std::max(longest_tick_us, times[i] - times[i - 1]);
    EXPECT_GE(times.back(), t_kill_us - kFlushIntervalUs - 2 * longest_tick_us)
        << "lost " << (t_kill_us - times.back()) / 1000 << " ms";
    // AND the tlog dumps (its cut last record tolerated) and the whole directory replays
    const test::CommandResult dump =
        test::run_command(test::binary_command() + " mavlink dump '" + flight + "/flight.tlog'");
    EXPECT_EQ(dump.exit_code, 0) << dump.output.substr(0, 2000);
    const test::CommandResult replay =
        test::run_command(test::binary_command() + " replay --config '" + flight +
                          "/config.xml' --flight '" + flight + "'");
    EXPECT_EQ(replay.exit_code, 0) << replay.output.substr(0, 4000);
  }
}

}  // namespace
}  // namespace vtol
