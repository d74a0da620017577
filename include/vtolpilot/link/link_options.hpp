// Options of the flight-controller link: MAVLink identities, link timing, the state histories
// and what we send.
#pragma once

#include <string>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/link/clock_sync.hpp"

namespace vtol {

// MAVLink 2 message signing (mavlink_signing.hpp has the rules; README, Signing, the set-up).
struct SigningOptions {
  std::string mode = "off";  // off | sign | require
  std::string key_file;      // 32-byte secret + 8-byte timestamp, mode 0600 (PX4's layout)
  int link_id = 0;           // ours, in every signature we send
};
void describe(config::Schema& s, SigningOptions& o);
// The rules describe() applies: a mode's key file present and private.
Status check_signing_options(const SigningOptions& o);

struct MavlinkOptions {
  int system_id = 1;        // ours: the vehicle's system id (companion shares it)
  int component_id = 191;   // MAV_COMP_ID_ONBOARD_COMPUTER
  int fc_system_id = 1;     // accept messages only from this flight controller
  int fc_component_id = 1;  // MAV_COMP_ID_AUTOPILOT1
  double heartbeat_rate_hz = 1.0;
  // The link is alive while frames from the FC come (none for link_timeout: lost) and its
  // HEARTBEAT does (none for heartbeat_timeout: lost; MAVLink: 4–5 missed ones on RF links).
  TimeUs link_timeout_us = 3 * kUsPerSecond;
  TimeUs heartbeat_timeout_us = 5 * kUsPerSecond;
  // The flight controller's state is kept this long, to be read at each frame's exposure time.
  TimeUs history_span_us = 2 * kUsPerSecond;
  // A query this far past the newest sample extrapolates it. PX4 SITL streams local position
  // at 10 Hz on the default link, so the newest sample is up to ~100 ms old at a frame.
  TimeUs history_max_hold_us = 250'000;
  // A message without an FC timestamp (or before the FC's clock is known) is this old on arrival.
  TimeUs assumed_latency_us = 0;
  // A LOCAL_POSITION_NED farther than this (plus ½·g·dt² for a gap) from where the previous one
  // and the two velocities put it is a reset of the FC's local frame (GPS glitch, EKF reset).
  double local_jump_m = 1.0;  // 0: never
  ClockSyncOptions clock_sync;
  // What we send (each selectable): LANDING_TARGET in the form PX4 takes (local NED x, y, z),
  // the one ArduPilot takes (body FRD x, y, z + angle_x/angle_y + distance), the one of the
  // stack the FC's HEARTBEAT.autopilot names (auto: PX4 and any other → px4, ArduPilot →
  // ardupilot), or none;
  // DISTANCE_SENSOR with the fused height; SET_POSITION_TARGET_LOCAL_NED setpoints and
  // COMMAND_LONG arm/disarm/mode requests when the flight logic asks for them.
  std::string landing_target = "auto";  // auto | none | px4 | ardupilot
  bool distance_sensor = true;
  bool setpoints = true;
  // What a setpoint carries besides position and yaw: none, velocity (the setpoint's velocity as
  // the FC position loop's feed-forward), acceleration (velocity and the horizontal
  // acceleration; PX4 and ArduPilot take both as feed-forward).
  std::string setpoint_feedforward = "none";  // none | velocity | acceleration
  bool commands = true;
  SigningOptions signing;
};
void describe(config::Schema& s, MavlinkOptions& o);

}  // namespace vtol
