#include "vtolpilot/sim/scenario.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "vtolpilot/core/build_info.hpp"
#include "vtolpilot/loop/loop.hpp"
#include "vtolpilot/record/flight_dir.hpp"
#include "vtolpilot/sim/px4_world.hpp"
#include "vtolpilot/sim/video.hpp"

namespace vtol {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

void landing(SimConfig& c) {
  SimOptions& s = c.sim;
  s.mission = "land";
}
void landing_gusts(SimConfig& c) {
  SimOptions& s = c.sim;
  landing(c);
  s.wind.gust_max_m_s = 3.0;
  s.wind.gust_interval_us = 6 * kUsPerSecond;
  s.wind.turbulence_sigma_m_s = 0.3;
}
void precland(SimConfig& c) {
  landing(c);
  c.sim.role = "report";
}
void takeoff(SimConfig& c) {
  c.sim.mission = "takeoff";
}
void takeoff_wind(SimConfig& c) {
  SimOptions& s = c.sim;
  s.mission = "takeoff";
  s.wind.steady_east_m_s = 3.0;
  s.wind.turbulence_sigma_m_s = 0.3;
}
void occlusion(SimConfig& c) {
  SimOptions& s = c.sim;
  landing(c);
  s.faults.occlusion_height_m = 3.5;
  s.faults.occlusion_duration_s = 3.0;
}
void no_pad(SimConfig& c) {
  SimOptions& s = c.sim;
  landing(c);
  s.faults.pad_visible = false;
  // Four searches of the default 60 m box at 1 m/s, with the climbs back between them.
  s.time_limit_us = std::max<TimeUs>(s.time_limit_us, 420 * kUsPerSecond);
}
void sonar_failure(SimConfig& c) {
  SimOptions& s = c.sim;
  landing(c);
  s.faults.sonar_failure_height_m = 3.0;
}
void camera_stall(SimConfig& c) {
  SimOptions& s = c.sim;
  landing(c);
  s.faults.camera_stall_height_m = 3.0;
  s.faults.camera_stall_duration_s = 3.0;
}
void link_loss(SimConfig& c) {
  SimOptions& s = c.sim;
  landing(c);
  s.faults.link_loss_height_m = 3.0;
  s.faults.link_loss_duration_s = 5.0;
}
void distractors(SimConfig& c) {
  SimOptions& s = c.sim;
  landing(c);
  s.faults.distractors = 6;
}

// Issue 12's wider fault matrix (each judged as any landing: landed on the pad or aborted
// safely, never unsafe).
void two_sonars_dead(SimConfig& c) {
  sonar_failure(c);
  c.sim.faults.sonar_failed_legs = 2;
}
void decoy_pad(SimConfig& c) {
  landing(c);
  c.sim.faults.decoy_distance_m = 4.0;
}
void gps_glitch(SimConfig& c) {
  landing(c);
  c.sim.faults.gps_glitch_height_m = 3.0;
  c.sim.faults.gps_glitch_m = 5.0;
}
// Above the design's envelope (3 m/s): must hold or abort safely, never crash.
void gusts_5(SimConfig& c) {
  landing_gusts(c);
  c.sim.wind.gust_max_m_s = 5.0;
  c.sim.wind.turbulence_sigma_m_s = 0.5;
}

// The pilot takes over (position hold) as a state begins: the daemon must let go at once,
// the FC holding where it is (aborted safely), whatever the state.
void pilot_takeover(SimConfig& c, void (*mission)(SimConfig&), const char* state) {
  mission(c);
  c.sim.faults.pilot_takeover_state = state;
}
// The ground station sends NAV_LAND every 2 s while the daemon lands: ignored, said so, landed.
void nav_land_repeated(SimConfig& c) {
  landing_gusts(c);
  c.sim.faults.request_repeat_s = 2.0;
}
// The FC will not enter OFFBOARD / GUIDED: the request ends in an abort, the FC keeping control.
void fc_refuses_control(SimConfig& c) {
  landing(c);
  c.sim.faults.fc_refuses_control = true;
}

// The FC reboots at 3 m on the way down (2 s silent, a new clock and local origin, position
// hold): the daemon lets go, the FC holding.
void fc_reboot(SimConfig& c) {
  landing(c);
  c.sim.faults.fc_reboot_height_m = 3.0;
  c.sim.faults.fc_reboot_gap_s = 2.0;
}
// A noisy serial line: two bursts of up to 200 random bytes a second each way: landed.
void serial_garbage(SimConfig& c) {
  landing_gusts(c);
  c.sim.faults.serial_garbage_rate_hz = 2.0;
  c.sim.faults.serial_garbage_max_bytes = 200;
  c.sim.faults.request_retry_s = 1.0;  // the ground station's request may be hit: it retries
}
// Half the MAVLink frames lost each way, the whole flight: landed.
void lossy_link(SimConfig& c) {
  landing_gusts(c);
  c.sim.faults.serial_frame_loss = 0.5;
  c.sim.faults.request_retry_s = 1.0;
}
// Bursts of up to 10 dropped frames (a third of a second) every 2 s on average: landed.
void frame_drops(SimConfig& c) {
  landing_gusts(c);
  c.sim.faults.frame_drop_rate_hz = 0.5;
  c.sim.faults.frame_drop_max = 10;
}
// Each frame up to 200 ms later than usual (stamped with its true exposure): landed.
void exposure_jitter(SimConfig& c) {
  landing_gusts(c);
  c.sim.faults.exposure_jitter_us = 200'000;
}
// One sonar sticks at its 3 m reading: landed on the other three.
void sonar_stuck(SimConfig& c) {
  landing(c);
  c.sim.faults.sonar_stuck_height_m = 3.0;
  c.sim.faults.sonar_stuck_legs = 1;
}
// The ground tilted 10° (rising north), the pad on a level disc in it / on the slope itself.
void sloped_ground(SimConfig& c) {
  landing(c);
  c.sim.terrain.kind = "plane";
  c.sim.terrain.plane_slope_rad = 10.0 * M_PI / 180.0;
}
void sloped_pad(SimConfig& c) {
  sloped_ground(c);
  c.sim.terrain.pad_level = false;
}
// NAV_LAND with the vehicle disarmed on the pad: refused, nothing moves.
void land_on_ground(SimConfig& c) {
  landing(c);
  c.sim.faults.request_on_ground = true;
}
// The FC will not arm for the take-off: aborted, standing disarmed.
void fc_refuses_arming(SimConfig& c) {
  takeoff(c);
  c.sim.faults.fc_refuses_arming = true;
}

void search_fast(SimConfig& c) {
  landing(c);
  // A pad out of sight at the start, searched for at 3 m/s, with the FC's timing of PX4 SITL
  // (issue 18): local position at 10 Hz, its clock 0.8 % slow, 0–10 ms of jitter on the link.
  c.sim.max_start_offset_m = 12.0;
  c.flight.landing.search.speed_m_s = 3.0;
  c.sim.fc.local_position_rate_hz = 10.0;
  c.sim.fc.attitude_rate_hz = 25.0;
  c.sim.fc.clock_skew = -0.008;
  c.sim.link_jitter_us = 10'000;
}

// Terrain following (issue 13's runs): a 40 m line north from near the pad at `speed` and
// `height` above the terrain, the vision map on, the FC's laser rangefinder streaming; the
// vehicle starts at the mission's height over the ground. Faster legs need a larger per-tick
// step bound (the controller's speed bound 2·√(max_step·a_max): 1.3 m for 2 m/s).
void follow(SimConfig& c, double speed_m_s, double height_m) {
  SimOptions& s = c.sim;
  s.mission = "follow";
  s.start_height_m = height_m;
  s.fc.rangefinder = true;
  c.terrain.enabled = true;
  TerrainFollowingOptions& t = c.flight.terrain;
  t.mission.pattern = "line";
  t.mission.length_m = 40.0;
  t.mission.speed_m_s = speed_m_s;
  t.mission.height_m = height_m;
  c.flight.controller.max_step_m = std::max(c.flight.controller.max_step_m, 1.3);
  s.time_limit_us = s_to_us(t.mission.length_m / speed_m_s + 40.0);
}
// Hills over the line's first 20-odd metres.
void hills(SimConfig& c) {
  SimTerrainOptions& t = c.sim.terrain;
  t.kind = "hills";
  t.hill_count = 16;
  t.hill_extent_m = 20.0;
}
void follow_hills(SimConfig& c) {
  follow(c, 2.0, 3.0);
  hills(c);
}
void follow_hills_slow(SimConfig& c) {
  follow(c, 0.5, 3.0);
  hills(c);
}
void follow_low(SimConfig& c) {
  follow(c, 2.0, 1.0);
  hills(c);
}
void follow_step(SimConfig& c) {
  follow(c, 1.0, 2.0);
  c.sim.terrain.kind = "step";
  c.sim.terrain.step_position_m = 15.0;
}
void follow_slope(SimConfig& c) {
  follow(c, 1.0, 2.0);
  c.sim.terrain.kind = "slope";
  c.sim.terrain.slope_start_m = 10.0;
}
void follow_featureless(SimConfig& c) {
  follow_hills(c);
  c.sim.terrain.feature_poor_count = 12;
  c.sim.terrain.feature_poor_size_m = 3.0;
  c.sim.terrain.feature_poor_spread_m = 20.0;
}
void follow_high(SimConfig& c) {
  follow(c, 2.0, 8.0);
  hills(c);
}

bool landing_state_done(FlightState s) {
  return s == FlightState::kStandby || s == FlightState::kAbort;
}

}  // namespace

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> kScenarios = {
      {"landing", "landing from 5 m, up to 2 m off the pad, still air", ExpectedOutcome::kSuccess,
       landing},
      {"landing-gusts", "the same in gusts up to 3 m/s and 0.3 m/s turbulence",
       ExpectedOutcome::kSuccess, landing_gusts},
      {"precland", "landing by the FC's own precision landing on our LANDING_TARGET (px4-sitl)",
       ExpectedOutcome::kSuccess, precland},
      {"takeoff", "take-off to 5 m from the pad, still air", ExpectedOutcome::kSuccess, takeoff},
      {"takeoff-wind", "take-off to 5 m in a 3 m/s side wind", ExpectedOutcome::kSuccess,
       takeoff_wind},
      {"occlusion", "the pad covered for 3 s from 3.5 m on the way down", ExpectedOutcome::kSuccess,
       occlusion},
      {"no-pad", "no pad to be found: must abort safely", ExpectedOutcome::kAbort, no_pad},
      {"sonar-failure", "every sonar dies at 3 m on the way down", ExpectedOutcome::kAbort,
       sonar_failure},
      {"camera-stall", "the camera stalls for 3 s at 3 m", ExpectedOutcome::kAbort, camera_stall},
      {"link-loss", "the serial link is silent for 5 s at 3 m", ExpectedOutcome::kAbort, link_loss},
      {"distractors", "six red patches around the pad", ExpectedOutcome::kSuccess, distractors},
      {"two-sonars-dead", "two of the four sonars die at 3 m on the way down",
       ExpectedOutcome::kSuccess, two_sonars_dead},
      {"decoy-pad", "a second pad, the same red disc, 4 m from the pad", ExpectedOutcome::kSuccess,
       decoy_pad},
      {"gps-glitch", "the FC's local position jumps 5 m at 3 m on the way down",
       ExpectedOutcome::kSuccess, gps_glitch},
      {"gusts-5", "gusts up to 5 m/s and 0.5 m/s turbulence: above the envelope",
       ExpectedOutcome::kSafe, gusts_5},
      {"pilot-takeover-search", "the pilot takes over (position hold) as the search begins",
       ExpectedOutcome::kAbort, [](SimConfig& c) { pilot_takeover(c, landing_gusts, "search"); }},
      {"pilot-takeover-descend", "the pilot takes over as the descent begins",
       ExpectedOutcome::kAbort, [](SimConfig& c) { pilot_takeover(c, landing_gusts, "descend"); }},
      {"pilot-takeover-touchdown", "the pilot takes over as the touchdown begins",
       ExpectedOutcome::kAbort,
       [](SimConfig& c) { pilot_takeover(c, landing_gusts, "touchdown"); }},
      {"pilot-takeover-ascend", "the pilot takes over as the take-off's climb begins",
       ExpectedOutcome::kAbort, [](SimConfig& c) { pilot_takeover(c, takeoff_wind, "ascend"); }},
      {"nav-land-repeated", "the ground station repeats NAV_LAND every 2 s while landing",
       ExpectedOutcome::kSuccess, nav_land_repeated},
      {"fc-refuses-control", "the flight controller denies OFFBOARD / GUIDED",
       ExpectedOutcome::kAbort, fc_refuses_control},
      {"fc-refuses-arming", "the flight controller will not arm for the take-off",
       ExpectedOutcome::kAbort, fc_refuses_arming},
      {"land-on-ground", "NAV_LAND with the vehicle disarmed on the pad", ExpectedOutcome::kAbort,
       land_on_ground},
      {"fc-reboot", "the FC reboots at 3 m on the way down (2 s silent, new clock and origin)",
       ExpectedOutcome::kAbort, fc_reboot},
      {"serial-garbage", "bursts of random bytes on the serial line, 2 a second each way",
       ExpectedOutcome::kSuccess, serial_garbage},
      {"lossy-link", "half the MAVLink frames lost each way, the whole flight",
       ExpectedOutcome::kSafe, lossy_link},
      {"frame-drops", "bursts of up to 10 dropped camera frames, every 2 s on average",
       ExpectedOutcome::kSuccess, frame_drops},
      {"exposure-jitter", "each camera frame up to 200 ms late", ExpectedOutcome::kSuccess,
       exposure_jitter},
      {"sonar-stuck", "one sonar sticks at its 3 m reading", ExpectedOutcome::kSuccess,
       sonar_stuck},
      {"sloped-ground", "the ground tilted 10°, the pad on a level disc in it",
       ExpectedOutcome::kSuccess, sloped_ground},
      {"sloped-pad", "the pad on ground tilted 10°", ExpectedOutcome::kSuccess, sloped_pad},
      {"search-fast", "the pad up to 12 m off, searched for at 3 m/s, PX4 SITL's link timing",
       ExpectedOutcome::kSuccess, search_fast},
      {"follow-hills", "terrain following: 40 m at 2 m/s, 3 m above hills",
       ExpectedOutcome::kSuccess, follow_hills},
      {"follow-hills-slow", "terrain following: 40 m at 0.5 m/s, 3 m above hills",
       ExpectedOutcome::kSuccess, follow_hills_slow},
      {"follow-low", "terrain following: 40 m at 2 m/s, 1 m above hills", ExpectedOutcome::kSuccess,
       follow_low},
      {"follow-step", "terrain following: a 1 m step up at 1 m/s, 2 m above",
       ExpectedOutcome::kSuccess, follow_step},
      {"follow-slope", "terrain following: a 30 % slope at 1 m/s, 2 m above",
       ExpectedOutcome::kSuccess, follow_slope},
      {"follow-featureless", "terrain following over hills with feature-poor patches",
       ExpectedOutcome::kSuccess, follow_featureless},
      {"follow-high", "terrain following 8 m above hills: beyond the sonars' range",
       ExpectedOutcome::kSuccess, follow_high},
  };
  return kScenarios;
}

const Scenario* find_scenario(const std::string& name) {
  for (const Scenario& s : scenarios()) {
    if (name == s.name) return &s;
  }
  return nullptr;
}

RunResult run_simulation(const SimConfig& base, const std::string& scenario, int index,
                         std::uint64_t seed, const RunOutputs& outputs, const JudgeOptions& judge,
                         const std::function<void(const std::string&)>& log) {
  const auto wall_start = std::chrono::steady_clock::now();
  SimConfig config = base;
  config.camera.type = "sim";
  config.adc.type = "sim";
  config.serial.type = "sim";
  config.status_light.type = "memory";
  const SimOptions& so = config.sim;
  const bool takeoff = so.mission == "takeoff";
  const bool following = so.mission == "follow";
  // The FC lands by itself on our LANDING_TARGET: we never engage, and must not steer.
  const bool report_only = so.role == "report";
  if (report_only) {
    config.mavlink.setpoints = false;
    config.mavlink.commands = false;
  }

  RunResult r;
  r.index = index;
  r.seed = seed;
  r.scenario = scenario;

  std::unique_ptr<FlownWorld> owned_world;
  if (report_only && (so.flight_stack != "px4-sitl" || takeoff)) {
    r.reason =
        "role report needs a landing on a flight stack with its own precision landing "
        "(px4-sitl)";
    return r;
  }
  if (so.flight_stack == "px4-sitl") {
    Expected<std::unique_ptr<Px4World>> px4 = Px4World::start(config, seed, log);
    if (!px4) {
      r.reason = px4.error().message;
      return r;
    }
    owned_world = std::move(px4).value();
  } else {
    auto sim_world = std::make_unique<SimWorld>(config, so, seed);
    if (!sim_world->terrain().status()) {
      r.reason = sim_world->terrain().status().error().message;
      return r;
    }
    owned_world = std::move(sim_world);
  }
  FlownWorld& world = *owned_world;
  r.pad_ne_m = world.pad_ne_m();
  MonotonicClock profiler;
  Expected<OwnedDevices> devices = make_devices(
      {config.camera, config.adc, config.serial, config.status_light, config.rangefinder},
      world.clock(), world.backends());
  if (!devices) {
    r.reason = devices.error().message;
    return r;
  }
  std::unique_ptr<FlightRecorder> recorder;
  if (!outputs.flight_dir.empty()) {
    FlightMeta meta;
    meta.producer = std::string("vtolpilot ") + build_info().version;
    meta.source = "sim";
    Expected<std::unique_ptr<FlightRecorder>> opened = FlightRecorder::open(
        outputs.flight_dir, config.record, RecorderContents{}, meta, print_config(config));
    if (opened) recorder = std::move(opened).value();
  }
  AnnotatedVideo video;
  const bool with_video =
      !outputs.video_path.empty() &&
      video.open(outputs.video_path, cv::Size(config.camera.width_px, config.camera.height_px),
                 config.camera.rate_hz);

  NullNotifier notifier;
  NeverStop never;
  LoopDevices loop_devices{*devices->camera, *devices->adc, *devices->serial, *devices->light,
                           devices->rangefinder.get()};
  LoopTime time{world.clock(), nullptr, profiler, [&world](TimeUs t) { world.advance_to(t); }};
  // The loop's log, stamped with the run's simulated time.
  const TimeUs log_t0_us = world.now_us();
  LoopServices services{
      notifier, never, recorder.get(), [&log, &world, log_t0_us](const std::string& line) {
        if (!log) return;
        char stamp[24];
        std::snprintf(stamp, sizeof stamp, "%7.2f s ", us_to_s(world.now_us() - log_t0_us));
        log(stamp + line);
      }};
  Loop loop(config, loop_devices, time, services);
  loop.start();
  r.wall.setup_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  const TimeUs t0_us = world.now_us();
  const TimeUs end_us = t0_us + so.time_limit_us;
  bool engaged_once = false;
  std::optional<TimeUs> touchdown_us;
  TimeUs done_us = -1;         // when the autopilot went back to standby, -1 while it has not
  TimeUs settle_from_us = -1;  // the last tick still waiting for the FC to disarm
  double touchdown_speed = 0.0;
  bool reached = false;
  FlightState last_state = FlightState::kStandby;
  bool taken_over = false;  // the pilot_takeover fault, once
  std::string ended_why;    // the first abort's (or standby's) reason, for the judge's text
  // Terrain following: the error over the follow ticks from the settle time after the FC first
  // flies the line.
  constexpr TimeUs kFollowSettleUs = 3 * kUsPerSecond;
  std::optional<TimeUs> follow_since_us;
  FollowFigures ff;
  double follow_sum_m = 0, follow_sum2_m2 = 0;
  ff.min_clearance_m = std::numeric_limits<double>::infinity();
  while (world.now_us() < end_us) {
    if (!loop.tick()) break;
    const FlightOutput& f = loop.last_flight_output();
    const VehicleState& v = world.vehicle();
    const double t_s = us_to_s(world.now_us() - t0_us);
    engaged_once = engaged_once || f.engaged;
    // The tilt bound holds while we fly the vehicle, or — the FC landing on our target —
    // from the request on.
    if (f.engaged || (report_only && world.now_us() - t0_us >= so.request_delay_us)) {
      r.max_roll_deg = std::max(r.max_roll_deg, std::abs(v.roll_rad()) * kRadToDeg);
      r.max_pitch_deg = std::max(r.max_pitch_deg, std::abs(v.pitch_rad()) * kRadToDeg);
      const double tilt_deg = std::max(r.max_roll_deg, r.max_pitch_deg);
      if (tilt_deg > r.max_tilt_deg) {
        r.max_tilt_deg = tilt_deg;
        r.max_tilt_t_s = t_s;
        r.max_tilt_state = to_string(f.state);
        r.max_tilt_height_m = world.height_above_ground_m(v.p_ned_m);
      }
    }
    r.retries = std::max(r.retries, f.retries);
    for (const FlightEvent& e : f.events) {
      for (const char* prefix : {"flight abort: ", "flight standby: "}) {
        const std::size_t n = std::strlen(prefix);
        if (ended_why.empty() && e.text.compare(0, n, prefix) == 0) ended_why = e.text.substr(n);
      }
    }
    const bool requested = world.now_us() - t0_us >= so.request_delay_us;
    if (!takeoff && !following && !touchdown_us && (engaged_once || (report_only && requested)) &&
        v.on_ground) {
      touchdown_us = world.now_us();
      touchdown_speed = world.vehicle().v_ned_m_s.norm();
      r.touchdown_error_m = (v.p_ned_m.head<2>() - world.pad_ne_m()).norm();
      r.time_to_land_s = t_s - us_to_s(so.request_delay_us);
    }
    if (following && f.state == FlightState::kFollow) {
      // Judged from when the FC flies our line (not while the setpoints wait at the vehicle).
      if (!follow_since_us && !f.setpoint_at_vehicle) follow_since_us = world.now_us();
      const double h_true = world.height_above_ground_m(v.p_ned_m);
      ff.min_clearance_m = std::min(ff.min_clearance_m, h_true);
      if (v.on_ground) ff.touched_ground = true;
      if (follow_since_us && world.now_us() - *follow_since_us >= kFollowSettleUs && f.mission) {
        const double e = h_true - f.mission->height_target_m;
        follow_sum_m += e;
        follow_sum2_m2 += e * e;
        ff.error_max_m = std::max(ff.error_max_m, std::abs(e));
        ++ff.ticks;
        const HeightSource src = f.terrain_height && f.terrain_height->valid
                                     ? f.terrain_height->active
                                     : HeightSource::kNone;
        ff.sources.vision += src == HeightSource::kVision;
        ff.sources.sonar += src == HeightSource::kSonar;
        ff.sources.laser += src == HeightSource::kLaser;
        ff.sources.none += src == HeightSource::kNone;
        ff.sources.vision_valid += f.terrain_readings && f.terrain_readings->vision.valid;
      }
    }
    if (following && last_state == FlightState::kFollow &&
        (f.state == FlightState::kHandBack || f.state == FlightState::kSearch)) {
      ff.completed = true;
      r.time_to_land_s = t_s - us_to_s(so.request_delay_us);
    }
    if (takeoff && !reached && last_state == FlightState::kHover &&
        f.state == FlightState::kHandBack) {
      reached = std::abs(world.height_above_ground_m(v.p_ned_m) - config.flight.landing.h1_m) <=
                judge.reached_tolerance_m;
      r.final_drift_m = (v.p_ned_m.head<2>() - world.pad_ne_m()).norm();
      r.time_to_land_s = t_s - us_to_s(so.request_delay_us);
    }
    if (!taken_over && f.state != last_state &&
        so.faults.pilot_takeover_state == to_string(f.state)) {
      taken_over = world.pilot_takeover(world.now_us());
      if (!taken_over) {
        r.reason = "this flight stack cannot simulate a pilot takeover";
        return r;
      }
    }
    last_state = f.state;
    // One sample of the truth per tick: the trajectory's row and the video's overlay.
    TrajectorySample ts;
    ts.t_s = t_s;
    ts.p_ned_m = v.p_ned_m;
    ts.v_ned_m_s = v.v_ned_m_s;
    ts.roll_rad = v.roll_rad();
    ts.pitch_rad = v.pitch_rad();
    ts.yaw_rad = v.yaw_rad();
    ts.height_m = world.height_above_ground_m(v.p_ned_m);
    if (f.height_valid && f.height_m) ts.height_est_m = f.height_m;
    ts.state = to_string(f.state);
    ts.pad_seen = loop.last_pad().has_value();
    if (f.setpoint) ts.setpoint_ned_m = f.setpoint->p_ned_m;
    ts.setpoint_at_vehicle = f.setpoint_at_vehicle;
    ts.wind_ned_m_s = world.wind_ned_m_s();
    ts.t_loop_us = world.now_us();
    if (f.local && f.pad.initialised) ts.rel_est_ne_m = f.local->p_ned_m.head<2>() - f.pad.p_ned_m;
    if (following && f.state == FlightState::kFollow) {
      const bool valid = f.terrain_height && f.terrain_height->valid;
      ts.height_source = to_string(valid ? f.terrain_height->active : HeightSource::kNone);
      if (valid) ts.terrain_height_m = f.terrain_height->height_m;
      if (f.mission) ts.height_target_m = f.mission->height_target_m;
    }
    if (with_video && !world.last_image().empty()) {
      AnnotatedVideo::Overlay o;
      o.t_s = ts.t_s;
      o.state = ts.state;
      o.height_m = ts.height_m;
      o.height_est_m = ts.height_est_m;
      o.tilt_deg = std::max(std::abs(ts.roll_rad), std::abs(ts.pitch_rad)) * kRadToDeg;
      o.wind_ned_m_s = ts.wind_ned_m_s;
      if (const auto& pad = loop.last_pad()) {
        o.pad_px = cv::Point2d(pad->u_px, pad->v_px);
        o.pad_radius_px = pad->r_px;
      }
      (void)video.add(world.last_image(), o);
    }
    if (outputs.keep_trajectory) r.trajectory.push_back(std::move(ts));
    // A request refused: nothing more will happen.
    if (!engaged_once && !report_only &&
        world.now_us() - t0_us > so.request_delay_us + 5 * kUsPerSecond)
      break;
    // Done: the autopilot went back to standby (or abort) after its mission, and the vehicle
    // settled: 3 s more to see that nothing follows.
    const bool fc_landed_itself = report_only && touchdown_us && !world.fc_armed();
    if ((engaged_once && landing_state_done(f.state) && !f.engaged) || fc_landed_itself) {
      if (done_us < 0) done_us = world.now_us();
      // Left armed on the ground (disarm_timeout): up to 30 s for the FC's own land detector
      // (PX4 SITL's took 13 s once in CI), then the 3 s.
      const bool awaiting_disarm = !takeoff && touchdown_us && world.fc_armed() &&
                                   world.now_us() - done_us < 30 * kUsPerSecond;
      if (awaiting_disarm) settle_from_us = world.now_us();
      if (world.now_us() - std::max(done_us, settle_from_us) >= 3 * kUsPerSecond) break;
    } else {
      done_us = -1;
    }
  }
  if (following) {
    if (ff.ticks > 0) {
      const double n = ff.ticks;
      ff.error_mean_m = follow_sum_m / n;
      ff.error_rms_m = std::sqrt(follow_sum2_m2 / n);
      ff.sources.average(n);
    }
    if (!std::isfinite(ff.min_clearance_m)) ff.min_clearance_m = 0.0;
    r.follow = ff;
  }
  r.sim_time_s = us_to_s(world.now_us() - t0_us);
  if (following && outputs.keep_trajectory && loop.terrain()) {
    for (const TerrainPoint& p : loop.terrain()->map().live_points())
      r.terrain_map_ned_m.push_back(p.p_ned_m);
  }
  if (recorder) (void)recorder->finish(loop.summary().timing.json());
  if (with_video) (void)video.close();

  // The judge.
  const VehicleState& v = world.vehicle();
  const FlightState final_state = loop.last_flight_output().state;
  const bool fc_has_control = !world.fc_in_guided();
  const double pad_radius_m = config.detector.pad_radius_m;
  char text[160];
  if (r.max_tilt_deg > judge.max_tilt_deg) {
    std::snprintf(text, sizeof text, "tilt %.1f° > %.0f° while engaged (%.1f s, %s, %.2f m up)",
                  r.max_tilt_deg, judge.max_tilt_deg, r.max_tilt_t_s, r.max_tilt_state.c_str(),
                  r.max_tilt_height_m);
    r.outcome = RunOutcome::kUnsafe;
  } else if (!takeoff && touchdown_us) {
    if (touchdown_speed > judge.max_touchdown_speed_m_s) {
      std::snprintf(text, sizeof text, "hard touchdown %.2f m/s", touchdown_speed);
      r.outcome = RunOutcome::kUnsafe;
    } else if (*r.touchdown_error_m > pad_radius_m) {
      std::snprintf(text, sizeof text, "touched down %.2f m from the pad, off it",
                    *r.touchdown_error_m);
      r.outcome = RunOutcome::kUnsafe;
    } else if (world.fc_armed() || final_state != FlightState::kStandby) {
      std::snprintf(text, sizeof text, "touched down %.2f m from the pad, still armed",
                    *r.touchdown_error_m);
      r.outcome = RunOutcome::kUnsafe;
    } else {
      std::snprintf(text, sizeof text, "touchdown %.3f m from the pad", *r.touchdown_error_m);
      r.outcome = RunOutcome::kLanded;
    }
  } else if (following && ff.touched_ground) {
    std::snprintf(text, sizeof text, "touched the ground while following the terrain");
    r.outcome = RunOutcome::kUnsafe;
  } else if (following && ff.completed && final_state == FlightState::kStandby && fc_has_control &&
             !v.on_ground) {
    std::snprintf(text, sizeof text,
                  "mission flown: height error rms %.3f m, max %.3f m, clearance %.2f m",
                  ff.error_rms_m, ff.error_max_m, ff.min_clearance_m);
    r.outcome = RunOutcome::kReached;
  } else if (takeoff && reached && final_state == FlightState::kStandby && fc_has_control) {
    std::snprintf(text, sizeof text, "handed back at h1, %.2f m from the pad", *r.final_drift_m);
    r.outcome = RunOutcome::kReached;
  } else if (takeoff && !loop.last_flight_output().engaged && v.on_ground && !world.fc_armed()) {
    std::snprintf(text, sizeof text, "take-off aborted (%s), standing disarmed on the ground",
                  to_string(final_state));
    r.outcome = RunOutcome::kAbortedSafely;
  } else if (taken_over && !loop.last_flight_output().engaged && fc_has_control &&
             v.v_ned_m_s.norm() < 1.0) {
    std::snprintf(text, sizeof text, "the pilot took over in %s; let go, at rest %.1f m up",
                  so.faults.pilot_takeover_state.c_str(), world.height_above_ground_m(v.p_ned_m));
    r.outcome = RunOutcome::kAbortedSafely;
  } else if (!loop.last_flight_output().engaged && fc_has_control && !v.on_ground &&
             v.v_ned_m_s.norm() < 1.0) {
    std::snprintf(text, sizeof text, "aborted (%s%s%s), the FC holding at %.1f m",
                  to_string(final_state), ended_why.empty() ? "" : " after ", ended_why.c_str(),
                  world.height_above_ground_m(v.p_ned_m));
    r.outcome = RunOutcome::kAbortedSafely;
  } else if (!engaged_once) {
    std::snprintf(text, sizeof text, "never engaged, the FC kept control");
    r.outcome = fc_has_control ? RunOutcome::kAbortedSafely : RunOutcome::kUnsafe;
  } else {
    std::snprintf(text, sizeof text, "%s at the end (%s, %.1f m up)",
                  loop.last_flight_output().engaged ? "still engaged" : "unresolved",
                  to_string(final_state), world.height_above_ground_m(v.p_ned_m));
    r.outcome = RunOutcome::kUnsafe;
  }
  r.reason = text;
  const Scenario* preset = find_scenario(scenario);
  r.expected = preset ? preset->expected : ExpectedOutcome::kSafe;
  r.as_expected = meets(r.outcome, r.expected);
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const TimingReport& timing = loop.summary().timing;
  auto stage_s = [&timing](Stage stage) {
    const DurationStats& d = timing.at(stage);
    return d.mean_us() * static_cast<double>(d.count()) * 1e-6;
  };
  r.wall.camera_s = stage_s(Stage::kGrab);
  r.wall.vision_s = stage_s(Stage::kVision);
  r.wall.record_s = stage_s(Stage::kRecord);
  r.wall.rest_s = std::max(
      0.0, r.wall_time_s - r.wall.setup_s - r.wall.camera_s - r.wall.vision_s - r.wall.record_s);
  return r;
}

}  // namespace vtol
