// AD7997 (8-channel, 10-bit, I2C) in command mode, checked against the AD7997/AD7998 datasheet
// (Rev. 0, "Conversion Result Register", Tables 13/14) and the Linux ad799x driver:
// - Writing the address pointer byte 0x80 | (ch << 4) (ch = 0..7 for VIN1..VIN8) starts a
//   conversion of that channel; the 2-byte read that follows (repeated start) returns it.
// - Conversion result, MSB first: D15 Alert_Flag, D14..D12 channel id, D11..D2 the 10-bit
//   result (D1, D0 read as 0 on the AD7997; they are the 2 LSBs on the 12-bit AD7998).
// The Alert_Flag is set when this or any other channel violated its limit registers; nothing
// here programs limits (their power-up values never trip), so a set flag means a corrupt read.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/i2c.hpp"

namespace vtol {

struct AdcOptions;

namespace ad7997 {

inline constexpr std::uint8_t kCommandModeBit = 0x80;  // C4 set: convert the channel in C3..C1
inline constexpr int kChannelShift = 4;
inline constexpr int kChannelCount = 8;
inline constexpr int kMinAddress = 0x20;  // AS pin and -0/-1 part select 0x20..0x24
inline constexpr int kMaxAddress = 0x24;

struct Ad7997Result {
  std::uint16_t counts = 0;  // 0..1023
  std::uint8_t channel = 0;  // 0..7, from the channel id bits
  bool alert = false;        // Alert_Flag
};

// The address pointer byte that converts channel ch (0..7; other bits of ch are ignored).
constexpr std::uint8_t command_byte(int ch) {
  return static_cast<std::uint8_t>(kCommandModeBit | ((ch & 0x7) << kChannelShift));
}

// Decodes the two result bytes (hi first, as on the bus). nullopt when the channel id is not
// expected_channel (or expected_channel is outside 0..7).
std::optional<Ad7997Result> decode_conversion(std::uint8_t hi, std::uint8_t lo,
                                              int expected_channel);

// The bytes the part would send for a result (simulators and tests).
std::array<std::uint8_t, 2> encode_conversion(std::uint16_t counts, int channel, bool alert);

}  // namespace ad7997

// The bus (I2cTransport, I2cOpener, open_linux_i2c) is shared with the other I2C devices:
// hal/i2c.hpp.

// The "ad7997" ADC backend. open() opens the transport and converts the lowest enabled channel
// once to check the part answers; read() converts every enabled channel in turn. A channel whose
// result carries another channel id or the alert flag is left invalid; the health record gets a
// success only when every enabled channel is valid. The sample is stamped with read's now_us.
class Ad7997Adc final : public Adc {
 public:
  Ad7997Adc(std::string name, const AdcOptions& options, I2cOpener open_transport);
  Expected<AdcSample> read(TimeUs now_us) override;

 protected:
  Status do_open() override;

 private:
  struct Conversion {
    std::optional<ad7997::Ad7997Result> result;  // nullopt: channel id mismatch
    Status status;                               // transport error
  };
  Conversion convert(int channel);

  std::string bus_;
  int address_;
  int channel_mask_;
  I2cOpener open_transport_;
  std::unique_ptr<I2cTransport> transport_;
};

}  // namespace vtol
