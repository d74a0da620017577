#include "vtolpilot/hal/devices.hpp"

namespace vtol {

namespace {

// The registered backend of this type, or the built-in factory.
template <class Device, class Builtin>
Expected<std::unique_ptr<Device>> make_one(
    const std::map<std::string, std::function<std::unique_ptr<Device>()>>& registered,
    const std::string& type, Builtin builtin) {
  const auto it = registered.find(type);
  if (it != registered.end()) return it->second();
  return builtin();
}

}  // namespace

Expected<OwnedDevices> make_devices(const DeviceOptions& options, const Clock& clock,
                                    const BackendRegistry& registered) {
  OwnedDevices d;
  auto camera = make_one(registered.cameras, options.camera.type,
                         [&] { return make_camera(options.camera, clock); });
  if (!camera) return camera.error();
  d.camera = std::move(camera).value();
  auto adc =
      make_one(registered.adcs, options.adc.type, [&] { return make_adc(options.adc, clock); });
  if (!adc) return adc.error();
  d.adc = std::move(adc).value();
  auto rangefinder = make_one(registered.rangefinders, options.rangefinder.type,
                              [&] { return make_rangefinder(options.rangefinder, clock); });
  if (!rangefinder) return rangefinder.error();
  d.rangefinder = std::move(rangefinder).value();
  auto serial = make_one(registered.serial_links, options.serial.type,
                         [&] { return make_serial_link(options.serial); });
  if (!serial) return serial.error();
  d.serial = std::move(serial).value();
  auto light = make_status_light(options.status_light);
  if (!light) return light.error();
  d.light = std::move(light).value();
  return d;
}

}  // namespace vtol
