// ADC interface for the sonars: one sample holds every configured channel at one instant.
#pragma once

#include <array>
#include <cstdint>

#include "vtolpilot/hal/device.hpp"

namespace vtol {

constexpr int kAdcMaxChannels = 8;

struct AdcSample {
  TimeUs t_us = 0;
  std::array<std::uint16_t, kAdcMaxChannels> counts{};  // 10-bit conversion results
  std::uint8_t valid_mask = 0;                          // bit c set: counts[c] was read
  bool valid(int channel) const { return (valid_mask >> channel) & 1U; }
};

class Adc : public Device {
 public:
  using Device::Device;
  // Reads every enabled channel now (live) or returns the recording's latest row at or before
  // now_us (fakes). kEndOfStream only when a recording has no row at all at or before now_us.
  virtual Expected<AdcSample> read(TimeUs now_us) = 0;
};

}  // namespace vtol
