// The height Kalman filter: convergence on a simulated descent, the flight controller's
// altitude through sonar dropouts, time-to-contact for the rate, gating, validity and timing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sonar_sim.hpp"
#include "vtolpilot/sense/height_filter.hpp"

namespace vtol {
namespace {

// A smooth descent: h = 5 − 0.4·t + 0.8·sin(0.5·t), rate −0.4·(1 − cos(0.5·t)): from a hover at
// 5 m to 0.6 m in 9 s, fastest 0.8 m/s.
double true_height(double t_s) {
  return 5.0 - 0.4 * t_s + 0.8 * std::sin(0.5 * t_s);
}
double true_rate(double t_s) {
  return -0.4 * (1.0 - std::cos(0.5 * t_s));
}

struct Scenario {
  double sonar_sigma_m = 0.02;
  double sonar_rate_hz = 10;
  double dropout = 0.2;                   // fraction of sonar heights lost
  double gap_from_s = -1, gap_to_s = -1;  // no sonar at all in between
  bool fc_altitude = true;                // 20 Hz, 0.1 m noise, 3 cm/s drift, datum 100 m
  bool tau = false;                       // 10 Hz, 1/τ with 0.03 /s noise
  double end_s = 9.0;
};

struct Figures {
  double height_rms_m = 0, rate_rms_m_s = 0;
  // Baselines without a filter: the last sonar height held, and the rate as the difference of
  // the last two sonar heights.
  double held_height_rms_m = 0, difference_rate_rms_m_s = 0;
  double gap_height_error_max_m = 0;
  bool valid_before_gap = true, invalid_late_in_gap = true;
};

// Runs the scenario on a 100 Hz grid; errors are sampled at every step from 1 s on, outside
// the gap.
Figures simulate(const Scenario& sc, const HeightFilterOptions& options, unsigned seed) {
  test::Rng rng(seed);
  HeightFilter filter(options);
  Figures f;
  double h2 = 0, r2 = 0, held2 = 0, diff2 = 0;
  int n = 0;
  double held_m = NAN, previous_m = NAN, difference_m_s = 0;
  TimeUs held_us = 0;
  const TimeUs step_us = 10'000;
  const int sonar_every = static_cast<int>(std::lround(100 / sc.sonar_rate_hz));
  for (int k = 0; k * step_us <= s_to_us(sc.end_s); ++k) {
    const TimeUs t_us = k * step_us;
    const double t = us_to_s(t_us);
    const bool in_gap = t >= sc.gap_from_s && t < sc.gap_to_s;
    if (k % sonar_every == 0 && !in_gap && (k == 0 || rng.uniform() >= sc.dropout)) {
      const double z = true_height(t) + rng.normal(sc.sonar_sigma_m);
      filter.add_sonar(t_us, z, sc.sonar_sigma_m);
      if (!std::isnan(held_m)) difference_m_s = (z - held_m) / us_to_s(t_us - held_us);
      previous_m = held_m;
      held_m = z;
      held_us = t_us;
    }
    if (sc.fc_altitude && k % 5 == 0) {
      filter.add_fc_altitude(t_us, 100.0 + true_height(t) + 0.03 * t + rng.normal(0.1));
    }
    if (sc.tau && k % 10 == 0) {
      const double inverse_tau = -true_rate(t) / true_height(t) + rng.normal(0.03);
      filter.add_time_to_contact(t_us, 1.0 / inverse_tau);
    }
    const HeightEstimate e = filter.estimate(t_us);
    if (in_gap) {
      f.gap_height_error_max_m =
          std::max(f.gap_height_error_max_m, std::abs(e.height_m - true_height(t)));
      if (t > sc.gap_from_s + 0.6 && e.valid) f.invalid_late_in_gap = false;
    } else if (t >= 1.0 && t < sc.gap_from_s && !e.valid) {
      f.valid_before_gap = false;
    }
    if (t >= 1.0 && !in_gap && !std::isnan(previous_m)) {
      h2 += std::pow(e.height_m - true_height(t), 2);
      r2 += std::pow(e.rate_m_s - true_rate(t), 2);
      held2 += std::pow(held_m - true_height(t), 2);
      diff2 += std::pow(difference_m_s - true_rate(t), 2);
      ++n;
    }
  }
  f.height_rms_m = std::sqrt(h2 / n);
  f.rate_rms_m_s = std::sqrt(r2 / n);
  f.held_height_rms_m = std::sqrt(held2 / n);
  f.difference_rate_rms_m_s = std::sqrt(diff2 / n);
  return f;
}

TEST(HeightFilter, ConvergesOnANoisyDescentWithDropouts) {
  // GIVEN a 9 s descent, sonar heights at 10 Hz with 2 cm noise, 20 % lost and a 1.5 s gap,
  // and the FC altitude (0.1 m noise, 3 cm/s drift) at 20 Hz
  Scenario sc;
  sc.gap_from_s = 4.0;
  sc.gap_to_s = 5.5;
  // WHEN filtered (default options), over 5 seeds
  Figures worst;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Figures f = simulate(sc, HeightFilterOptions{}, seed);
    worst.height_rms_m = std::max(worst.height_rms_m, f.height_rms_m);
    worst.rate_rms_m_s = std::max(worst.rate_rms_m_s, f.rate_rms_m_s);
    worst.held_height_rms_m = std::max(worst.held_height_rms_m, f.held_height_rms_m);
    worst.difference_rate_rms_m_s =
        std::max(worst.difference_rate_rms_m_s, f.difference_rate_rms_m_s);
    worst.gap_height_error_max_m = std::max(worst.gap_height_error_max_m, f.gap_height_error_max_m);
    // THEN valid with fresh sonars, invalid once they have been missing for the timeout
    EXPECT_TRUE(f.valid_before_gap) << seed;
    EXPECT_TRUE(f.invalid_late_in_gap) << seed;
    // ... and better than the unfiltered sonar on each run
    EXPECT_LT(f.height_rms_m, 0.7 * f.held_height_rms_m) << seed;
    EXPECT_LT(f.rate_rms_m_s, 0.5 * f.difference_rate_rms_m_s) << seed;
  }
  std::printf(
      "[ figures  ] descent, sonar 2 cm, 20 %% lost, FC altitude: height RMS %.4f m (last "
      "sonar held: %.4f), rate RMS %.3f m/s (sonar difference: %.3f); worst error in a "
      "1.5 s sonar gap %.3f m (worst of 5 seeds)\n",
      worst.height_rms_m, worst.held_height_rms_m, worst.rate_rms_m_s,
      worst.difference_rate_rms_m_s, worst.gap_height_error_max_m);
  EXPECT_LT(worst.height_rms_m, 0.04);
  EXPECT_LT(worst.rate_rms_m_s, 0.15);
  EXPECT_LT(worst.gap_height_error_max_m, 0.25);
}

TEST(HeightFilter, TheFcAltitudeCarriesTheHeightThroughASonarGap) {
  // GIVEN the same descent with a 1.5 s sonar gap, with and without the FC altitude
  Scenario with_fc, without_fc;
  with_fc.gap_from_s = without_fc.gap_from_s = 4.0;
  with_fc.gap_to_s = without_fc.gap_to_s = 5.5;
  without_fc.fc_altitude = false;
  // WHEN filtered
  double gap_with = 0, gap_without = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    gap_with += simulate(with_fc, HeightFilterOptions{}, seed).gap_height_error_max_m / 5;
    gap_without += simulate(without_fc, HeightFilterOptions{}, seed).gap_height_error_max_m / 5;
  }
  std::printf(
      "[ figures  ] worst height error in a 1.5 s sonar gap: %.3f m with the FC altitude, "
      "%.3f m without (mean of 5 seeds)\n",
      gap_with, gap_without);
  // THEN the FC altitude's changes keep the coasting error smaller
  EXPECT_LT(gap_with, 0.8 * gap_without);
}

TEST(HeightFilter, TimeToContactImprovesTheRate) {
  // GIVEN sonar heights only (5 cm noise, 5 Hz, 20 % lost), with and without flow 1/τ at 10 Hz
  Scenario sonar_only;
  sonar_only.sonar_sigma_m = 0.05;
  sonar_only.sonar_rate_hz = 5;
  sonar_only.fc_altitude = false;
  Scenario with_tau = sonar_only;
  with_tau.tau = true;
  HeightFilterOptions options;
  options.inverse_tau_sigma_hz = 0.03;
  // WHEN filtered over 5 seeds
  double rate_without = 0, rate_with = 0, h_without = 0, h_with = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Figures a = simulate(sonar_only, options, seed), b = simulate(with_tau, options, seed);
    rate_without += a.rate_rms_m_s / 5;
    rate_with += b.rate_rms_m_s / 5;
    h_without += a.height_rms_m / 5;
    h_with += b.height_rms_m / 5;
  }
  std::printf(
      "[ figures  ] rate RMS %.3f m/s with time-to-contact, %.3f m/s without; height RMS "
      "%.4f / %.4f m (mean of 5 seeds)\n",
      rate_with, rate_without, h_with, h_without);
  // THEN the rate error drops by a third at least, and the height does not suffer
  EXPECT_LT(rate_with, 0.67 * rate_without);
  EXPECT_LT(h_with, h_without * 1.05);
}

TEST(HeightFilter, TheSignOfTauIsTheDirection) {
  // GIVEN a filter started at 3 m with an unknown rate
  HeightFilter filter{HeightFilterOptions{}};
  ASSERT_EQ(filter.add_sonar(0, 3.0, 0.02), Fused::kStarted);
  // WHEN the flow says τ = −6 s (receding: climbing at 0.5 m/s) for 1 s, with sonar heights
  for (int k = 1; k <= 10; ++k) {
    const TimeUs t = k * 100'000;
    const double h = 3.0 + 0.5 * us_to_s(t);
    ASSERT_EQ(filter.add_time_to_contact(t, -h / 0.5), Fused::kFused);
    filter.add_sonar(t, h, 0.02);
  }
  // THEN the rate is +0.5 m/s (up)
  EXPECT_NEAR(filter.estimate(1'000'000).rate_m_s, 0.5, 0.03);
  // ... and a hover (τ infinite) is a measurement of zero rate, not an error
  EXPECT_EQ(filter.add_time_to_contact(1'050'000, INFINITY), Fused::kFused);
  EXPECT_EQ(filter.add_time_to_contact(1'060'000, 0.0), Fused::kIgnored);
}

TEST(HeightFilter, TauIsIgnoredCloseToTheGround) {
  // GIVEN a filter at 0.3 m (min_tau_height 0.4 m)
  HeightFilter filter{HeightFilterOptions{}};
  filter.add_sonar(0, 0.3, 0.02);
  // WHEN a τ comes THEN it is ignored and counted
  EXPECT_EQ(filter.add_time_to_contact(10'000, 1.0), Fused::kIgnored);
  EXPECT_EQ(filter.stats().tau_ignored, 1u);
  // ... also when the camera sits 0.1 m below a body origin at 0.45 m
  filter.add_sonar(20'000, 0.45, 0.02);
  EXPECT_EQ(filter.add_time_to_contact(30'000, 1.0, 0.1), Fused::kIgnored);
}

TEST(HeightFilter, AnOutlierIsGatedAndATerrainStepRestarts) {
  // GIVEN a hover at 3 m for 5 s with sonars at 10 Hz and the FC altitude at 100 + 3 m
  HeightFilter filter{HeightFilterOptions{}};
  test::Rng rng(11);
  TimeUs t = 0;
  for (; t <= 5'000'000; t += 100'000) {
    filter.add_sonar(t, 3.0 + rng.normal(0.02), 0.02);
    filter.add_fc_altitude(t, 103.0 + rng.normal(0.1));
  }
  const HeightEstimate before = filter.estimate(t);
  // WHEN one sonar height says 4 m
  EXPECT_EQ(filter.add_sonar(t, 4.0, 0.02), Fused::kGated);
  // THEN it is rejected, counted, and the estimate does not move
  EXPECT_EQ(filter.stats().sonar_gated, 1u);
  EXPECT_NEAR(filter.estimate(t).height_m, before.height_m, 1e-3);
  EXPECT_EQ(filter.add_sonar(t += 100'000, 3.0, 0.02), Fused::kFused);

  // WHEN the vehicle drifts over a 0.5 m box: the sonars say 2.5 m from now on
  std::vector<Fused> results;
  for (int i = 0; i < 5; ++i) {
    filter.add_fc_altitude(t += 100'000, 103.0 + rng.normal(0.1));
    results.push_back(filter.add_sonar(t, 2.5, 0.02));
  }
  // THEN gated four times, then the height restarts at 2.5 m
  EXPECT_EQ(results, (std::vector<Fused>{Fused::kGated, Fused::kGated, Fused::kGated, Fused::kGated,
                                         Fused::kRestarted}));
  const HeightEstimate after = filter.estimate(t);
  EXPECT_NEAR(after.height_m, 2.5, 1e-9);
  EXPECT_EQ(filter.stats().sonar_restarts, 1u);
  // ... and the FC altitude (103 m), which did not jump, still agrees: the bias took the step
  EXPECT_NEAR(before.height_m + before.fc_bias_m, 103.0, 0.05);
  EXPECT_NEAR(after.height_m + after.fc_bias_m, 103.0, 0.05);
  EXPECT_NEAR(after.fc_bias_m - before.fc_bias_m, 0.5, 0.05);
  EXPECT_EQ(filter.add_fc_altitude(t, 103.0), Fused::kFused);
  EXPECT_EQ(filter.add_sonar(t + 100'000, 2.5, 0.02), Fused::kFused);
}

TEST(HeightFilter, ValidityFollowsTheSonarAgeAndTheCovariance) {
  // GIVEN a filter fed sonar heights at 10 Hz for 1 s
  HeightFilter filter{HeightFilterOptions{}};
  EXPECT_FALSE(filter.estimate(0).started);
  for (TimeUs t = 0; t <= 1'000'000; t += 100'000) filter.add_sonar(t, 2.0, 0.02);
  // WHEN the sonars stop THEN valid for sonar_timeout (0.5 s), then not, the covariance growing
  const HeightEstimate fresh = filter.estimate(1'000'000);
  const HeightEstimate at_timeout = filter.estimate(1'500'000);
  const HeightEstimate past = filter.estimate(1'500'001);
  EXPECT_TRUE(fresh.valid);
  EXPECT_TRUE(at_timeout.valid);
  EXPECT_FALSE(past.valid);
  EXPECT_EQ(*past.sonar_age_us, 500'001);
  EXPECT_GT(at_timeout.height_sigma_m(), fresh.height_sigma_m());
  EXPECT_GT(at_timeout.rate_sigma_m_s(), fresh.rate_sigma_m_s());
  // WHEN a sonar height comes again THEN valid again
  filter.add_sonar(3'000'000, 2.0, 0.02);
  EXPECT_TRUE(filter.estimate(3'000'000).valid);
  // WHEN the sonar is poor (σ 0.5 m beyond max_height_sigma 0.25 m) on a fresh filter THEN not
  HeightFilter poor{HeightFilterOptions{}};
  poor.add_sonar(0, 2.0, 0.5);
  EXPECT_TRUE(poor.estimate(0).started);
  EXPECT_FALSE(poor.estimate(0).valid);
}

TEST(HeightFilter, LateMeasurementsAreUsedWithinMaxDelayOnly) {
  // GIVEN a filter at t = 1 s
  HeightFilter filter{HeightFilterOptions{}};
  // WHEN an FC altitude comes before any sonar THEN the filter has not started
  EXPECT_EQ(filter.add_fc_altitude(0, 50.0), Fused::kNotStarted);
  filter.add_sonar(0, 2.0, 0.02);
  filter.add_sonar(1'000'000, 2.0, 0.02);
  // WHEN a τ stamped 150 ms earlier comes (a frame's capture time) THEN it is fused
  EXPECT_EQ(filter.add_time_to_contact(850'000, INFINITY), Fused::kFused);
  // WHEN one stamped 300 ms earlier comes (max_delay 200 ms) THEN it is dropped and counted
  EXPECT_EQ(filter.add_sonar(700'000, 2.0, 0.02), Fused::kLate);
  EXPECT_EQ(filter.stats().late, 1u);
  // ... and the filter's time did not go back
  EXPECT_EQ(filter.estimate(0).t_us, 1'000'000);
}

TEST(HeightFilter, TheFirstFcAltitudeSetsTheBias) {
  // GIVEN a filter started at 4 m
  HeightFilter filter{HeightFilterOptions{}};
  filter.add_sonar(0, 4.0, 0.02);
  // WHEN the FC says 250 m (AMSL) THEN the bias is 246 m and later altitudes are fused
  EXPECT_EQ(filter.add_fc_altitude(10'000, 250.0), Fused::kStarted);
  EXPECT_TRUE(filter.estimate(10'000).fc_bias_known);
  EXPECT_NEAR(filter.estimate(10'000).fc_bias_m, 246.0, 1e-6);
  EXPECT_EQ(filter.add_fc_altitude(20'000, 250.1), Fused::kFused);
  // WHEN the FC's datum jumps by 30 m (an EKF reset) THEN gated, then taken after reset_after
  std::vector<Fused> r;
  for (int i = 0; i < 5; ++i) r.push_back(filter.add_fc_altitude(30'000 + i * 10'000, 280.0));
  EXPECT_EQ(r.back(), Fused::kRestarted);
  EXPECT_EQ(filter.stats().fc_gated, 4u);
  EXPECT_NEAR(filter.estimate(80'000).fc_bias_m, 276.0, 0.05);
  EXPECT_NEAR(filter.estimate(80'000).height_m, 4.0, 0.05);
}

}  // namespace
}  // namespace vtol
