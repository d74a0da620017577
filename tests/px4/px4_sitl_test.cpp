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

// Bounds: the end-to-end chain against the real PX4, not its precision. PX4 SITL's own hold
// circles its setpoint by 0.3-1.2 m (a heading-error toilet bowl, README: What PX4 does), so
// with our tight bounds one run in five fails by PX4's wander alone (campaign, seeds
// 3000-3019); the targets are the campaign's figures, these are that wander plus a margin.
// The tilt net is the judge's too: PX4's climb tilts past the source design's 10° in about one
// take-off in twenty (13.1°, 14.9° seen), which the campaign counts and this chain test does not.
constexpr double kPx4WanderBound_m = 1.5;
constexpr double kPx4TiltBound_deg = 15.0;

JudgeOptions px4_judge() {
  JudgeOptions judge;
  judge.max_tilt_deg = kPx4TiltBound_deg;
  return judge;
}

RunResult run(const SimConfig& config, const std::string& scenario, std::uint64_t seed,
              std::string* log) {
  RunOutputs outputs;
  outputs.keep_trajectory = false;
  return run_simulation(config, scenario, 0, seed, outputs, px4_judge(),
                        [log](const std::string& line) { *log += line + "\n"; });
}

TEST(Px4Sitl, LandingFromUpTo2mOffLandsOnThePadAndPx4Disarms) {
  // GIVEN PX4 hovering in AUTO.LOITER at 5 m, up to 2 m off the pad
  const SimConfig config = px4_config("landing");
  // WHEN the ground station's NAV_LAND reaches the daemon
  std::string log;
  const RunResult r = run(config, "landing", 1, &log);
  // THEN PX4 follows our setpoints down, the last centimetres in its AUTO.LAND, touches down
  // near the pad and disarms (the run ends in standby), never tilting past its own net
  ASSERT_TRUE(r.touchdown_error_m) << r.reason << "\n" << log;
  EXPECT_LE(*r.touchdown_error_m, kPx4WanderBound_m) << r.reason << "\n" << log;
  EXPECT_NE(log.find("landed and disarmed"), std::string::npos) << log;
  EXPECT_LE(r.max_tilt_deg, kPx4TiltBound_deg) << log;
}

TEST(Px4Sitl, TakeOffFromThePadReachesH1AndHandsBack) {
  // GIVEN PX4 standing disarmed on the pad
  const SimConfig config = px4_config("takeoff");
  // WHEN the ground station's NAV_TAKEOFF reaches the daemon
  std::string log;
  const RunResult r = run(config, "takeoff", 1, &log);
  // THEN we take OFFBOARD, arm, climb to h1 over the pad and hand back to PX4's hold
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.reason << "\n" << log;
  ASSERT_TRUE(r.final_drift_m) << r.reason << "\n" << log;
  EXPECT_LE(*r.final_drift_m, kPx4WanderBound_m) << log;
  EXPECT_LE(r.max_tilt_deg, kPx4TiltBound_deg) << log;
}

}  // namespace
}  // namespace vtol
