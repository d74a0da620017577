// The height from a downward laser range: tilt projection, freshness, the sensor's own range.
#include "vtolpilot/sense/laser_height.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace vtol {
namespace {

RangeReading reading(double distance_m, TimeUs t_us = 1'000'000) {
  return RangeReading{t_us, distance_m, 0.05, 40.0, -1.0};
}

TEST(LaserHeight, ATiltedBeamIsProjectedOnTheVertical) {
  LaserHeightOptions o;
  // GIVEN 5 m along the body z with 10° of roll and 5° of pitch
  const double roll = 10 * M_PI / 180, pitch = 5 * M_PI / 180;
  const auto h = laser_height(reading(5.0), roll, pitch, 1'000'000, o);
  // THEN the height is r·cos(roll)·cos(pitch), the default σ projected too
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->height_m, 5.0 * std::cos(roll) * std::cos(pitch), 1e-12);
  EXPECT_NEAR(h->sigma_m, o.sigma_m * std::cos(roll) * std::cos(pitch), 1e-12);
}

TEST(LaserHeight, StaleOutOfRangeTiltedOrSwitchedOffIsNoHeight) {
  LaserHeightOptions o;
  EXPECT_FALSE(laser_height(std::nullopt, 0, 0, 1'000'000, o));
  // older than max_age
  EXPECT_FALSE(laser_height(reading(3.0, 0), 0, 0, o.max_age_us + 1, o));
  EXPECT_TRUE(laser_height(reading(3.0, 0), 0, 0, o.max_age_us, o));
  // outside the sensor's range (a no-return reading of max + 1 cm)
  EXPECT_FALSE(laser_height(reading(40.01), 0, 0, 1'000'000, o));
  EXPECT_FALSE(laser_height(reading(0.01), 0, 0, 1'000'000, o));
  // tilted beyond max_tilt
  EXPECT_FALSE(laser_height(reading(3.0), 0.5, 0, 1'000'000, o));
  o.source = "none";
  EXPECT_FALSE(laser_height(reading(3.0), 0, 0, 1'000'000, o));
}

TEST(LaserHeight, TheSensorsOwnSigmaAndTheMountingOffsetAreUsed) {
  LaserHeightOptions o;
  o.offset_m = 0.1;
  RangeReading r = reading(2.0);
  r.sigma_m = 0.05;
  const auto h = laser_height(r, 0, 0, 1'000'000, o);
  ASSERT_TRUE(h);
  EXPECT_DOUBLE_EQ(h->height_m, 2.1);
  EXPECT_DOUBLE_EQ(h->sigma_m, 0.05);
}

}  // namespace
}  // namespace vtol
