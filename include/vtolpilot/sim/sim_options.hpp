// Options of one simulated run: the <sim> element of the XML (vtolpilot sim). A named scenario
// (sim/scenario.hpp) is applied over them first.
#pragma once

#include <string>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/sim/fc_sim.hpp"
#include "vtolpilot/sim/px4_sitl.hpp"
#include "vtolpilot/sim/terrain.hpp"
#include "vtolpilot/sim/vehicle.hpp"
#include "vtolpilot/sim/wind.hpp"

namespace vtol {

// The sonar model: a beam along body +z from each configured leg to the terrain.
struct SimSonarOptions {
  double rate_hz = 10.0;              // MB1210 ranging rate; the analog output holds in between
  double noise_sigma_m = 0.01;        // 1σ per reading
  double spike_probability = 0.002;   // per reading: a random range (a bird, a gust of dust)
  double beam_half_angle_rad = 0.35;  // past this tilt of the beam the echo is lost (max range)
};
void describe(config::Schema& s, SimSonarOptions& o);

// Faults and conditions of one scenario. A fault starts when the vehicle first comes down to its
// trigger height after the request (negative: never) and lasts its duration, so that "mid-descent"
// means the same moment whatever the search took.
struct SimFaultOptions {
  bool pad_visible = true;         // false: no pad anywhere
  double occlusion_height_m = -1;  // the pad is covered (not drawn)
  double occlusion_duration_s = 3;
  double sonar_failure_height_m = -1;  // sonars die (0 V) for the rest of the run
  int sonar_failed_legs = 4;           // how many (the first N)
  double camera_stall_height_m = -1;   // the camera delivers nothing
  double camera_stall_duration_s = 3;
  double link_loss_height_m = -1;  // the serial link carries nothing, either way
  double link_loss_duration_s = 5;
  int distractors = 0;              // red patches on the ground that are not the pad, around it
  double decoy_distance_m = -1;     // a second pad (same red disc) this far away (negative: none)
  double gps_glitch_height_m = -1;  // the FC's local position jumps at this height
  double gps_glitch_m = 5;          // ... by this much, horizontally (random direction)
  // The pilot switches the FC to position hold when the flight logic enters this state (a
  // FlightState name: search, align, descend, touchdown, ascend, ...; none: never).
  std::string pilot_takeover_state = "none";
  double request_repeat_s = 0;      // the ground station repeats its request this often (0: once)
  double request_retry_s = 0;       // ... sends it again while unanswered, after this (0: never)
  bool fc_refuses_control = false;  // the FC denies the switch to OFFBOARD / GUIDED
  bool fc_refuses_arming = false;   // the FC denies arming (a failed pre-arm check)
  double fc_reboot_height_m = -1;   // the FC reboots in flight here (FcSim::reboot)
  double fc_reboot_gap_s = 2;       // ... silent this long
  // The serial link, both ways, the whole run: bursts of random bytes (a noisy line) at this
  // rate, each 1 … garbage_max bytes, dropped in at a random place of the stream (inside a
  // frame too); each MAVLink frame lost with probability frame_loss.
  double serial_garbage_rate_hz = 0;
  int serial_garbage_max_bytes = 200;
  double serial_frame_loss = 0;
  // The camera, the whole run: bursts of 1 … frame_drop_max dropped frames at this rate; each
  // frame delivered up to exposure_jitter later than capture_latency (uniform, in order: those
  // behind a late one wait, a driver's 4 buffers, further ones lost), stamped with its true
  // exposure.
  double frame_drop_rate_hz = 0;
  int frame_drop_max = 10;
  TimeUs exposure_jitter_us = 0;
  double sonar_stuck_height_m = -1;  // sonars stick at their reading then, for good
  int sonar_stuck_legs = 1;          // how many (the first N)
  // Landing: the vehicle stands disarmed on the pad when the request comes (not in the air).
  bool request_on_ground = false;
};
void describe(config::Schema& s, SimFaultOptions& o);

// One run's set-up. The <sim> element of the XML; --scenario applies a named preset over it.
struct SimOptions {
  std::string scenario = "landing";  // the preset applied (see sim/scenario.hpp)
  // Who flies the vehicle: "model" (our vehicle and FC models, simulated time) or "px4-sitl"
  // (PX4 SITL with SIH as vehicle and flight controller, real time).
  std::string flight_stack = "model";
  std::string mission = "land";  // land | takeoff | follow
  // steer: the ground station asks the daemon, which flies the FC; report: the daemon only
  // reports the pad (LANDING_TARGET) and the ground station puts the FC in its own precision
  // landing (PX4 AUTO.PRECLAND; px4-sitl only).
  std::string role = "steer";
  double start_height_m = 5.0;      // landing: the hover height at the request
  double max_start_offset_m = 2.0;  // landing: the vehicle starts this far (at most) off the pad
  double takeoff_offset_m = 0.1;    // take-off: the vehicle stands this far (at most) off centre
  TimeUs request_delay_us = 3 * kUsPerSecond;  // the ground station's request, after the start
  TimeUs time_limit_us = 180 * kUsPerSecond;   // a run still going then is judged as it is
  double physics_rate_hz = 500.0;
  TimeUs capture_latency_us = 30'000;  // exposure → frame delivered to the loop
  TimeUs link_latency_us = 2'000;      // one way, serial
  TimeUs link_jitter_us = 0;           // FC to us: extra delay, uniform in 0 … this
  Eigen::Vector2d pad_ne_m = Eigen::Vector2d::Zero();
  AirframeOptions airframe;
  WindOptions wind;
  FcSimOptions fc;
  Px4SitlOptions px4;
  SimSonarOptions sonar;
  SimFaultOptions faults;
  SimTerrainOptions terrain;  // the ground's shape (model flight stack; PX4 SITL flies flat)
};
void describe(config::Schema& s, SimOptions& o);

}  // namespace vtol
