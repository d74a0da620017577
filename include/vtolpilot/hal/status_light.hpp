// Status light. The pattern logic (blinking from time) lives here once; backends only switch.
#pragma once

#include "vtolpilot/hal/device.hpp"

namespace vtol {

enum class LightPattern {
  kOff,
  kBooting,  // slow blink: initialising
  kReady,    // steady on: initialised, standing by
  kEngaged,  // fast blink: the autopilot is commanding the vehicle
  kFault,    // double flash: initialisation or self-check failed; never engages
};

const char* to_string(LightPattern pattern);

// Whether the light is lit at now_us for the pattern (pure, for tests and every backend).
bool light_is_on(LightPattern pattern, TimeUs now_us);

class StatusLight : public Device {
 public:
  using Device::Device;
  // Shows the pattern; call every tick so that blinking advances. Switches only on change.
  Status show(LightPattern pattern, TimeUs now_us);
  LightPattern pattern() const { return pattern_; }

 protected:
  virtual Status set_on(bool on, TimeUs now_us) = 0;

 private:
  LightPattern pattern_ = LightPattern::kOff;
  int lit_ = -1;  // unknown until first switched
};

}  // namespace vtol
