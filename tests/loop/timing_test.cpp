// Stage timing: counts, means, maxima and log-bucket quantiles, and the overrun report.
#include <gtest/gtest.h>

#include "vtolpilot/loop/timing.hpp"

namespace vtol {
namespace {

TEST(DurationStats, CountsMeanMaxAndQuantiles) {
  // GIVEN 99 durations of 1 ms and one of 50 ms
  DurationStats s;
  for (int i = 0; i < 99; ++i) s.add(1000);
  s.add(50'000);
  // THEN mean and max are exact, and the quantiles land within one log bucket (12 %)
  EXPECT_EQ(s.count(), 100u);
  EXPECT_DOUBLE_EQ(s.mean_us(), (99 * 1000 + 50'000) / 100.0);
  EXPECT_EQ(s.max_us(), 50'000);
  EXPECT_NEAR(s.quantile_us(0.5), 1000, 1000 * 0.13);
  EXPECT_NEAR(s.quantile_us(0.99), 1000, 1000 * 0.13);
  EXPECT_DOUBLE_EQ(s.quantile_us(1.0), 50'000);
}

TEST(DurationStats, EmptyAndNegative) {
  DurationStats s;
  EXPECT_EQ(s.quantile_us(0.5), 0.0);
  s.add(-5);  // a clock step backwards counts as zero, not as a huge value
  EXPECT_EQ(s.max_us(), 0);
}

TEST(TimingReport, TableAndJsonNameEveryStage) {
  TimingReport r;
  r.budget_us = 33'333;
  r.overruns = 2;
  r.at(Stage::kWork).add(40'000);
  const std::string table = r.table();
  const std::string json = r.json();
  for (const char* stage :
       {"grab", "adc", "link_rx", "vision", "decide", "link_tx", "record", "work"}) {
    EXPECT_NE(table.find(stage), std::string::npos) << stage;
    EXPECT_NE(json.find(std::string("\"") + stage + "\""), std::string::npos) << stage;
  }
  EXPECT_NE(table.find("overruns 2 of 1 ticks"), std::string::npos) << table;
  EXPECT_NE(json.find("\"overruns\":2"), std::string::npos) << json;
}

TEST(TimingReport, ThePeriodGivesTheLoopsJitter) {
  // GIVEN ticks 33 ms apart but one late by 17 ms
  TimingReport r;
  for (int i = 0; i < 99; ++i) r.period.add(33'000);
  r.period.add(50'000);
  // THEN the table and the JSON give its p50 and p99 (the upper edge of 33 ms's bucket: 20 a
  // decade) and its max
  const std::string table = r.table(), json = r.json();
  EXPECT_NE(table.find("period: p50 35.481 ms, p99 35.481 ms, max 50.000 ms"), std::string::npos)
      << table;
  EXPECT_NE(json.find("\"period\":{\"count\":100,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"max_ms\":50}"), std::string::npos) << json;
}

}  // namespace
}  // namespace vtol
