// The loop thread's real-time hygiene (<loop realtime_priority cpu lock_memory>): SCHED_FIFO at
// the priority, pinned to one CPU, memory locked — each applied to the calling thread (the
// process, for the lock) and each, when the kernel refuses it (no CAP_SYS_NICE / CAP_IPC_LOCK,
// RLIMIT_RTPRIO / RLIMIT_MEMLOCK too small, a CPU that is not there), reported and skipped: a
// loop on the default scheduler still flies, a loop that refused to start does not.
#pragma once

#include <string>
#include <vector>

#include "vtolpilot/loop/options.hpp"

namespace vtol {

struct RealtimeResult {
  bool fifo = false, pinned = false, locked = false;  // what took
  std::vector<std::string> messages;                  // one line per setting asked for
};

// Nothing asked (the defaults): nothing done, no message.
RealtimeResult apply_realtime(const LoopOptions& options);

}  // namespace vtol
