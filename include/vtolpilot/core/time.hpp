// Time in vtolpilot is an integer count of microseconds. Monotonic time drives the loop; wall
// (Unix epoch) time appears only in .tlog timestamps, converted once at the edge.
#pragma once

#include <cstdint>

namespace vtol {

using TimeUs = std::int64_t;  // microseconds on the monotonic clock (or simulated time)

constexpr TimeUs kUsPerSecond = 1'000'000;
constexpr double us_to_s(TimeUs t_us) {
  return static_cast<double>(t_us) * 1e-6;
}
constexpr TimeUs s_to_us(double t_s) {
  return static_cast<TimeUs>(t_s * 1e6 + (t_s >= 0 ? 0.5 : -0.5));
}

// The clock is injected everywhere it is needed; nothing else reads the system time.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimeUs now_us() const = 0;
};

// CLOCK_MONOTONIC, the clock V4L2 and the kernel's I/O timestamps use.
class MonotonicClock final : public Clock {
 public:
  TimeUs now_us() const override;
};

// Time that moves only when told: replay, simulation and tests.
class SimClock final : public Clock {
 public:
  explicit SimClock(TimeUs start_us = 0) : now_us_(start_us) {}
  TimeUs now_us() const override { return now_us_; }
  void set_us(TimeUs t_us) { now_us_ = t_us; }
  void advance_us(TimeUs dt_us) { now_us_ += dt_us; }

 private:
  TimeUs now_us_;
};

// Microseconds since the Unix epoch from the real-time clock (for tlog timestamps only).
TimeUs wall_clock_epoch_us();

}  // namespace vtol
