// The take-off state machine on scripted inputs: arm (only with a pad fix), ascend over the pad
// to h1, hover, hand back, standby.
#include <gtest/gtest.h>

#include "flight_world.hpp"

namespace vtol {
namespace {

using test::World;

// On the pad, disarmed, the flight controller in the pilot's mode; the sonars blind below 0.6 m.
World on_the_pad() {
  World w;
  w.p_ned = Eigen::Vector3d(0, 0, -0.3);
  w.fc.armed = false;
  w.fc.guided = false;
  w.fc.landed = LandedState::kOnGround;
  w.sonar_min_height_m = 0.6;
  w.obey_commands = true;
  w.start = default_start(LandingOptions{}, Eigen::Vector3d::Zero());
  return w;
}

// Each test starts on the pad, in a world of its own.
class TakeoffOnThePad : public ::testing::Test {
 protected:
  FlightLogic logic{FlightOptions{}};
  World w = on_the_pad();
};

FlightOutput request_takeoff(FlightLogic& logic, World& w) {
  test::run_ticks(logic, w, 3);  // the pad filter gets its fixes
  w.request = FlightRequest::kTakeoff;
  const FlightOutput out = logic.step(w.input());
  w.apply(out);
  return out;
}

TEST_F(TakeoffOnThePad, NeverArmsWithoutAPadFix) {
  // GIVEN the vehicle on the ground with no pad in view
  w.pad_visible = false;
  // WHEN take-off is requested THEN it is refused, nothing is sent
  const FlightOutput out = request_takeoff(logic, w);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(out.commands.empty());
  EXPECT_TRUE(test::has_event(out, "take-off refused: no pad fix"));
}

TEST_F(TakeoffOnThePad, RefusedInTheAir) {
  w.obey_commands = false;
  w.fc.landed = LandedState::kInAir;
  const FlightOutput out = request_takeoff(logic, w);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(test::has_event(out, "take-off refused: not on the ground"));
}

TEST_F(TakeoffOnThePad, AsksForControlThenArmsThenAscends) {
  // GIVEN the vehicle on the pad with a fix, and a flight controller that is slow to arm
  w.obey_commands = false;
  // WHEN take-off is requested
  FlightOutput out = request_takeoff(logic, w);
  // THEN it streams setpoints on the ground, then asks for control and arming together
  EXPECT_EQ(out.state, FlightState::kArm);
  ASSERT_TRUE(out.setpoint);
  EXPECT_NEAR(out.setpoint->p_ned_m.z(), -0.3, 1e-9);
  EXPECT_TRUE(out.commands.empty());
  out = test::run_until(
      logic, w, [](const FlightOutput& o) { return !o.commands.empty(); }, 10);
  ASSERT_EQ(out.commands.size(), 2u);
  EXPECT_EQ(out.commands[0], FlightCommand::kRequestControl);
  EXPECT_EQ(out.commands[1], FlightCommand::kArm);
  w.fc.guided = true;
  // AND repeats the arm request every second until armed
  EXPECT_FALSE(test::has_command(test::run_ticks(logic, w, 9), FlightCommand::kArm));
  EXPECT_TRUE(test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kArm));
  w.fc.armed = true;
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kAscend);
  EXPECT_TRUE(test::has_event(out, "flight ascend: armed"));
}

TEST_F(TakeoffOnThePad, ArmTimeoutAborts) {
  w.obey_commands = false;
  request_takeoff(logic, w);
  w.fc.guided = true;
  // WHEN the flight controller does not arm within arm_timeout (5 s)
  int ticks = 0;
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kAbort, 100, &ticks);
  // THEN abort, handing control back
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_EQ(ticks, 50);
  EXPECT_TRUE(test::has_event(out, "flight abort: not armed"));
  EXPECT_TRUE(test::has_command(out, FlightCommand::kHandBack));
}

TEST_F(TakeoffOnThePad, PadLostBeforeArmingAborts) {
  w.obey_commands = false;
  request_takeoff(logic, w);
  // WHEN the pad fix times out before the flight controller armed
  w.pad_visible = false;
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kAbort, 30);
  EXPECT_TRUE(test::has_event(out, "no pad fix, not arming"));
}

TEST_F(TakeoffOnThePad, ClimbsOverThePadToH1HoversAndHandsBack) {
  // GIVEN the pad filling the view below 1 m (no fixes there), and a crosswind drift of the
  // vehicle: every tick it is blown 2 cm east of where the setpoint put it
  request_takeoff(logic, w);
  FlightOutput out;
  double max_offset_above_track = 0;
  std::vector<FlightState> states;
  for (int i = 0; i < 400 && (i == 0 || out.state != FlightState::kStandby); ++i) {
    w.pad_visible = w.height() < 0.31 || w.height() > 1.0;
    out = logic.step(w.input());
    w.apply(out);
    if (out.state == FlightState::kAscend || out.state == FlightState::kHover) {
      w.p_ned.y() += 0.02;
    }
    if (states.empty() || states.back() != out.state) states.push_back(out.state);
    if (w.height() > 1.5)
      max_offset_above_track = std::max(max_offset_above_track, w.p_ned.head<2>().norm());
  }
  // THEN arm → ascend → hover → hand-back → standby, in that order
  const std::vector<FlightState> expected = {FlightState::kArm, FlightState::kAscend,
                                             FlightState::kHover, FlightState::kHandBack,
                                             FlightState::kStandby};
  EXPECT_EQ(states, expected);
  EXPECT_TRUE(test::has_event(out, "flight standby: control handed back"));
  // AND the climb ended at h1, kept over the pad against the drift
  EXPECT_NEAR(w.height(), 5.0, 0.2);
  EXPECT_LT(max_offset_above_track, 0.2);
  EXPECT_LT(w.p_ned.head<2>().norm(), 0.2);
}

TEST_F(TakeoffOnThePad, NoSidewaysSetpointOnItsLegsThePadFromClimbMinUp) {
  // GIVEN the vehicle standing 0.3 m west of the pad's centre (an FC estimate that drifted)
  w.p_ned.y() = -0.3;
  request_takeoff(logic, w);
  FlightOutput out = test::run_to_state(logic, w, FlightState::kAscend, 30);
  ASSERT_EQ(out.state, FlightState::kAscend);
  // WHEN it climbs THEN below climb_min (0.3 m risen) every setpoint is where it stands
  const double start_z = w.p_ned.z();
  bool pad_seen_above = false;
  for (int i = 0; i < 60; ++i) {
    out = logic.step(w.input());
    ASSERT_TRUE(out.setpoint);
    const double risen_m = start_z - w.p_ned.z();
    if (risen_m < 0.3) {
      EXPECT_NEAR(out.setpoint->p_ned_m.y(), w.p_ned.y(), 1e-9) << "risen " << risen_m;
      EXPECT_NEAR(out.setpoint->p_ned_m.x(), w.p_ned.x(), 1e-9);
    } else if (std::abs(out.setpoint->p_ned_m.y() - w.p_ned.y()) > 0.01) {
      // AND above it the setpoint moves towards the pad
      pad_seen_above = out.setpoint->p_ned_m.y() > w.p_ned.y();
    }
    w.apply(out);
  }
  EXPECT_TRUE(pad_seen_above);
}

TEST_F(TakeoffOnThePad, HandBackNotConfirmedTimesOut) {
  // GIVEN hovering at h1 after a take-off, and a flight controller that ignores the hand-back
  request_takeoff(logic, w);
  test::run_to_state(logic, w, FlightState::kHover, 300);
  w.obey_commands = false;
  FlightOutput out = test::run_to_state(logic, w, FlightState::kHandBack, 30);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kHandBack));
  EXPECT_TRUE(test::has_event(out, "flight hand-back: take-off complete"));
  // WHEN hand_back_timeout passes THEN standby with a warning
  int ticks = 0;
  out = test::run_to_state(logic, w, FlightState::kStandby, 100, &ticks);
  EXPECT_EQ(ticks, 30);
  EXPECT_TRUE(test::has_event(out, "hand-back not confirmed"));
}

TEST_F(TakeoffOnThePad, PadLossIsExpectedBelowTheTrackHeightOnly) {
  // GIVEN climbing with the pad out of view from the start of the climb
  request_takeoff(logic, w);
  test::run_to_state(logic, w, FlightState::kAscend, 20);
  w.pad_visible = false;
  // WHEN it climbs THEN below track_height (1.5 m) it goes on; above it, the pad is lost
  const FlightOutput out = test::run_until(
      logic, w, [](const FlightOutput& o) { return o.state != FlightState::kAscend; }, 200);
  EXPECT_EQ(out.state, FlightState::kLost);
  EXPECT_GE(w.height(), 1.5);
  EXPECT_LT(w.height(), 1.5 + 0.1);
}

}  // namespace
}  // namespace vtol
