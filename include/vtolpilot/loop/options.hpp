// Options of the loop, the flight-controller link protocol and recording.
#pragma once

#include <string>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/loop/timesync.hpp"

namespace vtol {

struct LoopOptions {
  // monotonic: real time (hardware); replay: time follows the frames' capture stamps and the
  // loop runs as fast as the CPU allows.
  std::string clock = "monotonic";
  TimeUs adc_poll_margin_us = 2'000;            // read the ADC when it is due within this margin
  TimeUs flush_interval_us = 1 * kUsPerSecond;  // logs lose at most this much when killed
};
void describe(config::Schema& s, LoopOptions& o);

struct MavlinkOptions {
  int system_id = 1;        // ours: the vehicle's system id (companion shares it)
  int component_id = 191;   // MAV_COMP_ID_ONBOARD_COMPUTER
  int fc_system_id = 1;     // accept messages only from this flight controller
  int fc_component_id = 1;  // MAV_COMP_ID_AUTOPILOT1
  double heartbeat_rate_hz = 1.0;
  TimeUs link_timeout_us = 3 * kUsPerSecond;  // no FC heartbeat for this long → link lost
  // The flight controller's state is kept this long, to be read at each frame's exposure time.
  TimeUs history_span_us = 2 * kUsPerSecond;
  TimeUs history_max_hold_us = 60'000;  // a query this far past the newest sample holds it
  // Without a clock offset (TIMESYNC), a message is taken as this old on arrival.
  TimeUs assumed_latency_us = 0;
  TimesyncOptions timesync;
  // What we send (each selectable): LANDING_TARGET in the form PX4 takes (local NED x, y, z),
  // the one ArduPilot takes (body FRD x, y, z + angle_x/angle_y + distance), or none;
  // DISTANCE_SENSOR with the fused height; SET_POSITION_TARGET_LOCAL_NED setpoints and
  // COMMAND_LONG arm/disarm/mode requests when the flight logic asks for them.
  std::string landing_target = "px4";  // none | px4 | ardupilot
  bool distance_sensor = true;
  bool setpoints = true;
  bool commands = true;
};
void describe(config::Schema& s, MavlinkOptions& o);

struct RecordOptions {
  std::string frames = "jpg";  // jpg (small, lossy) | png (lossless, slower)
  int jpeg_quality = 95;
};
void describe(config::Schema& s, RecordOptions& o);

}  // namespace vtol
