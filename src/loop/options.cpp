#include "vtolpilot/loop/options.hpp"

namespace vtol {

void describe(config::Schema& s, LoopOptions& o) {
  s.choice("clock", o.clock, {"monotonic", "replay"},
           "monotonic: real time; replay: time follows the frames, as fast as the CPU allows");
  s.duration("adc_margin", o.adc_poll_margin_us, 0, 100'000,
             "Read the ADC when it falls due within this margin");
  s.duration("flush_interval", o.flush_interval_us, 10'000, 10 * kUsPerSecond,
             "Logs are flushed at least this often");
  s.integer("realtime_priority", o.realtime_priority, 0, 99,
            "SCHED_FIFO priority of the loop thread (1-99; needs CAP_SYS_NICE or the unit's "
            "LimitRTPRIO); 0: the default scheduler. Not permitted: said, and the loop runs on");
  s.integer("cpu", o.cpu, -1, 1023, "Pin the loop thread to this CPU; -1: any");
  s.flag("lock_memory", o.lock_memory,
         "mlockall(current and future): no page fault stalls a tick (needs CAP_IPC_LOCK or the "
         "unit's LimitMEMLOCK). Not permitted: said, and the loop runs on");
}

}  // namespace vtol
