// Every failsafe branch of the flight logic on scripted inputs: target lost (hold, resume,
// return, retry, abort), pilot mode change, link lost, camera stalled, sonar dead or blind,
// no local position, refused commands, no control, abort request.
#include <gtest/gtest.h>

#include "flight_world.hpp"

namespace vtol {
namespace {

using test::quick_options;
using test::World;

// Engaged and aligning over the pad at h1.
void aligning(FlightLogic& logic, World& w) {
  test::engage_landing(logic, w);
  ASSERT_EQ(test::run_to_state(logic, w, FlightState::kAlign, 10).state, FlightState::kAlign);
}

// Each test starts aligning over the pad at h1, in a world of its own.
class FailsafeWhileAligning : public ::testing::Test {
 protected:
  void SetUp() override { aligning(logic, w); }
  FlightLogic logic{quick_options()};
  World w;
};

TEST_F(FailsafeWhileAligning, TargetLostHoldsThePositionAndResumesWhenItIsBack) {
  // GIVEN aligning over the pad
  // WHEN the pad disappears THEN the estimate coasts for coast_timeout (1 s after the last
  // frame's exposure, 20 ms before its tick), then: lost
  w.pad_visible = false;
  int ticks = 0;
  FlightOutput out = test::run_to_state(logic, w, FlightState::kLost, 30, &ticks);
  ASSERT_EQ(out.state, FlightState::kLost);
  EXPECT_EQ(ticks, 10);
  const Eigen::Vector3d where = w.p_ned;
  EXPECT_TRUE(test::has_event(out, "flight lost: pad lost"));
  EXPECT_EQ(out.events.at(0).severity, 4);
  // AND it holds where it was
  out = test::run_ticks(logic, w, 20);
  EXPECT_EQ(out.state, FlightState::kLost);
  EXPECT_LT((out.setpoint->p_ned_m - where).norm(), 0.01);
  // WHEN a single fix comes (it could be a false detection) THEN it still holds
  w.pad_visible = true;
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kLost);
  w.pad_visible = false;
  test::run_ticks(logic, w, 1);
  // WHEN the pad is back within lost_timeout THEN it resumes aligning on the third fix
  // (min_fixes, without a rejected fix or a coast timeout between)
  w.pad_visible = true;
  EXPECT_EQ(test::run_ticks(logic, w, 1).state, FlightState::kLost);
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kAlign);
  EXPECT_TRUE(test::has_event(out, "flight align: pad found again"));
  EXPECT_EQ(out.retries, 0);
}

TEST_F(FailsafeWhileAligning, LostInTheDescentResumesTheDescent) {
  test::run_to_state(logic, w, FlightState::kDescend, 50);
  w.pad_visible = false;
  test::run_to_state(logic, w, FlightState::kLost, 30);
  w.pad_visible = true;
  EXPECT_EQ(test::run_ticks(logic, w, 3).state, FlightState::kDescend);
}

TEST(Failsafe, LostTooLongClimbsToH1OverTheStartAndSearchesAgain) {
  // GIVEN descending over the pad, the landing coordinates 1 m south-west of it
  FlightLogic logic(quick_options());
  World w;
  w.start = default_start(logic.options().landing, Eigen::Vector3d(-1, -1, 0));
  w.request = FlightRequest::kLand;
  test::run_to_state(logic, w, FlightState::kDescend, 100);
  test::run_ticks(logic, w, 20);
  ASSERT_LT(w.height(), 4.5);
  // WHEN the pad is gone for longer than lost_timeout (4 s)
  w.pad_visible = false;
  test::run_to_state(logic, w, FlightState::kLost, 30);
  int ticks = 0;
  FlightOutput out = test::run_to_state(logic, w, FlightState::kReturn, 100, &ticks);
  // THEN it returns (retry 1 of 3) ...
  ASSERT_EQ(out.state, FlightState::kReturn);
  EXPECT_EQ(ticks, 40);
  EXPECT_EQ(out.retries, 1);
  EXPECT_TRUE(test::has_event(out, "flight return: retry 1/3"));
  // ... climbing to h1 over the start point, then searches from there
  out = test::run_to_state(logic, w, FlightState::kSearch, 200);
  ASSERT_EQ(out.state, FlightState::kSearch);
  EXPECT_TRUE(test::has_event(out, "flight search: search again"));
  EXPECT_LT((w.p_ned.head<2>() - Eigen::Vector2d(-1, -1)).norm(), 0.5);
  EXPECT_NEAR(w.height(), 5.0, 0.5);
  // AND it finds the pad again on the search
  w.pad_visible = true;
  EXPECT_EQ(test::run_to_state(logic, w, FlightState::kAlign, 10).state, FlightState::kAlign);
}

TEST_F(FailsafeWhileAligning, PadSeenOnTheWayBackEndsTheReturn) {
  w.pad_visible = false;
  test::run_to_state(logic, w, FlightState::kReturn, 100);
  w.pad_visible = true;
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kAlign, 5);
  EXPECT_EQ(out.state, FlightState::kAlign);
}

TEST(Failsafe, AfterMaxRetriesItAbortsAndHandsBack) {
  // GIVEN a landing that keeps losing the pad: it shows at the start point only
  FlightOptions o = quick_options();
  o.failsafe.max_retries = 2;
  FlightLogic logic(o);
  World w;
  aligning(logic, w);
  w.pad_visible = false;
  std::vector<int> retries_seen;
  FlightOutput out;
  for (int i = 0; i < 3000 && out.state != FlightState::kAbort; ++i) {
    out = logic.step(w.input());
    w.apply(out);
    if (out.changed && out.state == FlightState::kReturn) retries_seen.push_back(out.retries);
    // The search finds it at once (the pad is below the start point), then it is gone again.
    w.pad_visible = out.state == FlightState::kSearch;
  }
  // THEN two returns, then abort with the reason, control handed back
  EXPECT_EQ(retries_seen, (std::vector<int>{1, 2}));
  ASSERT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_event(out, "flight abort: pad lost, 2 retries done"));
  EXPECT_TRUE(test::has_command(out, FlightCommand::kHandBack));
  // AND holds until the flight controller leaves our mode, then stands by
  const Eigen::Vector3d held = out.setpoint->p_ned_m;
  out = test::run_ticks(logic, w, 5);
  EXPECT_LT((out.setpoint->p_ned_m - held).norm(), 0.3);
  w.fc.guided = false;
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(test::has_event(out, "flight standby: control handed back"));
}

TEST(Failsafe, SearchWithoutThePadRetriesThenAborts) {
  FlightOptions o = quick_options();
  o.failsafe.max_retries = 1;
  o.landing.search.legs = 2;
  FlightLogic logic(o);
  World w;
  w.pad_visible = false;
  test::engage_landing(logic, w);
  FlightOutput out = test::run_until(
      logic, w, [](const FlightOutput& o) { return o.changed; }, 200);
  EXPECT_EQ(out.state, FlightState::kSearch);
  EXPECT_TRUE(test::has_event(out, "flight search: pad not found, retry 1/1"));
  out = test::run_until(
      logic, w, [](const FlightOutput& o) { return o.changed; }, 200);
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_event(out, "flight abort: pad not found"));
}

TEST(Failsafe, TakeoffLostTooLongReturnsOverThePadAndHovers) {
  // GIVEN a take-off that loses the pad above the track height
  FlightLogic logic{FlightOptions{}};
  World w;
  w.p_ned = Eigen::Vector3d(0, 0, -0.3);
  w.fc = FcState{true, false, LandedState::kOnGround, false, false, false};
  w.obey_commands = true;
  w.start = default_start(LandingOptions{}, Eigen::Vector3d::Zero());
  test::run_ticks(logic, w, 3);
  w.request = FlightRequest::kTakeoff;
  test::run_to_state(logic, w, FlightState::kAscend, 20);
  test::run_until(
      logic, w, [&w](const FlightOutput&) { return w.height() > 2.5; }, 200);
  w.pad_visible = false;
  test::run_to_state(logic, w, FlightState::kLost, 20);
  // WHEN it stays lost THEN it climbs to h1 over the pad's last position and hovers there
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kHover, 200);
  EXPECT_EQ(out.state, FlightState::kHover);
  EXPECT_TRUE(test::has_event(out, "flight hover: over the start point"));
  EXPECT_NEAR(w.height(), 5.0, 0.5);
}

TEST(Failsafe, PilotModeChangeStandsByAtOnce) {
  for (const bool by_flag : {false, true}) {
    SCOPED_TRACE(by_flag ? "override flag" : "mode left");
    // GIVEN descending, in our mode
    FlightLogic logic(quick_options());
    World w;
    aligning(logic, w);
    test::run_to_state(logic, w, FlightState::kDescend, 50);
    // WHEN the pilot switches the mode (or overrides) THEN standby in that tick, no setpoint
    if (by_flag) {
      w.fc.pilot_override = true;
    } else {
      w.fc.guided = false;
    }
    const FlightOutput out = test::run_ticks(logic, w, 1);
    EXPECT_EQ(out.state, FlightState::kStandby);
    EXPECT_FALSE(out.setpoint);
    EXPECT_TRUE(out.commands.empty());
    EXPECT_TRUE(test::has_event(out, "flight standby: pilot took over"));
  }
}

// A landing engaged over a flight controller in its hold mode (not ours yet), whose last
// HEARTBEAT came before the request.
class ControlNotYetOurs : public ::testing::Test {
 protected:
  void SetUp() override {
    w.fc.guided = false;
    w.fc.heartbeat_us = w.t_us - 300'000;
    test::engage_landing(logic, w);
  }
  FlightLogic logic{quick_options()};
  World w;
};

TEST_F(ControlNotYetOurs, AModeChangeBeforeWeHaveControlIsThePilotsAndKept) {
  // WHEN the control request delay passes with no newer HEARTBEAT
  bool asked = false;
  for (int i = 0; i < 10; ++i)
    asked =
        asked || test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kRequestControl);
  // THEN control is not asked for: the FC has not told its mode since
  EXPECT_FALSE(asked);
  // WHEN its next HEARTBEAT says the pilot switched to position hold meanwhile
  w.fc.heartbeat_us = w.t_us;
  w.fc.mode_changes += 1;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  // THEN the daemon lets go at once: standby, no setpoint, no request for control
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_FALSE(out.setpoint);
  EXPECT_FALSE(test::has_command(out, FlightCommand::kRequestControl));
  EXPECT_TRUE(test::has_event(out, "flight standby: pilot took over"));
}

TEST_F(ControlNotYetOurs, AHeartbeatWithTheSameModeAfterTheRequestLetsControlBeAskedFor) {
  // WHEN a newer HEARTBEAT comes, the mode unchanged, long after the delay
  test::run_ticks(logic, w, 8);
  w.fc.heartbeat_us = w.t_us;
  // THEN the next tick asks for control
  EXPECT_TRUE(test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kRequestControl));
}

TEST_F(ControlNotYetOurs, ARequestLostOnTheWayIsSentAgainOnlyAfterAHeartbeatShowsTheModeUntouched) {
  // GIVEN control asked for (a newer HEARTBEAT, the mode unchanged), the request lost: the FC
  // stays in its hold mode
  test::run_ticks(logic, w, 8);
  w.fc.heartbeat_us = w.t_us;
  ASSERT_TRUE(test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kRequestControl));
  // WHEN command_retry (1 s) passes with no HEARTBEAT since THEN it is not sent again: the FC
  // has told nothing, a pilot's switch could be on its way
  int again = 0;
  for (int i = 0; i < 12; ++i)
    again += test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kRequestControl);
  EXPECT_EQ(again, 0);
  // WHEN a HEARTBEAT then shows the mode untouched THEN the request goes again, once
  w.fc.heartbeat_us = w.t_us;
  for (int i = 0; i < 5; ++i)
    again += test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kRequestControl);
  EXPECT_EQ(again, 1);
  // AND a HEARTBEAT showing a mode change instead is the pilot's: standby, nothing sent
  test::run_ticks(logic, w, 10);
  w.fc.heartbeat_us = w.t_us;
  w.fc.mode_changes += 1;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_FALSE(test::has_command(out, FlightCommand::kRequestControl));
}

TEST_F(FailsafeWhileAligning, LinkLostStandsBy) {
  w.fc.link_alive = false;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_FALSE(out.setpoint);
  EXPECT_TRUE(test::has_event(out, "flight standby: link lost"));
}

TEST_F(FailsafeWhileAligning, CameraStalledAbortsAboveH2) {
  // GIVEN descending
  test::run_to_state(logic, w, FlightState::kDescend, 50);
  // WHEN no frame arrives for camera_timeout (1 s) THEN abort
  w.frames = false;
  int ticks = 0;
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kAbort, 30, &ticks);
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_event(out, "flight abort: camera stalled"));
  EXPECT_TRUE(test::has_command(out, FlightCommand::kHandBack));
}

TEST_F(FailsafeWhileAligning, CameraStalledInTheTouchdownLandsOnTheSonars) {
  // GIVEN the touchdown below h2
  test::run_to_state(logic, w, FlightState::kTouchdown, 300);
  // WHEN the camera stalls THEN the touchdown goes on to a landing over the predicted pad
  w.frames = false;
  const FlightOutput out = test::run_until(
      logic, w, [](const FlightOutput& o) { return o.state != FlightState::kTouchdown; }, 200);
  EXPECT_EQ(out.state, FlightState::kLanded);
  EXPECT_LT(w.p_ned.head<2>().norm(), 0.05);
}

TEST_F(FailsafeWhileAligning, SonarDeadAboveH2DescendsToH2OnTheFlightControllerAndStops) {
  // GIVEN descending from h1 with the sonar height dead from the start of the descent
  test::run_to_state(logic, w, FlightState::kDescend, 50);
  w.height_valid = false;
  // WHEN the descent goes on THEN it stops at h2 (on the flight controller's altitude)
  FlightOutput out = test::run_ticks(logic, w, 100);
  EXPECT_EQ(out.state, FlightState::kDescend);
  EXPECT_FALSE(out.height_valid);
  EXPECT_NEAR(w.height(), 2.0, 1e-6);
  // AND aborts after height_timeout without a valid height there
  out = test::run_to_state(logic, w, FlightState::kAbort, 100);
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_event(out, "flight abort: no valid height at h2"));
  EXPECT_GE(w.height(), 2.0 - 1e-6);
}

TEST_F(FailsafeWhileAligning, SonarBackAtH2ContinuesTheLanding) {
  test::run_to_state(logic, w, FlightState::kDescend, 50);
  w.height_valid = false;
  test::run_ticks(logic, w, 80);
  w.height_valid = true;
  EXPECT_EQ(test::run_to_state(logic, w, FlightState::kTouchdown, 10).state,
            FlightState::kTouchdown);
}

TEST_F(FailsafeWhileAligning, SonarDeadInTheTouchdownClimbsBackToH2) {
  // GIVEN the touchdown at about 1.5 m
  test::run_to_state(logic, w, FlightState::kTouchdown, 300);
  test::run_until(
      logic, w, [this](const FlightOutput&) { return w.height() < 1.5; }, 100);
  // WHEN the sonar height is lost THEN back to the descent, which climbs to h2 and waits there
  w.height_valid = false;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kDescend);
  EXPECT_TRUE(test::has_event(out, "height lost below h2, back to h2"));
  test::run_ticks(logic, w, 20);
  EXPECT_NEAR(w.height(), 2.0, 1e-6);
}

TEST(Failsafe, BlindFinalMetresDoNotStopTheTouchdown) {
  // GIVEN the touchdown, the sonars blind below 0.6 m (their minimum range)
  FlightLogic logic(quick_options());
  World w;
  w.sonar_min_height_m = 0.6;
  aligning(logic, w);
  test::run_to_state(logic, w, FlightState::kTouchdown, 300);
  // WHEN it comes down through 0.6 m THEN it lands on the flight controller's altitude
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kLanded, 200);
  EXPECT_EQ(out.state, FlightState::kLanded);
  EXPECT_FALSE(out.height_valid);
}

TEST_F(FailsafeWhileAligning, AGapInTheLocalPositionHoldsAndResumes) {
  // GIVEN aligning, the setpoint at rest; WHEN the local position is missing for 0.5 s (a lossy
  // link; position_timeout is 1 s)
  const FlightOutput before = test::run_ticks(logic, w, 1);
  w.have_local = false;
  for (int i = 0; i < 5; ++i) {
    const FlightOutput out = test::run_ticks(logic, w, 1);
    // THEN it holds in align, braking: the setpoint stays, no event
    EXPECT_EQ(out.state, FlightState::kAlign) << i;
    EXPECT_TRUE(out.events.empty()) << i;
    ASSERT_TRUE(out.setpoint);
    EXPECT_LT((out.setpoint->p_ned_m - before.setpoint->p_ned_m).norm(), 0.05) << i;
  }
  // AND with the position back it goes on aligning, then descends as before
  w.have_local = true;
  EXPECT_EQ(test::run_ticks(logic, w, 1).state, FlightState::kAlign);
  EXPECT_EQ(test::run_to_state(logic, w, FlightState::kDescend, 200).state, FlightState::kDescend);
}

TEST_F(FailsafeWhileAligning, NoLocalPositionForItsTimeoutAbortsHoldingTheLastSetpoint) {
  const FlightOutput before = test::run_ticks(logic, w, 1);
  w.have_local = false;
  // GIVEN 0.9 s without a local position: still holding in align
  EXPECT_EQ(test::run_ticks(logic, w, 9).state, FlightState::kAlign);
  // WHEN it reaches position_timeout (1 s) THEN abort, the setpoint held where it was
  const FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_event(out, "flight abort: no local position"));
  ASSERT_TRUE(out.setpoint);
  EXPECT_LT((out.setpoint->p_ned_m - before.setpoint->p_ned_m).norm(), 0.05);
}

TEST_F(FailsafeWhileAligning, RefusedCommandAborts) {
  w.fc.command_denied = true;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_event(out, "flight abort: command refused"));
}

TEST(Failsafe, NoControlGivenAbortsAndStandsBy) {
  // GIVEN a flight controller that never enters our mode
  FlightLogic logic(quick_options());
  World w;
  w.fc.guided = false;
  test::engage_landing(logic, w);
  // WHEN control_timeout passes after the request THEN abort, and standby at once since the
  // flight controller never left the pilot's mode
  int ticks = 0;
  FlightOutput out = test::run_to_state(logic, w, FlightState::kAbort, 100, &ticks);
  EXPECT_EQ(ticks, 5 + 31);
  EXPECT_TRUE(test::has_event(out, "flight abort: no control given"));
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(test::has_event(out, "control with the flight controller"));
}

TEST_F(FailsafeWhileAligning, AbortRequestHoldsAndHandsBack) {
  w.request = FlightRequest::kAbort;
  FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kHandBack));
  EXPECT_TRUE(test::has_event(out, "flight abort: abort requested"));
  // AND repeats the hand-back each second while the flight controller stays in our mode
  EXPECT_FALSE(test::has_command(test::run_ticks(logic, w, 9), FlightCommand::kHandBack));
  EXPECT_TRUE(test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kHandBack));
}

// Aligning, then the vehicle moves at v_ned on its own (the test flies it, not the world).
World moving_while_aligning(FlightLogic& logic, const Eigen::Vector3d& v_ned) {
  World w;
  aligning(logic, w);
  w.follow = false;
  w.v_ned = v_ned;
  return w;
}

TEST(Failsafe, AnAbortAtSpeedBrakesToRestBeforeHandingBack) {
  // GIVEN a vehicle flying north at 1.2 m/s whose velocity follows 1/s times its distance from
  // the setpoint with a 0.5 s lag (a position loop over a velocity loop)
  const FlightOptions o = quick_options();
  FlightLogic logic(o);
  World w = moving_while_aligning(logic, Eigen::Vector3d(1.2, 0, 0));
  const auto fly = [&](const FlightOutput& out) {
    if (out.setpoint) {
      const Eigen::Vector3d v = 1.0 * (out.setpoint->p_ned_m - w.p_ned);
      w.v_ned.head<2>() += (v.head<2>() - w.v_ned.head<2>()) * (us_to_s(w.dt_us) / 0.5);
    }
    w.p_ned += w.v_ned * us_to_s(w.dt_us);
  };
  // WHEN an abort is requested
  w.request = FlightRequest::kAbort;
  FlightOutput out = logic.step(w.input());
  fly(out);
  w.apply(out);
  // THEN no hand-back yet: braking, said so, setpoints still sent
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_FALSE(test::has_command(out, FlightCommand::kHandBack));
  EXPECT_TRUE(test::has_event(out, "flight braking before the hand-back: 1.20 m/s"));
  // AND the hand-back goes on the first tick the vehicle and the setpoint are both below
  // hand_back_max_speed, the setpoint having decelerated within the tilt bound all along
  int ticks = 0;
  double v_at_hand_back = -1;
  for (; ticks < 100 && v_at_hand_back < 0; ++ticks) {
    const double v_before = w.v_ned.head<2>().norm();
    out = logic.step(w.input());
    ASSERT_TRUE(out.setpoint);
    EXPECT_LE(out.controller.implied_accel_m_s2, o.controller.max_accel_m_s2() + 1e-9);
    if (test::has_command(out, FlightCommand::kHandBack)) v_at_hand_back = v_before;
    fly(out);
    w.apply(out);
  }
  EXPECT_GE(v_at_hand_back, 0);
  EXPECT_LE(v_at_hand_back, o.failsafe.hand_back_max_speed_m_s);
  EXPECT_GE(ticks, 4);  // 1.2 → 0.3 m/s with the 0.5 s lag: six ticks in all
  EXPECT_LT(us_to_s(ticks * w.dt_us), us_to_s(o.failsafe.hand_back_brake_time_us));
}

TEST(Failsafe, AnAbortThatCannotStopHandsBackAfterTheBrakeTime) {
  // GIVEN a vehicle that keeps drifting at 1 m/s whatever the setpoint says (a gust it cannot
  // beat)
  const FlightOptions o = quick_options();
  FlightLogic logic(o);
  World w = moving_while_aligning(logic, Eigen::Vector3d(0, 1.0, 0));
  // WHEN an abort is requested
  w.request = FlightRequest::kAbort;
  FlightOutput out;
  int hand_back_tick = -1;
  for (int i = 0; i < 100 && hand_back_tick < 0; ++i) {
    out = logic.step(w.input());
    if (test::has_command(out, FlightCommand::kHandBack)) hand_back_tick = i;
    w.p_ned += w.v_ned * us_to_s(w.dt_us);
    w.apply(out);
  }
  // THEN control goes back after hand_back_brake_time, not never
  EXPECT_EQ(hand_back_tick, o.failsafe.hand_back_brake_time_us / w.dt_us);
  // AND hand_back_timeout counts from that request
  w.fc.guided = true;
  out = test::run_ticks(logic, w, o.failsafe.hand_back_timeout_us / w.dt_us - 1);
  EXPECT_EQ(out.state, FlightState::kAbort);
  out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(test::has_event(out, "hand-back not confirmed"));
}

TEST(Failsafe, AttitudeBeyondTheLimitStopsCorrecting) {
  // GIVEN aligning towards a pad 1 m away
  FlightLogic logic(quick_options());
  World w;
  w.pad_ne = Eigen::Vector2d(1, 0);
  aligning(logic, w);
  // WHEN the measured tilt exceeds 10° THEN the setpoint holds
  w.attitude.roll_rad = 12 * M_PI / 180;
  w.follow = false;
  test::run_ticks(logic, w, 3);  // braking to a stop within the acceleration bound
  const FlightOutput a = test::run_ticks(logic, w, 1);
  const FlightOutput b = test::run_ticks(logic, w, 1);
  EXPECT_TRUE(b.controller.attitude_hold);
  EXPECT_EQ(a.setpoint->p_ned_m, b.setpoint->p_ned_m);
  // AND corrects again once the tilt is back within the limit
  w.attitude.roll_rad = 5 * M_PI / 180;
  const FlightOutput c = test::run_ticks(logic, w, 1);
  EXPECT_FALSE(c.controller.attitude_hold);
  EXPECT_GT(c.setpoint->p_ned_m.x(), b.setpoint->p_ned_m.x());
}

}  // namespace
}  // namespace vtol
