#include "vtolpilot/hal/ad7997.hpp"
#include "vtolpilot/hal/adc_backends.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {

void describe(config::Schema& s, AdcOptions& o) {
  s.choice("type", o.type, {"ad7997", "csv", "sim"},
           "ADC backend: the AD7997 on an I2C bus, a recorded CSV (t_us,ch0..ch7), or the "
           "simulator's sonars (vtolpilot sim only)");
  s.path("bus", o.bus, "ad7997: the I2C bus device");
  s.integer("address", o.address, ad7997::kMinAddress, ad7997::kMaxAddress,
            "ad7997: 7-bit I2C address, 32..36 (0x20..0x24) by part and AS pin");
  s.integer("channel_mask", o.channel_mask, 1, 255,
            "Channels to convert: bit c set converts channel c (VINc+1); 15 = channels 0..3");
  s.number("rate", o.rate_hz, config::Dimension::kFrequency, 0.1, 1000.0,
           "How often the loop reads the ADC");
  s.path("path", o.path, "csv: the recording to replay");
  s.duration("timeout", o.timeout_us, 1000, 60 * kUsPerSecond,
             "No complete sample for this long: the ADC is unhealthy");
  s.integer("max_consecutive_failures", o.max_consecutive_failures, 1, 1000,
            "This many bad reads in a row: the ADC has failed");
}

Expected<std::unique_ptr<Adc>> make_adc(const AdcOptions& options, const Clock& /*clock*/) {
  // Samples are stamped with the now_us the loop passes to read(); no clock needed here.
  if (options.channel_mask <= 0 || options.channel_mask > 0xFF) {
    return make_error(ErrorCode::kInvalidArgument, "adc: channel_mask must be 1..255");
  }
  if (options.type == "ad7997") {
    if (options.bus.empty())
      return make_error(ErrorCode::kInvalidArgument, "adc: ad7997 needs a bus");
    const std::string bus = options.bus;
    const int address = options.address;
    return std::unique_ptr<Adc>(std::make_unique<Ad7997Adc>(
        "adc", options, [bus, address] { return open_linux_i2c(bus, address); }));
  }
  if (options.type == "csv") {
    if (options.path.empty())
      return make_error(ErrorCode::kInvalidArgument, "adc: csv needs a path");
    return make_csv_adc(options);
  }
  if (options.type == "sim") return make_error(ErrorCode::kInvalidArgument, kSimOnly);
  return make_error(ErrorCode::kInvalidArgument,
                    "adc: unknown type '" + options.type + "' (ad7997, csv)");
}

}  // namespace vtol
