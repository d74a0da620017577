// A take-off that did not happen is never reported done: ascend and hover check that the FC is
// armed and the vehicle climbs; on ArduPilot NAV_TAKEOFF starts it and the position targets
// wait until it is airborne.
#include <gtest/gtest.h>

#include "flight_world.hpp"

namespace vtol {
namespace {

using test::World;

World on_the_pad(FcStack stack) {
  World w;
  w.p_ned = Eigen::Vector3d(0, 0, -0.3);
  w.fc.armed = false;
  w.fc.guided = false;
  w.fc.landed = LandedState::kOnGround;
  w.fc.stack = stack;
  w.sonar_min_height_m = 0.6;
  w.obey_commands = true;
  w.start = default_start(LandingOptions{}, Eigen::Vector3d::Zero());
  return w;
}

FlightOutput to_ascend(FlightLogic& logic, World& w) {
  test::run_ticks(logic, w, 3);
  w.request = FlightRequest::kTakeoff;
  logic.step(w.input());
  return test::run_to_state(logic, w, FlightState::kAscend, 50);
}

TEST(TakeoffChecks, DisarmedByTheFcDuringTheAscentAbortsNeverComplete) {
  // GIVEN a PX4 take-off climbing
  FlightLogic logic{FlightOptions{}};
  World w = on_the_pad(FcStack::kPx4);
  ASSERT_EQ(to_ascend(logic, w).state, FlightState::kAscend);
  test::run_ticks(logic, w, 10);
  // WHEN the FC disarms (its own failsafe, say)
  w.fc.armed = false;
  w.obey_commands = false;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  // THEN abort with the reason, never "take-off complete"
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_event(out, "flight abort: disarmed by the flight controller"));
  EXPECT_FALSE(test::has_event(test::run_ticks(logic, w, 100), "take-off complete"));
}

TEST(TakeoffChecks, NoClimbWithinTheTimeoutAbortsIntoTheLandMode) {
  // GIVEN an armed vehicle that stays on the pad whatever the setpoints say
  FlightLogic logic{FlightOptions{}};
  World w = on_the_pad(FcStack::kPx4);
  ASSERT_EQ(to_ascend(logic, w).state, FlightState::kAscend);
  w.follow = false;
  w.v_ned.setZero();
  // WHEN climb_timeout (5 s) passes
  int ticks = 0;
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kAbort, 100, &ticks);
  // THEN abort "no climb", and, armed on the ground, the land mode rather than a hold
  EXPECT_TRUE(test::has_event(out, "flight abort: no climb within 5 s"));
  EXPECT_LE(ticks, 50);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kLandMode));
  EXPECT_FALSE(test::has_command(out, FlightCommand::kHandBack));
}

TEST(TakeoffChecks, DisarmedInHoverAborts) {
  FlightLogic logic{FlightOptions{}};
  World w = on_the_pad(FcStack::kPx4);
  to_ascend(logic, w);
  ASSERT_EQ(test::run_to_state(logic, w, FlightState::kHover, 300).state, FlightState::kHover);
  w.obey_commands = false;
  w.fc.armed = false;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_TRUE(test::has_event(out, "flight abort: disarmed by the flight controller"));
}

TEST(TakeoffChecks, ArduPilotGetsNavTakeoffAndNoTargetsUntilAirborne) {
  // GIVEN ArduPilot on the pad
  FlightLogic logic{FlightOptions{}};
  World w = on_the_pad(FcStack::kArduPilot);
  test::run_ticks(logic, w, 3);
  w.request = FlightRequest::kTakeoff;
  // WHEN the take-off goes through arming: no position targets meanwhile
  FlightOutput out;
  for (int i = 0; i < 50 && out.state != FlightState::kAscend; ++i) {
    out = logic.step(w.input());
    w.apply(out);
    EXPECT_FALSE(out.setpoint) << to_string(out.state);
  }
  // THEN entering the ascent, NAV_TAKEOFF to h1 (5 m) above home
  ASSERT_EQ(out.state, FlightState::kAscend);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kTakeoff));
  EXPECT_DOUBLE_EQ(out.takeoff_altitude_m, 5.0);
  // AND still no targets while its land detector says on the ground; NAV_TAKEOFF again each s
  out = test::run_ticks(logic, w, 10);
  EXPECT_FALSE(out.setpoint);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kTakeoff));
  // WHEN its own take-off lifts it to 1.2 m and it says taking off
  w.p_ned.z() = -1.2;
  w.fc.landed = LandedState::kTakingOff;
  w.obey_commands = false;
  out = logic.step(w.input());
  w.apply(out);
  // THEN targets resume from where it is (not back down at the pad)
  ASSERT_TRUE(out.setpoint);
  EXPECT_NEAR(out.setpoint->p_ned_m.z(), -1.2, 0.16);
  // AND it goes on to h1 and completes, armed
  w.fc.landed = LandedState::kInAir;
  out = test::run_to_state(logic, w, FlightState::kHandBack, 400);
  EXPECT_TRUE(test::has_event(out, "take-off complete"));
}

TEST(TakeoffChecks, ArduPilotThatIgnoresNavTakeoffAbortsAfterClimbTimeout) {
  // GIVEN an ArduPilot that never leaves the ground (and disarms after 10 s by DISARM_DELAY)
  FlightLogic logic{FlightOptions{}};
  World w = on_the_pad(FcStack::kArduPilot);
  ASSERT_EQ(to_ascend(logic, w).state, FlightState::kAscend);
  // WHEN 5 s pass THEN abort, never complete
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kAbort, 60);
  EXPECT_TRUE(test::has_event(out, "no climb within 5 s"));
}

}  // namespace
}  // namespace vtol
