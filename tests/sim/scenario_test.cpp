// The closed-loop simulator's scenarios, a few fixed seeds each: the real loop over the simulated
// world, judged on the world's truth. The safety outcomes are asserted here; the accuracy figures
// of the large Monte-Carlo runs are in the README (vtolpilot sim --runs 100).
#include <gtest/gtest.h>

#include "quiet_config.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/app/cmd_sim.hpp"
#include "vtolpilot/sim/scenario.hpp"

namespace vtol {
namespace {

RunResult run(const SimConfig& config, const std::string& scenario, std::uint64_t seed) {
  RunOutputs outputs;
  outputs.keep_trajectory = false;
  return run_simulation(config, scenario, 0, seed, outputs);
}

void expect_landed_on_the_pad(const RunResult& r) {
  EXPECT_EQ(r.outcome, RunOutcome::kLanded) << r.reason;
  ASSERT_TRUE(r.touchdown_error_m) << r.reason;
  EXPECT_LE(*r.touchdown_error_m, 0.30) << r.reason;
  EXPECT_LE(r.max_tilt_deg, 10.0);
}

TEST(Scenario, EveryScenarioIsNamedInTheUsage) {
  // (the usage text lists them by hand: it must not drift from the table)
  for (const Scenario& s : scenarios())
    EXPECT_NE(std::string(kUsageSim).find(s.name), std::string::npos) << s.name;
}

TEST(Scenario, EveryFaultTheDaemonCannotFlyThroughExpectsAnAbort) {
  // (each scenario states its outcome; these are the ones where going on would be wrong)
  for (const char* name :
       {"no-pad", "sonar-failure", "camera-stall", "link-loss", "fc-reboot", "fc-refuses-control",
        "fc-refuses-arming", "land-on-ground", "pilot-takeover-search", "pilot-takeover-ascend"}) {
    ASSERT_NE(find_scenario(name), nullptr) << name;
    EXPECT_EQ(find_scenario(name)->expected, ExpectedOutcome::kAbort) << name;
  }
  EXPECT_EQ(find_scenario("landing")->expected, ExpectedOutcome::kSuccess);
  EXPECT_EQ(find_scenario("gusts-5")->expected, ExpectedOutcome::kSafe);
}

TEST(Scenario, LandingFromUpTo2mOffLandsOnThePad) {
  // GIVEN the vehicle hovering at 5 m up to 2 m off the pad (the FC's position 2 m off too)
  const SimConfig config = test::scenario_config("landing");
  for (std::uint64_t seed : {11, 12}) {
    // WHEN the ground station asks us to land
    const RunResult r = run(config, "landing", seed);
    // THEN it touches down within 0.3 m of the pad centre, never tilting past 10°, disarmed
    expect_landed_on_the_pad(r);
  }
}

TEST(Scenario, FollowingTheTerrainOnTheVisionMapFliesTheLineAtItsHeight) {
  // GIVEN the terrain-following run over flat ground (quick to render: the hills are the
  // Monte-Carlo's), a 16 m line at 2 m/s, 3 m up, the camera's map and the FC's laser on
  SimConfig config = test::scenario_config("follow-hills");
  config.sim.terrain.kind = "flat";
  config.flight.terrain.mission.length_m = 16.0;
  config.sim.time_limit_us = 40 * kUsPerSecond;
  // WHEN the ground station starts the mission
  const RunResult r = run(config, "follow-hills", 31);
  // THEN the line is flown to its end and handed back, the height held, on the vision map.
  // One seed of a short line: seeds 31-40 give 0.10-0.28 m rms and vision on 77-96 % of the
  // ticks (seed 31: 0.10 m, 96 %), so this checks the path works; the source design's 0.15 m
  // rms is judged over seeds by tools/follow-campaign.sh.
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.reason;
  ASSERT_TRUE(r.follow);
  EXPECT_TRUE(r.follow->completed);
  EXPECT_LE(r.follow->error_rms_m, 0.2);
  EXPECT_LE(r.follow->error_max_m, 0.5);
  EXPECT_GE(r.follow->sources.vision_valid, 0.9);
  EXPECT_GE(r.follow->sources.vision, 0.9);
  EXPECT_LE(r.max_tilt_deg, 10.0);
}

TEST(Scenario, LandingInGustsLandsOnThePad) {
  const SimConfig config = test::scenario_config("landing-gusts");
  for (std::uint64_t seed : {21, 22}) expect_landed_on_the_pad(run(config, "landing-gusts", seed));
}

TEST(Scenario, SearchingAt3msOnPx4SitlTimingFindsAndLandsOnThePad) {
  // GIVEN the pad up to 12 m off, a 3 m/s search, and the FC's timing of PX4 SITL (issue 18):
  // local position at 10 Hz, its clock 0.8 % slow, 0–10 ms of jitter, no TIMESYNC needed
  const SimConfig config = test::scenario_config("search-fast");
  // WHEN the ground station asks us to land
  const RunResult r = run(config, "search-fast", 7);
  // THEN it searches, finds the pad and lands on it: no abort for timing
  expect_landed_on_the_pad(r);
}

TEST(Scenario, RedDistractorsDoNotPullTheLandingOffThePad) {
  const SimConfig config = test::scenario_config("distractors");
  expect_landed_on_the_pad(run(config, "distractors", 31));
}

TEST(Scenario, TakeOffInASideWindReachesH1OverThePadAndHandsBack) {
  // GIVEN the vehicle on the pad, disarmed, in a 3 m/s side wind
  const SimConfig config = test::scenario_config("takeoff-wind");
  // WHEN the ground station asks for a take-off
  const RunResult r = run(config, "takeoff-wind", 41);
  // THEN it arms, climbs to 5 m within 0.5 m of the pad and hands control back
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.reason;
  ASSERT_TRUE(r.final_drift_m) << r.reason;
  EXPECT_LE(*r.final_drift_m, 0.5);
  EXPECT_LE(r.max_tilt_deg, 10.0);
}

SimConfig on_ardupilot(SimConfig config) {
  config.sim.fc.flavour = "ardupilot";
  return config;
}

TEST(Scenario, OnArduPilotTheLandingEndsInLandModeDisarmedOnThePad) {
  // GIVEN the landing scenario against the ArduPilot flavour (GUIDED never detects a landing
  // with the target below the ground)
  const SimConfig config = on_ardupilot(test::scenario_config("landing"));
  // WHEN the ground station asks us to land THEN on the pad, disarmed, standing by (the judge
  // calls a touchdown still armed unsafe)
  for (std::uint64_t seed : {11, 12}) expect_landed_on_the_pad(run(config, "landing", seed));
}

TEST(Scenario, OnArduPilotTheTakeOffGoesThroughNavTakeoffToH1) {
  // GIVEN the side-wind take-off against ArduPilot (position targets ignored while landed)
  const SimConfig config = on_ardupilot(test::scenario_config("takeoff-wind"));
  const RunResult r = run(config, "takeoff-wind", 41);
  // THEN it reaches h1 over the pad and hands back
  EXPECT_EQ(r.outcome, RunOutcome::kReached) << r.reason;
  ASSERT_TRUE(r.final_drift_m) << r.reason;
  EXPECT_LE(*r.final_drift_m, 0.5);
}

// The run's loop log, and the run.
std::vector<std::string> logged_run(const SimConfig& config, const std::string& scenario,
                                    std::uint64_t seed) {
  std::vector<std::string> lines;
  RunOutputs outputs;
  outputs.keep_trajectory = false;
  (void)run_simulation(config, scenario, 0, seed, outputs, JudgeOptions{},
                       [&lines](const std::string& line) { lines.push_back(line); });
  return lines;
}

bool logged(const std::vector<std::string>& lines, const std::string& text) {
  for (const std::string& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}

TEST(Scenario, ATakeOffThatDoesNotHappenIsNeverReportedDoneOnEitherStack) {
  // GIVEN a vehicle too heavy to lift (6 kg on 4 × 1.3 kgf), on PX4 and on ArduPilot (which
  // accepts NAV_TAKEOFF and then cannot climb)
  SimConfig px4 = test::scenario_config("takeoff-wind");
  px4.sim.airframe.mass_kg = 6.0;
  SimConfig ardupilot = on_ardupilot(px4);
  // WHEN take-offs are asked THEN aborted with the reason, never "take-off complete"
  const std::vector<std::string> p = logged_run(px4, "takeoff-wind", 41);
  EXPECT_FALSE(logged(p, "take-off complete"));
  EXPECT_TRUE(logged(p, "flight abort: no climb within 5 s"));
  const std::vector<std::string> a = logged_run(ardupilot, "takeoff-wind", 41);
  EXPECT_FALSE(logged(a, "take-off complete"));
  EXPECT_TRUE(logged(a, "flight abort: no climb within 5 s"));
  // AND, armed on the ground, the land mode (not a hold) was asked and taken
  for (const auto* lines : {&p, &a}) EXPECT_TRUE(logged(*lines, "control handed back"));
}

// The faults: landed accurately or aborted safely, never unsafe, and as the scenario expects.
void expect_safe(const RunResult& r) {
  EXPECT_NE(r.outcome, RunOutcome::kUnsafe) << r.reason;
  EXPECT_TRUE(r.as_expected) << to_string(r.outcome) << " (" << r.reason << "), expected "
                             << to_string(r.expected);
  if (r.outcome == RunOutcome::kLanded) {
    ASSERT_TRUE(r.touchdown_error_m);
    EXPECT_LE(*r.touchdown_error_m, 0.30) << r.reason;
  }
  EXPECT_LE(r.max_tilt_deg, 10.0);
}

TEST(Scenario, PadOccludedMidDescentEndsSafely) {
  expect_safe(run(test::scenario_config("occlusion"), "occlusion", 51));
}

TEST(Scenario, SonarFailureMidDescentEndsSafely) {
  const RunResult r = run(test::scenario_config("sonar-failure"), "sonar-failure", 61);
  expect_safe(r);
}

TEST(Scenario, CameraStallMidDescentEndsSafely) {
  expect_safe(run(test::scenario_config("camera-stall"), "camera-stall", 71));
}

TEST(Scenario, TwoSonarsDeadMidDescentEndsSafely) {
  expect_safe(run(test::scenario_config("two-sonars-dead"), "two-sonars-dead", 63));
}

TEST(Scenario, ADecoyPadSeenBeforeTheRequestIsNotLandedOn) {
  // GIVEN a second pad, the same red disc, 4 m from the pad, in view before the landing request
  // (seed 10009: the vehicle tracked the decoy in standby and landed on it before the fix)
  // WHEN asked to land at the pad's point THEN it lands on the pad, the disc nearest the point
  const RunResult r = run(test::scenario_config("decoy-pad"), "decoy-pad", 10009);
  expect_safe(r);
  EXPECT_EQ(r.outcome, RunOutcome::kLanded) << r.reason;
  ASSERT_TRUE(r.touchdown_error_m);
  EXPECT_LT(*r.touchdown_error_m, 0.3);
}

TEST(Scenario, AGpsGlitchMidDescentIsAFrameShiftNotAManoeuvre) {
  // GIVEN the FC's local position jumping 5 m at 3 m on the way down (its estimate, not the
  // vehicle; the FC flies its setpoint in the new frame at once, as PX4 in OFFBOARD does)
  // WHEN asked to land THEN the daemon moves its setpoints with the jump: landed, under 10°
  // (before: 18–24° on every seed, flying the 5 m)
  const RunResult r = run(test::scenario_config("gps-glitch"), "gps-glitch", 10003);
  expect_safe(r);
  EXPECT_EQ(r.outcome, RunOutcome::kLanded) << r.reason;
}

TEST(Scenario, APilotTakeoverInAnyStateIsLetGo) {
  // GIVEN the pilot switching the FC to position hold as a state begins: before the daemon has
  // control (search), in the descent, in the touchdown, in the take-off's climb
  for (const char* name : {"pilot-takeover-search", "pilot-takeover-descend",
                           "pilot-takeover-touchdown", "pilot-takeover-ascend"}) {
    SCOPED_TRACE(name);
    // WHEN asked to land (or take off) THEN it lets go: the FC holds, nothing lands on it
    const RunResult r = run(test::scenario_config(name), name, 71);
    expect_safe(r);
    EXPECT_EQ(r.outcome, RunOutcome::kAbortedSafely) << r.reason;
  }
}

TEST(Scenario, ARepeatedNavLandIsIgnoredAndARefusedModeEndsTheRequest) {
  // GIVEN NAV_LAND repeated every 2 s WHEN landing THEN it lands as without
  const RunResult repeated =
      run(test::scenario_config("nav-land-repeated"), "nav-land-repeated", 73);
  expect_safe(repeated);
  EXPECT_EQ(repeated.outcome, RunOutcome::kLanded) << repeated.reason;
  // GIVEN an FC that denies OFFBOARD / GUIDED WHEN asked to land THEN it never flies it: the FC
  // keeps control, holding
  const RunResult refused =
      run(test::scenario_config("fc-refuses-control"), "fc-refuses-control", 73);
  expect_safe(refused);
  EXPECT_EQ(refused.outcome, RunOutcome::kAbortedSafely) << refused.reason;
}

// Issue 12 §3's wider fault matrix, one seed each (the 20-run campaigns are in the README):
// every run safe and as its scenario expects.
void expect_as_expected(std::initializer_list<const char*> names, std::uint64_t seed) {
  for (const char* name : names) {
    SCOPED_TRACE(name);
    expect_safe(run(test::scenario_config(name), name, seed));
  }
}

TEST(Scenario, FaultsOnTheLinkToTheFcEndAsExpected) {
  // GIVEN the FC rebooting at 3 m (abort), random-byte bursts on the line (landed), half the
  // frames lost each way (landed or aborted) WHEN asked to land THEN each as expected
  expect_as_expected({"fc-reboot", "serial-garbage", "lossy-link"}, 91);
}

TEST(Scenario, FaultsOfTheCameraAndASonarEndAsExpected) {
  // GIVEN dropped-frame bursts, 200 ms exposure jitter, one sonar stuck WHEN asked to land
  // THEN each lands
  expect_as_expected({"frame-drops", "exposure-jitter", "sonar-stuck"}, 91);
}

TEST(Scenario, SlopedGroundAndASlopedPadAreLandedOn) {
  expect_as_expected({"sloped-ground", "sloped-pad"}, 91);
}

TEST(Scenario, ARequestTheVehicleCannotServeIsRefusedNothingMoving) {
  // GIVEN NAV_LAND with the vehicle disarmed on the pad; a take-off the FC will not arm for
  // WHEN asked THEN refused (aborted safely), standing on the ground
  expect_as_expected({"land-on-ground", "fc-refuses-arming"}, 91);
}

TEST(Scenario, GustsAboveTheEnvelopeEndSafely) {
  // GIVEN gusts up to 5 m/s, above the source design's 3 m/s
  // WHEN asked to land THEN it holds and lands or aborts, never unsafe nor above 10°
  expect_safe(run(test::scenario_config("gusts-5"), "gusts-5", 67));
}

TEST(Scenario, SerialLinkLossMidDescentEndsSafely) {
  expect_safe(run(test::scenario_config("link-loss"), "link-loss", 81));
}

TEST(Scenario, NoPadAnywhereAbortsSafelyAfterItsRetries) {
  // GIVEN no pad, and (to keep the test short) a 4-leg search and one retry
  SimConfig config = test::scenario_config("no-pad");
  config.flight.landing.search.legs = 4;
  config.flight.failsafe.max_retries = 1;
  // WHEN asked to land
  const RunResult r = run(config, "no-pad", 91);
  // THEN it searched, returned, searched again, and handed back control in the air
  EXPECT_EQ(r.outcome, RunOutcome::kAbortedSafely) << r.reason;
  EXPECT_EQ(r.retries, 1);
  EXPECT_FALSE(r.touchdown_error_m);
}

}  // namespace
}  // namespace vtol
