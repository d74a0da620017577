// How a landing ends on each flight stack: PX4 refuses DISARM until its land detector decides
// and disarms by itself; ArduPilot is switched to LAND for the final centimetres; the land mode
// instead of any hand-back while armed on the ground.
#include <gtest/gtest.h>

#include "flight_world.hpp"

namespace vtol {
namespace {

using test::World;

// Touched down over the pad, in the disarm state, on the given stack; the FC's land detector
// still undecided.
class LandingFinish : public ::testing::Test {
 protected:
  void land_on(FcStack stack) {
    w.fc.stack = stack;
    test::engage_landing(logic, w);
    test::run_to_state(logic, w, FlightState::kTouchdown, 300);
    const FlightOutput out = test::run_blind_to_state(logic, w, FlightState::kDisarm, 300);
    ASSERT_EQ(out.state, FlightState::kDisarm);
  }
  FlightLogic logic{test::quick_options()};
  World w;
};

TEST_F(LandingFinish, Px4WaitsForItsLandDetectorAndTakesTemporarilyRejectedAsNotYet) {
  // GIVEN PX4 down, its land detector undecided
  land_on(FcStack::kPx4);
  // WHEN a DISARM refusal "temporarily rejected" arrives (e.g. from before)
  w.fc.command_denied = true;
  w.fc.denied_command = FcCommand::kDisarm;
  w.fc.denied_result = 1;
  FlightOutput out = test::run_ticks(logic, w, 1);
  w.fc.command_denied = false;
  // THEN no abort, and no DISARM while the detector has not decided
  EXPECT_EQ(out.state, FlightState::kDisarm);
  out = test::run_ticks(logic, w, 15);
  EXPECT_FALSE(test::has_command(out, FlightCommand::kDisarm));
  // WHEN it says on-ground THEN DISARM goes out
  w.fc.landed = LandedState::kOnGround;
  out = test::run_until(
      logic, w, [](const FlightOutput& o) { return test::has_command(o, FlightCommand::kDisarm); },
      15);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kDisarm));
  // AND when it disarms (its COM_DISARM_LAND or our DISARM) the landing ends handed back
  w.fc.armed = false;
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(test::has_event(out, "landed and disarmed"));
  EXPECT_TRUE(test::has_command(out, FlightCommand::kHandBack));
}

TEST_F(LandingFinish, Px4StillArmedAfterLandModeDelayGetsAutoLand) {
  land_on(FcStack::kPx4);
  // WHEN its detector stays undecided for land_mode_delay (1 s)
  int ticks = 0;
  const FlightOutput out = test::run_until(
      logic, w,
      [](const FlightOutput& o) { return test::has_command(o, FlightCommand::kLandMode); }, 100,
      &ticks);
  // THEN its land mode is asked for
  EXPECT_TRUE(test::has_command(out, FlightCommand::kLandMode));
  EXPECT_EQ(ticks, 10);
}

TEST_F(LandingFinish, ArduPilotIsSwitchedToLandAndDisarmsItself) {
  // GIVEN ArduPilot down in GUIDED, its land detector never deciding there
  land_on(FcStack::kArduPilot);
  // WHEN the next tick comes THEN LAND is asked for, not DISARM
  FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kLandMode));
  EXPECT_FALSE(test::has_command(out, FlightCommand::kDisarm));
  // WHEN it is in LAND (out of GUIDED) THEN that is no pilot takeover: still waiting
  w.fc.guided = false;
  w.fc.land_mode = true;
  out = test::run_ticks(logic, w, 10);
  EXPECT_EQ(out.state, FlightState::kDisarm);
  // WHEN LAND detects the landing and disarms THEN landed and disarmed
  w.fc.landed = LandedState::kOnGround;
  w.fc.armed = false;
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(test::has_event(out, "landed and disarmed"));
}

TEST_F(LandingFinish, AnotherModeWhileDisarmingIsThePilot) {
  land_on(FcStack::kArduPilot);
  test::run_ticks(logic, w, 1);
  // WHEN the FC leaves GUIDED for something else than its land mode
  w.fc.guided = false;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(test::has_event(out, "pilot took over"));
}

TEST_F(LandingFinish, AnAbortArmedOnTheGroundAsksForTheLandModeNotAHold) {
  // GIVEN down and armed, the FC saying on-ground
  land_on(FcStack::kPx4);
  w.fc.landed = LandedState::kOnGround;
  // WHEN an abort is requested
  w.request = FlightRequest::kAbort;
  FlightOutput out = logic.step(w.input());
  w.apply(out);
  // THEN the land mode, no hand-back, and again while it has not taken
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kLandMode));
  EXPECT_FALSE(test::has_command(out, FlightCommand::kHandBack));
  out = test::run_ticks(logic, w, 10);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kLandMode));
  // WHEN the FC is in its land mode THEN control is with it
  w.fc.guided = false;
  w.fc.land_mode = true;
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
}

}  // namespace
}  // namespace vtol
