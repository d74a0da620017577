// Bytes as they were read from a link, stamped with when they arrived (our monotonic clock):
// the serial backends hand them over like this so that a message's arrival is the time its
// bytes came in, not the time the loop got round to reading them.
#pragma once

#include <cstdint>
#include <vector>

#include "vtolpilot/core/time.hpp"

namespace vtol {

struct TimedBytes {
  TimeUs t_us = 0;
  std::vector<std::uint8_t> bytes;
};

}  // namespace vtol
