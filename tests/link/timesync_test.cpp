// Clock offset to the flight controller from TIMESYNC: exact on a symmetric link, robust to slow
// round trips, ignores answers to requests that are not ours, restarts when the FC reboots.
#include "vtolpilot/link/timesync.hpp"

#include <gtest/gtest.h>

#include <random>

namespace vtol {
namespace {

// A flight controller whose clock is ours + offset, answering over a link with the given
// one-way delays.
struct FakeFc {
  TimeUs offset_us;
  std::int64_t answer_tc1_ns(TimeUs fc_receive_local_us) const {
    return (fc_receive_local_us + offset_us) * 1000;
  }
};

TimeUs exchange(TimesyncEstimator& ts, const FakeFc& fc, TimeUs now_us, TimeUs up_us,
                TimeUs down_us) {
  const std::optional<std::int64_t> ts1 = ts.request(now_us);
  EXPECT_TRUE(ts1);
  const TimeUs fc_receive = now_us + up_us;
  ts.on_response(fc.answer_tc1_ns(fc_receive), *ts1, fc_receive + down_us);
  return fc_receive + down_us;
}

TEST(Timesync, SymmetricLinkGivesTheExactOffset) {
  // GIVEN a flight controller 123.456 s ahead over a link with 4 ms each way
  TimesyncEstimator ts{TimesyncOptions{}};
  const FakeFc fc{123'456'000};
  TimeUs now = 5 * kUsPerSecond;
  // WHEN three exchanges happen, one a second
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(ts.offset_us(now)) << "valid after " << i << " samples";
    exchange(ts, fc, now, 4'000, 4'000);
    now += kUsPerSecond;
  }
  // THEN the offset is exact and converts FC stamps to ours
  ASSERT_TRUE(ts.offset_us(now));
  EXPECT_EQ(*ts.offset_us(now), 123'456'000);
  EXPECT_EQ(*ts.to_local_us(200'000'000, now), 200'000'000 - 123'456'000);
  EXPECT_EQ(*ts.last_rtt_us(), 8'000);
}

TEST(Timesync, RequestsComeAtTheirInterval) {
  TimesyncEstimator ts{TimesyncOptions{}};
  EXPECT_TRUE(ts.request(0));
  EXPECT_FALSE(ts.request(999'999));
  EXPECT_TRUE(ts.request(1'000'000));
  EXPECT_EQ(ts.counters().requests, 2u);
}

TEST(Timesync, AsymmetricSlowRoundTripsAreRejected) {
  // GIVEN jittery 3–6 ms one-way delays, and one in five exchanges with a 40 ms queue one way
  TimesyncEstimator ts{TimesyncOptions{}};
  const FakeFc fc{-7'000'000};
  std::mt19937 rng(3);
  std::uniform_int_distribution<TimeUs> jitter(3'000, 6'000);
  TimeUs now = 0;
  for (int i = 0; i < 40; ++i) {
    const TimeUs queue = i % 5 == 4 ? 40'000 : 0;
    exchange(ts, fc, now, jitter(rng) + queue, jitter(rng));
    now += kUsPerSecond;
  }
  // THEN the estimate is within the jitter's half-spread, and the queued ones were rejected
  ASSERT_TRUE(ts.offset_us(now));
  EXPECT_NEAR(static_cast<double>(*ts.offset_us(now)), -7'000'000.0, 1'500.0);
  EXPECT_EQ(ts.counters().rejected, 8u);
}

TEST(Timesync, AnswersToOtherRequestsAreIgnored) {
  TimesyncEstimator ts{TimesyncOptions{}};
  (void)ts.request(0);
  ts.on_response(5'000'000'000, 42, 8'000);  // ts1 we never sent
  EXPECT_EQ(ts.counters().unmatched, 1u);
  EXPECT_FALSE(ts.last_rtt_us());
}

TEST(Timesync, FlightControllerRebootRestartsTheEstimate) {
  // GIVEN a settled estimate
  TimesyncEstimator ts{TimesyncOptions{}};
  TimeUs now = 0;
  for (int i = 0; i < 10; ++i)
    now = exchange(ts, FakeFc{500'000'000}, now + kUsPerSecond, 4'000, 4'000);
  // WHEN the flight controller reboots (its clock starts from 0 again)
  const FakeFc rebooted{-now};
  now = exchange(ts, rebooted, now + kUsPerSecond, 4'000, 4'000);
  // THEN one odd sample does not move the estimate
  EXPECT_EQ(*ts.offset_us(now), 500'000'000);
  // AND a few in a row restart it on the new clock
  for (int i = 0; i < 5; ++i) now = exchange(ts, rebooted, now + kUsPerSecond, 4'000, 4'000);
  ASSERT_TRUE(ts.offset_us(now));
  EXPECT_EQ(*ts.offset_us(now), rebooted.offset_us);
  EXPECT_EQ(ts.counters().resets, 1u);
}

TEST(Timesync, StaleEstimateIsNotValid) {
  TimesyncEstimator ts{TimesyncOptions{}};
  TimeUs now = 0;
  for (int i = 0; i < 3; ++i) now = exchange(ts, FakeFc{1'000}, now + kUsPerSecond, 2'000, 2'000);
  EXPECT_TRUE(ts.offset_us(now + 9 * kUsPerSecond));
  EXPECT_FALSE(ts.offset_us(now + 11 * kUsPerSecond));
}

}  // namespace
}  // namespace vtol
