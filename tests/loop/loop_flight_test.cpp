// The flight logic inside the loop: requests arrive as COMMAND_LONGs addressed to us and are
// answered; while engaged the loop streams setpoints, asks the FC for the mode that takes them,
// shows it (light, HEARTBEAT); a pilot's mode change stands it down at once.
#include <gtest/gtest.h>

#include "loop/loop_rig.hpp"

namespace vtol {
namespace {

using test::kStartUs;
using test::Rig;
using test::StopAfter;

const std::uint32_t kPx4Loiter =
    mavlink::custom_mode_of(mavlink::Autopilot::kPx4, mavlink::FlightMode::kHold);
const std::uint32_t kPx4Posctl =
    mavlink::custom_mode_of(mavlink::Autopilot::kPx4, mavlink::FlightMode::kPosition);

mavlink::CommandLong command_to_us(std::uint16_t command, std::uint8_t component = 191) {
  mavlink::CommandLong c;
  c.command = command;
  c.target_system = 1;
  c.target_component = component;
  return c;
}

// A PX4 vehicle hovering in AUTO.LOITER, armed, with telemetry, that obeys mode requests.
void airborne(Rig& rig) {
  rig.serial.telemetry = true;
  rig.serial.armed = true;
  rig.serial.custom_mode = kPx4Loiter;
  rig.serial.follow_mode_requests = true;
}

std::vector<mavlink::CommandAck> acks_of(const Rig& rig, std::uint16_t command) {
  std::vector<mavlink::CommandAck> out;
  for (const auto& a : rig.serial.sent(&mavlink::unpack_command_ack)) {
    if (a.command == command) out.push_back(a);
  }
  return out;
}

TEST(LoopFlight, ALandRequestEngagesStreamsSetpointsAndTakesOffboard) {
  // GIVEN a healthy autopilot over a hovering PX4 vehicle
  Rig rig(60);
  airborne(rig);
  // WHEN the ground station asks us to land 2 s in
  rig.serial.inject_from_gcs(kStartUs + 2 * kUsPerSecond, command_to_us(mavlink::kMavCmdNavLand));
  NeverStop never;
  (void)rig.run(never);
  // THEN the request is accepted, answered to the ground station
  const auto acks = acks_of(rig, mavlink::kMavCmdNavLand);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].result, mavlink::kMavResultAccepted);
  EXPECT_EQ(acks[0].target_system, 255);
  EXPECT_EQ(acks[0].target_component, 190);
  // AND the landing starts with the search, logged once
  EXPECT_TRUE(rig.logged("flight search"));
  // AND a setpoint goes out on every tick from then on, in local NED, to the FC
  const auto setpoints = rig.serial.sent(&mavlink::unpack_set_position_target_local_ned);
  EXPECT_GE(setpoints.size(), 35u);
  EXPECT_LE(setpoints.size(), 41u);
  EXPECT_EQ(setpoints.front().coordinate_frame, mavlink::kMavFrameLocalNed);
  EXPECT_EQ(setpoints.front().target_system, 1);
  // AND after the setpoint stream has started it asks for OFFBOARD (main mode 6), which it gets
  const auto modes = rig.serial.sent(&mavlink::unpack_command_long);
  bool asked_offboard = false;
  for (const auto& c : modes)
    asked_offboard |= c.command == mavlink::kMavCmdDoSetMode && c.param2 == 6.0f;
  EXPECT_TRUE(asked_offboard);
  EXPECT_EQ(mavlink::flight_mode_of(mavlink::Autopilot::kPx4, rig.serial.custom_mode),
            mavlink::FlightMode::kGuided);
  // AND it shows that it is in command: fast blink, MAV_STATE_ACTIVE in our heartbeat
  EXPECT_EQ(rig.light.pattern(), LightPattern::kEngaged);
  const auto heartbeats = rig.serial.sent(&mavlink::unpack_heartbeat);
  EXPECT_EQ(heartbeats.back().system_status, mavlink::kMavStateActive);
  EXPECT_TRUE(rig.last_flight.engaged);
}

TEST(LoopFlight, APilotModeChangeStandsItDownAtOnce) {
  // GIVEN a landing under way in OFFBOARD
  Rig rig(80);
  airborne(rig);
  rig.serial.inject_from_gcs(kStartUs + 1 * kUsPerSecond, command_to_us(mavlink::kMavCmdNavLand));
  // WHEN the pilot flips the FC to POSCTL at 5 s
  const TimeUs switch_us = kStartUs + 5 * kUsPerSecond;
  rig.serial.pilot_switch_us = switch_us;
  rig.serial.pilot_mode = kPx4Posctl;
  rig.serial.follow_mode_requests = true;
  NeverStop never;
  (void)rig.run(never);
  // THEN the autopilot is in standby, says why, and sent no setpoint after the next tick
  EXPECT_EQ(rig.last_flight.state, FlightState::kStandby);
  EXPECT_TRUE(rig.logged("flight standby"));
  EXPECT_EQ(rig.light.pattern(), LightPattern::kReady);
  std::size_t late = 0;
  for (const auto& sp : rig.serial.sent(&mavlink::unpack_set_position_target_local_ned))
    late += sp.time_boot_ms > (switch_us + 200'000) / 1000;
  EXPECT_EQ(late, 0u);
  // AND it never fought the pilot for the mode back
  EXPECT_EQ(rig.serial.custom_mode, kPx4Posctl);
}

TEST(LoopFlight, ARequestToAFaultyAutopilotIsRefusedAndSaysWhy) {
  // GIVEN a camera that never opened (fault), the FC hovering
  Rig rig(0, /*camera_opens=*/false);
  airborne(rig);
  // (without a camera no frame paces the loop: its time starts at 0)
  rig.serial.inject_from_gcs(1 * kUsPerSecond, command_to_us(mavlink::kMavCmdNavLand));
  StopAfter stop(30);
  (void)rig.run(stop);
  // THEN the land request is denied and nothing is commanded
  const auto acks = acks_of(rig, mavlink::kMavCmdNavLand);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].result, mavlink::kMavResultDenied);
  EXPECT_TRUE(rig.serial.sent(&mavlink::unpack_set_position_target_local_ned).empty());
  EXPECT_EQ(rig.last_flight.state, FlightState::kStandby);
  bool said = false;
  for (const std::string& t : rig.serial.statustexts())
    said |= t.find("fault") != std::string::npos && t.find("land") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(LoopFlight, OtherCommandsToUsAreUnsupportedAndOthersCommandsAreNotOurs) {
  // GIVEN an arm command addressed to us, and a land command addressed to the FC itself
  Rig rig(30);
  airborne(rig);
  rig.serial.inject_from_gcs(kStartUs + 1 * kUsPerSecond,
                             command_to_us(mavlink::kMavCmdComponentArmDisarm));
  rig.serial.inject_from_gcs(kStartUs + 1 * kUsPerSecond,
                             command_to_us(mavlink::kMavCmdNavLand, /*component=*/1));
  NeverStop never;
  (void)rig.run(never);
  // THEN we answer the first as unsupported, leave the second alone, and never engage
  const auto arm_acks = acks_of(rig, mavlink::kMavCmdComponentArmDisarm);
  ASSERT_EQ(arm_acks.size(), 1u);
  EXPECT_EQ(arm_acks[0].result, mavlink::kMavResultUnsupported);
  EXPECT_TRUE(acks_of(rig, mavlink::kMavCmdNavLand).empty());
  EXPECT_EQ(rig.last_flight.state, FlightState::kStandby);
}

}  // namespace
}  // namespace vtol
