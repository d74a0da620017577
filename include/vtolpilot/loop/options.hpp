// Options of the loop: its clock, when it reads the ADC, how often it flushes its logs.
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

}  // namespace vtol
