// The real PX4 (SITL with SIH physics, ../shared/px4-sitl) as vehicle and flight controller:
// one landing and one take-off, the daemon's real loop talking to it over UDP, judged on SIH's
// ground truth. Registered only when the package exists (tests/CMakeLists.txt), labelled px4;
// the 20-run campaigns are tools/px4-campaign.sh (README, Simulator → PX4 SITL).
#include <gtest/gtest.h>

#include "support/test_support.hpp"
#include "vtolpilot/sim/scenario.hpp"

namespace vtol {
namespace {

SimConfig px4_config(const std::string& scenario) {
  Expected<SimConfig> c = load_config(test::source_dir() + "/config/sim.xml");
  EXPECT_TRUE(c) << (c ? "" : c.error().message);
  SimConfig config = c ? *c : SimConfig{};
  find_scenario(scenario)->apply(config);
  config.sim.flight_stack = "px4-sitl";
  config.sim.px4.dir = VTOL_PX4_SITL_DIR;
  return config;
}

RunResult run(const SimConfig& config, const std::string& scenario, std::uint64_t seed) {
  RunOutputs outputs;
  outputs.keep_trajectory = false;
  std::string log;
  RunResult r = run_simulation(config, scenario, 0, seed, outputs, {},
                               [&log](const std::string& line) { log += line + "\n"; });
  if (r.outcome != RunOutcome::kLanded && r.outcome != RunOutcome::kReached) {
    ADD_FAILURE() << "the run's log:\n" << log;
  }
  return r;
}

TEST(Px4Sitl, LandingFromUpTo2mOffLandsOnThePadAndPx4Disarms) {
  // GIVEN PX4 hovering in AUTO.LOITER at 5 m, up to 2 m off the pad
  const SimConfig config = px4_config("landing");
  // WHEN the ground station's NAV_LAND reaches the daemon
  const RunResult r = run(config, "landing", 1);
  // THEN PX4 follows our setpoints down onto the pad (within its radius: PX4 SITL's estimate
  // wanders by 0.3 m rms, so the 0.20 m target is the campaign's figure, not asserted here),
  // disarms, and we are back in standby, never tilting past 10°
  EXPECT_EQ(r.outcome, RunOutcome::kLanded) << r.reason;
  ASSERT_TRUE(r.touchdown_error_m) << r.reason;
  EXPECT_LE(*r.touchdown_error_m, 0.75) << r.reason;
  EXPECT_LE(r.max_tilt_deg, 10.0);
}

TEST(Px4Sitl, TakeOffFromThePadReachesH1AndHandsBack) {
  // GIVEN PX4 standing disarmed on the pad
  const SimConfig config = px4_config("takeoff");
  // WHEN the ground station's NAV_TAKEOFF reaches the daemon
  const RunResult r = run(config, "takeoff", 1);
  // THEN we take OFFBOARD, arm, climb to h1 over the pad and hand back to PX4's hold
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.reason;
  ASSERT_TRUE(r.final_drift_m) << r.reason;
  EXPECT_LE(*r.final_drift_m, 0.75);  // still over the pad
  EXPECT_LE(r.max_tilt_deg, 10.0);
}

}  // namespace
}  // namespace vtol
