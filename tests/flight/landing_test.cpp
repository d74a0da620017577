// The landing state machine, transition by transition, on scripted inputs: search, align,
// descend, touchdown, landed, disarm, standby, with the refusals of a landing request.
#include <gtest/gtest.h>

#include "flight_world.hpp"

namespace vtol {
namespace {

using test::quick_options;
using test::World;

TEST(Landing, RequestEngagesSearchAndAsksForControlAfterTheStream) {
  // GIVEN a flying vehicle over the landing coordinates at h1, the pad in view
  FlightLogic logic(quick_options());
  World w;
  // WHEN landing is requested
  const FlightOutput out = test::engage_landing(logic, w);
  // THEN it engages in search, sends the current position as the first setpoint, says so
  EXPECT_EQ(out.state, FlightState::kSearch);
  EXPECT_TRUE(out.engaged);
  EXPECT_TRUE(out.changed);
  ASSERT_TRUE(out.setpoint);
  EXPECT_NEAR((out.setpoint->p_ned_m - Eigen::Vector3d(0, 0, -5)).norm(), 0.0, 1e-9);
  EXPECT_TRUE(test::has_event(out, "flight search: landing engaged"));
  // AND it asks for control only after control_request_delay of setpoints (PX4 OFFBOARD)
  EXPECT_FALSE(test::has_command(out, FlightCommand::kRequestControl));
  int ticks = 0;
  const FlightOutput asked = test::run_until(
      logic, w,
      [](const FlightOutput& o) { return test::has_command(o, FlightCommand::kRequestControl); },
      20, &ticks);
  EXPECT_TRUE(test::has_command(asked, FlightCommand::kRequestControl));
  EXPECT_EQ(ticks, 5);  // 500 ms at 10 Hz
}

TEST(Landing, APadTrackedBeforeTheRequestIsForgottenAndLookedForNearTheRequest) {
  // GIVEN a vehicle in standby that has been seeing a red disc 4 m north (a decoy, chosen with
  // no idea where to look), and a landing requested at the real pad's point
  FlightLogic logic(quick_options());
  World w;
  w.pad_ne = Eigen::Vector2d(4, 0);
  const FlightOutput standby = test::run_ticks(logic, w, 5);
  ASSERT_TRUE(standby.pad.initialised);
  EXPECT_FALSE(standby.expected_pad_ne_m);  // no expectation while not engaged
  w.pad_ne = Eigen::Vector2d(0.5, 0);       // the request's point: 0.5 m off the real pad
  w.start = default_start(logic.options().landing, Eigen::Vector3d(0.5, 0, 0));
  w.request = FlightRequest::kLand;
  w.pad_visible = false;
  // WHEN the landing engages
  const FlightOutput engaged = logic.step(w.input());
  w.apply(engaged);
  // THEN the standby estimate is gone and the pad is expected at the request's point
  EXPECT_EQ(engaged.state, FlightState::kSearch);
  EXPECT_FALSE(engaged.pad.initialised);
  ASSERT_TRUE(engaged.expected_pad_ne_m);
  EXPECT_EQ(*engaged.expected_pad_ne_m, Eigen::Vector2d(0.5, 0));
  // AND once the pad is seen (at 0, 0) the expectation is its estimate
  w.pad_ne = Eigen::Vector2d(0, 0);
  w.pad_visible = true;
  const FlightOutput seen = test::run_ticks(logic, w, 2);
  ASSERT_TRUE(seen.pad.initialised);
  ASSERT_TRUE(seen.expected_pad_ne_m);
  EXPECT_NEAR(seen.expected_pad_ne_m->norm(), 0.0, 0.05);
}

TEST(Landing, AJumpOfTheFcsLocalFrameMovesEverythingWithItAndNothingElse) {
  // GIVEN a landing descending over the pad, and a copy of it whose flight controller's local
  // frame jumps 3 m north, 4 m west and 0.5 m down (a GPS glitch): the same world, new numbers
  FlightLogic logic(quick_options());
  World w;
  w.pad_ne = Eigen::Vector2d(0.4, -0.3);
  test::engage_landing(logic, w);
  ASSERT_EQ(
      test::run_until(
          logic, w, [](const FlightOutput& o) { return o.state == FlightState::kDescend; }, 200)
          .state,
      FlightState::kDescend);
  FlightLogic jumped_logic = logic;
  World jumped = w;
  const Eigen::Vector3d d(3.0, -4.0, 0.5);
  jumped.p_ned += d;
  jumped.pad_ne += d.head<2>();
  jumped.ground_z += d.z();
  // WHEN both fly on, the jumped one told of the shift on its first tick
  bool told = false;
  for (int i = 0; i < 30; ++i) {
    const FlightOutput out = logic.step(w.input());
    FlightInput in = jumped.input();
    if (i == 0) in.local_frame_shift_ned_m = d;
    const FlightOutput out_j = jumped_logic.step(in);
    w.apply(out);
    jumped.apply(out_j);
    told = told || test::has_event(out_j, "local position jumped 5.02 m");
    // THEN they make the same decisions, the jumped one's setpoints and pad moved by the jump
    ASSERT_EQ(out.state, out_j.state) << i;
    ASSERT_TRUE(out.setpoint && out_j.setpoint);
    EXPECT_NEAR((out_j.setpoint->p_ned_m - out.setpoint->p_ned_m - d).norm(), 0.0, 1e-6) << i;
    EXPECT_NEAR((out_j.pad.p_ned_m - out.pad.p_ned_m - d.head<2>()).norm(), 0.0, 1e-6) << i;
  }
  EXPECT_TRUE(told);
}

TEST(Landing, RefusedUnlessReadyFlyingAndSane) {
  struct Case {
    const char* name;
    std::function<void(World&)> spoil;
    const char* reason;
  };
  const std::vector<Case> cases = {
      {"supervisor", [](World& w) { w.may_engage = false; }, "supervisor degraded"},
      {"link", [](World& w) { w.fc.link_alive = false; }, "no flight controller link"},
      {"local", [](World& w) { w.have_local = false; }, "no local position"},
      {"attitude", [](World& w) { w.have_attitude = false; }, "no attitude"},
      {"camera", [](World& w) { w.frames = false; }, "camera stalled"},
      {"disarmed", [](World& w) { w.fc.armed = false; }, "not flying"},
      {"on ground", [](World& w) { w.fc.landed = LandedState::kOnGround; }, "not flying"},
      {"heights", [](World& w) { w.start.h2_m = 6; }, "need h1 > h2 > landed_height"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    // GIVEN one precondition missing
    FlightLogic logic(quick_options());
    World w;
    w.start = default_start(logic.options().landing, Eigen::Vector3d::Zero());
    c.spoil(w);
    w.request = FlightRequest::kLand;
    // WHEN landing is requested THEN it stays in standby, sends nothing, says why
    const FlightOutput out = logic.step(w.input());
    EXPECT_EQ(out.state, FlightState::kStandby);
    EXPECT_FALSE(out.engaged);
    EXPECT_FALSE(out.setpoint);
    EXPECT_TRUE(out.commands.empty());
    EXPECT_TRUE(test::has_event(out, std::string("land refused: ") + c.reason));
  }
}

TEST(Landing, SearchEndsAfterMinFixesInARow) {
  // GIVEN a search with the pad out of view
  FlightLogic logic(quick_options());
  World w;
  w.pad_visible = false;
  test::engage_landing(logic, w);
  test::run_ticks(logic, w, 5);
  EXPECT_EQ(logic.state(), FlightState::kSearch);
  // WHEN the pad comes into view THEN the search ends on the third fix (min_fixes), not before
  w.pad_visible = true;
  EXPECT_EQ(test::run_ticks(logic, w, 2).state, FlightState::kSearch);
  const FlightOutput out = test::run_ticks(logic, w, 1);
  EXPECT_EQ(out.state, FlightState::kAlign);
  EXPECT_TRUE(test::has_event(out, "flight align: pad found"));
}

TEST(Landing, SearchFlysTheBoxPatternAtH1) {
  // GIVEN a vehicle 2 m below h1 over the landing coordinates, the pad nowhere in view
  FlightOptions o = quick_options();
  FlightLogic logic(o);
  World w;
  w.p_ned = Eigen::Vector3d(0, 0, -3);
  w.pad_visible = false;
  test::engage_landing(logic, w);
  // WHEN it searches for 20 s
  const std::vector<Eigen::Vector2d> corners = {{3, 0}, {3, 3}, {-3, 3}};
  std::vector<double> closest(corners.size(), 1e9);
  for (int i = 0; i < 200; ++i) {
    const FlightOutput out = logic.step(w.input());
    w.apply(out);
    for (std::size_t c = 0; c < corners.size(); ++c) {
      closest[c] = std::min(closest[c], (w.p_ned.head<2>() - corners[c]).norm());
    }
  }
  // THEN it climbed to h1 and went L north, L east, 2L south (L = 3 m), through each corner
  // within the turn the acceleration bound allows (v²/2a = 0.60 m at 1 m/s)
  EXPECT_NEAR(w.height(), 5.0, 0.01);
  const double v = o.landing.search.speed_m_s;
  for (std::size_t c = 0; c < corners.size(); ++c) {
    EXPECT_LT(closest[c], v * v / (2 * o.controller.max_accel_m_s2())) << "corner " << c;
  }
  EXPECT_EQ(logic.state(), FlightState::kSearch);
}

TEST(Landing, AlignWaitsForTheDwellCentredThenDescends) {
  // GIVEN the pad found 1.2 m east of the vehicle
  FlightLogic logic(quick_options());
  World w;
  w.pad_ne = Eigen::Vector2d(0, 1.2);
  w.start = default_start(logic.options().landing, Eigen::Vector3d::Zero());
  w.request = FlightRequest::kLand;
  test::run_to_state(logic, w, FlightState::kAlign, 10);
  // WHEN aligning
  int ticks = 0;
  double first_centred_s = -1;
  FlightOutput out;
  for (ticks = 0; ticks < 100 && logic.state() == FlightState::kAlign; ++ticks) {
    out = logic.step(w.input());
    if (first_centred_s < 0 && out.horizontal_error_m && *out.horizontal_error_m <= 0.3) {
      first_centred_s = us_to_s(w.t_us);
    }
    w.apply(out);
  }
  // THEN the vehicle moved over the pad, and the descent started align_dwell after it was
  // centred, at h1
  ASSERT_EQ(out.state, FlightState::kDescend);
  EXPECT_TRUE(test::has_event(out, "flight descend: centred"));
  EXPECT_LT(std::abs(w.p_ned.y() - 1.2), 0.3);
  EXPECT_NEAR(us_to_s(w.t_us) - 0.1 - first_centred_s, 1.0, 0.1 + 1e-9);
  EXPECT_NEAR(w.height(), 5.0, 0.05);
}

TEST(Landing, AlignRestartsTheDwellWhenTheErrorGrows) {
  // GIVEN aligning over the pad, centred for 0.5 s
  FlightLogic logic(quick_options());
  World w;
  test::engage_landing(logic, w);
  test::run_to_state(logic, w, FlightState::kAlign, 10);
  test::run_ticks(logic, w, 5);
  // WHEN a gust pushes the vehicle 0.5 m off (beyond the tolerance) for a tick
  w.p_ned.y() += 0.5;
  w.follow = false;
  test::run_ticks(logic, w, 1);
  w.follow = true;
  // THEN the descent waits a whole dwell after it is centred again
  int ticks = 0;
  test::run_to_state(logic, w, FlightState::kDescend, 100, &ticks);
  EXPECT_GE(ticks, 10);
}

TEST(Landing, DescentRampsAtItsRateAndPausesWhileTheErrorIsLarge) {
  // GIVEN descending over the pad
  FlightLogic logic(quick_options());
  World w;
  test::engage_landing(logic, w);
  test::run_to_state(logic, w, FlightState::kDescend, 100);
  // WHEN 1 s passes THEN the height target came down by the descent rate (0.5 m/s)
  const double before = *test::run_ticks(logic, w, 1).height_target_m;
  const FlightOutput a = test::run_ticks(logic, w, 10);
  EXPECT_NEAR(before - *a.height_target_m, 0.5, 1e-9);
  // WHEN the vehicle is blown 0.8 m off the pad (beyond pause_error)
  w.p_ned.x() += 0.8;
  w.follow = false;
  const FlightOutput paused = test::run_ticks(logic, w, 1);
  // THEN the descent pauses, saying so
  EXPECT_TRUE(paused.descent_paused);
  EXPECT_TRUE(test::has_event(paused, "flight descent paused: error 0.8"));
  const FlightOutput still = test::run_ticks(logic, w, 5);
  EXPECT_NEAR(*still.height_target_m, *paused.height_target_m, 1e-12);
  // AND resumes once centred again
  w.follow = true;
  const FlightOutput resumed = test::run_until(
      logic, w, [](const FlightOutput& o) { return !o.descent_paused; }, 100);
  EXPECT_TRUE(test::has_event(resumed, "flight descent resumed"));
  EXPECT_LE(*resumed.horizontal_error_m, 0.3);
  EXPECT_EQ(resumed.state, FlightState::kDescend);
}

TEST(Landing, TouchdownBelowH2OnAValidHeight) {
  // GIVEN descending
  FlightLogic logic(quick_options());
  World w;
  test::engage_landing(logic, w);
  test::run_to_state(logic, w, FlightState::kDescend, 100);
  // WHEN the sonar height reaches h2 (+ tolerance)
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kTouchdown, 200);
  // THEN touchdown starts there, not higher
  ASSERT_EQ(out.state, FlightState::kTouchdown);
  EXPECT_LE(w.height(), 2.0 + 0.15 + 0.15);
  EXPECT_GT(w.height(), 1.8);
  // AND goes down at the touchdown rate (0.25 m/s)
  const double before = *out.height_target_m;
  EXPECT_NEAR(before - *test::run_ticks(logic, w, 4).height_target_m, 0.1, 1e-9);
}

TEST(Landing, TouchdownDetectedThenDisarmThenStandby) {
  // GIVEN a touchdown over the pad; the sonars go blind below 0.6 m as they do (minimum range)
  FlightLogic logic(quick_options());
  World w;
  test::engage_landing(logic, w);
  test::run_to_state(logic, w, FlightState::kTouchdown, 300);
  // WHEN the vehicle comes down on its legs (0.3 m) and stops
  FlightOutput out = test::run_blind_to_state(logic, w, FlightState::kLanded, 200);
  // THEN touchdown is detected (stopped at the landed height for landed_dwell)
  ASSERT_EQ(out.state, FlightState::kLanded);
  EXPECT_TRUE(test::has_event(out, "flight landed: touchdown"));
  EXPECT_NEAR(w.height(), 0.3, 1e-9);
  // AND after disarm_delay, with the FC's land detector saying on-ground, it disarms,
  // repeating the command each second until disarmed
  w.fc.landed = LandedState::kOnGround;
  out = test::run_to_state(logic, w, FlightState::kDisarm, 10);
  EXPECT_FALSE(test::has_command(out, FlightCommand::kDisarm));
  EXPECT_TRUE(test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kDisarm));
  EXPECT_FALSE(test::has_command(test::run_ticks(logic, w, 9), FlightCommand::kDisarm));
  EXPECT_TRUE(test::has_command(test::run_ticks(logic, w, 1), FlightCommand::kDisarm));
  w.fc.armed = false;
  out = test::run_ticks(logic, w, 1);
  // AND then stands by, handing the mode back
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_FALSE(out.engaged);
  EXPECT_FALSE(out.setpoint);
  EXPECT_TRUE(test::has_command(out, FlightCommand::kHandBack));
  EXPECT_TRUE(test::has_event(out, "flight standby: landed and disarmed"));
}

TEST(Landing, FlightControllerLandedStateAlsoMeansTouchdown) {
  // GIVEN a touchdown at 1.5 m
  FlightLogic logic(quick_options());
  World w;
  test::engage_landing(logic, w);
  test::run_to_state(logic, w, FlightState::kTouchdown, 300);
  // WHEN the flight controller reports on-ground for landed_dwell (its own land detector)
  w.fc.landed = LandedState::kOnGround;
  int ticks = 0;
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kLanded, 30, &ticks);
  // THEN that is a touchdown
  EXPECT_EQ(out.state, FlightState::kLanded);
  EXPECT_EQ(ticks, 11);
}

TEST(Landing, DisarmNotConfirmedLeavesItInLandModeWithACriticalWarning) {
  // GIVEN landed and disarming, and a flight controller that never disarms nor changes mode
  FlightOptions o = quick_options();
  FlightLogic logic(o);
  World w;
  test::engage_landing(logic, w);
  w.fc.landed = LandedState::kOnGround;
  test::run_to_state(logic, w, FlightState::kDisarm, 400);
  // WHEN disarm_timeout (12 s) passes THEN standby with a critical warning, the land mode asked
  // for again and no hand-back: never a hold armed on the ground
  int ticks = 0;
  const FlightOutput out = test::run_to_state(logic, w, FlightState::kStandby, 200, &ticks);
  EXPECT_EQ(ticks, 120);
  EXPECT_TRUE(test::has_event(out, "still armed on the ground after 12 s"));
  EXPECT_TRUE(test::has_event(out, "land mode not confirmed"));
  EXPECT_EQ(out.events.at(0).severity, 2);  // MAV_SEVERITY_CRITICAL
  EXPECT_TRUE(test::has_command(out, FlightCommand::kLandMode));
  EXPECT_FALSE(test::has_command(out, FlightCommand::kHandBack));
}

TEST(Landing, AFlightControllerDisarmingAfterTheWarningIsSaidToThePilotOnce) {
  // GIVEN standby left armed on the ground by disarm_timeout
  FlightLogic logic(quick_options());
  World w;
  test::engage_landing(logic, w);
  w.fc.landed = LandedState::kOnGround;
  test::run_to_state(logic, w, FlightState::kDisarm, 400);
  test::run_to_state(logic, w, FlightState::kStandby, 200);
  const auto said = [](const FlightOutput& o) { return test::has_event(o, "landed and disarmed"); };
  EXPECT_FALSE(said(test::run_until(logic, w, said, 49)));
  // WHEN its land detector disarms it 5 s later
  w.fc.armed = false;
  const FlightOutput out = test::run_ticks(logic, w, 1);
  // THEN the pilot hears that it ended, once, and nothing is commanded
  EXPECT_TRUE(test::has_event(out, "flight standby: landed and disarmed, 5 s after the warning"));
  EXPECT_TRUE(out.commands.empty());
  EXPECT_FALSE(said(test::run_until(logic, w, said, 20)));
}

TEST(Landing, RequestsWhileEngagedAreIgnoredAndSaidSo) {
  FlightLogic logic(quick_options());
  World w;
  test::engage_landing(logic, w);
  w.request = FlightRequest::kTakeoff;
  const FlightOutput out = logic.step(w.input());
  EXPECT_EQ(out.state, FlightState::kSearch);
  EXPECT_TRUE(test::has_event(out, "flight busy: takeoff ignored"));
}

}  // namespace
}  // namespace vtol
