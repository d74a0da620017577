#include "vtolpilot/loop/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace vtol {

namespace {
std::string refused(const char* what, int err, const char* needs) {
  return std::string("realtime: ") + what + " not permitted (" + std::strerror(err) + "; " + needs +
         "): running without it";
}
}  // namespace

RealtimeResult apply_realtime(const LoopOptions& o) {
  RealtimeResult r;
  if (o.realtime_priority > 0) {
    sched_param p{};
    p.sched_priority = o.realtime_priority;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    r.fifo = err == 0;
    const std::string what = "SCHED_FIFO " + std::to_string(o.realtime_priority);
    r.messages.push_back(r.fifo ? "realtime: loop thread " + what
                                : refused(what.c_str(), err, "CAP_SYS_NICE or LimitRTPRIO"));
  }
  if (o.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(o.cpu), &set);
    const int err = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    r.pinned = err == 0;
    const std::string what = "pinning to CPU " + std::to_string(o.cpu);
    r.messages.push_back(r.pinned ? "realtime: loop thread on CPU " + std::to_string(o.cpu)
                                  : refused(what.c_str(), err, "a CPU this machine has"));
  }
  if (o.lock_memory) {
    r.locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    r.messages.push_back(r.locked ? "realtime: memory locked"
                                  : refused("mlockall", errno, "CAP_IPC_LOCK or LimitMEMLOCK"));
  }
  return r;
}

}  // namespace vtol
