// The simulated flight controller, flown in a closed loop with the vehicle model and talked to
// over MAVLink as the companion does: telemetry rates, hold with the estimator bias, OFFBOARD
// rules and tracking, setpoint loss, arming, landing, take-off, TIMESYNC and the ArduPilot modes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vtolpilot/link/autopilot_modes.hpp"
#include "vtolpilot/sim/fc_sim.hpp"
#include "vtolpilot/sim/vehicle.hpp"

namespace vtol {
namespace {

constexpr TimeUs kStepUs = 2'000;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The FC and the vehicle at 500 Hz, and the companion's end of the serial link.
class Loop {
 public:
  Loop(const FcSimOptions& options, const VehicleState& initial, mavlink::FlightMode mode,
       bool armed, std::uint64_t seed = 5)
      : vehicle(airframe, initial), fc(options, airframe, seed, t_us) {
    fc.start(mode, armed, vehicle.state(), t_us);
  }

  template <class Message>
  void send(Message m) {
    const std::vector<std::uint8_t> bytes = companion.encode(m);
    fc.receive(t_us, bytes.data(), bytes.size());
  }
  void send_command(std::uint16_t command, float p1 = 0, float p2 = 0, float p3 = 0, float p7 = 0) {
    mavlink::CommandLong c;
    c.command = command;
    c.param1 = p1;
    c.param2 = p2;
    c.param3 = p3;
    c.param7 = p7;
    c.target_system = 1;
    c.target_component = 1;
    send(c);
  }
  // Position and yaw (mask 0x09F8), or with the velocity (0x09C0) and acceleration (0x0800).
  void send_setpoint(const Eigen::Vector3d& p_ned_m, double yaw_rad = 0.0,
                     std::uint16_t type_mask = 0x09F8,
                     const Eigen::Vector3d& v_ned_m_s = Eigen::Vector3d::Zero(),
                     const Eigen::Vector3d& a_ned_m_s2 = Eigen::Vector3d::Zero()) {
    mavlink::SetPositionTargetLocalNed sp;
    sp.x_m = static_cast<float>(p_ned_m.x());
    sp.y_m = static_cast<float>(p_ned_m.y());
    sp.z_m = static_cast<float>(p_ned_m.z());
    sp.vx_m_s = static_cast<float>(v_ned_m_s.x());
    sp.vy_m_s = static_cast<float>(v_ned_m_s.y());
    sp.vz_m_s = static_cast<float>(v_ned_m_s.z());
    sp.afx_m_s2 = static_cast<float>(a_ned_m_s2.x());
    sp.afy_m_s2 = static_cast<float>(a_ned_m_s2.y());
    sp.afz_m_s2 = static_cast<float>(a_ned_m_s2.z());
    sp.yaw_rad = static_cast<float>(yaw_rad);
    sp.type_mask = type_mask;
    sp.coordinate_frame = mavlink::kMavFrameLocalNed;
    sp.target_system = 1;
    sp.target_component = 1;
    send(sp);
  }
  // Runs `seconds`, calling each_step (if any) before every step.
  void run(double seconds, const std::function<void()>& each_step = {}) {
    const int steps = static_cast<int>(std::lround(seconds * 1e6 / kStepUs));
    for (int i = 0; i < steps; ++i) {
      if (each_step) each_step();
      out.clear();
      const auto cmd = fc.step(t_us, us_to_s(kStepUs), vehicle.state(), out);
      parsed.clear();
      parser.push(out.data(), out.size(), parsed);
      for (auto& f : parsed) {
        ++count[f.message_id];
        if (auto hb = mavlink::unpack_heartbeat(f)) last_heartbeat = hb;
        if (auto ack = mavlink::unpack_command_ack(f)) {
          all_acks.push_back(*ack);
          // Ours (the companion, 1/191); PX4 also sends the ground station's on this link.
          if (ack->target_system == 1 && ack->target_component == 191) acks.push_back(*ack);
        }
        if (auto st = mavlink::unpack_statustext(f)) texts.push_back(st->text);
        if (auto ess = mavlink::unpack_extended_sys_state(f))
          landed_states.push_back(ess->landed_state);
        frames.push_back(std::move(f));
      }
      vehicle.step(us_to_s(kStepUs), cmd, Eigen::Vector3d::Zero());
      t_us += kStepUs;
      max_tilt_rad =
          std::max(max_tilt_rad,
                   std::acos(std::clamp(
                       (vehicle.state().R_ned_body() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)));
    }
  }
  // The result of the last COMMAND_ACK for `command`, or −1.
  int last_ack(std::uint16_t command) const {
    for (auto it = acks.rbegin(); it != acks.rend(); ++it) {
      if (it->command == command) return it->result;
    }
    return -1;
  }
  // The mode the last HEARTBEAT reports, read as the daemon reads it.
  std::optional<mavlink::FlightMode> reported_mode() const {
    if (!last_heartbeat) return std::nullopt;
    return mavlink::flight_mode_of(mavlink::autopilot_of(*last_heartbeat),
                                   last_heartbeat->custom_mode);
  }

  AirframeOptions airframe;
  TimeUs t_us = 100 * kUsPerSecond;
  Vehicle vehicle;
  FcSim fc;
  mavlink::Encoder companion{1, 191};
  mavlink::Parser parser;
  std::vector<std::uint8_t> out;
  std::vector<mavlink::Frame> parsed, frames;
  std::map<std::uint32_t, int> count;
  std::optional<mavlink::Heartbeat> last_heartbeat;
  std::vector<mavlink::CommandAck> acks, all_acks;
  std::vector<std::string> texts;  // the FC's STATUSTEXTs
  std::vector<std::uint8_t> landed_states;
  double max_tilt_rad = 0.0;
};

VehicleState hover5(const AirframeOptions& a = AirframeOptions{}) {
  return hover_state(a, Eigen::Vector3d(0, 0, -5));
}

// Setpoints at 20 Hz to `p` while running.
std::function<void()> stream(Loop& loop, const Eigen::Vector3d& p) {
  return [&loop, p] {
    if (loop.t_us % 50'000 == 0) loop.send_setpoint(p);
  };
}

void set_mode_px4(Loop& loop, int main_mode, int sub_mode = 0) {
  loop.send_command(mavlink::kMavCmdDoSetMode, 1, static_cast<float>(main_mode),
                    static_cast<float>(sub_mode));
}

TEST(FcSim, StreamsTelemetryAtItsRates) {
  // GIVEN a PX4 hovering in hold
  Loop loop(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  // WHEN 10 s of telemetry are parsed by the companion
  loop.run(10.0);
  // THEN the counts match the rates, from system 1 component 1, with a PX4 quad heartbeat
  EXPECT_NEAR(loop.count[mavlink::kMsgIdHeartbeat], 10, 1);
  EXPECT_NEAR(loop.count[mavlink::kMsgIdAttitude], 500, 1);
  EXPECT_NEAR(loop.count[mavlink::kMsgIdLocalPositionNed], 300, 1);
  EXPECT_NEAR(loop.count[mavlink::kMsgIdAltitude], 100, 1);
  EXPECT_NEAR(loop.count[mavlink::kMsgIdExtendedSysState], 50, 1);
  EXPECT_EQ(loop.parser.stats().crc_errors, 0u);
  EXPECT_EQ(loop.parser.lost_frames(1, 1), 0u);
  for (const auto& f : loop.frames) {
    ASSERT_EQ(f.system_id, 1);
    ASSERT_EQ(f.component_id, 1);
  }
  ASSERT_TRUE(loop.last_heartbeat);
  EXPECT_EQ(loop.last_heartbeat->type, mavlink::kMavTypeQuadrotor);
  EXPECT_EQ(loop.last_heartbeat->autopilot, mavlink::kMavAutopilotPx4);
  EXPECT_EQ(loop.last_heartbeat->custom_mode, mavlink::px4_custom_mode(4, 3));
  EXPECT_EQ(loop.last_heartbeat->base_mode, 1 | 128);
  EXPECT_EQ(loop.last_heartbeat->system_status, mavlink::kMavStateActive);
  // AND time_boot_ms counts from the FC's creation
  std::optional<mavlink::Attitude> att;
  for (const auto& f : loop.frames) {
    if (auto a = mavlink::unpack_attitude(f)) att = a;
  }
  ASSERT_TRUE(att);
  EXPECT_NEAR(att->time_boot_ms, 10'000, 25);
}

TEST(FcSim, HoldsItsEstimatedPositionSoTheTruePositionIsOffsetByTheBias) {
  // GIVEN a PX4 hovering at 5 m in AUTO_LOITER with a 2 m position bias
  Loop loop(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  const Eigen::Vector3d hold = loop.fc.target_ned_m();
  // WHEN it holds for 15 s (the last 10 s averaged, from the telemetry and the truth)
  loop.run(5.0);
  Eigen::Vector3d est_sum = Eigen::Vector3d::Zero(), offset_sum = Eigen::Vector3d::Zero();
  int n = 0;
  double worst_est_m = 0.0;
  loop.run(10.0, [&] {
    const Eigen::Vector3d est = loop.fc.estimate().p_ned_m;
    est_sum += est;
    offset_sum += loop.vehicle.state().p_ned_m + loop.fc.position_bias_ned_m();
    worst_est_m = std::max(worst_est_m, (est - hold).norm());
    ++n;
  });
  // THEN the estimate stays on the hold point within its noise and the truth sits a bias away
  EXPECT_LT((est_sum / n - hold).norm(), 0.05);
  EXPECT_LT(worst_est_m, 0.3);
  EXPECT_LT((offset_sum / n - hold).norm(), 0.06);
  const Eigen::Vector3d truth_offset = loop.vehicle.state().p_ned_m - hold;
  EXPECT_GT(truth_offset.head<2>().norm(), 1.6);
  EXPECT_LT(truth_offset.head<2>().norm(), 2.6);
  // AND LOCAL_POSITION_NED and ALTITUDE report the estimate
  for (auto it = loop.frames.rbegin(); it != loop.frames.rend(); ++it) {
    if (auto alt = mavlink::unpack_altitude(*it)) {
      EXPECT_NEAR(alt->altitude_local_m, -hold.z(), 0.2);
      break;
    }
  }
  EXPECT_EQ(loop.fc.landed_state(), mavlink::kMavLandedStateInAir);
}

TEST(FcSim, Px4OffboardNeedsASetpointStreamThenTracksAStepWithinItsTiltLimit) {
  // GIVEN a PX4 hovering in hold
  FcSimOptions options;
  options.max_tilt_rad = 20 * kDeg;
  Loop loop(options, hover5(), mavlink::FlightMode::kHold, true);
  loop.run(1.0);
  const Eigen::Vector3d hold = loop.fc.target_ned_m();
  // WHEN OFFBOARD is asked without setpoints
  set_mode_px4(loop, 6);
  loop.run(0.1);
  // THEN it is refused and the heartbeat keeps AUTO_LOITER
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultTemporarilyRejected);
  // WHEN one setpoint alone (1 Hz) precedes the request, it is still refused
  loop.send_setpoint(hold);
  loop.run(0.3);
  set_mode_px4(loop, 6);
  loop.run(0.1);
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultTemporarilyRejected);
  EXPECT_EQ(loop.fc.mode(), mavlink::FlightMode::kHold);
  // WHEN setpoints at 20 Hz have streamed for 1 s
  loop.run(1.0, stream(loop, hold));
  set_mode_px4(loop, 6);
  loop.run(1.1, stream(loop, hold));
  // THEN it is accepted and reported
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultAccepted);
  EXPECT_EQ(loop.reported_mode(), mavlink::FlightMode::kGuided);
  // WHEN the setpoint steps 3 m north
  const Eigen::Vector3d goal = hold + Eigen::Vector3d(3, 0, 0);
  double furthest = 0.0, worst_z = 0.0;
  loop.max_tilt_rad = 0.0;
  loop.run(12.0, [&] {
    stream(loop, goal)();
    furthest = std::max(furthest, loop.fc.estimate().p_ned_m.x() - hold.x());
    worst_z = std::max(worst_z, std::abs(loop.fc.estimate().p_ned_m.z() - hold.z()));
  });
  // THEN it gets there with under 10 % overshoot, holding height, never past its tilt limit
  EXPECT_LT((loop.fc.estimate().p_ned_m - goal).norm(), 0.15);
  EXPECT_GT(furthest, 2.9);
  EXPECT_LT(furthest, 3.3);
  EXPECT_LT(worst_z, 0.3);
  EXPECT_LE(loop.max_tilt_rad, 20 * kDeg);
  EXPECT_GT(loop.max_tilt_rad, 10 * kDeg);  // the step is aggressive enough to reach it
}

TEST(FcSim, FeedsTheSetpointsVelocityAndAccelerationForward) {
  // GIVEN an ArduPilot in GUIDED (no stream needed first), and a setpoint that accelerates north
  // at 1 m/s² for 1 s, then moves on at 1 m/s for 6 s, at 20 Hz
  struct Lag {
    double cruise_m = 0, accel_m = 0;  // |estimate − setpoint| at the end, and at 1 s
  };
  const auto fly = [](std::uint16_t mask) {
    FcSimOptions options;
    options.flavour = "ardupilot";
    Loop loop(options, hover5(), mavlink::FlightMode::kGuided, true);
    const Eigen::Vector3d start = loop.fc.target_ned_m();
    const TimeUs t0_us = loop.t_us;
    Lag lag;
    Eigen::Vector3d p = start, v = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero();
    loop.run(7.0, [&] {
      const double t = us_to_s(loop.t_us - t0_us);
      a = Eigen::Vector3d(t < 1.0 ? 1.0 : 0.0, 0, 0);
      v = Eigen::Vector3d(std::min(t, 1.0), 0, 0);
      p = start + Eigen::Vector3d(t < 1.0 ? 0.5 * t * t : t - 0.5, 0, 0);
      if (loop.t_us % 50'000 == 0) loop.send_setpoint(p, 0.0, mask, v, a);
      if (loop.t_us - t0_us == kUsPerSecond) lag.accel_m = (loop.fc.estimate().p_ned_m - p).norm();
    });
    lag.cruise_m = (loop.fc.estimate().p_ned_m - p).norm();
    return lag;
  };
  // WHEN flown on position alone, with the velocity, and with velocity and acceleration
  const Lag position = fly(0x09F8), velocity = fly(0x09C0), acceleration = fly(0x0800);
  // THEN position alone lags v/K_p (≈ 1 m at 1 m/s, K_p 0.95), the velocity removes most of
  // that (what is left: the drag the velocity loop's integral trims, a setpoint up to 50 ms
  // old), and the acceleration shortens the lag while accelerating too
  EXPECT_GT(position.cruise_m, 0.8);
  EXPECT_LT(velocity.cruise_m, 0.25 * position.cruise_m);
  EXPECT_LT(acceleration.cruise_m, 0.25 * position.cruise_m);
  EXPECT_LT(acceleration.accel_m, 0.7 * velocity.accel_m);
}

TEST(FcSim, Px4FallsBackToHoldWhenTheSetpointStreamStops) {
  // GIVEN a PX4 in OFFBOARD tracking a setpoint 1 m east of its hold point
  Loop loop(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  loop.run(0.5);
  const Eigen::Vector3d goal = loop.fc.target_ned_m() + Eigen::Vector3d(0, 1, 0);
  loop.run(1.0, stream(loop, goal));
  set_mode_px4(loop, 6);
  loop.run(5.0, stream(loop, goal));
  ASSERT_EQ(loop.fc.mode(), mavlink::FlightMode::kGuided);
  // WHEN the stream stops: 0.9 s later it is still in OFFBOARD, 1.2 s later in AUTO_LOITER
  const TimeUs stopped_us = *loop.fc.last_setpoint_us();
  loop.run(0.9);
  EXPECT_EQ(loop.fc.mode(), mavlink::FlightMode::kGuided);
  loop.run(0.3);
  EXPECT_EQ(loop.fc.mode(), mavlink::FlightMode::kHold);
  EXPECT_GT(loop.t_us - stopped_us, FcSimOptions{}.setpoint_timeout_us);
  // THEN the next heartbeat says AUTO_LOITER and it holds where it was
  loop.run(1.5);
  EXPECT_EQ(loop.last_heartbeat->custom_mode, mavlink::px4_custom_mode(4, 3));
  loop.run(3.0);
  // (its estimate's noise wanders with a 1 s correlation: 5 cm on top of the hold)
  EXPECT_LT((loop.fc.estimate().p_ned_m - goal).norm(), 0.25);
}

TEST(FcSim, ArmIsRefusedInTheAirAndAcceptedOnTheGround) {
  // GIVEN a disarmed vehicle falling from 20 m
  Loop air(FcSimOptions{}, hover_state(AirframeOptions{}, Eigen::Vector3d(0, 0, -20)),
           mavlink::FlightMode::kPosition, false);
  air.run(0.1);
  // WHEN asked to arm
  air.send_command(mavlink::kMavCmdComponentArmDisarm, 1);
  air.run(0.01);
  // THEN it refuses
  EXPECT_EQ(air.last_ack(mavlink::kMavCmdComponentArmDisarm),
            mavlink::kMavResultTemporarilyRejected);
  EXPECT_FALSE(air.fc.armed());

  // GIVEN a disarmed vehicle standing in POSCTL, motors off
  Loop ground(FcSimOptions{}, resting_state(AirframeOptions{}, Eigen::Vector2d(0, 0)),
              mavlink::FlightMode::kPosition, false);
  ground.run(1.5);
  EXPECT_EQ(ground.last_heartbeat->system_status, mavlink::kMavStateStandby);
  EXPECT_EQ(ground.last_heartbeat->base_mode & 128, 0);
  EXPECT_EQ(ground.landed_states.back(), mavlink::kMavLandedStateOnGround);
  // WHEN asked to arm
  ground.send_command(mavlink::kMavCmdComponentArmDisarm, 1);
  ground.run(1.0);
  // THEN it arms, idles on the ground and reports armed
  EXPECT_EQ(ground.last_ack(mavlink::kMavCmdComponentArmDisarm), mavlink::kMavResultAccepted);
  EXPECT_TRUE(ground.fc.armed());
  EXPECT_EQ(ground.last_heartbeat->base_mode & 128, 128);
  EXPECT_TRUE(ground.vehicle.state().on_ground);
  EXPECT_GT(ground.vehicle.state().total_thrust_n(), 0.0);
  // AND an unknown command is answered unsupported
  ground.send_command(31000);
  ground.run(0.01);
  EXPECT_EQ(ground.last_ack(31000), mavlink::kMavResultUnsupported);
}

TEST(FcSim, OffboardDescentLandsAndDisarmIsAcceptedOnlyAfterLanding) {
  // GIVEN a PX4 in OFFBOARD at 5 m, no automatic disarm, a setpoint 0.5 m below the ground
  FcSimOptions options;
  options.disarm_after_landing_us = 0;
  Loop loop(options, hover5(), mavlink::FlightMode::kHold, true);
  const Eigen::Vector3d hold = loop.fc.target_ned_m();
  Eigen::Vector3d below = hold;
  below.z() = 0.5;
  loop.run(1.0, stream(loop, hold));
  set_mode_px4(loop, 6);
  loop.run(0.5, stream(loop, below));
  // WHEN disarm is asked in the air
  loop.send_command(mavlink::kMavCmdComponentArmDisarm, 0);
  loop.run(0.5, stream(loop, below));
  // THEN it is refused
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdComponentArmDisarm),
            mavlink::kMavResultTemporarilyRejected);
  EXPECT_TRUE(loop.fc.armed());
  // WHEN the descent (at most 1 m/s) reaches the ground and the land detector agrees
  double fastest_down = 0.0;
  loop.run(10.0, [&] {
    stream(loop, below)();
    fastest_down = std::max(fastest_down, loop.vehicle.state().v_ned_m_s.z());
  });
  // (1 m/s, plus the velocity estimate's 5 cm/s noise, which wanders over a second)
  EXPECT_LT(fastest_down, 1.15);
  EXPECT_TRUE(loop.vehicle.state().on_ground);
  EXPECT_LT(loop.vehicle.last_touchdown_speed_m_s(), 1.1);
  EXPECT_EQ(loop.landed_states.back(), mavlink::kMavLandedStateOnGround);
  EXPECT_TRUE(loop.fc.armed());
  loop.send_command(mavlink::kMavCmdComponentArmDisarm, 0);
  loop.run(0.1);
  // THEN disarm is accepted and the motors stop
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdComponentArmDisarm), mavlink::kMavResultAccepted);
  EXPECT_FALSE(loop.fc.armed());
  loop.run(0.5);
  EXPECT_LT(loop.vehicle.state().total_thrust_n(), 0.1);
}

TEST(FcSim, LandModeDescendsAtLandSpeedReportsLandingAndDisarms) {
  // GIVEN a PX4 hovering at 5 m
  Loop loop(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  loop.run(1.0);
  // WHEN AUTO_LAND is commanded
  set_mode_px4(loop, 4, 6);
  double vz_sum = 0.0;
  int vz_n = 0;
  bool reported_landing = false;
  loop.run(12.0, [&] {
    const double h = -loop.vehicle.state().p_ned_m.z();
    if (h < 3.5 && h > 1.0) {
      vz_sum += loop.vehicle.state().v_ned_m_s.z();
      ++vz_n;
    }
    reported_landing =
        reported_landing || (!loop.landed_states.empty() &&
                             loop.landed_states.back() == mavlink::kMavLandedStateLanding);
  });
  // THEN it accepted, came down at 0.7 m/s, reported LANDING then ON_GROUND, and disarmed
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultAccepted);
  ASSERT_GT(vz_n, 0);
  EXPECT_NEAR(vz_sum / vz_n, 0.7, 0.05);
  EXPECT_TRUE(reported_landing);
  EXPECT_EQ(loop.landed_states.back(), mavlink::kMavLandedStateOnGround);
  EXPECT_TRUE(loop.vehicle.state().on_ground);
  EXPECT_FALSE(loop.fc.armed());
  EXPECT_EQ(loop.last_heartbeat->custom_mode, mavlink::px4_custom_mode(4, 6));
  EXPECT_LT(loop.vehicle.last_touchdown_speed_m_s(), 0.8);
}

TEST(FcSim, TakesOffFromTheGroundInOffboardTo5m) {
  // GIVEN a PX4 standing disarmed in POSCTL
  Loop loop(FcSimOptions{}, resting_state(AirframeOptions{}, Eigen::Vector2d(0, 0)),
            mavlink::FlightMode::kPosition, false);
  loop.run(0.5);
  Eigen::Vector3d goal = loop.fc.estimate().p_ned_m;
  goal.z() = -5.0;
  // WHEN the companion streams a 5 m setpoint, switches to OFFBOARD and arms
  loop.run(1.0, stream(loop, goal));
  set_mode_px4(loop, 6);
  loop.run(0.2, stream(loop, goal));
  loop.send_command(mavlink::kMavCmdComponentArmDisarm, 1);
  double fastest_up = 0.0;
  bool reported_takeoff = false;
  loop.run(10.0, [&] {
    stream(loop, goal)();
    fastest_up = std::max(fastest_up, -loop.vehicle.state().v_ned_m_s.z());
    reported_takeoff =
        reported_takeoff || (!loop.landed_states.empty() &&
                             loop.landed_states.back() == mavlink::kMavLandedStateTakeoff);
  });
  // THEN it climbed (at most 2 m/s) to 5 m in its estimated frame and reports in air
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultAccepted);
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdComponentArmDisarm), mavlink::kMavResultAccepted);
  EXPECT_NEAR(loop.fc.estimate().p_ned_m.z(), -5.0, 0.15);
  EXPECT_LT((loop.fc.estimate().p_ned_m - goal).head<2>().norm(), 0.2);
  EXPECT_LT(fastest_up, 2.1);
  EXPECT_GT(fastest_up, 1.5);
  EXPECT_TRUE(reported_takeoff);
  EXPECT_EQ(loop.landed_states.back(), mavlink::kMavLandedStateInAir);
}

TEST(FcSim, AnswersTimesyncRequestsWithItsBootTime) {
  // GIVEN an FC that booted 30 s before the simulation
  FcSimOptions options;
  options.boot_time_offset_us = 30 * kUsPerSecond;
  Loop loop(options, hover5(), mavlink::FlightMode::kHold, true);
  loop.run(2.0);
  // WHEN the companion sends a TIMESYNC request
  mavlink::Timesync request;
  request.ts1_ns = 123'456'789'000;
  request.target_system = 1;
  loop.send(request);
  loop.run(0.002);
  // THEN the answer echoes ts1 with the FC's time, to the companion
  std::optional<mavlink::Timesync> answer;
  for (const auto& f : loop.frames) {
    if (auto ts = mavlink::unpack_timesync(f)) answer = ts;
  }
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->ts1_ns, 123'456'789'000);
  EXPECT_EQ(answer->tc1_ns, 32'000'000'000);
  EXPECT_EQ(answer->target_system, 1);
  EXPECT_EQ(answer->target_component, 191);
}

TEST(FcSim, PilotModeSwitchShowsInTheNextHeartbeat) {
  // GIVEN a PX4 in AUTO_LOITER whose heartbeat has just gone out
  Loop loop(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  loop.run(0.01);
  ASSERT_EQ(loop.count[mavlink::kMsgIdHeartbeat], 1);
  // WHEN the pilot flips to POSCTL
  loop.fc.set_mode(mavlink::FlightMode::kPosition, loop.t_us);
  loop.run(1.0);
  // THEN the next heartbeat carries POSCTL
  EXPECT_EQ(loop.count[mavlink::kMsgIdHeartbeat], 2);
  EXPECT_EQ(loop.last_heartbeat->custom_mode, mavlink::px4_custom_mode(3, 0));
}

TEST(FcSim, RelaysGcsCommandsAndKeepsTheCompanionsAcksAndTexts) {
  // GIVEN a hovering FC
  Loop loop(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  // WHEN the GCS asks the companion to land
  loop.fc.send_companion_command(mavlink::kMavCmdNavLand, {0, 0, 0, 0, 47.1f, 8.2f, 0});
  loop.run(0.002);
  // THEN a COMMAND_LONG from the FC's ids, addressed to the companion, comes out
  std::optional<mavlink::CommandLong> relayed;
  for (const auto& f : loop.frames) {
    if (auto c = mavlink::unpack_command_long(f)) relayed = c;
  }
  ASSERT_TRUE(relayed);
  EXPECT_EQ(relayed->command, mavlink::kMavCmdNavLand);
  EXPECT_EQ(relayed->target_system, 1);
  EXPECT_EQ(relayed->target_component, 191);
  EXPECT_FLOAT_EQ(relayed->param5, 47.1f);
  // WHEN the companion acknowledges it and sends a long STATUSTEXT in two chunks
  mavlink::CommandAck ack;
  ack.command = mavlink::kMavCmdNavLand;
  ack.result = mavlink::kMavResultAccepted;
  loop.send(ack);
  const std::string text(60, 'x');
  mavlink::Statustext first;
  first.text = text.substr(0, 50);
  first.id = 7;
  mavlink::Statustext second;
  second.text = text.substr(50);
  second.id = 7;
  second.chunk_seq = 1;
  loop.send(first);
  loop.send(second);
  // THEN both are kept, the text joined
  ASSERT_EQ(loop.fc.companion_acks().size(), 1u);
  EXPECT_EQ(loop.fc.companion_acks()[0].command, mavlink::kMavCmdNavLand);
  ASSERT_EQ(loop.fc.statustexts().size(), 1u);
  EXPECT_EQ(loop.fc.statustexts()[0], text);
}

TEST(FcSim, ArduPilotUsesItsModeNumbersAndKeepsGuidedWithoutASetpointStream) {
  // GIVEN an ArduPilot copter hovering in LOITER
  FcSimOptions options;
  options.flavour = "ardupilot";
  Loop loop(options, hover5(), mavlink::FlightMode::kPosition, true);
  loop.run(1.0);
  EXPECT_EQ(loop.last_heartbeat->autopilot, mavlink::kMavAutopilotArdupilotmega);
  EXPECT_EQ(loop.last_heartbeat->custom_mode, 5u);
  const Eigen::Vector3d hold = loop.fc.target_ned_m();
  // WHEN GUIDED (4) is asked without any setpoint
  loop.send_command(mavlink::kMavCmdDoSetMode, 1, 4);
  loop.run(1.0);
  // THEN it is accepted and reported, holding where it was
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultAccepted);
  EXPECT_EQ(loop.last_heartbeat->custom_mode, 4u);
  // WHEN one setpoint 2 m west arrives and nothing follows for 8 s
  loop.send_setpoint(hold + Eigen::Vector3d(0, -2, 0));
  loop.run(8.0);
  // THEN it flew there and is still in GUIDED
  EXPECT_EQ(loop.fc.mode(), mavlink::FlightMode::kGuided);
  EXPECT_EQ(loop.last_heartbeat->custom_mode, 4u);
  EXPECT_LT((loop.fc.estimate().p_ned_m - (hold + Eigen::Vector3d(0, -2, 0))).norm(), 0.2);
  // AND LAND (9) lands it; an unknown mode number fails
  loop.send_command(mavlink::kMavCmdDoSetMode, 1, 99);
  loop.run(0.01);
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultFailed);
  loop.send_command(mavlink::kMavCmdDoSetMode, 1, 9);
  loop.run(10.0);
  EXPECT_EQ(loop.last_heartbeat->custom_mode, 9u);
  EXPECT_TRUE(loop.vehicle.state().on_ground);
  EXPECT_FALSE(loop.fc.armed());
}

TEST(FcSim, RejectsModesItDoesNotFlyAndIgnoresOther) {
  // GIVEN a PX4 hovering in hold
  Loop loop(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  loop.run(0.5);
  const Eigen::Vector3d hold = loop.fc.target_ned_m();
  // WHEN DO_SET_MODE asks for AUTO_MISSION (main 4, sub 4), a mode FlightMode does not name
  set_mode_px4(loop, 4, 4);
  loop.run(0.1);
  // THEN it fails and the FC stays in hold
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultFailed);
  EXPECT_EQ(loop.reported_mode(), mavlink::FlightMode::kHold);
  // WHEN the main mode is 256 + 3 (POSCTL in its low byte)
  set_mode_px4(loop, 256 + 3);
  loop.run(0.1);
  // THEN it fails rather than aliasing POSCTL
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdDoSetMode), mavlink::kMavResultFailed);
  EXPECT_EQ(loop.reported_mode(), mavlink::FlightMode::kHold);
  // WHEN the pilot side asks for kOther
  loop.fc.set_mode(mavlink::FlightMode::kOther, loop.t_us);
  loop.run(2.0);
  // THEN nothing changes: still hold, still holding the same point
  EXPECT_EQ(loop.fc.mode(), mavlink::FlightMode::kHold);
  EXPECT_EQ(loop.reported_mode(), mavlink::FlightMode::kHold);
  EXPECT_LT((loop.fc.target_ned_m() - hold).norm(), 1e-9);
  EXPECT_LT((loop.fc.estimate().p_ned_m - hold).norm(), 0.3);
}

VehicleState hover1() {
  return hover_state(AirframeOptions{}, Eigen::Vector3d(0, 0, -1));
}

// The PX4 (hovering at 1 m) switched to OFFBOARD with its setpoint 0.3 m below the ground, as
// the daemon's touchdown pushes; returns that setpoint, to be streamed on.
Eigen::Vector3d px4_pushed_into_the_ground(Loop& loop) {
  Eigen::Vector3d below = loop.fc.target_ned_m();
  below.z() = 0.3;
  loop.run(0.5, stream(loop, below));
  set_mode_px4(loop, 6);
  return below;
}

TEST(FcSim, Px4RefusesDisarmUntilItsLandDetectorDecidesThenDisarmsItself) {
  // GIVEN a PX4 in OFFBOARD pushed 0.3 m into the ground from 1 m (as the daemon's touchdown)
  Loop loop(FcSimOptions{}, hover1(), mavlink::FlightMode::kHold, true);
  const Eigen::Vector3d below = px4_pushed_into_the_ground(loop);
  // WHEN DISARM is asked each 0.25 s from the moment it touches
  std::optional<TimeUs> touched_us, landed_us, accepted_us, disarmed_us;
  int refused = 0;
  loop.run(8.0, [&] {
    stream(loop, below)();
    const TimeUs t = loop.t_us;
    if (!touched_us && loop.vehicle.state().on_ground) touched_us = t;
    if (!landed_us && loop.fc.landed()) landed_us = t;
    if (!disarmed_us && !loop.fc.armed()) disarmed_us = t;
    if (touched_us && !disarmed_us && (t - *touched_us) % 250'000 == 0)
      loop.send_command(mavlink::kMavCmdComponentArmDisarm, 0);
  });
  for (const FcCommandRecord& r : loop.fc.commands()) {
    if (r.command.command != mavlink::kMavCmdComponentArmDisarm) continue;
    if (r.result == mavlink::kMavResultTemporarilyRejected) {
      ++refused;
      EXPECT_FALSE(landed_us && r.t_us >= *landed_us);
    } else if (!accepted_us) {
      accepted_us = r.t_us;
    }
  }
  // THEN refused "temporarily rejected" (with PX4's text) until the detector decided, about
  // land_detect_time (1 s) after touching, then accepted
  ASSERT_TRUE(touched_us && landed_us && accepted_us);
  EXPECT_GE(refused, 3);
  EXPECT_NEAR(us_to_s(*landed_us - *touched_us), 1.0, 0.5);
  EXPECT_GE(*accepted_us, *landed_us);
  EXPECT_NE(std::find(loop.fc.sent_statustexts().begin(), loop.fc.sent_statustexts().end(),
                      "Disarming denied: not landed"),
            loop.fc.sent_statustexts().end());
}

TEST(FcSim, Px4AutoDisarmsComDisarmLandAfterLanding) {
  // GIVEN the same touchdown, nobody asking to disarm
  Loop loop(FcSimOptions{}, hover1(), mavlink::FlightMode::kHold, true);
  const Eigen::Vector3d below = px4_pushed_into_the_ground(loop);
  std::optional<TimeUs> landed_us, disarmed_us;
  loop.run(8.0, [&] {
    stream(loop, below)();
    if (!landed_us && loop.fc.landed() && loop.fc.armed()) landed_us = loop.t_us;
    if (landed_us && !disarmed_us && !loop.fc.armed()) disarmed_us = loop.t_us;
  });
  // THEN it disarmed itself 2 s (COM_DISARM_LAND) after its detector decided
  ASSERT_TRUE(landed_us && disarmed_us);
  EXPECT_NEAR(us_to_s(*disarmed_us - *landed_us), 2.0, 0.01);
}

TEST(FcSim, Px4AnswersAModeChangeTwiceAndSendsTheGroundStationsAcksToo) {
  Loop loop(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  loop.run(0.5);
  const std::size_t before = loop.acks.size();
  // WHEN a mode change is asked
  set_mode_px4(loop, 3);
  loop.run(4.0);
  // THEN two ACKs to us for it, the same result
  ASSERT_EQ(loop.acks.size(), before + 2);
  EXPECT_EQ(loop.acks[before].command, mavlink::kMavCmdDoSetMode);
  EXPECT_EQ(loop.acks[before + 1].command, mavlink::kMavCmdDoSetMode);
  EXPECT_EQ(loop.acks[before].result, loop.acks[before + 1].result);
  // AND ACKs to the ground station (255/190) arrive on the same link, refusals among them
  int to_gcs = 0, gcs_refusals_of_ours = 0;
  for (const auto& a : loop.all_acks) {
    if (a.target_system != 255 || a.target_component != 190) continue;
    ++to_gcs;
    if ((a.command == mavlink::kMavCmdDoSetMode ||
         a.command == mavlink::kMavCmdComponentArmDisarm) &&
        a.result != mavlink::kMavResultAccepted)
      ++gcs_refusals_of_ours;
  }
  EXPECT_EQ(to_gcs, 3);  // 0.5 Hz over 4.5 s, from t0
  EXPECT_GE(gcs_refusals_of_ours, 2);
}

FcSimOptions ardupilot() {
  FcSimOptions o;
  o.flavour = "ardupilot";
  return o;
}

TEST(FcSim, ArduPilotIgnoresPositionTargetsWhileLandedAndTakesOffOnNavTakeoff) {
  // GIVEN an ArduPilot on the ground in GUIDED, armed
  Loop loop(ardupilot(), resting_state(AirframeOptions{}, Eigen::Vector2d(0, 0)),
            mavlink::FlightMode::kGuided, false);
  loop.run(0.5);
  loop.send_command(mavlink::kMavCmdComponentArmDisarm, 1);
  loop.run(0.1);
  ASSERT_TRUE(loop.fc.armed());
  const double home_z = loop.fc.estimate().p_ned_m.z();
  Eigen::Vector3d goal = loop.fc.estimate().p_ned_m;
  goal.z() = -5.0;
  // WHEN position targets 5 m up stream for 3 s
  loop.run(3.0, stream(loop, goal));
  // THEN it stays on the ground, the targets ignored
  EXPECT_TRUE(loop.vehicle.state().on_ground);
  EXPECT_GT(loop.fc.counters().setpoints_ignored, 50u);
  // WHEN NAV_TAKEOFF to 4 m
  loop.send_command(mavlink::kMavCmdNavTakeoff, 0, 0, 0, 4.0f);
  bool reported_takeoff = false;
  loop.run(6.0, [&] {
    reported_takeoff =
        reported_takeoff || (!loop.landed_states.empty() &&
                             loop.landed_states.back() == mavlink::kMavLandedStateTakeoff);
  });
  // THEN accepted, it climbs to 4 m above home, reporting TAKEOFF on the way
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdNavTakeoff), mavlink::kMavResultAccepted);
  EXPECT_NEAR(loop.fc.estimate().p_ned_m.z(), home_z - 4.0, 0.2);
  EXPECT_TRUE(reported_takeoff);
  EXPECT_FALSE(loop.fc.taking_off());
  // AND targets are flown once airborne
  goal.z() = -5.0;
  loop.run(5.0, stream(loop, goal));
  EXPECT_NEAR(loop.fc.estimate().p_ned_m.z(), -5.0, 0.2);
}

TEST(FcSim, ArduPilotDisarmsTenSecondsAfterArmingWithoutATakeoff) {
  Loop loop(ardupilot(), resting_state(AirframeOptions{}, Eigen::Vector2d(0, 0)),
            mavlink::FlightMode::kGuided, false);
  loop.send_command(mavlink::kMavCmdComponentArmDisarm, 1);
  loop.run(9.5);
  EXPECT_TRUE(loop.fc.armed());
  loop.run(1.0);
  EXPECT_FALSE(loop.fc.armed());  // DISARM_DELAY
  // AND NAV_TAKEOFF disarmed fails
  loop.send_command(mavlink::kMavCmdNavTakeoff, 0, 0, 0, 4.0f);
  loop.run(0.1);
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdNavTakeoff), mavlink::kMavResultFailed);
}

TEST(FcSim, ArduPilotGuidedNeverDetectsALandingWithTheTargetBelowGroundLandDoes) {
  // GIVEN an ArduPilot in GUIDED at 1 m, the target 0.3 m below the ground
  Loop loop(ardupilot(), hover1(), mavlink::FlightMode::kGuided, true);
  Eigen::Vector3d below = loop.fc.target_ned_m();
  below.z() = 0.3;
  loop.send_setpoint(below);
  // WHEN it has sat on the ground for 15 s
  loop.run(15.0);
  // THEN still "in air", still armed, and DISARM fails (result 4)
  EXPECT_TRUE(loop.vehicle.state().on_ground);
  EXPECT_EQ(loop.landed_states.back(), mavlink::kMavLandedStateInAir);
  loop.send_command(mavlink::kMavCmdComponentArmDisarm, 0);
  loop.run(0.1);
  EXPECT_EQ(loop.last_ack(mavlink::kMavCmdComponentArmDisarm), mavlink::kMavResultFailed);
  EXPECT_TRUE(loop.fc.armed());
  // WHEN LAND (9) THEN it lands and disarms itself within a couple of seconds
  loop.send_command(mavlink::kMavCmdDoSetMode, 1, 9);
  loop.run(2.5);
  EXPECT_FALSE(loop.fc.armed());
  EXPECT_EQ(loop.landed_states.back(), mavlink::kMavLandedStateOnGround);
}

TEST(FcSim, LandingTargetFramesEachStackTakes) {
  mavlink::LandingTarget local_ned;
  local_ned.frame = mavlink::kMavFrameLocalNed;
  local_ned.position_valid = 1;
  mavlink::LandingTarget body_frd = local_ned;
  body_frd.frame = mavlink::kMavFrameBodyFrd;
  body_frd.distance_m = 2.0f;
  // GIVEN ArduPilot WHEN LOCAL_NED twice THEN rejected, "Plnd: Frame not supported" once
  Loop ap(ardupilot(), hover5(), mavlink::FlightMode::kGuided, true);
  ap.send(local_ned);
  ap.send(local_ned);
  ap.send(body_frd);
  ap.run(0.1);
  EXPECT_EQ(ap.fc.counters().landing_targets_rejected, 2u);
  EXPECT_EQ(std::count(ap.texts.begin(), ap.texts.end(), "Plnd: Frame not supported"), 1);
  // GIVEN PX4 WHEN BODY_FRD THEN rejected silently, LOCAL_NED taken
  Loop px4(FcSimOptions{}, hover5(), mavlink::FlightMode::kHold, true);
  px4.send(body_frd);
  px4.send(local_ned);
  px4.run(0.1);
  EXPECT_EQ(px4.fc.counters().landing_targets_rejected, 1u);
  EXPECT_TRUE(px4.texts.empty());
}

}  // namespace
}  // namespace vtol
