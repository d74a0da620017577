#include "vtolpilot/core/time.hpp"

#include <ctime>

namespace vtol {

namespace {
TimeUs read_clock(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<TimeUs>(ts.tv_sec) * kUsPerSecond + ts.tv_nsec / 1000;
}
}  // namespace

TimeUs MonotonicClock::now_us() const {
  return read_clock(CLOCK_MONOTONIC);
}

TimeUs wall_clock_epoch_us() {
  return read_clock(CLOCK_REALTIME);
}

}  // namespace vtol
