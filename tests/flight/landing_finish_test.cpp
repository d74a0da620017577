// How a landing ends on each flight stack: PX4 refuses DISARM until its land detector decides
// and disarms by itself; ArduPilot is switched to LAND for the final centimetres; the land mode
// instead of any hand-back while armed on the ground.
#include <gtest/gtest.h>

#include <functional>
#include <optional>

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
  static FlightOptions in_offboard() {  // the finish in our mode (land_mode_height off)
    FlightOptions o = test::quick_options();
    o.landing.land_mode_height_m = 0;
    return o;
  }
  FlightLogic logic{in_offboard()};
  World w;
};

TEST(LandingFinishLow, LandModeWaitsAtItsHeightUntilCentredOrLandModeWait) {
  // GIVEN PX4 in the touchdown, a vehicle that never gets within 0.4 m of the pad (the pad kept
  // 0.4 m north of it), land_mode_error 0.15 m, land_mode_wait 10 s
  FlightLogic logic{test::quick_options()};
  World w;
  w.fc.stack = FcStack::kPx4;
  test::engage_landing(logic, w);
  test::run_to_state(logic, w, FlightState::kTouchdown, 300);
  std::optional<TimeUs> at_height_us, land_mode_us;
  double lowest_waiting_m = 10;
  FlightOutput out;
  for (int i = 0; i < 400 && !land_mode_us; ++i) {
    w.pad_ne = w.p_ned.head<2>() + Eigen::Vector2d(0.4, 0);
    // WHEN it comes down to 0.6 m and waits there
    out = logic.step(w.input());
    w.apply(out);
    if (!at_height_us && w.height() <= 0.6 + 1e-9) at_height_us = w.t_us;
    if (test::has_command(out, FlightCommand::kLandMode)) land_mode_us = w.t_us;
    if (at_height_us && !land_mode_us) lowest_waiting_m = std::min(lowest_waiting_m, w.height());
  }
  // THEN it holds about 0.6 m, and hands over after land_mode_wait, saying how far off it was
  ASSERT_TRUE(at_height_us && land_mode_us);
  EXPECT_NEAR(us_to_s(*land_mode_us - *at_height_us), 10.0, 0.25);
  EXPECT_GE(lowest_waiting_m, 0.5);
  EXPECT_TRUE(test::has_event(out, "in the FC's land mode, error 0.4"));
}

// PX4 in the touchdown, flown down to the land mode's hand-over; `at_height` shapes the world on
// each tick once the vehicle is at 0.6 m (given the time since). When each happened, and the
// output that asked for the land mode.
struct HandOver {
  std::optional<TimeUs> at_height_us, land_mode_us;
  FlightOutput out;
};
HandOver fly_to_hand_over(const std::function<void(World&, TimeUs)>& at_height) {
  FlightLogic logic{test::quick_options()};
  World w;
  w.fc.stack = FcStack::kPx4;
  test::engage_landing(logic, w);
  test::run_to_state(logic, w, FlightState::kTouchdown, 300);
  HandOver h;
  for (int i = 0; i < 600 && !h.land_mode_us; ++i) {
    if (!h.at_height_us && w.height() <= 0.6 + 1e-9) h.at_height_us = w.t_us;
    if (h.at_height_us) at_height(w, w.t_us - *h.at_height_us);
    h.out = logic.step(w.input());
    w.apply(h.out);
    if (test::has_command(h.out, FlightCommand::kLandMode)) h.land_mode_us = w.t_us;
  }
  return h;
}

TEST(LandingFinishLow, AnUnseenPadIsWaitedForNotHandedOver) {
  // GIVEN PX4 in the touchdown; WHEN at 0.6 m the pad is unseen for 3 s with the vehicle kept
  // 0.4 m off it, then seen again
  const HandOver h = fly_to_hand_over([](World& w, TimeUs since_us) {
    w.pad_visible = since_us >= 3 * kUsPerSecond;
    if (!w.pad_visible) w.pad_ne = w.p_ned.head<2>() + Eigen::Vector2d(0.4, 0);
  });
  // THEN the land mode is asked for only once the pad is seen again and centred on
  ASSERT_TRUE(h.at_height_us && h.land_mode_us);
  EXPECT_GE(us_to_s(*h.land_mode_us - *h.at_height_us), 3.0);
  EXPECT_LT(us_to_s(*h.land_mode_us - *h.at_height_us), 9.0);
  EXPECT_TRUE(test::has_event(h.out, "in the FC's land mode, error 0."));
}

TEST(LandingFinishLow, APadNeverSeenAgainIsHandedOverAfterTheWait) {
  // GIVEN the same, WHEN the pad is never seen again below 0.6 m
  const HandOver h = fly_to_hand_over([](World& w, TimeUs) {
    w.pad_visible = false;
    w.pad_ne = w.p_ned.head<2>() + Eigen::Vector2d(0.4, 0);
  });
  // THEN after land_mode_wait (10 s) the land mode takes it, saying the pad was not seen
  ASSERT_TRUE(h.at_height_us && h.land_mode_us);
  EXPECT_NEAR(us_to_s(*h.land_mode_us - *h.at_height_us), 10.0, 0.25);
  EXPECT_TRUE(test::has_event(h.out, "in the FC's land mode, pad not seen"));
}

TEST(LandingFinishLow, Px4TakesTheLastCentimetresInItsLandModeAndItsDetectorEndsIt) {
  // GIVEN PX4, land_mode_height 0.6 m, a landing in the touchdown
  FlightLogic logic{test::quick_options()};
  World w;
  w.fc.stack = FcStack::kPx4;
  test::engage_landing(logic, w);
  test::run_to_state(logic, w, FlightState::kTouchdown, 300);
  // WHEN it comes down to 0.6 m
  const FlightOutput out = test::run_until(
      logic, w,
      [](const FlightOutput& o) { return test::has_command(o, FlightCommand::kLandMode); }, 300);
  // THEN its land mode is asked for there, still in the touchdown
  ASSERT_TRUE(test::has_command(out, FlightCommand::kLandMode));
  EXPECT_EQ(out.state, FlightState::kTouchdown);
  EXPECT_LE(w.height(), 0.6 + 0.05);
  EXPECT_GT(w.height(), 0.4);
  EXPECT_TRUE(test::has_event(out, "in the FC's land mode"));
  // WHEN PX4 is in AUTO.LAND (out of OFFBOARD), then decides it is on the ground
  w.fc.guided = false;
  w.fc.land_mode = true;
  FlightOutput later = test::run_ticks(logic, w, 5);
  EXPECT_EQ(later.state, FlightState::kTouchdown);  // no pilot takeover
  w.fc.landed = LandedState::kOnGround;
  later = test::run_until(
      logic, w, [](const FlightOutput& o) { return o.state == FlightState::kDisarm; }, 100);
  ASSERT_EQ(later.state, FlightState::kDisarm);
  // THEN no DISARM in its land mode (COM_DISARM_LAND disarms), and its disarm ends the landing
  later = test::run_ticks(logic, w, 20);
  EXPECT_FALSE(test::has_command(later, FlightCommand::kDisarm));
  w.fc.armed = false;
  later = test::run_ticks(logic, w, 1);
  EXPECT_EQ(later.state, FlightState::kStandby);
}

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
