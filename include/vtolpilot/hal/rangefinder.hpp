// Rangefinder interface for the downward laser altimeter (issue 13). The sensor is mounted
// pointing down along body +z (FRD): distance_m is the slant range along that axis, not the
// height; the caller tilts it with the attitude.
#pragma once

#include <cstdint>
#include <optional>

#include "vtolpilot/hal/device.hpp"

namespace vtol {

struct RangeSample {
  TimeUs t_us = 0;          // when the measurement was taken (see each backend)
  double distance_m = 0.0;  // along the sensor axis; meaningful only when valid
  bool valid = false;       // within the configured min..max range and the part saw a return
  std::uint8_t signal_strength = 0;  // the backend's own 0..255 scale; 0: unknown
};

class Rangefinder : public Device {
 public:
  using Device::Device;
  // Never blocks: advances the device to now_us (starts a measurement when one is due, collects
  // one that has finished) and returns the measurement completed since the previous poll, or
  // nullopt when there is none yet. An error is a bus failure or a measurement that timed out;
  // each one is also in the health record, and the next poll carries on.
  virtual Expected<std::optional<RangeSample>> poll(TimeUs now_us) = 0;
};

}  // namespace vtol
