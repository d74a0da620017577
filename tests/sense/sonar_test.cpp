// Counts → ranges: one count is one centimetre, the valid window is enforced per leg.
#include <gtest/gtest.h>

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
