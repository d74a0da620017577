// Byte link to the flight controller. Reads never block. read_timed hands the bytes over with
// their arrival times (the loop's clock): a replay at the recorded times, the simulator at its
// simulated ones; a backend that cannot tell stamps them with the read's time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vtolpilot/core/timed_bytes.hpp"
#include "vtolpilot/hal/device.hpp"

namespace vtol {

class SerialLink : public Device {
 public:
  using Device::Device;
  // Appends whatever bytes are available at now_us to out (possibly none) and returns how many.
  virtual Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) = 0;
  // The same, in chunks each stamped with when its bytes arrived (≤ now_us, in order).
  virtual Expected<std::size_t> read_timed(TimeUs now_us, std::vector<TimedBytes>& out) {
    TimedBytes chunk{now_us, {}};
    Expected<std::size_t> n = read(now_us, chunk.bytes);
    if (n && !chunk.bytes.empty()) out.push_back(std::move(chunk));
    return n;
  }
  virtual Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) = 0;

 protected:
  // read() for a backend whose reads are stamped chunks: read_timed(), the chunks joined.
  Expected<std::size_t> read_joined(TimeUs now_us, std::vector<std::uint8_t>& out) {
    std::vector<TimedBytes> chunks;
    Expected<std::size_t> n = read_timed(now_us, chunks);
    for (const TimedBytes& c : chunks) out.insert(out.end(), c.bytes.begin(), c.bytes.end());
    return n;
  }
  // Tells the health record what a read gave (an error: a failure; bytes: a success) and
  // passes it on.
  Expected<std::size_t> reported(TimeUs now_us, Expected<std::size_t> n) {
    if (!n) {
      mutable_health().on_failure(now_us, n.error());
    } else if (*n > 0) {
      mutable_health().on_success(now_us);
    }
    return n;
  }
};

}  // namespace vtol
