// The parts of the I2C abstraction that do not depend on the bus (hal/i2c.hpp).
#include "vtolpilot/hal/i2c.hpp"

#include <cstdio>

namespace vtol {

Status I2cTransport::write_read(const std::uint8_t* tx, std::size_t tx_size, std::uint8_t* rx,
                                std::size_t rx_size) {
  Status status = write(tx, tx_size);
  if (!status) return status;
  return read(rx, rx_size);
}

Status write_register(I2cTransport& bus, std::uint8_t reg, std::uint8_t value) {
  const std::uint8_t bytes[2] = {reg, value};
  return bus.write(bytes, sizeof bytes);
}

Status read_registers(I2cTransport& bus, std::uint8_t reg, std::uint8_t* data, std::size_t size) {
  Status status = bus.write(&reg, 1);
  if (!status) return status;
  return bus.read(data, size);
}

std::string hex_byte(int value) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%02x", static_cast<unsigned>(value) & 0xFFU);
  return text;
}

}  // namespace vtol
