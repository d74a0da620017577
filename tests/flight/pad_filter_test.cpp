// The pad filter: initialisation, averaging, gating and restart, coasting through dropouts,
// late fixes, and the flow velocity carrying the frame's drift.
#include "vtolpilot/flight/pad_filter.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "flight_world.hpp"

namespace vtol {
namespace {

// A fix of the pad at pad_ne (ground z 0) seen from 5 m straight above (0, 0), level.
PadMeasurement fix_at(TimeUs t_us, const Eigen::Vector2d& pad_ne,
                      const Eigen::Vector3d& vehicle = Eigen::Vector3d(0, 0, -5)) {
  PadMeasurement m;
  m.t_capture_us = t_us;
  m.target = test::exact_target(vehicle, m.attitude, Eigen::Vector3d(pad_ne.x(), pad_ne.y(), 0));
  m.height_sigma_m = 0.05;
  return m;
}

// The geometric noise model alone (no min_fix_sigma floor) in the next two tests.
PadFilterOptions geometric_only() {
  PadFilterOptions o;
  o.min_fix_sigma_m = 0.0;
  return o;
}

TEST(PadFilter, FirstFixStartsItWithTheFixNoise) {
  PadFilter f{geometric_only()};
  EXPECT_FALSE(f.estimate(0).initialised);
  const PadMeasurement m = fix_at(1'000'000, Eigen::Vector2d(1, 2));
  const PadEstimate e = f.step(1'000'000, m, std::nullopt);
  EXPECT_TRUE(e.initialised);
  EXPECT_TRUE(e.valid);
  EXPECT_EQ(e.last_update, PadUpdate::kInitialised);
  EXPECT_EQ(e.fixes_in_row, 1);
  EXPECT_NEAR((e.p_ned_m - Eigen::Vector2d(1, 2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(
      (e.covariance.topLeftCorner<2, 2>() - pad_fix_covariance(m, PadFilterOptions{}.los_sigma_rad))
          .norm(),
      0.0, 1e-15);
}

TEST(PadFilter, AveragesNoisyFixesAndKnowsItsError) {
  // GIVEN 200 runs of 5 s of fixes at 10 Hz of a pad 5 m straight below, with the noise the
  // model expects there (5 m × 0.5° = 4.4 cm per axis)
  const double sigma = 5 * PadFilterOptions{}.los_sigma_rad;
  test::Rng rng(7);
  double error2 = 0, reported2 = 0;
  int fixes_in_row = 0;
  std::uint64_t gated = 0;
  const int runs = 200;
  for (int run = 0; run < runs; ++run) {
    PadFilter f{geometric_only()};
    PadEstimate e;
    for (int k = 0; k < 50; ++k) {
      const TimeUs t = 1'000'000 + k * 100'000;
      PadMeasurement m = fix_at(t, Eigen::Vector2d(1, 2), Eigen::Vector3d(1, 2, -5));
      m.target.p_ned_m->head<2>() += Eigen::Vector2d(rng.normal(sigma), rng.normal(sigma));
      e = f.step(t, m, std::nullopt);
    }
    error2 += (e.p_ned_m - Eigen::Vector2d(1, 2)).squaredNorm() / 2;
    reported2 += e.covariance.topLeftCorner<2, 2>().trace() / 2;
    fixes_in_row += e.fixes_in_row;
    gated += f.stats().gated;
  }
  const double rms = std::sqrt(error2 / runs), reported = std::sqrt(reported2 / runs);
  // THEN the error per axis is half a fix's (the drift model lets it follow a slowly moving
  // frame, so it does not average forever: 2.1 cm in steady state)
  EXPECT_LT(rms, sigma / 1.8);
  // AND the covariance is honest: a little conservative, as the pad did not drift while the
  // model allows it to (steady state 2.12 cm)
  EXPECT_NEAR(reported, 0.0212, 0.0005);
  EXPECT_LT(rms, reported * 1.05);
  EXPECT_GT(rms, reported * 0.6);
  // AND fixes with the expected noise are hardly ever gated (the 99.9 % gate)
  EXPECT_LT(static_cast<double>(gated) / (runs * 49), 0.005);
  EXPECT_GT(fixes_in_row, runs * 45);
  std::printf("pad filter: rms error %.4f m per axis (fix %.4f m), reported sigma %.4f m\n", rms,
              sigma, reported);
}

TEST(PadFilter, GatesAnOutlierAndRestartsAfterFiveInARow) {
  // GIVEN a settled estimate
  PadFilter f{PadFilterOptions{}};
  TimeUs t = 1'000'000;
  for (int k = 0; k < 20; ++k, t += 100'000) f.step(t, fix_at(t, Eigen::Vector2d(0, 0)), {});
  // WHEN a fix 1.5 m away comes THEN it is rejected and the estimate does not move
  PadEstimate e = f.step(t, fix_at(t, Eigen::Vector2d(1.5, 0)), std::nullopt);
  EXPECT_EQ(e.last_update, PadUpdate::kGated);
  EXPECT_GT(e.last_d2, 13.8);
  EXPECT_LT(e.p_ned_m.norm(), 1e-9);
  EXPECT_EQ(e.fixes_in_row, 0);
  EXPECT_TRUE(e.valid);
  // AND a good fix in between resets the run
  t += 100'000;
  EXPECT_EQ(f.step(t, fix_at(t, Eigen::Vector2d(0, 0)), {}).last_update, PadUpdate::kFused);
  // WHEN five come in a row THEN the filter restarts there (the pad is really there)
  for (int k = 0; k < 4; ++k) {
    t += 100'000;
    EXPECT_EQ(f.step(t, fix_at(t, Eigen::Vector2d(1.5, 0)), {}).last_update, PadUpdate::kGated);
  }
  t += 100'000;
  e = f.step(t, fix_at(t, Eigen::Vector2d(1.5, 0)), std::nullopt);
  EXPECT_EQ(e.last_update, PadUpdate::kRestarted);
  EXPECT_NEAR(e.p_ned_m.x(), 1.5, 1e-12);
  EXPECT_EQ(f.stats().restarts, 1u);
  EXPECT_EQ(f.stats().gated, 6u);
}

TEST(PadFilter, CoastsThroughADropoutUntilTheTimeout) {
  PadFilter f{PadFilterOptions{}};
  TimeUs t = 1'000'000;
  for (int k = 0; k < 10; ++k, t += 100'000) f.step(t, fix_at(t, Eigen::Vector2d(3, 4)), {});
  const TimeUs last_fix = t - 100'000;
  // WHEN fixes stop THEN the estimate is predicted and valid for coast_timeout after the last
  PadEstimate e = f.step(last_fix + 1'000'000, std::nullopt, std::nullopt);
  EXPECT_TRUE(e.valid);
  EXPECT_EQ(*e.fix_age_us, 1'000'000);
  EXPECT_NEAR((e.p_ned_m - Eigen::Vector2d(3, 4)).norm(), 0.0, 1e-6);
  e = f.step(last_fix + 1'000'001, std::nullopt, std::nullopt);
  EXPECT_FALSE(e.valid);
  EXPECT_TRUE(e.initialised);
  EXPECT_EQ(e.fixes_in_row, 0);
  // AND the next fix, however far, starts it again
  e = f.step(last_fix + 2'000'000, fix_at(last_fix + 2'000'000, Eigen::Vector2d(-3, 0)), {});
  EXPECT_EQ(e.last_update, PadUpdate::kInitialised);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.p_ned_m.x(), -3, 1e-12);
}

TEST(PadFilter, LateFixesAreUsedUpToMaxDelay) {
  PadFilter f{PadFilterOptions{}};
  f.step(1'000'000, fix_at(1'000'000, Eigen::Vector2d(0, 0)), std::nullopt);
  f.step(2'000'000, fix_at(2'000'000, Eigen::Vector2d(0, 0)), std::nullopt);
  // A fix exposed 200 ms before the filter's time is fused, one 400 ms before is dropped
  EXPECT_EQ(f.step(2'000'000, fix_at(1'800'000, Eigen::Vector2d(0.01, 0)), {}).last_update,
            PadUpdate::kFused);
  EXPECT_EQ(f.step(2'000'000, fix_at(1'600'000, Eigen::Vector2d(0.01, 0)), {}).last_update,
            PadUpdate::kLate);
  EXPECT_EQ(f.stats().late, 1u);
}

TEST(PadFilter, TargetWithoutLocalPositionIsCounted) {
  PadFilter f{PadFilterOptions{}};
  PadMeasurement m = fix_at(1'000'000, Eigen::Vector2d(0, 0));
  m.target.p_ned_m.reset();
  EXPECT_EQ(f.step(1'000'000, m, std::nullopt).last_update, PadUpdate::kNoPosition);
  EXPECT_FALSE(f.estimate(1'000'000).initialised);
  EXPECT_EQ(f.stats().no_position, 1u);
}

TEST(PadFilter, FlowVelocityCarriesTheDriftThroughADropout) {
  // GIVEN a flight controller whose position estimate drifts 0.2 m/s north (the vehicle hovers
  // over the ground, the FC believes it moves north): in local NED the pad moves north at 0.2
  // m/s. One fix at t = 1 s, then none for 0.9 s; flow says the vehicle is still over ground.
  auto run = [](bool with_flow) {
    PadFilter f{PadFilterOptions{}};
    f.step(1'000'000, fix_at(1'000'000, Eigen::Vector2d(0, 0)), std::nullopt);
    PadEstimate e;
    for (int k = 1; k <= 9; ++k) {
      const TimeUs t = 1'000'000 + k * 100'000;
      FlowMeasurement flow;
      flow.t_us = t;
      flow.ground.valid = true;  // v_body = 0: still over the ground
      flow.v_fc_ned_m_s = Eigen::Vector3d(0.2, 0, 0);
      e = f.step(t, std::nullopt, with_flow ? std::optional(flow) : std::nullopt);
    }
    return e;
  };
  // THEN with flow the estimate follows the pad (0.18 m north at 1.9 s), without it stays
  const PadEstimate with = run(true);
  const PadEstimate without = run(false);
  EXPECT_LT(std::abs(with.p_ned_m.x() - 0.18), 0.05);
  EXPECT_NEAR(with.v_ned_m_s.x(), 0.2, 0.03);
  EXPECT_NEAR(without.p_ned_m.x(), 0.0, 1e-9);
  EXPECT_TRUE(with.valid);
}

TEST(PadFilter, FlowOutlierIsGated) {
  PadFilter f{PadFilterOptions{}};
  f.step(1'000'000, fix_at(1'000'000, Eigen::Vector2d(0, 0)), std::nullopt);
  FlowMeasurement flow;
  flow.t_us = 1'100'000;
  flow.ground.valid = true;
  flow.v_fc_ned_m_s = Eigen::Vector3d(5, 0, 0);
  f.step(1'100'000, std::nullopt, flow);
  EXPECT_EQ(f.stats().flow_gated, 1u);
  EXPECT_NEAR(f.estimate(1'100'000).v_ned_m_s.norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace vtol

namespace vtol {
namespace {

TEST(PadFilter, EveryFixCarriesAtLeastTheNoiseFloor) {
  // GIVEN a fix 0.3 m straight below (the angular model alone: about 3 mm)
  PadFilterOptions o;
  o.min_fix_sigma_m = 0.05;
  PadFilter f{o};
  const PadMeasurement m = fix_at(1'000'000, Eigen::Vector2d(1, 2), Eigen::Vector3d(1, 2, -0.3));
  const PadEstimate e = f.step(1'000'000, m, std::nullopt);
  // THEN the filter starts with the floor added on each axis
  const Eigen::Matrix2d geometric = pad_fix_covariance(m, o.los_sigma_rad);
  EXPECT_NEAR(e.covariance(0, 0), geometric(0, 0) + 0.05 * 0.05, 1e-12);
  EXPECT_NEAR(e.covariance(1, 1), geometric(1, 1) + 0.05 * 0.05, 1e-12);
  // AND a fix 6 cm away (beyond 3.7σ of the geometry alone) is fused, not gated
  PadMeasurement next = fix_at(1'100'000, Eigen::Vector2d(1.06, 2), Eigen::Vector3d(1, 2, -0.3));
  EXPECT_EQ(f.step(1'100'000, next, std::nullopt).last_update, PadUpdate::kFused);
}

}  // namespace
}  // namespace vtol
