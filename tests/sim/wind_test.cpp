// The wind model: nothing when nothing is asked, gusts bounded by and reaching gust_max in
// their direction window, turbulence with its sigma and correlation time, seeded repeatability.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "vtolpilot/sim/wind.hpp"

namespace vtol {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Wind, DefaultOptionsGiveNoWind) {
  // GIVEN default options (no steady wind, gusts or turbulence)
  Wind wind(WindOptions{}, 7);
  // WHEN it runs for 100 s
  double largest = 0.0;
  for (int i = 0; i < 50'000; ++i) largest = std::max(largest, wind.step(0.002).norm());
  // THEN the air never moves
  EXPECT_EQ(largest, 0.0);
  EXPECT_EQ(wind.max_gust_m_s_seen(), 0.0);
  EXPECT_EQ(wind.gusts_started(), 0);
}

TEST(Wind, GustsNeverExceedTheirMaximumAndReachItInTheirDirectionWindow) {
  // GIVEN a 2 m/s steady north wind and gusts of up to 5 m/s blowing east ± 30°
  WindOptions o;
  o.steady_north_m_s = 2.0;
  o.gust_max_m_s = 5.0;
  o.gust_interval_us = 5 * kUsPerSecond;
  o.gust_duration_us = 2 * kUsPerSecond;
  o.gust_direction_rad = kPi / 2;
  o.gust_spread_rad = kPi / 6;
  Wind wind(o, 42);
  // WHEN it runs 10 minutes at 500 Hz
  double largest_gust = 0.0;
  double widest_angle = 0.0;
  for (int i = 0; i < 300'000; ++i) {
    const Eigen::Vector3d w = wind.step(0.002);
    const Eigen::Vector3d gust = w - Eigen::Vector3d(2.0, 0, 0);
    largest_gust = std::max(largest_gust, gust.norm());
    if (gust.norm() > 0.1) {
      widest_angle = std::max(widest_angle, std::abs(std::atan2(gust.y(), gust.x()) - kPi / 2));
    }
  }
  // THEN many gusts blew, none beyond 5 m/s, the strongest above 80 % of it, all within ±30°
  EXPECT_GT(wind.gusts_started(), 40);
  EXPECT_LE(largest_gust, 5.0 + 1e-9);
  EXPECT_GE(largest_gust, 0.8 * 5.0);
  EXPECT_NEAR(wind.max_gust_m_s_seen(), largest_gust, 1e-9);
  EXPECT_LE(widest_angle, kPi / 6 + 1e-9);
  EXPECT_GT(widest_angle, kPi / 12);  // the window is used, not only its centre
}

TEST(Wind, TurbulenceHasItsSigmaAndCorrelationTime) {
  // GIVEN turbulence of 1.5 m/s horizontally, 0.5 m/s vertically, correlated over 2 s
  WindOptions o;
  o.turbulence_sigma_m_s = 1.5;
  o.turbulence_vertical_sigma_m_s = 0.5;
  o.turbulence_correlation_us = 2 * kUsPerSecond;
  Wind wind(o, 3);
  // WHEN 4000 s are sampled every 20 ms
  const double dt = 0.02;
  const int lag = 100;  // 2 s
  std::vector<Eigen::Vector3d> w;
  w.reserve(200'000);
  for (int i = 0; i < 200'000; ++i) w.push_back(wind.step(dt));
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  double lagged_xy = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    sum_sq += w[i].cwiseProduct(w[i]);
    if (i >= lag) lagged_xy += w[i].x() * w[i - lag].x() + w[i].y() * w[i - lag].y();
  }
  const Eigen::Vector3d sigma = (sum_sq / static_cast<double>(w.size())).cwiseSqrt();
  const double correlation =
      lagged_xy / (static_cast<double>(w.size() - lag) * (sum_sq.x() + sum_sq.y()) / w.size());
  // THEN the measured sigmas match within 8 % and the correlation at one time constant is e⁻¹
  EXPECT_NEAR(sigma.x(), 1.5, 0.12);
  EXPECT_NEAR(sigma.y(), 1.5, 0.12);
  EXPECT_NEAR(sigma.z(), 0.5, 0.04);
  EXPECT_NEAR(correlation, std::exp(-1.0), 0.08);
}

TEST(Wind, SameSeedSameWindOtherSeedOtherWind) {
  // GIVEN gusts and turbulence, two instances with seed 11 and one with seed 12
  WindOptions o;
  o.gust_max_m_s = 4.0;
  o.gust_interval_us = 2 * kUsPerSecond;
  o.turbulence_sigma_m_s = 0.7;
  Wind a(o, 11), b(o, 11), c(o, 12);
  // WHEN they run 60 s
  double diff_same = 0.0, diff_other = 0.0;
  for (int i = 0; i < 30'000; ++i) {
    const Eigen::Vector3d wa = a.step(0.002);
    diff_same = std::max(diff_same, (wa - b.step(0.002)).norm());
    diff_other = std::max(diff_other, (wa - c.step(0.002)).norm());
  }
  // THEN the same seed repeats exactly and another seed differs
  EXPECT_EQ(diff_same, 0.0);
  EXPECT_GT(diff_other, 0.1);
  EXPECT_EQ(a.gusts_started(), b.gusts_started());
}

}  // namespace
}  // namespace vtol
