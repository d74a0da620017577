// Per-stage durations of the loop and deadline overruns, measured on a real clock even when
// the loop itself runs on replayed time.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vtolpilot/core/time.hpp"

namespace vtol {

enum class Stage { kGrab, kAdc, kLinkRx, kVision, kDecide, kLinkTx, kRecord, kWork, kCount };
const char* to_string(Stage stage);

// Durations bucketed on a log scale (1 µs … 100 s, 20 buckets a decade) for percentiles
// without keeping every sample.
class DurationStats {
 public:
  void add(TimeUs duration_us);
  std::uint64_t count() const { return count_; }
  double mean_us() const {
    return count_ ? static_cast<double>(sum_us_) / static_cast<double>(count_) : 0.0;
  }
  TimeUs max_us() const { return max_us_; }
  // Upper edge of the bucket holding the q-quantile (q in [0, 1]).
  double quantile_us(double q) const;

 private:
  static constexpr int kBuckets = 8 * 20 + 1;
  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  TimeUs sum_us_ = 0;
  TimeUs max_us_ = 0;
};

// The loop's latency budget, per frame looked at: exposure → processed (the loop's time at the
// tick minus the exposure, plus the vision step on the real clock), how old the FC's newest
// local position was at the exposure (0: a newer one was there to interpolate), and what the
// FC's clock offset was known from, with its uncertainty.
struct LatencyBudget {
  DurationStats exposure_to_processed;
  DurationStats fc_sample_age;
  std::array<std::uint64_t, 3> offset_source{};  // assumed, min-delay, timesync (OffsetSource)
  DurationStats offset_uncertainty;
};

struct TimingReport {
  std::array<DurationStats, static_cast<std::size_t>(Stage::kCount)> stages;
  TimeUs budget_us = 0;  // one period of the loop
  std::uint64_t overruns =
      0;  // ticks whose work (everything but waiting for the frame) exceeded it

  // From one tick's frame to the next (the real clock): the loop's rate and its jitter.
  DurationStats period;
  LatencyBudget latency;
  DurationStats& at(Stage s) { return stages[static_cast<std::size_t>(s)]; }
  const DurationStats& at(Stage s) const { return stages[static_cast<std::size_t>(s)]; }
  std::string table() const;  // human-readable, printed at exit
  std::string json() const;
};

}  // namespace vtol
