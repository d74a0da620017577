// Property, in closed loop: the real loop against our flight-controller model, vehicle and wind,
// with faults drawn at random per seed — gusts up to 3 m/s with turbulence, the pad covered at a
// random height for a random time (a loss and a re-acquisition), the camera stalling, the link
// going silent, the start up to 2 m off; take-offs in a steady wind from a random direction.
// Whatever the draw: no run is unsafe, the tilt stays within the source design's 10°, and the
// setpoints the flight logic sends accelerate by no more than the trajectory's bound
// (g·tan(max_tilt) − disturbance_reserve), tick to tick. The seeds are the test's; the
// 100-run campaigns of fixed scenarios are tools/montecarlo.sh's.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "quiet_config.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/app/cmd_sim.hpp"
#include "vtolpilot/sim/scenario.hpp"

namespace vtol {
namespace {

// A landing in random gusts with random faults, drawn from seed.
SimConfig random_landing(std::uint64_t seed) {
  SimConfig c = test::scenario_config("landing-gusts");
  std::mt19937_64 rng(seed);
  auto u = [&rng](double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng); };
  auto chance = [&u](double p) { return u(0, 1) < p; };
  SimOptions& s = c.sim;
  s.wind.gust_max_m_s = u(0.5, 3.0);
  s.wind.gust_interval_us = s_to_us(u(2.0, 8.0));
  s.wind.turbulence_sigma_m_s = u(0.0, 0.3);
  s.wind.steady_north_m_s = u(-1.0, 1.0);
  s.wind.steady_east_m_s = u(-1.0, 1.0);
  s.request_delay_us = s_to_us(u(0.5, 4.0));
  if (chance(0.7)) {
    s.faults.occlusion_height_m = u(1.0, 4.5);
    s.faults.occlusion_duration_s = u(0.3, 3.0);
  }
  if (chance(0.4)) {
    s.faults.camera_stall_height_m = u(1.0, 4.5);
    s.faults.camera_stall_duration_s = u(0.2, 2.0);
  }
  if (chance(0.4)) {
    s.faults.link_loss_height_m = u(1.0, 4.5);
    s.faults.link_loss_duration_s = u(0.2, 3.0);
  }
  return c;
}

SimConfig random_takeoff(std::uint64_t seed) {
  SimConfig c = test::scenario_config("takeoff-wind");
  std::mt19937_64 rng(seed);
  auto u = [&rng](double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng); };
  const double speed = u(0.0, 3.0), from = u(-M_PI, M_PI);
  c.sim.wind.steady_north_m_s = speed * std::cos(from);
  c.sim.wind.steady_east_m_s = speed * std::sin(from);
  c.sim.wind.turbulence_sigma_m_s = u(0.0, 0.3);
  c.sim.wind.gust_max_m_s = u(0.0, 1.5);
  c.sim.request_delay_us = s_to_us(u(0.5, 4.0));
  return c;
}

// The largest tick-to-tick horizontal acceleration of the flight logic's setpoints, once the FC
// follows them (before, they are the vehicle's own position: its noise, not a command).
double max_setpoint_accel_m_s2(const RunResult& r) {
  double worst = 0.0;
  for (std::size_t i = 2; i < r.trajectory.size(); ++i) {
    const TrajectorySample &a = r.trajectory[i - 2], &b = r.trajectory[i - 1], &c = r.trajectory[i];
    if (!a.setpoint_ned_m || !b.setpoint_ned_m || !c.setpoint_ned_m) continue;
    if (b.setpoint_at_vehicle || c.setpoint_at_vehicle) continue;
    const double dt1 = us_to_s(b.t_loop_us - a.t_loop_us), dt2 = us_to_s(c.t_loop_us - b.t_loop_us);
    if (dt1 <= 0 || dt2 <= 0) continue;
    const Eigen::Vector2d v1 = (*b.setpoint_ned_m - *a.setpoint_ned_m).head<2>() / dt1;
    const Eigen::Vector2d v2 = (*c.setpoint_ned_m - *b.setpoint_ned_m).head<2>() / dt2;
    worst = std::max(worst, (v2 - v1).norm() / dt2);
  }
  return worst;
}

void expect_safe_and_within_the_bounds(const SimConfig& config, const std::string& scenario,
                                       std::uint64_t seed) {
  RunOutputs outputs;  // the trajectory kept: the setpoints are checked from it
  const RunResult r = run_simulation(config, scenario, 0, seed, outputs);
  const double bound = config.flight.controller.max_accel_m_s2();
  const double accel = max_setpoint_accel_m_s2(r);
  std::printf("seed %llu: %s (%s), max tilt %.1f° in %s, setpoint accel %.3f m/s² (bound %.3f)\n",
              static_cast<unsigned long long>(seed), to_string(r.outcome), r.reason.c_str(),
              r.max_tilt_deg, r.max_tilt_state.c_str(), accel, bound);
  EXPECT_NE(r.outcome, RunOutcome::kUnsafe) << "seed " << seed << ": " << r.reason;
  EXPECT_LE(r.max_tilt_deg, 10.0) << "seed " << seed << " in " << r.max_tilt_state;
  EXPECT_LE(accel, bound + 1e-6) << "seed " << seed;
  EXPECT_GT(r.trajectory.size(), 100U) << "seed " << seed;
}

TEST(ClosedLoopProperty, RandomGustsAndFaultsNeverMakeALandingUnsafeOrTilting) {
  // GIVEN landings with gusts, occlusions, camera stalls and link losses drawn per seed
  for (std::uint64_t seed : {101, 102, 103, 104}) {
    // WHEN each is flown THEN it ends safely, within 10°, its setpoints within the bound
    expect_safe_and_within_the_bounds(random_landing(seed), "landing-gusts", seed);
  }
}

TEST(ClosedLoopProperty, RandomWindNeverMakesATakeOffUnsafeOrTilting) {
  // GIVEN take-offs in a steady wind from a random direction with gusts, drawn per seed
  for (std::uint64_t seed : {201, 202, 203}) {
    // WHEN each is flown THEN it ends safely, within 10°, its setpoints within the bound
    expect_safe_and_within_the_bounds(random_takeoff(seed), "takeoff-wind", seed);
  }
}

}  // namespace
}  // namespace vtol
