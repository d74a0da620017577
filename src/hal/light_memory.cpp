// "memory" and "none" status lights.
#include "vtolpilot/hal/light_backends.hpp"

namespace vtol {

MemoryStatusLight::MemoryStatusLight(std::string name)
    : StatusLight(std::move(name), status_light_health_options()) {}

Status MemoryStatusLight::set_on(bool on, TimeUs now_us) {
  transitions_.push_back(LightTransition{now_us, on});
  return ok_status();
}

NoneStatusLight::NoneStatusLight(std::string name)
    : StatusLight(std::move(name), status_light_health_options()) {}

}  // namespace vtol
