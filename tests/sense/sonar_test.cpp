// Counts → ranges: one count is one centimetre, the valid window is enforced per leg.
#include <gtest/gtest.h>

#include <cstdio>

#include "sonar_sim.hpp"
#include "vtolpilot/sense/sonar.hpp"

namespace vtol {
namespace {

TEST(SonarRanges, CountsAreCentimetres) {
  // GIVEN the four default legs and a sample with one channel of each kind
  SonarOptions options;
  AdcSample s;
  s.counts = {150, 15, 720, 0, 0, 0, 0, 0};
  s.valid_mask = 0x07;  // channel 3 not read
  // WHEN converted
  const auto r = sonar_ranges(options, s);
  // THEN in range, below, above, and missing
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].status, SonarStatus::kOk);
  EXPECT_DOUBLE_EQ(r[0].range_m, 1.5);
  EXPECT_EQ(r[1].status, SonarStatus::kBelowRange);
  EXPECT_EQ(r[2].status, SonarStatus::kAboveRange);
  EXPECT_EQ(r[3].status, SonarStatus::kNoReading);
  EXPECT_FALSE(r[3].valid());
}

TEST(SonarRanges, FollowsTheLegsChannels) {
  SonarOptions options;
  options.legs = {{"only", 6, 0, 0, 0}};
  AdcSample s;
  s.counts[6] = 321;
  s.valid_mask = 1U << 6;
  const auto r = sonar_ranges(options, s);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].range_m, 3.21);
}

}  // namespace
}  // namespace vtol

// ---- SonarFilter: the per-sensor rules over successive samples ---------------------------------

namespace vtol {
namespace {

using test::sample_of;
constexpr TimeUs kPeriodUs = 50'000;  // the ADC at 20 Hz

std::vector<SonarStatus> statuses(const std::vector<SonarRange>& r) {
  std::vector<SonarStatus> s;
  for (const SonarRange& x : r) s.push_back(x.status);
  return s;
}

TEST(SonarFilter, PassesTheRangeWindowAndMissingChannelsThrough) {
  // GIVEN a filter on the four default legs
  SonarFilter filter{SonarOptions{}};
  // WHEN one sample has a leg in range, one below, one above and one not read
  const auto& r = filter.update(sample_of(0, {150, 15, 720, -1}));
  // THEN the window statuses are kept and only the first leg is valid
  EXPECT_EQ(statuses(r),
            (std::vector<SonarStatus>{SonarStatus::kOk, SonarStatus::kBelowRange,
                                      SonarStatus::kAboveRange, SonarStatus::kNoReading}));
  EXPECT_DOUBLE_EQ(r[0].range_m, 1.5);
}

TEST(SonarFilter, IdenticalCountsWhileOthersVaryAreStuckAfterStuckTime) {
  // GIVEN legs 1..3 descending 1 cm per sample and leg 0 frozen at 300 counts
  SonarFilter filter{SonarOptions{}};
  TimeUs frozen_ok_until = -1, stuck_from = -1;
  for (int i = 0; i <= 30; ++i) {
    const TimeUs t = i * kPeriodUs;
    const auto& r = filter.update(sample_of(t, {300, 300 - i, 301 - i, 299 - i}));
    EXPECT_TRUE(r[1].valid() && r[2].valid() && r[3].valid());
    if (r[0].status == SonarStatus::kOk) frozen_ok_until = t;
    if (r[0].status == SonarStatus::kStuck && stuck_from < 0) stuck_from = t;
  }
  // THEN leg 0 is ok until its counts have been identical for 1 s, stuck from then on
  EXPECT_EQ(frozen_ok_until, 950'000);
  EXPECT_EQ(stuck_from, 1'000'000);
  // WHEN its counts change again THEN it is ok at once
  const auto& r = filter.update(sample_of(31 * kPeriodUs, {290, 269, 270, 268}));
  EXPECT_EQ(r[0].status, SonarStatus::kOk);
}

TEST(SonarFilter, OthersWithinTheVariationDoNotMakeALegStuck) {
  // GIVEN all legs hovering: leg 0 frozen, the others jittering by 2 cm (below 3 cm)
  SonarFilter filter{SonarOptions{}};
  for (int i = 0; i <= 100; ++i) {
    const int jitter = i % 3;  // 0, 1, 2
    const auto& r = filter.update(sample_of(i * kPeriodUs, {300, 300 + jitter, 300, 301}));
    // THEN leg 0 stays ok for 5 s
    ASSERT_EQ(r[0].status, SonarStatus::kOk) << "at sample " << i;
  }
}

TEST(SonarFilter, IdenticalCountsEverywhereAreStuckOnlyAfterStuckTimeout) {
  // GIVEN every leg frozen (vehicle parked), the default stuck_timeout of 10 s
  SonarFilter filter{SonarOptions{}};
  SonarStatus at_9950ms{}, at_10s{};
  for (int i = 0; i <= 200; ++i) {
    const auto& r = filter.update(sample_of(i * kPeriodUs, {30, 31, 30, 32}));
    if (i == 199) at_9950ms = r[0].status;
    if (i == 200) at_10s = r[0].status;
  }
  // THEN ok just before 10 s, stuck at 10 s
  EXPECT_EQ(at_9950ms, SonarStatus::kOk);
  EXPECT_EQ(at_10s, SonarStatus::kStuck);

  // GIVEN stuck_timeout 0 (the absolute rule off) WHEN frozen for a minute THEN never stuck
  SonarOptions off;
  off.filter.stuck_timeout_us = 0;
  SonarFilter never(off);
  for (int i = 0; i <= 1200; ++i) {
    ASSERT_EQ(never.update(sample_of(i * kPeriodUs, {30, 31, 30, 32}))[0].status, SonarStatus::kOk);
  }
}

// Leg 0 fed one reading per ADC period, the other legs steady at 2 m.
struct LegZero {
  SonarFilter filter{SonarOptions{}};
  TimeUs t_us = 0;
  SonarStatus feed(int counts) {
    t_us += kPeriodUs;
    return filter.update(sample_of(t_us, {counts, 200, 200, 200}))[0].status;
  }
};

TEST(SonarFilter, AnImpossibleJumpIsASpikeUntilConfirmed) {
  // GIVEN a leg steady at 2.00 m (3 m/s max, 0.15 m margin: 0.30 m possible in 50 ms)
  LegZero leg;
  for (int i = 0; i < 5; ++i) ASSERT_EQ(leg.feed(200 + (i % 2)), SonarStatus::kOk);
  // WHEN a single reading jumps to 3.50 m and the next is back THEN the jump is a spike and the
  // return is ok
  EXPECT_EQ(leg.feed(350), SonarStatus::kSpike);
  EXPECT_EQ(leg.feed(201), SonarStatus::kOk);
  // WHEN a jump to 1.20 m persists THEN spike for two readings, accepted on the third
  // (spike_confirm 3), then ok
  EXPECT_EQ(leg.feed(120), SonarStatus::kSpike);
  EXPECT_EQ(leg.feed(121), SonarStatus::kSpike);
  EXPECT_EQ(leg.feed(120), SonarStatus::kOk);
  EXPECT_EQ(leg.feed(119), SonarStatus::kOk);
  // WHEN the jump is within what is possible (0.29 m in 50 ms) THEN ok
  EXPECT_EQ(leg.feed(148), SonarStatus::kOk);
}

TEST(SonarFilter, AnEchoFarAwayFromAReadingBelowTheMinimumIsASpike) {
  // GIVEN a leg reading its minimum (standing on the ground: the ground is closer than 20 cm)
  LegZero leg;
  for (int i = 0; i < 5; ++i) ASSERT_EQ(leg.feed(20), SonarStatus::kBelowRange);
  // WHEN one echo reads 5 m THEN it is a spike, not the ground
  EXPECT_EQ(leg.feed(500), SonarStatus::kSpike);
  EXPECT_EQ(leg.feed(20), SonarStatus::kBelowRange);
  // AND a climb that the rate allows is a range at once
  EXPECT_EQ(leg.feed(40), SonarStatus::kOk);
}

TEST(SonarFilter, DisagreeingCandidatesDoNotConfirmEachOther) {
  // GIVEN a leg at 2 m
  LegZero leg;
  ASSERT_EQ(leg.feed(200), SonarStatus::kOk);
  // WHEN it returns scattered garbage (echoes off different things) THEN every reading is a
  // spike: no two consecutive ones agree
  for (int c : {500, 80, 650, 30, 420, 600}) EXPECT_EQ(leg.feed(c), SonarStatus::kSpike) << c;
}

TEST(SonarFilter, TheJumpAllowedGrowsWithTheTimeSinceTheLastAcceptedRange) {
  // GIVEN a leg at 2 m, then out of range (no echo) for 1 s
  SonarFilter filter{SonarOptions{}};
  ASSERT_EQ(filter.update(sample_of(0, {200, 200, 200, 200}))[0].status, SonarStatus::kOk);
  for (int i = 1; i <= 20; ++i) {
    ASSERT_EQ(filter.update(sample_of(i * kPeriodUs, {800, 200, 200, 200}))[0].status,
              SonarStatus::kAboveRange);
  }
  // WHEN it reads 5 m (3 m in 1.05 s, 3.3 m possible) THEN ok
  EXPECT_EQ(filter.update(sample_of(21 * kPeriodUs, {500, 200, 200, 200}))[0].status,
            SonarStatus::kOk);
}

TEST(SonarFilter, StaleAfterTheTimeout) {
  // GIVEN one sample at t = 1 s
  SonarFilter filter{SonarOptions{}};
  EXPECT_EQ(filter.at(5'000'000)[0].status, SonarStatus::kNoReading);  // nothing yet
  filter.update(sample_of(1'000'000, {200, 200, 200, 200}));
  // WHEN queried 300 ms later THEN still ok; 1 µs more THEN stale, range kept
  EXPECT_EQ(filter.at(1'300'000)[0].status, SonarStatus::kOk);
  const auto later = filter.at(1'300'001);
  EXPECT_EQ(later[0].status, SonarStatus::kStale);
  EXPECT_DOUBLE_EQ(later[0].range_m, 2.0);
}

TEST(SonarFilter, ARepeatedSampleChangesNothing) {
  // GIVEN a leg frozen for 0.95 s while the others vary
  SonarFilter filter{SonarOptions{}};
  for (int i = 0; i <= 19; ++i) filter.update(sample_of(i * kPeriodUs, {300, 300 - i, 300, 300}));
  // WHEN the same sample (same time) comes again, as the csv ADC repeats rows
  const auto& again = filter.update(sample_of(19 * kPeriodUs, {999, 0, 0, 0}));
  // THEN the result is the previous one
  EXPECT_EQ(again[0].status, SonarStatus::kOk);
  EXPECT_DOUBLE_EQ(again[0].range_m, 3.0);
  EXPECT_DOUBLE_EQ(again[1].range_m, 2.81);
}

TEST(SonarFilter, GlitchRejectionOnANoisyDescent) {
  // GIVEN a descent from 6 m to 0.5 m at 1.5 m/s, ADC at 20 Hz, 1 cm noise, and on leg 0 single
  // glitches (a random 0.2..7 m reading, 10 % of samples)
  test::Rng rng(7);
  SonarFilter filter{SonarOptions{}};
  int glitches = 0, caught = 0, false_rejections = 0, good = 0;
  bool previous_glitch = false;
  TimeUs t = 0;
  for (double h = 6.0; h > 0.5; h -= 1.5 * 0.05, t += kPeriodUs) {
    std::vector<int> counts;
    for (int leg = 0; leg < 4; ++leg) {
      counts.push_back(static_cast<int>(std::lround(100 * h + rng.normal())));
    }
    // (not in the first readings: the first reading of a leg is accepted as it is)
    const bool glitch = t >= 5 * kPeriodUs && !previous_glitch && rng.uniform() < 0.1;
    previous_glitch = glitch;
    if (glitch) {
      // 0.5 m or more from the truth: beyond the 0.30 m possible in 50 ms
      do {
        counts[0] = static_cast<int>(rng.uniform(20, 700));
      } while (std::abs(counts[0] - 100 * h) < 50);
    }
    const auto& r = filter.update(sample_of(t, counts));
    if (glitch) {
      ++glitches;
      caught += r[0].status == SonarStatus::kSpike;
    } else {
      ++good;
      false_rejections += !r[0].valid();
    }
  }
  std::printf(
      "[ figures  ] spike rule on a 1.5 m/s descent: %d/%d glitches rejected, "
      "%d/%d good readings rejected\n",
      caught, glitches, false_rejections, good);
  // THEN every glitch is rejected and no good reading is
  EXPECT_GT(glitches, 3);
  EXPECT_EQ(caught, glitches);
  EXPECT_EQ(false_rejections, 0);
}

}  // namespace
}  // namespace vtol
