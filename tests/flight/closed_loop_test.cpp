// Closed loop: the flight logic flying a point-mass vehicle under a position controller, seeing
// the pad through the source design's lens (pixel noise, latency, attitude and height errors),
// landing from 5 m with the pad 2 m off; and the same in gusts with a drifting flight-controller
// position, where the pad filter's velocity (from flow) and the feed-forward keep it on the pad.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>

#include "flight_world.hpp"
#include "vtolpilot/vision/pad_geometry.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Scenario {
  Eigen::Vector2d pad_ne = Eigen::Vector2d(0, 0);
  Eigen::Vector3d start_ned = Eigen::Vector3d(1.2, 1.6, -5);  // 2 m from the pad, 5 m up
  double pixel_sigma = 0.5;
  double attitude_sigma_rad = 0.3 * kDeg;
  double height_sigma_m = 0.02;
  TimeUs latency_us = 30'000;  // exposure to the tick that sees the frame
  double gust_m_s2 = 0.0;      // amplitude of a gusting horizontal acceleration
  Eigen::Vector2d drift_m_s = Eigen::Vector2d::Zero();  // the FC's position estimate drifts
  // The FC's velocity estimate is biased while its position stays pinned to the truth (GPS).
  Eigen::Vector2d velocity_bias_m_s = Eigen::Vector2d::Zero();
  bool flow = false;
  double fc_ki = 0.3;  // the flight controller's integral gain (1/s³); 0: a PD position loop
};

struct Result {
  bool landed = false;
  double touchdown_error_m = 1e9;  // truth, at the touchdown
  double time_s = 0;
  double max_vehicle_tilt_deg = 0;  // of the point mass's acceleration
  double max_setpoint_tilt_deg = 0;
  std::vector<FlightState> states;
};

// The vehicle: a point mass whose flight controller (PD on its own position estimate, with an
// integrator for steady wind, acceleration limited to 25° of tilt) tracks the setpoint.
Result fly(const Scenario& sc, const FlightOptions& options, unsigned seed) {
  test::Rng rng(seed);
  FlightLogic logic(options);
  const CameraModel camera(LensOptions{}, CameraMountOptions{}, 640, 480);
  const double ground_z = 0.0, contact_m = 0.3;
  const TimeUs physics_us = 5'000, tick_us = 50'000;  // 200 Hz physics, a 20 Hz loop
  const double wn = 1.5, zeta = 0.9, wz = 2.0, ki = sc.fc_ki;

  Eigen::Vector3d p = sc.start_ned, v = Eigen::Vector3d::Zero(), integ = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  FcState fc{true, true, LandedState::kInAir, true, false, false};
  std::optional<Setpoint> sp;
  struct Past {
    TimeUs t_us;
    Eigen::Vector3d p, v, a;
  };
  std::deque<Past> past;
  Result res;
  TimeUs on_ground_since = -1;
  Eigen::Vector2d prev_sp_v = Eigen::Vector2d::Zero();
  bool have_prev_sp = false, have_prev_sp_v = false;
  Eigen::Vector3d prev_sp_p = Eigen::Vector3d::Zero();

  auto attitude_of = [](const Eigen::Vector3d& accel) {
    AttitudeSample att;  // heading north: forward = north, right = east
    att.pitch_rad = -std::atan(accel.x() / kGravity_m_s2);
    att.roll_rad = std::atan(accel.y() / kGravity_m_s2 * std::cos(att.pitch_rad));
    return att;
  };

  for (TimeUs t = 0; t < 120 * kUsPerSecond; t += physics_us) {
    const double dt = us_to_s(physics_us);
    const Eigen::Vector3d drift(sc.drift_m_s.x() * us_to_s(t), sc.drift_m_s.y() * us_to_s(t), 0);
    const Eigen::Vector3d drift_v(sc.drift_m_s.x(), sc.drift_m_s.y(), 0);
    const Eigen::Vector3d bias_v(sc.velocity_bias_m_s.x(), sc.velocity_bias_m_s.y(), 0);
    // Physics.
    const Eigen::Vector3d p_fc = p + drift, v_fc = v + drift_v + bias_v;
    Eigen::Vector3d cmd = Eigen::Vector3d::Zero();
    const bool resting = p.z() >= ground_z - contact_m - 1e-9 && !fc.armed;
    if (sp && fc.armed) {
      const Eigen::Vector3d e = sp->p_ned_m - p_fc;
      integ += ki * e * dt;
      cmd.head<2>() = wn * wn * e.head<2>() - 2 * zeta * wn * v_fc.head<2>() + integ.head<2>();
      cmd.z() = wz * wz * e.z() - 2 * wz * v_fc.z();
      const double a_max = kGravity_m_s2 * std::tan(25 * kDeg);
      if (cmd.head<2>().norm() > a_max) cmd.head<2>() *= a_max / cmd.head<2>().norm();
    }
    const double ts = us_to_s(t);
    const Eigen::Vector3d gust(sc.gust_m_s2 * std::sin(0.7 * ts),
                               sc.gust_m_s2 * std::cos(0.45 * ts), 0);
    a = cmd + (resting ? Eigen::Vector3d::Zero() : gust);
    v += a * dt;
    p += v * dt;
    if (p.z() > ground_z - contact_m) {  // on the legs: the ground stops it
      p.z() = ground_z - contact_m;
      v.setZero();
      a.setZero();
    }
    past.push_back({t, p, v, a});
    while (past.size() > 100) past.pop_front();
    const double tilt = std::atan(a.head<2>().norm() / kGravity_m_s2) / kDeg;
    if (fc.armed && p.z() < ground_z - contact_m - 0.05) {
      res.max_vehicle_tilt_deg = std::max(res.max_vehicle_tilt_deg, tilt);
    }
    const bool touching = p.z() >= ground_z - contact_m - 1e-9;
    if (touching && on_ground_since < 0) on_ground_since = t;
    if (!touching) on_ground_since = -1;
    fc.landed = on_ground_since >= 0 && t - on_ground_since > 500'000 ? LandedState::kOnGround
                                                                      : LandedState::kInAir;
    if (t % tick_us != 0) continue;

    // The loop tick: what the sensors said, with their errors and delays.
    FlightInput in;
    in.t_us = t + kUsPerSecond;
    in.may_engage = true;
    in.fc = fc;
    in.local = LocalPositionSample{p_fc, v_fc};
    AttitudeSample att = attitude_of(a);
    att.roll_rad += rng.normal(sc.attitude_sigma_rad);
    att.pitch_rad += rng.normal(sc.attitude_sigma_rad);
    in.attitude = att;
    const double height = ground_z - p.z();
    in.height.started = true;
    in.height.valid = height > 0.45 && height < 7;
    in.height.height_m = height + rng.normal(sc.height_sigma_m);
    in.height.covariance(0, 0) = sc.height_sigma_m * sc.height_sigma_m;
    // The frame exposed latency_us ago.
    const TimeUs exposure = t - sc.latency_us;
    const Past* then = &past.front();
    for (const Past& s : past) {
      if (s.t_us <= exposure) then = &s;
    }
    in.last_frame_us = exposure + kUsPerSecond;
    const AttitudeSample att_then = attitude_of(then->a);
    const Eigen::Matrix3d R =
        CameraModel::rotation_ned_body(att_then.roll_rad, att_then.pitch_rad, att_then.yaw_rad);
    const Eigen::Vector3d pad_ned(sc.pad_ne.x(), sc.pad_ne.y(), ground_z);
    const Eigen::Vector3d ray_cam =
        camera.R_body_camera().transpose() * (R.transpose() * (pad_ned - then->p));
    const auto px = camera.ray_to_pixel(ray_cam);
    const double height_then = ground_z - then->p.z();
    const bool visible = px && camera.in_image(*px) && height_then > 0.8 &&
                         std::acos(ray_cam.normalized().z()) < 60 * kDeg;
    if (visible) {
      AttitudeSample att_meas = att_then;
      att_meas.roll_rad += rng.normal(sc.attitude_sigma_rad);
      att_meas.pitch_rad += rng.normal(sc.attitude_sigma_rad);
      const Eigen::Vector3d drift_then(sc.drift_m_s.x() * us_to_s(exposure),
                                       sc.drift_m_s.y() * us_to_s(exposure), 0);
      const auto target = pad_target(camera, px->x() + rng.normal(sc.pixel_sigma),
                                     px->y() + rng.normal(sc.pixel_sigma), att_meas,
                                     height_then + rng.normal(sc.height_sigma_m),
                                     LocalPositionSample{then->p + drift_then, then->v + drift_v});
      if (target) {
        PadMeasurement m;
        m.t_capture_us = exposure + kUsPerSecond;
        m.target = *target;
        m.attitude = att_meas;
        m.height_sigma_m = sc.height_sigma_m;
        in.pad = m;
      }
    }
    if (sc.flow && height_then > 0.4) {
      FlowMeasurement f;
      f.t_us = exposure + kUsPerSecond;
      f.attitude = att_then;
      f.ground.valid = true;
      f.ground.v_body_m_s = R.transpose() * then->v +
                            Eigen::Vector3d(rng.normal(0.05), rng.normal(0.05), rng.normal(0.05));
      f.v_fc_ned_m_s = then->v + drift_v;  // the velocity its position follows
      f.v_fc_reported_ned_m_s = then->v + drift_v + bias_v;
      in.flow = f;
    }
    if (t == 0) {
      in.request = FlightRequest::kLand;
      in.start = default_start(options.landing,
                               Eigen::Vector3d(sc.start_ned.x(), sc.start_ned.y(), ground_z));
    }

    const FlightOutput out = logic.step(in);
    if (res.states.empty() || res.states.back() != out.state) res.states.push_back(out.state);
    for (FlightCommand c : out.commands) {
      if (c == FlightCommand::kDisarm) fc.armed = false;
    }
    if (out.setpoint) {
      if (have_prev_sp) {
        const Eigen::Vector2d vel = (out.setpoint->p_ned_m - prev_sp_p).head<2>() / 0.05;
        if (have_prev_sp_v) {
          const double implied = std::atan((vel - prev_sp_v).norm() / 0.05 / kGravity_m_s2) / kDeg;
          res.max_setpoint_tilt_deg = std::max(res.max_setpoint_tilt_deg, implied);
        }
        prev_sp_v = vel;
        have_prev_sp_v = true;
      }
      prev_sp_p = out.setpoint->p_ned_m;
      have_prev_sp = true;
    }
    sp = out.setpoint;
    if (out.changed && out.state == FlightState::kLanded) {
      res.landed = true;
      res.touchdown_error_m = (p.head<2>() - sc.pad_ne).norm();
      res.time_s = us_to_s(t);
    }
    if (res.landed && out.state == FlightState::kStandby) break;
  }
  return res;
}

TEST(ClosedLoop, LandsFromFiveMetresWithThePadTwoMetresOff) {
  // GIVEN a vehicle hovering 5 m up, 2 m from the pad, 0.5 px pixel noise, 0.3° attitude noise,
  // 2 cm sonar noise, 30 ms frame latency
  const Scenario sc;
  double worst = 0, sum = 0;
  const int runs = 5;
  for (unsigned seed = 1; seed <= runs; ++seed) {
    // WHEN it lands
    const Result r = fly(sc, FlightOptions{}, seed);
    // THEN through search, align, descend, touchdown, landed, disarm to standby
    const std::vector<FlightState> expected = {
        FlightState::kSearch, FlightState::kAlign,  FlightState::kDescend, FlightState::kTouchdown,
        FlightState::kLanded, FlightState::kDisarm, FlightState::kStandby};
    EXPECT_EQ(r.states, expected) << "seed " << seed;
    ASSERT_TRUE(r.landed);
    // AND on the pad, the setpoints never asking for more than 10° of tilt
    EXPECT_LT(r.touchdown_error_m, 0.10) << "seed " << seed;
    EXPECT_LE(r.max_setpoint_tilt_deg, 10.0 + 1e-6);
    worst = std::max(worst, r.touchdown_error_m);
    sum += r.touchdown_error_m;
    std::printf(
        "calm, seed %u: touchdown error %.3f m after %.1f s; tilt: vehicle %.1f deg, "
        "setpoints %.1f deg\n",
        seed, r.touchdown_error_m, r.time_s, r.max_vehicle_tilt_deg, r.max_setpoint_tilt_deg);
  }
  std::printf("calm: touchdown error mean %.3f m, worst %.3f m\n", sum / runs, worst);
}

TEST(ClosedLoop, LandsInGustsWithADriftingPositionEstimate) {
  // GIVEN gusts of 0.3 m/s² and a flight-controller position estimate drifting 8.5 cm/s
  Scenario sc;
  sc.gust_m_s2 = 0.3;
  sc.drift_m_s = Eigen::Vector2d(0.08, -0.03);
  double sum = 0, worst = 0, no_flow_sum = 0;
  const int runs = 5;
  for (unsigned seed = 1; seed <= runs; ++seed) {
    // WHEN it lands (with the flow velocity, and for comparison without)
    sc.flow = true;
    const Result r = fly(sc, FlightOptions{}, seed);
    sc.flow = false;
    const Result no_flow = fly(sc, FlightOptions{}, seed);
    // THEN it lands within ArduPilot + IR-LOCK's 30 cm, without exceeding the tilt
    ASSERT_TRUE(r.landed && no_flow.landed) << "seed " << seed;
    EXPECT_LT(r.touchdown_error_m, 0.25) << "seed " << seed;
    EXPECT_LE(r.max_setpoint_tilt_deg, 10.0 + 1e-6);
    sum += r.touchdown_error_m;
    worst = std::max(worst, r.touchdown_error_m);
    no_flow_sum += no_flow.touchdown_error_m;
  }
  std::printf(
      "gusts + drift: touchdown error mean %.3f m, worst %.3f m (without flow: mean %.3f "
      "m)\n",
      sum / runs, worst, no_flow_sum / runs);
}

TEST(ClosedLoop, FeedForwardRemovesTheLagOfAPositionLoopWithoutIntegrator) {
  // GIVEN a flight controller with a PD position loop (ω = 1.5 rad/s, ζ = 0.9: a ramp lags by
  // 2ζ/ω = 1.2 s) and a position estimate drifting 8.5 cm/s, so that the pad moves in its frame
  Scenario sc;
  sc.fc_ki = 0;
  sc.drift_m_s = Eigen::Vector2d(0.08, -0.03);
  sc.flow = true;
  FlightOptions without, with;
  without.controller.feedforward_us = 0;
  with.controller.feedforward_us = 1'200'000;
  without.controller.bias_lead_us = with.controller.bias_lead_us = 0;  // T_ff alone
  // The controller's lag alone, to the ground: the land mode's wait for a centred fix at 0.6 m
  // would hide it.
  without.landing.land_mode_height_m = with.landing.land_mode_height_m = 0;
  double without_sum = 0, with_sum = 0;
  const int runs = 5;
  for (unsigned seed = 1; seed <= runs; ++seed) {
    // WHEN it lands without and with T_ff = 1.2 s of velocity feed-forward
    const Result a = fly(sc, without, seed);
    const Result b = fly(sc, with, seed);
    ASSERT_TRUE(a.landed && b.landed) << "seed " << seed;
    without_sum += a.touchdown_error_m;
    with_sum += b.touchdown_error_m;
    EXPECT_LE(b.max_setpoint_tilt_deg, 10.0 + 1e-6);
  }
  // THEN the lag is gone: the touchdown error drops to a third
  std::printf(
      "PD flight controller, drifting: touchdown error mean %.3f m without feed-forward, "
      "%.3f m with 1.2 s\n",
      without_sum / runs, with_sum / runs);
  EXPECT_LT(with_sum, without_sum / 3);
}

TEST(ClosedLoop, BiasLeadPutsAFlightControllerWithABiasedVelocityOnThePad) {
  // GIVEN a flight controller whose velocity estimate is biased by 0.4 m/s while its position
  // stays on the truth (an EKF pinned to GPS, as PX4 SITL's), with a PD position loop (ω = 1.5
  // rad/s, ζ = 0.9): it holds 2ζ/ω·b = 0.48 m off any setpoint
  Scenario sc;
  sc.fc_ki = 0;
  sc.velocity_bias_m_s = Eigen::Vector2d(0.32, -0.24);
  sc.flow = true;
  FlightOptions without, with;
  without.controller.bias_lead_us = 0;
  with.controller.bias_lead_us = 1'200'000;
  double without_sum = 0, with_sum = 0, with_worst = 0;
  int without_landed = 0;
  const int runs = 5;
  for (unsigned seed = 11; seed < 11 + runs; ++seed) {
    // WHEN it lands without and with the bias lead T_b = 2ζ/ω
    const Result a = fly(sc, without, seed);
    const Result b = fly(sc, with, seed);
    ASSERT_TRUE(b.landed) << "seed " << seed;
    if (a.landed) {
      ++without_landed;
      without_sum += a.touchdown_error_m;
    }
    with_sum += b.touchdown_error_m;
    with_worst = std::max(with_worst, b.touchdown_error_m);
    EXPECT_LE(b.max_setpoint_tilt_deg, 10.0 + 1e-6);
  }
  std::printf(
      "velocity bias 0.4 m/s, PD flight controller: without the bias lead %d of %d landed "
      "(error mean %.3f m); with 1.2 s all landed, error mean %.3f m, worst %.3f m\n",
      without_landed, runs, without_landed ? without_sum / without_landed : 0.0, with_sum / runs,
      with_worst);
  // THEN the stand-off is gone: without the lead it cannot centre within the align radius (or
  // lands three times further off), with it every landing is within 10 cm
  EXPECT_TRUE(without_landed == 0 || without_sum / without_landed > 3 * with_sum / runs);
  EXPECT_LT(with_worst, 0.10);
}

}  // namespace
}  // namespace vtol
