#include "vtolpilot/loop/options.hpp"

namespace vtol {

void describe(config::Schema& s, LoopOptions& o) {
  s.choice("clock", o.clock, {"monotonic", "replay"},
           "monotonic: real time; replay: time follows the frames, as fast as the CPU allows");
  s.duration("adc_margin", o.adc_poll_margin_us, 0, 100'000,
             "Read the ADC when it falls due within this margin");
  s.duration("flush_interval", o.flush_interval_us, 10'000, 10 * kUsPerSecond,
             "Logs are flushed at least this often");
}

}  // namespace vtol
