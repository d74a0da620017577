// The AD7997 register logic and the "ad7997" ADC backend (see hal/ad7997.hpp for the datasheet
// facts it relies on).
#include "vtolpilot/hal/ad7997.hpp"

#include "vtolpilot/hal/backends.hpp"

namespace vtol {

namespace ad7997 {

std::optional<Ad7997Result> decode_conversion(std::uint8_t hi, std::uint8_t lo,
                                              int expected_channel) {
  if (expected_channel < 0 || expected_channel >= kChannelCount) return std::nullopt;
  const auto word = static_cast<std::uint16_t>((hi << 8) | lo);
  Ad7997Result result;
  result.alert = (word & 0x8000U) != 0;
  result.channel = static_cast<std::uint8_t>((word >> 12) & 0x7U);
  result.counts = static_cast<std::uint16_t>((word >> 2) & 0x3FFU);
  if (result.channel != expected_channel) return std::nullopt;
  return result;
}

std::array<std::uint8_t, 2> encode_conversion(std::uint16_t counts, int channel, bool alert) {
  const auto word = static_cast<std::uint16_t>((alert ? 0x8000U : 0U) |
                                               ((static_cast<unsigned>(channel) & 0x7U) << 12) |
                                               ((counts & 0x3FFU) << 2));
  return {static_cast<std::uint8_t>(word >> 8), static_cast<std::uint8_t>(word & 0xFFU)};
}

}  // namespace ad7997

Ad7997Adc::Ad7997Adc(std::string name, const AdcOptions& options, I2cOpener open_transport)
    : Adc(std::move(name), HealthOptions{options.timeout_us, options.max_consecutive_failures}),
      bus_(options.bus),
      address_(options.address),
      channel_mask_(options.channel_mask),
      open_transport_(std::move(open_transport)) {}

Status Ad7997Adc::do_open() {
  if (channel_mask_ <= 0 || channel_mask_ > 0xFF) {
    return make_error(ErrorCode::kInvalidArgument,
                      name() + ": channel_mask must enable 1 to 8 channels (1..255)");
  }
  if (address_ < ad7997::kMinAddress || address_ > ad7997::kMaxAddress) {
    return make_error(ErrorCode::kInvalidArgument, name() + ": address " + hex_byte(address_) +
                                                       " is not an AD7997 address (0x20..0x24)");
  }
  auto transport = open_transport_();
  if (!transport) return transport.error();
  transport_ = std::move(transport.value());
  // Convert once so that a missing or different part fails at open, not in flight.
  int first = 0;
  while (((channel_mask_ >> first) & 1) == 0) ++first;
  const Conversion probe = convert(first);
  const std::string where = name() + ": AD7997 at " + hex_byte(address_) + " on " + bus_;
  if (!probe.status) {
    transport_.reset();
    return make_error(probe.status.error().code, where + ": " + probe.status.error().message);
  }
  if (!probe.result) {
    transport_.reset();
    return make_error(ErrorCode::kProtocol,
                      where + ": the result of channel " + std::to_string(first) +
                          " carries another channel id: not an AD7997 in command mode?");
  }
  return ok_status();
}

Ad7997Adc::Conversion Ad7997Adc::convert(int channel) {
  const std::uint8_t command = ad7997::command_byte(channel);
  std::uint8_t result[2] = {0, 0};
  Conversion conversion;
  conversion.status = transport_->write_read(&command, 1, result, sizeof result);
  if (conversion.status) {
    conversion.result = ad7997::decode_conversion(result[0], result[1], channel);
  }
  return conversion;
}

Expected<AdcSample> Ad7997Adc::read(TimeUs now_us) {
  if (!transport_) return make_error(ErrorCode::kIo, name() + ": not opened");
  AdcSample sample;
  sample.t_us = now_us;
  std::string problems;
  for (int channel = 0; channel < kAdcMaxChannels; ++channel) {
    if (((channel_mask_ >> channel) & 1) == 0) continue;
    const Conversion conversion = convert(channel);
    if (!conversion.status) {
      // The bus or the part is gone: no point in trying the other channels.
      Error error = make_error(conversion.status.error().code,
                               name() + ": channel " + std::to_string(channel) + ": " +
                                   conversion.status.error().message);
      mutable_health().on_failure(now_us, error);
      return error;
    }
    const std::string label = "channel " + std::to_string(channel);
    if (!conversion.result) {
      problems += (problems.empty() ? "" : "; ") + label + ": result for another channel";
    } else if (conversion.result->alert) {
      problems += (problems.empty() ? "" : "; ") + label + ": alert flag set";
    } else {
      sample.counts[static_cast<std::size_t>(channel)] = conversion.result->counts;
      sample.valid_mask = static_cast<std::uint8_t>(sample.valid_mask | (1U << channel));
    }
  }
  if (problems.empty()) {
    mutable_health().on_success(now_us);
  } else {
    mutable_health().on_failure(now_us, make_error(ErrorCode::kProtocol, name() + ": " + problems));
  }
  return sample;
}

}  // namespace vtol
