// ClockSync: the FC's clock from the minimum delay of its stamped messages (offset and skew),
// bounded by TIMESYNC when it answers; against clocks that drift ±1 % and jump (reboot), with
// arrival jitter, and never restarting for drift.
#include "vtolpilot/link/clock_sync.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vtol {
namespace {

// A flight controller clock: fc = offset + (1 + skew)·t on our t.
struct FakeFcClock {
  TimeUs offset_us = 0;
  double skew = 0.0;
  TimeUs fc_us(TimeUs t_us) const {
    return offset_us + static_cast<TimeUs>(std::llround(static_cast<double>(t_us) * (1.0 + skew)));
  }
};

// Messages every period_us from t0 to t1, each sent at its stamp and read base + U(0, jitter)
// later (in order), and TIMESYNC exchanges once a second when `timesync`.
void stream(ClockSync& sync, const FakeFcClock& fc, TimeUs t0_us, TimeUs t1_us, TimeUs period_us,
            TimeUs base_us, TimeUs jitter_us, bool timesync, std::mt19937_64& rng) {
  std::uniform_int_distribution<TimeUs> jitter(0, jitter_us);
  TimeUs last_rx = 0;
  for (TimeUs t = t0_us; t < t1_us; t += period_us) {
    // time_boot_ms: the FC's stamp in whole milliseconds.
    const TimeUs stamp = fc.fc_us(t) / 1000 * 1000;
    last_rx = std::max(last_rx, t + base_us + jitter(rng));
    sync.on_message(stamp, last_rx);
    if (timesync) {
      if (auto ts1 = sync.request(t)) {
        const TimeUs at_fc = t + base_us + jitter(rng);
        const TimeUs back = at_fc + base_us + jitter(rng);
        sync.on_timesync(fc.fc_us(at_fc) * 1000, *ts1, back);
      }
    }
  }
}

// The estimate at now: from `source`, and the FC's clock read through it within tolerance_us.
ClockEstimate expect_reads_fc(const ClockSync& sync, const FakeFcClock& fc, TimeUs now_us,
                              OffsetSource source, double tolerance_us) {
  const std::optional<ClockEstimate> e = sync.estimate(now_us);
  EXPECT_TRUE(e);
  if (!e) return ClockEstimate{};
  EXPECT_EQ(e->source, source);
  EXPECT_NEAR(static_cast<double>(now_us + e->offset_us), static_cast<double>(fc.fc_us(now_us)),
              tolerance_us);
  return *e;
}

TEST(ClockSync, NothingIsKnownBeforeTheFirstStamp) {
  ClockSync sync{ClockSyncOptions{}};
  EXPECT_FALSE(sync.estimate(0));
  EXPECT_FALSE(sync.to_fc_us(0));
  EXPECT_FALSE(sync.to_local_us(0));
}

TEST(ClockSync, MinimumDelayFindsOffsetAndSkewThroughJitter) {
  // GIVEN FCs whose clocks run 1 % fast and 1 % slow (and exact), streaming at 25 Hz with a
  // 1 ms shortest delay and 0–20 ms jitter, no TIMESYNC
  for (double skew : {-0.01, 0.0, 0.01}) {
    ClockSync sync{ClockSyncOptions{}};
    const FakeFcClock fc{-123 * kUsPerSecond, skew};
    std::mt19937_64 rng(7);
    stream(sync, fc, 200 * kUsPerSecond, 230 * kUsPerSecond, 40'000, 1'000, 20'000, false, rng);
    // WHEN the FC clock is read at our time now
    const TimeUs now = 230 * kUsPerSecond;
    // THEN offset within 2 ms (the stamps are whole ms), skew within 100 ppm, from min-delay
    SCOPED_TRACE(skew);
    const ClockEstimate e = expect_reads_fc(sync, fc, now, OffsetSource::kMinDelay, 2'000);
    EXPECT_NEAR(e.skew, skew, 1e-4);
    // AND the two directions invert each other
    EXPECT_NEAR(static_cast<double>(*sync.to_local_us(*sync.to_fc_us(now))),
                static_cast<double>(now), 1.0);
    EXPECT_EQ(sync.counters().resets, 0u);
  }
}

TEST(ClockSync, TimesyncBoundsTheOffsetFromBothSides) {
  // GIVEN a slow shortest delay (8 ms each way) that minimum delay alone cannot see
  ClockSync sync{ClockSyncOptions{}};
  const FakeFcClock fc{5 * kUsPerSecond, -0.008};  // PX4 SITL's lockstep clock, 0.8 % slow
  std::mt19937_64 rng(3);
  stream(sync, fc, 10 * kUsPerSecond, 40 * kUsPerSecond, 20'000, 8'000, 5'000, true, rng);
  const TimeUs now = 40 * kUsPerSecond;
  // THEN the estimate comes from TIMESYNC, within 2 ms, and its uncertainty says ~8 ms
  const ClockEstimate e = expect_reads_fc(sync, fc, now, OffsetSource::kTimesync, 2'000);
  EXPECT_NEAR(static_cast<double>(e.uncertainty_us), 8'000, 1'500);
  // AND 30 s of 0.8 % drift never restarted it (issue 18: 8 resets in 90 s)
  EXPECT_EQ(sync.counters().resets, 0u);
  EXPECT_GT(sync.counters().answers, 25u);
}

TEST(ClockSync, AnswersOnAnotherClockAreNotUsed) {
  // GIVEN an FC whose TIMESYNC answers are 1000 s off its message stamps
  ClockSync sync{ClockSyncOptions{}};
  TimeUs t = 10 * kUsPerSecond;
  for (int i = 0; i < 100; ++i, t += 20'000) {
    sync.on_message(t - 3 * kUsPerSecond, t + 1'000);
    if (auto ts1 = sync.request(t))
      sync.on_timesync((t + 1'000 - 3 * kUsPerSecond - 1000 * kUsPerSecond) * 1000, *ts1,
                       t + 2'000);
  }
  // THEN the messages' offset stands, from min-delay, and no reset happened
  const std::optional<ClockEstimate> e = sync.estimate(t);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->source, OffsetSource::kMinDelay);
  EXPECT_NEAR(static_cast<double>(e->offset_us), -3.0 * kUsPerSecond, 1'000);
  EXPECT_EQ(sync.counters().resets, 0u);
}

TEST(ClockSync, ARebootIsANewClockAndOneOddStampIsNot) {
  // GIVEN 10 s of a steady FC clock
  ClockSync sync{ClockSyncOptions{}};
  FakeFcClock fc{-50 * kUsPerSecond, 0.005};
  std::mt19937_64 rng(11);
  stream(sync, fc, 60 * kUsPerSecond, 70 * kUsPerSecond, 20'000, 1'000, 3'000, false, rng);
  // WHEN one stamp is garbage
  sync.on_message(1'000, 70 * kUsPerSecond);
  // THEN it is ignored
  EXPECT_EQ(sync.epoch(), 0u);
  EXPECT_EQ(sync.counters().outliers, 1u);
  // WHEN the FC reboots (its clock starts again at 0) and streams on
  fc = FakeFcClock{-70'350'000 + 500'000, 0.005};  // 0.5 s at 70 s
  stream(sync, fc, 70'020'000, 75 * kUsPerSecond, 20'000, 1'000, 3'000, false, rng);
  // THEN after reset_after stamps the new clock is taken, and it is right
  EXPECT_EQ(sync.epoch(), 1u);
  expect_reads_fc(sync, fc, 75 * kUsPerSecond, OffsetSource::kMinDelay, 3'000);
}

TEST(ClockSync, ForeignAndLateAnswersAreCounted) {
  ClockSyncOptions options;
  options.max_rtt_us = 50'000;
  ClockSync sync{options};
  const std::optional<std::int64_t> ts1 = sync.request(1'000'000);
  ASSERT_TRUE(ts1);
  EXPECT_FALSE(sync.request(1'500'000));              // not due yet
  sync.on_timesync(7'000'000'000, 12345, 1'010'000);  // not ours
  EXPECT_EQ(sync.counters().unmatched, 1u);
  sync.on_timesync(7'000'000'000, *ts1, 1'100'000);  // ours, 100 ms round trip
  EXPECT_EQ(sync.counters().slow_exchanges, 1u);
  // The slow answer's lower bound still counts: offset ≥ tc1 − t_rx.
  ASSERT_TRUE(sync.estimate(1'100'000));
  EXPECT_EQ(sync.estimate(1'100'000)->source, OffsetSource::kMinDelay);
}

}  // namespace
}  // namespace vtol
