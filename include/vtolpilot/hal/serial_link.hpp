// Byte link to the flight controller. Reads never block.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vtolpilot/hal/device.hpp"

namespace vtol {

class SerialLink : public Device {
 public:
  using Device::Device;
  // Appends whatever bytes are available at now_us to out (possibly none) and returns how many.
  virtual Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) = 0;
  virtual Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) = 0;
};

}  // namespace vtol
