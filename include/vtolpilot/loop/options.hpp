// Options of the loop, the flight-controller link protocol and recording.
#pragma once

#include <string>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"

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
};
void describe(config::Schema& s, MavlinkOptions& o);

struct RecordOptions {
  std::string frames = "jpg";  // jpg (small, lossy) | png (lossless, slower)
  int jpeg_quality = 95;
};
void describe(config::Schema& s, RecordOptions& o);

}  // namespace vtol
