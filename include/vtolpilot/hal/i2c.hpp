// The I2C bus abstraction every I2C device driver talks through (the AD7997 ADC, the LIDAR-Lite
// rangefinder): a byte transport to one slave, opened by an injectable opener so that drivers
// are tested against fakes, and the Linux i2c-dev implementation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "vtolpilot/core/expected.hpp"

namespace vtol {

// Lowest and highest 7-bit addresses that are not reserved by the I2C specification.
inline constexpr int kI2cMinAddress = 0x08;
inline constexpr int kI2cMaxAddress = 0x77;

// Byte transport to one I2C slave (the address is fixed when the transport is opened).
class I2cTransport {
 public:
  virtual ~I2cTransport() = default;
  // One transfer each: start, address, the bytes, stop.
  virtual Status write(const std::uint8_t* data, std::size_t size) = 0;
  virtual Status read(std::uint8_t* data, std::size_t size) = 0;
  // Write then read, with a repeated start where the bus can do it. The default is a write and
  // a separate read.
  virtual Status write_read(const std::uint8_t* tx, std::size_t tx_size, std::uint8_t* rx,
                            std::size_t rx_size);
};

using I2cOpener = std::function<Expected<std::unique_ptr<I2cTransport>>()>;

// /dev/i2c-N through i2c-dev: open, ioctl(I2C_SLAVE); write_read uses I2C_RDWR (one combined
// transaction) when the adapter supports plain I2C, else the SMBus read-word transfer.
Expected<std::unique_ptr<I2cTransport>> open_linux_i2c(const std::string& bus, int address);

// Register access for parts whose registers are written as [register, value] in one transfer
// and read by writing the register byte, a stop, then reading (no repeated start).
Status write_register(I2cTransport& bus, std::uint8_t reg, std::uint8_t value);
Status read_registers(I2cTransport& bus, std::uint8_t reg, std::uint8_t* data, std::size_t size);

// "0x62": addresses in messages.
std::string hex_byte(int value);

}  // namespace vtol
