// Property: whatever the inputs — random requests, flags, dropouts, outliers, position jumps,
// excessive attitudes, stalled and irregular ticks — every desired position the flight logic
// emits is finite, changes within the per-tick and per-second bounds, accelerates by no more than
// the trajectory's bound (the tilt limit's acceleration less the disturbance reserve), and never
// moves below h2 without a valid height. Fixed seeds: deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "flight_world.hpp"

namespace vtol {
namespace {

struct Stats {
  int steps = 0;
  int engaged = 0;
  int checked = 0;
  int at_vehicle = 0;  // setpoints held at the vehicle (control not ours yet)
  std::set<FlightState> states;
  double max_accel_m_s2 = 0;
  double max_step_m = 0;
};

bool finite(const Eigen::Vector3d& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

bool correcting(FlightState s) {
  switch (s) {
    case FlightState::kSearch:
    case FlightState::kAlign:
    case FlightState::kDescend:
    case FlightState::kTouchdown:
    case FlightState::kAscend:
    case FlightState::kHover:
    case FlightState::kLost:
    case FlightState::kReturn:
      return true;
    default:
      return false;
  }
}

// One random flight of n steps; every violated property is a test failure. hostility (0..1)
// scales the rate of the disruptive inputs, so that some flights get deep into a landing or a
// take-off and others are knocked about all the time.
void random_flight(const FlightOptions& o, unsigned seed, double hostility, int n, Stats& stats) {
  test::Rng rng(seed);
  FlightLogic logic(o);
  const ControllerOptions& c = o.controller;
  const double eps = 1e-9;
  const double h = hostility;

  TimeUs t_us = 1'000'000;
  Eigen::Vector3d p(rng.uniform(-5, 5), rng.uniform(-5, 5), -rng.uniform(0.3, 8));
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector2d pad(rng.uniform(-3, 3), rng.uniform(-3, 3));
  double yaw = rng.uniform(-M_PI, M_PI);
  FcState fc{true, p.z() < -0.5, LandedState::kUnknown, false, false, false};
  bool camera_ok = true, sonar_ok = true, pad_ok = true;
  std::optional<Setpoint> prev_sp;
  // (a flag beside the vector: GCC 12 misreads std::optional<Eigen::Vector2d> as uninitialised)
  bool have_prev_v = false;
  Eigen::Vector2d prev_v = Eigen::Vector2d::Zero();
  TimeUs prev_t_us = 0;
  double h2 = 2.0;

  for (int i = 0; i < n; ++i) {
    // Time: mostly 10 Hz with jitter; sometimes a repeated tick, sometimes a stall.
    const double r = rng.uniform();
    const TimeUs dt_us = r < 0.02 * h   ? 0
                         : r < 0.04 * h ? static_cast<TimeUs>(rng.uniform(0.5, 3.0) * 1e6)
                                        : static_cast<TimeUs>(rng.uniform(0.07, 0.13) * 1e6);
    t_us += dt_us;

    // The flight controller and the devices: states that persist, and flip now and then.
    const bool on_ground = p.z() >= -0.31;
    if (rng.chance(0.003 * h)) fc.link_alive = !fc.link_alive;
    if (!fc.link_alive && rng.chance(0.2)) fc.link_alive = true;
    if (rng.chance(0.003 * h)) fc.guided = !fc.guided;
    if (rng.chance(0.002 * h)) fc.armed = !fc.armed;
    fc.pilot_override = rng.chance(0.001 * h);
    fc.command_denied = rng.chance(0.001 * h);
    fc.landed = on_ground ? LandedState::kOnGround : LandedState::kInAir;
    if (rng.chance(0.02 * h))
      fc.landed = static_cast<LandedState>(static_cast<int>(rng.uniform(0, 4.99)));
    if (rng.chance(0.005 * h)) camera_ok = !camera_ok;
    if (!camera_ok && rng.chance(0.05)) camera_ok = true;
    if (rng.chance(0.01 * h)) sonar_ok = !sonar_ok;
    if (!sonar_ok && rng.chance(0.02)) sonar_ok = true;
    if (rng.chance(0.02)) pad_ok = !pad_ok;

    FlightInput in;
    in.t_us = t_us;
    in.may_engage = !rng.chance(0.1 * h);
    in.fc = fc;
    if (!rng.chance(0.003 * h)) in.local = LocalPositionSample{p, v};
    AttitudeSample att;
    att.roll_rad = rng.normal(2 + 5 * h) * M_PI / 180;
    att.pitch_rad = rng.normal(2 + 5 * h) * M_PI / 180;
    att.yaw_rad = yaw;
    if (!rng.chance(0.01 * h)) in.attitude = att;
    const double height = -p.z();
    if (camera_ok) in.last_frame_us = t_us - static_cast<TimeUs>(rng.uniform(0, 0.1) * 1e6);
    const bool in_view = (pad - p.head<2>()).norm() < height * std::tan(60 * M_PI / 180) &&
                         (height < 0.31 || height > 0.8);
    if (camera_ok && (pad_ok || rng.chance(0.3 * h)) && in_view && rng.chance(0.9)) {
      PadMeasurement m;
      m.t_capture_us = t_us - static_cast<TimeUs>(rng.uniform(0, 0.4) * 1e6);
      m.attitude = att;
      Eigen::Vector3d pad_ned(pad.x() + rng.normal(0.03), pad.y() + rng.normal(0.03), 0);
      if (rng.chance(0.05 * h)) pad_ned.head<2>() += Eigen::Vector2d(rng.normal(5), rng.normal(5));
      m.target = test::exact_target(p, att, pad_ned);
      if (rng.chance(0.02 * h)) m.target.p_ned_m.reset();
      m.height_sigma_m = rng.uniform(0.01, 0.3);
      in.pad = m;
    }
    if (rng.chance(0.3)) {
      FlowMeasurement f;
      f.t_us = t_us;
      f.attitude = att;
      f.ground.valid = rng.chance(0.8);
      f.ground.v_body_m_s =
          Eigen::Vector3d(rng.normal(0.1 + h), rng.normal(0.1 + h), rng.normal(0.3));
      f.v_fc_ned_m_s = v;
      in.flow = f;
    }
    in.height.started = true;
    in.height.valid = sonar_ok && height > 0.5 && height < 7 && !rng.chance(0.05 * h);
    in.height.height_m = rng.chance(0.03 * h) ? rng.uniform(-2, 50) : height + rng.normal(0.02);
    in.height.rate_m_s = -v.z();
    // Terrain following's sources: the sonar height and a vision map that comes and goes, now
    // and then far off.
    in.terrain_heights.sonar = {in.height.valid, in.height.height_m, 0.03, -v.z(), true};
    in.terrain_heights.vision = {
        camera_ok && rng.chance(0.9),
        rng.chance(0.03 * h) ? rng.uniform(-2, 50) : height + rng.normal(0.1), 0.1, 0.0, false};
    const bool standby = logic.state() == FlightState::kStandby;
    if (rng.chance(standby ? 0.05 : 0.002 * h)) {
      const double k = rng.uniform();
      in.request = k < 0.1                   ? FlightRequest::kAbort
                   : k > 0.9                 ? FlightRequest::kFollow
                   : on_ground == (k < 0.85) ? FlightRequest::kTakeoff
                                             : FlightRequest::kLand;
      in.start.p_ned_m = Eigen::Vector3d(pad.x() + rng.normal(2), pad.y() + rng.normal(2), 0);
      in.start.h1_m = rng.uniform(3, 8);
      in.start.h2_m = rng.uniform(1, in.start.h1_m - 0.5);
      if (rng.chance(0.1)) {
        in.start.h1_m = rng.uniform(0, 10);
        in.start.h2_m = rng.uniform(0, 10);
      }
    }

    const bool was_engaged = logic.state() != FlightState::kStandby;
    const FlightOutput out = logic.step(in);
    if (!was_engaged && out.engaged) h2 = in.start.h2_m;
    ++stats.steps;
    stats.states.insert(out.state);

    // Setpoints exactly while engaged, always finite.
    ASSERT_EQ(out.engaged, out.setpoint.has_value()) << "step " << i;
    if (out.setpoint) {
      ++stats.engaged;
      ASSERT_TRUE(finite(out.setpoint->p_ned_m)) << "step " << i;
      ASSERT_TRUE(std::isfinite(out.setpoint->yaw_rad));
    }
    if (out.setpoint && out.setpoint_at_vehicle) {
      // Control not ours yet: the setpoint is where the vehicle is, not a profile run ahead
      // (the continuity checks start again from there).
      ++stats.at_vehicle;
      if (in.local) {
        EXPECT_LE((out.setpoint->p_ned_m - in.local->p_ned_m).norm(), eps) << "step " << i;
      }
    }
    if (!out.setpoint || out.setpoint_at_vehicle) {
      prev_sp.reset();
      have_prev_v = false;
    } else if (prev_sp && t_us > prev_t_us) {
      ++stats.checked;
      const double dt_s = us_to_s(t_us - prev_t_us);
      const Eigen::Vector3d d = out.setpoint->p_ned_m - prev_sp->p_ned_m;
      const double step_xy = d.head<2>().norm();
      stats.max_step_m = std::max(stats.max_step_m, step_xy);
      // Per tick and per second.
      EXPECT_LE(step_xy, c.max_step_m + eps) << "step " << i;
      // Terrain following flies its legs at their speed (with a margin to catch up).
      // Leaving it, the setpoint brakes within the tilt bound: never faster than it was.
      double max_speed_m_s =
          out.state == FlightState::kFollow
              ? std::max(c.max_speed_m_s, o.terrain.mission.speed_m_s + kFollowSpeedMargin_m_s)
              : c.max_speed_m_s;
      if (have_prev_v) max_speed_m_s = std::max(max_speed_m_s, prev_v.norm());
      EXPECT_LE(step_xy / dt_s, max_speed_m_s + eps) << "step " << i;
      EXPECT_LE(std::abs(d.z()), c.max_vertical_step_m + eps) << "step " << i;
      EXPECT_LE(d.z(), c.max_descent_rate_m_s * dt_s + eps) << "step " << i;
      EXPECT_GE(d.z(), -c.max_climb_rate_m_s * dt_s - eps) << "step " << i;
      // The setpoint's own acceleration: within g·tan(max_tilt) − disturbance_reserve, and
      // the one it says it has (what it feeds forward).
      const Eigen::Vector2d vel = d.head<2>() / dt_s;
      if (have_prev_v) {
        const double accel = (vel - prev_v).norm() / dt_s;
        stats.max_accel_m_s2 = std::max(stats.max_accel_m_s2, accel);
        EXPECT_LE(accel, c.max_accel_m_s2() + 1e-9)
            << "step " << i << " " << to_string(out.state) << " dt " << dt_s << " local "
            << in.local.has_value() << " changed " << out.changed;
      }
      // The velocity it feeds forward is the one it moves at.
      EXPECT_LE((out.setpoint->v_ned_m_s.head<2>() - vel).norm(), 1e-6) << "step " << i;
      prev_v = vel;
      have_prev_v = true;
      // The correction the flight controller is asked for: within the tilt too.
      if (correcting(out.state) && !out.controller.attitude_hold && in.local) {
        EXPECT_LE(out.controller.correction_m.norm(), c.max_correction_m() + eps) << "step " << i;
      }
      // Never below h2 without a valid height (but for the blind final metres).
      const bool blind = out.state == FlightState::kTouchdown ||
                         out.state == FlightState::kLanded || out.state == FlightState::kDisarm;
      // Terrain following has its own sources: without a valid one it never moves down.
      if (out.state == FlightState::kFollow) {
        if (out.terrain_height && !out.terrain_height->valid) {
          EXPECT_LE(out.setpoint->p_ned_m.z(), prev_sp->p_ned_m.z() + eps) << "step " << i;
        }
      } else if (!out.height_valid && !blind && out.ground_z_ned_m) {
        const double floor_z = *out.ground_z_ned_m - h2;
        EXPECT_LE(out.setpoint->p_ned_m.z(), std::max(prev_sp->p_ned_m.z(), floor_z) + eps)
            << "step " << i;
      }
    }
    if (out.setpoint && (!prev_sp || t_us > prev_t_us)) {
      prev_sp = out.setpoint;
      prev_t_us = t_us;
    }
    if (::testing::Test::HasFailure()) return;

    // The flight controller mostly does what it is asked.
    for (FlightCommand command : out.commands) {
      if (rng.chance(0.1 * h)) continue;
      if (command == FlightCommand::kRequestControl) fc.guided = true;
      if (command == FlightCommand::kArm) fc.armed = true;
      if (command == FlightCommand::kDisarm) fc.armed = false;
      if (command == FlightCommand::kHandBack) fc.guided = false;
    }
    // The vehicle: lags the setpoint, is blown about, its position estimate sometimes jumps.
    const double dt_s = us_to_s(dt_us);
    if (out.setpoint && dt_s > 0) {
      const Eigen::Vector3d next =
          p + (out.setpoint->p_ned_m - p) * std::min(1.0, 0.6 * dt_s / 0.1) +
          Eigen::Vector3d(rng.normal(0.02), rng.normal(0.02), rng.normal(0.01));
      v = (next - p) / dt_s;
      p = next;
    } else if (dt_s > 0 && !on_ground) {
      v = Eigen::Vector3d(rng.normal(0.3), rng.normal(0.3), rng.normal(0.1));
      p += v * dt_s;
    }
    p.z() = std::min(p.z(), -0.3);
    if (rng.chance(0.002 * h)) p.head<2>() += Eigen::Vector2d(rng.normal(10), rng.normal(10));
    yaw += rng.normal(0.02);
  }
}

void run_property(const FlightOptions& o, const char* name) {
  Stats stats;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    random_flight(o, seed, (seed % 3) / 2.0, 5000, stats);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << name << ": seed " << seed;
      return;
    }
  }
  std::printf(
      "%s: %d steps, %d engaged (%d at the vehicle before control), %d step pairs checked, %zu "
      "states visited, largest step %.3f m, largest acceleration %.3f m/s2 (bound %.3f)\n",
      name, stats.steps, stats.engaged, stats.at_vehicle, stats.checked, stats.states.size(),
      stats.max_step_m, stats.max_accel_m_s2, o.controller.max_accel_m_s2());
  // The random inputs do exercise the logic: engaged a good part of the time, through every
  // state, and the bounds are reached (not trivially met by a setpoint that never moves).
  EXPECT_GT(stats.engaged, stats.steps / 8);
  EXPECT_GT(stats.checked, stats.engaged / 2);  // most engaged ticks are ours to check
  EXPECT_GT(stats.at_vehicle, 0);
  EXPECT_EQ(stats.states.size(), 15u);
  EXPECT_GT(stats.max_step_m, 0.9 * o.controller.max_step_m);
  EXPECT_GT(stats.max_accel_m_s2, 0.9 * o.controller.max_accel_m_s2());
}

TEST(FlightProperty, RandomInputsNeverGiveAnUnboundedOrTiltingSetpoint) {
  run_property(FlightOptions{}, "defaults");
}

TEST(FlightProperty, TheBoundsHoldForOtherLimitsToo) {
  // GIVEN tighter limits: 5°, a faster flight controller, small steps, and feed-forward on
  FlightOptions o;
  o.controller.feedforward_us = 1'000'000;
  o.controller.max_tilt_rad = 5 * M_PI / 180;
  o.controller.fc_bandwidth_rad_s = 2.0;
  o.controller.disturbance_reserve_m_s2 = 0.3;
  o.controller.max_step_m = 0.15;
  o.controller.max_speed_m_s = 0.5;
  o.controller.max_vertical_step_m = 0.05;
  o.controller.max_climb_rate_m_s = 0.6;
  o.controller.max_descent_rate_m_s = 0.5;
  o.landing.search.speed_m_s = 0.5;
  o.takeoff.ascent_rate_m_s = 0.4;
  o.landing.descent_rate_m_s = 0.3;
  ASSERT_LE(o.controller.max_speed_m_s,
            2 * std::sqrt(o.controller.max_step_m * o.controller.max_accel_m_s2()));
  run_property(o, "tight");
}

}  // namespace
}  // namespace vtol
