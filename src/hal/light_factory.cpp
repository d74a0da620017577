#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/light_backends.hpp"

namespace vtol {

HealthOptions status_light_health_options() {
  HealthOptions health;
  health.timeout_us = 100LL * 365 * 24 * 3600 * kUsPerSecond;  // a century: never
  health.max_consecutive_failures = 3;
  return health;
}

void describe(config::Schema& s, StatusLightOptions& o) {
  s.choice("type", o.type, {"sysfs", "memory", "none"},
           "Status light backend: a sysfs LED or GPIO file, an in-memory fake, or no light");
  s.path("path", o.path,
         "sysfs: /sys/class/leds/<led>/brightness or /sys/class/gpio/gpio<N>/value (direction "
         "already out)");
  s.flag("active_low", o.active_low, "sysfs: the light is lit when the file holds 0");
  s.integer("max_brightness", o.max_brightness, 1, 65535,
            "sysfs: the value written for on (1 for a GPIO; up to the LED's max_brightness)");
}

Expected<std::unique_ptr<StatusLight>> make_status_light(const StatusLightOptions& options) {
  if (options.type == "sysfs") {
    if (options.path.empty()) {
      return make_error(ErrorCode::kInvalidArgument, "status-light: sysfs needs a path");
    }
    if (options.max_brightness < 1) {
      return make_error(ErrorCode::kInvalidArgument, "status-light: max_brightness must be >= 1");
    }
    return std::unique_ptr<StatusLight>(std::make_unique<SysfsStatusLight>(
        "status-light", options.path, options.active_low, options.max_brightness));
  }
  if (options.type == "memory") {
    return std::unique_ptr<StatusLight>(std::make_unique<MemoryStatusLight>());
  }
  if (options.type == "none") {
    return std::unique_ptr<StatusLight>(std::make_unique<NoneStatusLight>());
  }
  return make_error(ErrorCode::kInvalidArgument,
                    "status-light: unknown type '" + options.type + "' (sysfs, memory, none)");
}

}  // namespace vtol
