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
  // The loop thread's real-time hygiene, applied when the loop starts (loop/realtime.hpp).
  int realtime_priority = 0;  // SCHED_FIFO 1..99; 0: the default scheduler
  int cpu = -1;               // pin the loop thread to this CPU; -1: any
  bool lock_memory = false;   // mlockall: no page fault stalls a tick
};
void describe(config::Schema& s, LoopOptions& o);

}  // namespace vtol
