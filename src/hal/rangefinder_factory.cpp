#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/lidarlite.hpp"
#include "vtolpilot/hal/rangefinder_backends.hpp"

namespace vtol {

void describe(config::Schema& s, RangefinderOptions& o) {
  s.choice("type", o.type, {"none", "lidarlite", "csv", "sim"},
           "Rangefinder backend: none (no rangefinder), a Garmin LIDAR-Lite v3 on an I2C bus, a "
           "recorded CSV (t_us,distance_m,valid,signal_strength), or the simulator's (vtolpilot "
           "sim only)");
  s.path("bus", o.bus, "lidarlite: the I2C bus device");
  s.integer("address", o.address, kI2cMinAddress, kI2cMaxAddress,
            "lidarlite: 7-bit I2C address (98 = 0x62, the LIDAR-Lite v3's default)");
  s.number("rate", o.rate_hz, config::Dimension::kFrequency, 1.0, 500.0,
           "How often a measurement is started, at most (the loop's polls bound it too)");
  s.number("min_range", o.min_range_m, config::Dimension::kLength, 0.0, 40.0,
           "Readings below this are invalid");
  s.number("max_range", o.max_range_m, config::Dimension::kLength, 0.01, 40.0,
           "Readings above this are invalid (the LIDAR-Lite v3 is specified to 40 m)");
  s.choice("orientation", o.orientation, {"down"},
           "How it is mounted: down = pointing along body +z (FRD), the range is along that axis");
  s.path("path", o.path, "csv: the recording to replay");
  s.duration("measurement_timeout", o.measurement_timeout_us, 1000, kUsPerSecond,
             "lidarlite: a measurement still busy after this long fails and the part is reset");
  s.duration("timeout", o.timeout_us, 1000, 60 * kUsPerSecond,
             "No measurement for this long: the rangefinder is unhealthy");
  s.integer("max_consecutive_failures", o.max_consecutive_failures, 1, 1000,
            "This many failed polls in a row: the rangefinder has failed");
  s.require(o.min_range_m < o.max_range_m, "rangefinder min_range must be below max_range");
}

Expected<std::unique_ptr<Rangefinder>> make_rangefinder(const RangefinderOptions& options,
                                                        const Clock& /*clock*/) {
  // Polls are given the loop's now_us; no clock needed here.
  if (options.type == "none") return std::unique_ptr<Rangefinder>();
  if (!(options.rate_hz > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "rangefinder: rate must be above 0");
  }
  if (!(options.min_range_m >= 0.0 && options.min_range_m < options.max_range_m)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "rangefinder: min_range must be at least 0 and below max_range");
  }
  if (options.type == "lidarlite") {
    if (options.bus.empty()) {
      return make_error(ErrorCode::kInvalidArgument, "rangefinder: lidarlite needs a bus");
    }
    const std::string bus = options.bus;
    const int address = options.address;
    return std::unique_ptr<Rangefinder>(std::make_unique<LidarLiteRangefinder>(
        "rangefinder", options, [bus, address] { return open_linux_i2c(bus, address); }));
  }
  if (options.type == "csv") {
    if (options.path.empty()) {
      return make_error(ErrorCode::kInvalidArgument, "rangefinder: csv needs a path");
    }
    return make_csv_rangefinder(options);
  }
  if (options.type == "sim") return make_error(ErrorCode::kInvalidArgument, kSimOnly);
  return make_error(ErrorCode::kInvalidArgument,
                    "rangefinder: unknown type '" + options.type + "' (none, lidarlite, csv)");
}

}  // namespace vtol
