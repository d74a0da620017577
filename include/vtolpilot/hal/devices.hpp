// Building the configured devices. Each device's backend is chosen by its XML `type`: first among
// the backends registered from above the HAL (the simulator registers its type="sim" devices over
// its world), then among the built-in ones (real, file/replay, pty), which refuse type="sim".
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {

struct BackendRegistry {
  std::map<std::string, std::function<std::unique_ptr<Camera>()>> cameras;
  std::map<std::string, std::function<std::unique_ptr<Adc>()>> adcs;
  std::map<std::string, std::function<std::unique_ptr<Rangefinder>()>> rangefinders;
  std::map<std::string, std::function<std::unique_ptr<SerialLink>()>> serial_links;
};

// Devices built from a configuration, owned together.
struct OwnedDevices {
  std::unique_ptr<Camera> camera;
  std::unique_ptr<Adc> adc;
  std::unique_ptr<Rangefinder> rangefinder;  // nullptr: none configured (type "none")
  std::unique_ptr<SerialLink> serial;
  std::unique_ptr<StatusLight> light;
};

struct DeviceOptions {
  const CameraOptions& camera;
  const AdcOptions& adc;
  const SerialOptions& serial;
  const StatusLightOptions& status_light;
  const RangefinderOptions& rangefinder;
};

Expected<OwnedDevices> make_devices(const DeviceOptions& options, const Clock& clock,
                                    const BackendRegistry& registered = {});

}  // namespace vtol
