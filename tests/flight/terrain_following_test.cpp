// Terrain following: the mission (patterns, CSV, the carrot), the height-source switch, the PID,
// the flight logic's follow state, and a closed loop over a terrain profile.
#include "vtolpilot/flight/terrain_following.hpp"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "flight_world.hpp"
#include "vtolpilot/flight/flight_logic.hpp"

namespace vtol {
namespace {

TEST(MissionPattern, ALineGoesAheadAlongTheHeading) {
  // GIVEN a 20 m line from (1, 2) facing east
  MissionOptions o;
  o.pattern = "line";
  o.length_m = 20;
  // WHEN it is laid out
  const auto w = generate_mission(o, Eigen::Vector2d(1, 2), M_PI / 2);
  // THEN one waypoint 20 m east
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0].ne_m.x(), 1.0, 1e-9);
  EXPECT_NEAR(w[0].ne_m.y(), 22.0, 1e-9);
  EXPECT_DOUBLE_EQ(w[0].height_m, o.height_m);
}

TEST(MissionPattern, ASquareAndACircleEndWhereTheyStarted) {
  MissionOptions o;
  o.pattern = "square";
  const auto sq = generate_mission(o, Eigen::Vector2d(5, 5), 0.3);
  ASSERT_EQ(sq.size(), 4u);
  EXPECT_NEAR((sq.back().ne_m - Eigen::Vector2d(5, 5)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((sq[1].ne_m - sq[0].ne_m).norm(), o.length_m, 1e-9);
  o.pattern = "circle";
  const auto c = generate_mission(o, Eigen::Vector2d(0, 0), 0.0);
  ASSERT_EQ(c.size(), static_cast<std::size_t>(o.circle_points));
  EXPECT_NEAR(c.back().ne_m.norm(), 0.0, 1e-9);
  for (const auto& p : c)
    EXPECT_NEAR((p.ne_m - Eigen::Vector2d(0, o.radius_m)).norm(), o.radius_m, 1e-9);
}

TEST(MissionPattern, ALawnmowerSweepsItsLegsSpacingApart) {
  // GIVEN 20 m legs, 6 m wide, 3 m apart, facing north
  MissionOptions o;
  o.pattern = "lawnmower";
  o.length_m = 20;
  o.width_m = 6;
  o.spacing_m = 3;
  const auto w = generate_mission(o, Eigen::Vector2d(0, 0), 0.0);
  // THEN 3 legs: out, across, back, across, out
  ASSERT_EQ(w.size(), 5u);
  EXPECT_NEAR(w[0].ne_m.x(), 20, 1e-9);
  EXPECT_NEAR(w[1].ne_m.y(), 3, 1e-9);
  EXPECT_NEAR(w[2].ne_m.x(), 0, 1e-9);
  EXPECT_NEAR(w[4].ne_m.x(), 20, 1e-9);
  EXPECT_NEAR(w[4].ne_m.y(), 6, 1e-9);
}

std::optional<Eigen::Vector2d> flat_earth(double lat, double lon, const void*) {
  return Eigen::Vector2d((lat - 47.0) * 111'000.0, (lon - 8.0) * 76'000.0);
}

TEST(MissionCsv, LocalAndGlobalRowsWithDefaults) {
  MissionOptions o;
  o.height_m = 3;
  // GIVEN a local file with some columns, and a lat/lon one
  auto local = parse_mission_csv("north_m,east_m,speed_m_s\n10,0,2\n10,10,0.5\n", "m.csv", o);
  ASSERT_TRUE(local) << local.error().message;
  ASSERT_EQ(local.value().size(), 2u);
  EXPECT_DOUBLE_EQ(local.value()[0].speed_m_s, 2.0);
  EXPECT_DOUBLE_EQ(local.value()[1].height_m, 3.0);  // the default
  auto global = parse_mission_csv("lat_deg,lon_deg,height_m,hold_s\n47.0001,8,1.5,2\n", "g.csv", o,
                                  flat_earth);
  ASSERT_TRUE(global) << global.error().message;
  EXPECT_NEAR(global.value()[0].ne_m.x(), 11.1, 1e-6);
  EXPECT_EQ(global.value()[0].hold_us, 2 * kUsPerSecond);
}

TEST(MissionCsv, BadFilesAreRefusedWithTheLine) {
  MissionOptions o;
  EXPECT_FALSE(parse_mission_csv("x,y\n1,2\n", "a.csv", o));
  EXPECT_FALSE(parse_mission_csv("lat_deg,lon_deg\n1,2\n", "b.csv", o));  // no converter
  auto bad = parse_mission_csv("north_m,east_m\n1,2\n3,x\n", "c.csv", o);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("c.csv:3"), std::string::npos) << bad.error().message;
  auto low = parse_mission_csv("north_m,east_m,height_m\n1,2,0.1\n", "d.csv", o);
  ASSERT_FALSE(low);
  EXPECT_FALSE(parse_mission_csv("north_m,east_m\n", "e.csv", o));  // no waypoints
}

TEST(MissionCsv, LatitudesAndLongitudesOffTheEarthAreRefused) {
  // GIVEN rows with a latitude or longitude no place has (found by mission_csv_fuzz: 2e307
  // converted to an infinite north)
  MissionOptions o;
  for (const char* row : {"2e307,8", "-90.5,8", "47,180.5", "47,-1e300"}) {
    // WHEN parsed with a converter
    auto bad = parse_mission_csv(std::string("lat_deg,lon_deg\n47,8\n") + row + "\n", "g.csv", o,
                                 flat_earth);
    // THEN refused at its line, saying the ranges
    ASSERT_FALSE(bad) << row;
    EXPECT_NE(bad.error().message.find("g.csv:3: lat_deg must be in [-90, 90]"), std::string::npos)
        << bad.error().message;
  }
  // AND the poles and the antimeridian are places
  EXPECT_TRUE(parse_mission_csv("lat_deg,lon_deg\n90,180\n-90,-180\n", "g.csv", o, flat_earth));
}

TEST(MissionTrackerTest, TheCarrotMovesAtTheLegSpeedAndWaitsForTheVehicle) {
  // GIVEN a 10 m leg north at 2 m/s, the vehicle standing at the start
  MissionWaypoint w;
  w.ne_m = Eigen::Vector2d(10, 0);
  w.speed_m_s = 2.0;
  MissionTracker t({w}, Eigen::Vector2d(0, 0), 0.5, 2.0, 0);
  t.step(0, Eigen::Vector2d(0, 0));
  // WHEN 0.5 s pass: the carrot is 1 m ahead
  auto p = t.step(500'000, Eigen::Vector2d(0, 0));
  EXPECT_NEAR(p.carrot_ne_m.x(), 1.0, 1e-9);
  // THEN it never runs more than the lead ahead of a vehicle that does not follow
  for (int i = 0; i < 20; ++i) p = t.step(500'000 + (i + 1) * 100'000, Eigen::Vector2d(0, 0));
  EXPECT_NEAR(p.carrot_ne_m.x(), 2.0, 1e-9);
  EXPECT_FALSE(p.done);
}

TEST(MissionTrackerTest, WaypointsAreReachedHeldAndTheMissionEnds) {
  MissionWaypoint a, b;
  a.ne_m = Eigen::Vector2d(2, 0);
  a.hold_us = 1 * kUsPerSecond;
  b.ne_m = Eigen::Vector2d(2, 2);
  MissionTracker t({a, b}, Eigen::Vector2d(0, 0), 0.3, 5.0, 500'000);
  TimeUs now = 0;
  Eigen::Vector2d p(0, 0);
  MissionProgress m;
  // The vehicle sits on the carrot: it flies the legs exactly.
  for (int i = 0; i < 200 && !m.done; ++i, now += 100'000) {
    m = t.step(now, p);
    if (m.leg == 0 && m.holding) {
      EXPECT_NEAR((p - a.ne_m).norm(), 0.0, 0.3);
    }
    p = m.carrot_ne_m;
  }
  EXPECT_TRUE(m.done);
  EXPECT_EQ(m.leg, 1u);
  // 2 m + 2 m at 1 m/s, 1 s hold, 0.5 s final hold: about 5.5 s
  EXPECT_NEAR(us_to_s(now), 5.6, 0.3);
}

HeightReading reading(bool valid, double h, double sigma = 0.05) {
  return HeightReading{valid, h, sigma, 0.0, false};
}

TEST(HeightSwitch, ThePreferredSourceWinsOnceHealthyAndAFailingOneIsLeftAtOnce) {
  HeightSwitchOptions o;
  o.blend = false;
  HeightSourceSwitch sw(o);
  HeightReadings r;
  r.laser = reading(true, 3.0);
  // GIVEN only the laser: it is used at once
  auto c = sw.step(0, r);
  EXPECT_EQ(c.active, HeightSource::kLaser);
  // WHEN the vision map comes: not before it is healthy and the laser held min_dwell
  r.vision = reading(true, 3.1);
  TimeUs t = 0;
  for (; t < 3 * kUsPerSecond && sw.active() != HeightSource::kVision; t += 33'000) sw.step(t, r);
  EXPECT_EQ(sw.active(), HeightSource::kVision);
  EXPECT_GE(t, o.min_dwell_us);
  // THEN a vision failure goes to the laser on that very tick
  r.vision.valid = false;
  c = sw.step(t + 33'000, r);
  EXPECT_EQ(c.active, HeightSource::kLaser);
  EXPECT_TRUE(c.switched);
  EXPECT_DOUBLE_EQ(c.height_m, 3.0);
}

TEST(HeightSwitch, AMapThatContradictsTheLaserIsNotTakenOverItUntilTheyAgree) {
  // GIVEN the laser in use at 3 m and the vision map healthy but saying 1.5 m (a young map on a
  // few bad points)
  HeightSwitchOptions o;
  o.blend = false;
  HeightSourceSwitch sw(o);
  HeightReadings r;
  r.laser = reading(true, 3.0);
  HeightChoice c = sw.step(0, r);
  ASSERT_EQ(c.active, HeightSource::kLaser);
  r.vision = reading(true, 1.5);
  TimeUs t = 33'000;
  // WHEN min_dwell and healthy_after have long passed
  for (; t < 5 * kUsPerSecond; t += 33'000) c = sw.step(t, r);
  // THEN the laser stays, and the tick says which source it refused
  EXPECT_EQ(c.active, HeightSource::kLaser);
  EXPECT_EQ(c.refused, HeightSource::kVision);
  EXPECT_DOUBLE_EQ(c.height_m, 3.0);
  // AND once the map agrees within handover_max_difference (0.5 m) it takes over
  r.vision = reading(true, 2.6);
  c = sw.step(t, r);
  EXPECT_EQ(c.active, HeightSource::kVision);
  EXPECT_TRUE(c.switched);
  EXPECT_EQ(c.refused, HeightSource::kNone);
  // AND a laser that fails is left for the map whatever the map says
  HeightSourceSwitch sw2(o);
  r.vision.valid = false;
  sw2.step(0, r);
  r.vision = reading(true, 1.5);
  for (t = 33'000; t < 3 * kUsPerSecond; t += 33'000) sw2.step(t, r);
  ASSERT_EQ(sw2.active(), HeightSource::kLaser);
  r.laser.valid = false;
  EXPECT_EQ(sw2.step(t, r).active, HeightSource::kVision);
}

TEST(HeightSwitch, AFlickeringSourceDoesNotMakeItChatter) {
  // GIVEN the laser steady and the vision map valid 0.3 s, invalid 0.1 s, over and over
  HeightSwitchOptions o;
  HeightSourceSwitch sw(o);
  HeightReadings r;
  r.laser = reading(true, 3.0);
  int switches = 0;
  for (TimeUs t = 0; t < 20 * kUsPerSecond; t += 33'000) {
    r.vision = reading((t / 100'000) % 4 != 3, 3.05);
    // (the first tick takes the first valid source, vision, and leaves it when it drops)
    if (sw.step(t, r).switched && t > kUsPerSecond) ++switches;
  }
  // THEN it never becomes healthy (healthy_after 0.5 s): the laser all along
  EXPECT_EQ(sw.active(), HeightSource::kLaser);
  EXPECT_EQ(switches, 0);
}

TEST(HeightSwitch, AgreeingHealthySourcesAreBlendedByInverseVariance) {
  HeightSwitchOptions o;
  HeightSourceSwitch sw(o);
  HeightReadings r;
  r.vision = reading(true, 3.0, 0.1);
  r.sonar = reading(true, 3.1, 0.1);
  r.laser = reading(true, 4.0, 0.1);  // disagrees: left out
  HeightChoice c;
  for (TimeUs t = 0; t <= kUsPerSecond; t += 100'000) c = sw.step(t, r);
  EXPECT_EQ(c.active, HeightSource::kVision);
  EXPECT_TRUE(c.blended);
  EXPECT_EQ(c.blended_count, 2);
  EXPECT_NEAR(c.height_m, 3.05, 1e-9);
  EXPECT_NEAR(c.sigma_m, 0.1 / std::sqrt(2.0), 1e-9);
}

TEST(HeightSwitch, PriorityListsAreChecked) {
  EXPECT_EQ(parse_priority("laser,sonar").size(), 2u);
  EXPECT_TRUE(parse_priority("laser,laser").empty());
  EXPECT_TRUE(parse_priority("radar").empty());
}

TEST(TerrainPidTest, TheIntegralDoesNotWindUpWhileTheCommandIsClamped) {
  TerrainPidOptions o;
  TerrainPid pid(o);
  // GIVEN a large error for 10 s: the command saturates at the climb rate
  TerrainPidReport r;
  for (int i = 0; i < 100; ++i) r = pid.step(0.1, 5.0, 0.0, 0.0);
  EXPECT_TRUE(r.saturated);
  EXPECT_DOUBLE_EQ(r.v_up_m_s, o.max_climb_rate_m_s);
  // THEN the integral stayed where it was when the clamp began (it cannot grow past the clamp)
  EXPECT_LT(r.i_m_s, 0.1);
  // and at zero error the command comes back at once
  r = pid.step(0.1, 0.0, 0.0, 0.0);
  EXPECT_LT(std::abs(r.v_up_m_s), 0.1);
}

TEST(TerrainPidTest, TheFeedForwardClimbsWithTheTerrainWithoutError) {
  TerrainPid pid(TerrainPidOptions{});
  const auto r = pid.step(0.1, 0.0, 0.0, 0.4);
  EXPECT_NEAR(r.v_up_m_s, 0.4, 1e-12);
  EXPECT_NEAR(r.ff_m_s, 0.4, 1e-12);
}

// --- the flight logic's follow state, over a terrain profile -----------------------------------

// A vehicle whose flight controller tracks the position setpoint with a first-order loop
// (v = K·(sp − p), K = 1/s horizontally and vertically), over terrain g(n, e) (height up), with
// a sonar-like height (σ = 2 cm) on every tick of a 30 Hz loop.
struct TerrainWorld {
  std::function<double(double, double)> ground_up_m;
  Eigen::Vector3d p = Eigen::Vector3d(0, 0, -3);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  TimeUs t_us = 1'000'000;
  TimeUs dt_us = 33'333;
  std::mt19937_64 rng{1};
  bool height_valid = true;
  bool give_map = true;

  double height() const { return -p.z() - ground_up_m(p.x(), p.y()); }

  FlightInput input(FlightRequest request = FlightRequest::kNone) {
    FlightInput in;
    in.t_us = t_us;
    in.may_engage = true;
    in.fc = FcState{true, true, LandedState::kInAir, true, false, false};
    in.local = LocalPositionSample{p, v};
    in.attitude = AttitudeSample{};
    in.last_frame_us = t_us;
    std::normal_distribution<double> noise(0.0, 0.02);
    const double h = height() + noise(rng);
    in.height.started = true;
    in.height.valid = height_valid;
    in.height.height_m = h;
    in.height.t_us = t_us;
    in.height.covariance(0, 0) = 0.02 * 0.02;
    in.terrain_heights.sonar = HeightReading{height_valid, h, 0.02, 0.0, false};
    if (give_map) {
      in.terrain_z_ned_m = [this](const Eigen::Vector2d& ne) {
        return std::optional<double>(-ground_up_m(ne.x(), ne.y()));
      };
    }
    in.request = request;
    return in;
  }

  void apply(const FlightOutput& out) {
    const double dt_s = us_to_s(dt_us);
    if (out.setpoint) {
      v = (out.setpoint->p_ned_m - p) * 1.0;
      p += v * dt_s;
    }
    t_us += dt_us;
  }
};

FlightOptions follow_options(double speed_m_s, double height_m) {
  FlightOptions o;
  o.terrain.mission.pattern = "line";
  o.terrain.mission.length_m = 60;
  o.terrain.mission.speed_m_s = speed_m_s;
  o.terrain.mission.height_m = height_m;
  o.controller.max_step_m = 1.3;  // 2 m/s needs 2·√(max_step·a_max) ≥ 2
  o.controller.fc_bandwidth_rad_s = 1.0;
  return o;
}

struct FollowFigures {
  double rms_m = 0, max_m = 0, min_height_m = 1e9;
  FlightState end = FlightState::kStandby;
  int ticks = 0;
};

FollowFigures fly(FlightLogic& logic, TerrainWorld& w, double target_m, int max_ticks) {
  FollowFigures f;
  FlightOutput out = logic.step(w.input(FlightRequest::kFollow));
  w.apply(out);
  double sum2 = 0;
  int n = 0;
  for (int i = 0; i < max_ticks && out.state == FlightState::kFollow; ++i) {
    out = logic.step(w.input());
    w.apply(out);
    // Judged once the vehicle has settled on its first leg (5 s).
    if (i > 150) {
      const double e = w.height() - target_m;
      sum2 += e * e;
      ++n;
      f.max_m = std::max(f.max_m, std::abs(e));
      f.min_height_m = std::min(f.min_height_m, w.height());
    }
  }
  f.rms_m = n ? std::sqrt(sum2 / n) : 0;
  f.end = out.state;
  f.ticks = n;
  return f;
}

double hills(double n, double e) {
  return 1.0 * std::sin(2 * M_PI * n / 25.0) + 0.5 * std::sin(2 * M_PI * (n + e) / 11.0);
}

TEST(FollowTerrain, AtTwoMetresPerSecondThreeMetresOverHillsTheHeightHolds) {
  // GIVEN hills of ±1.5 m, a 60 m line at 2 m/s, 3 m above the terrain, seeds 1-10
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    FlightOptions o = follow_options(2.0, 3.0);
    FlightLogic logic(o);
    TerrainWorld w;
    w.rng.seed(seed);
    w.ground_up_m = hills;
    w.p.z() = -(3.0 + hills(0, 0));
    // WHEN it follows the terrain
    const FollowFigures f = fly(logic, w, 3.0, 2000);
    std::printf("hills 2 m/s 3 m, seed %d: height error rms %.3f m, max %.3f m\n",
                static_cast<int>(seed), f.rms_m, f.max_m);
    // THEN the source design's targets: rms ≤ 0.15 m, max ≤ 0.5 m, and the mission ends
    EXPECT_GT(f.ticks, 600) << "seed " << seed;
    EXPECT_LE(f.rms_m, 0.15) << "seed " << seed;
    EXPECT_LE(f.max_m, 0.5) << "seed " << seed;
    EXPECT_EQ(f.end, FlightState::kHandBack) << "seed " << seed;
  }
}

TEST(FollowTerrain, TheLookAheadFeedForwardIsWhatKeepsItTight) {
  // GIVEN the same flight with and without the map's look-ahead
  auto run = [](bool map) {
    FlightLogic logic(follow_options(2.0, 3.0));
    TerrainWorld w;
    w.ground_up_m = hills;
    w.give_map = map;
    w.p.z() = -(3.0 + hills(0, 0));
    return fly(logic, w, 3.0, 2000);
  };
  const FollowFigures with = run(true), without = run(false);
  std::printf("look-ahead: rms %.3f m with, %.3f m without\n", with.rms_m, without.rms_m);
  // THEN without the feed-forward the PID alone lags the hills (measurably worse)
  EXPECT_LT(with.rms_m * 1.5, without.rms_m) << with.rms_m << " vs " << without.rms_m;
}

TEST(FollowTerrain, OneMetreOverAStepNeverCloserThanHalfAMetre) {
  // GIVEN a 1 m step down then back up, at 1 m above the terrain and 1 m/s
  auto step = [](double n, double) { return n > 20 && n < 35 ? -1.0 : 0.0; };
  FlightLogic logic(follow_options(1.0, 1.0));
  TerrainWorld w;
  w.ground_up_m = step;
  w.p.z() = -1.0;
  const FollowFigures f = fly(logic, w, 1.0, 3000);
  std::printf("1 m step at 1 m: lowest clearance %.2f m\n", f.min_height_m);
  // THEN the clearance stays above 0.5 m (the step up is the hard part)
  EXPECT_GT(f.min_height_m, 0.5);
  EXPECT_EQ(f.end, FlightState::kHandBack);
}

TEST(FollowTerrain, RefusedWithoutAHeightHoldsThenAbortsWhenItIsLost) {
  FlightOptions o = follow_options(1.0, 3.0);
  FlightLogic logic(o);
  TerrainWorld w;
  w.ground_up_m = [](double, double) { return 0.0; };
  // GIVEN no height source: refused
  w.height_valid = false;
  FlightOutput out = logic.step(w.input(FlightRequest::kFollow));
  EXPECT_EQ(out.state, FlightState::kStandby);
  EXPECT_TRUE(test::has_event(out, "no height above the terrain"));
  // WHEN it is engaged with one and then loses it
  w.height_valid = true;
  out = logic.step(w.input(FlightRequest::kFollow));
  w.apply(out);
  ASSERT_EQ(out.state, FlightState::kFollow);
  for (int i = 0; i < 30; ++i) w.apply(out = logic.step(w.input()));
  w.height_valid = false;
  // THEN after height_timeout the setpoint freezes (braking first, along the acceleration
  // bound), after height_abort it aborts
  std::optional<Eigen::Vector3d> frozen;
  for (int i = 0; i < 400 && out.state == FlightState::kFollow; ++i) {
    out = logic.step(w.input());
    w.apply(out);
    const double lost_s = (i + 1) * us_to_s(w.dt_us);
    const double braking_s = o.terrain.mission.speed_m_s / o.controller.max_accel_m_s2();
    if (lost_s > us_to_s(o.terrain.height_timeout_us) + braking_s + 0.1 && out.setpoint) {
      if (frozen) {
        EXPECT_NEAR((*frozen - out.setpoint->p_ned_m).norm(), 0.0, 1e-9);
      }
      frozen = out.setpoint->p_ned_m;
    }
  }
  EXPECT_EQ(out.state, FlightState::kAbort);
  EXPECT_TRUE(frozen.has_value());
}

TEST(FollowTerrain, AMissionEndingInALandingSearchesAtItsLastWaypoint) {
  FlightOptions o = follow_options(1.0, 3.0);
  o.terrain.mission.length_m = 5;
  o.terrain.mission.end = "land";
  FlightLogic logic(o);
  TerrainWorld w;
  w.ground_up_m = [](double, double) { return 0.0; };
  FlightOutput out = logic.step(w.input(FlightRequest::kFollow));
  for (int i = 0; i < 600 && out.state == FlightState::kFollow; ++i) {
    w.apply(out);
    out = logic.step(w.input());
  }
  EXPECT_EQ(out.state, FlightState::kSearch);
  EXPECT_NEAR(w.p.x(), 5.0, 1.0);
}

}  // namespace
}  // namespace vtol
