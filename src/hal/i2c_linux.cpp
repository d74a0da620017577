// I2cTransport over Linux i2c-dev (/dev/i2c-N).
#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

extern "C" {
#include <i2c/smbus.h>
}

#include "vtolpilot/hal/i2c.hpp"

namespace vtol {

namespace {

std::string errno_text(int error_number) {
  return std::strerror(error_number);
}

class LinuxI2cTransport final : public I2cTransport {
 public:
  LinuxI2cTransport(int fd, std::string bus, int address, unsigned long functions)
      : fd_(fd), bus_(std::move(bus)), address_(address), functions_(functions) {}
  ~LinuxI2cTransport() override { ::close(fd_); }
  LinuxI2cTransport(const LinuxI2cTransport&) = delete;
  LinuxI2cTransport& operator=(const LinuxI2cTransport&) = delete;

  Status write(const std::uint8_t* data, std::size_t size) override {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) return io_error("write", errno);
    if (static_cast<std::size_t>(n) != size) return short_transfer("write");
    return ok_status();
  }

  Status read(std::uint8_t* data, std::size_t size) override {
    const ssize_t n = ::read(fd_, data, size);
    if (n < 0) return io_error("read", errno);
    if (static_cast<std::size_t>(n) != size) return short_transfer("read");
    return ok_status();
  }

  Status write_read(const std::uint8_t* tx, std::size_t tx_size, std::uint8_t* rx,
                    std::size_t rx_size) override {
    if ((functions_ & I2C_FUNC_I2C) != 0) {
      // One combined transaction: write, repeated start, read.
      i2c_msg messages[2] = {};
      messages[0].addr = static_cast<__u16>(address_);
      messages[0].flags = 0;
      messages[0].len = static_cast<__u16>(tx_size);
      messages[0].buf = const_cast<__u8*>(tx);  // the kernel does not write to it
      messages[1].addr = static_cast<__u16>(address_);
      messages[1].flags = I2C_M_RD;
      messages[1].len = static_cast<__u16>(rx_size);
      messages[1].buf = rx;
      i2c_rdwr_ioctl_data transfer{messages, 2};
      if (::ioctl(fd_, I2C_RDWR, &transfer) < 0) return io_error("transfer", errno);
      return ok_status();
    }
    if (tx_size == 1 && rx_size == 2 && (functions_ & I2C_FUNC_SMBUS_READ_WORD_DATA) != 0) {
      // SMBus read word is the same bus sequence, but assembles the word LSB first.
      const __s32 word = i2c_smbus_read_word_data(fd_, tx[0]);
      if (word < 0) return io_error("SMBus read word", errno);
      rx[0] = static_cast<std::uint8_t>(word & 0xFF);
      rx[1] = static_cast<std::uint8_t>((word >> 8) & 0xFF);
      return ok_status();
    }
    return I2cTransport::write_read(tx, tx_size, rx, rx_size);
  }

 private:
  Error io_error(const char* what, int error_number) const {
    return make_error(ErrorCode::kIo, bus_ + " " + what + " at address " + hex_byte(address_) +
                                          ": " + errno_text(error_number));
  }
  Error short_transfer(const char* what) const {
    return make_error(ErrorCode::kIo, bus_ + ": short " + std::string(what));
  }

  int fd_;
  std::string bus_;
  int address_;
  unsigned long functions_;
};

}  // namespace

Expected<std::unique_ptr<I2cTransport>> open_linux_i2c(const std::string& bus, int address) {
  const int fd = ::open(bus.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    const int error_number = errno;
    return make_error(error_number == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                      "cannot open I2C bus " + bus + ": " + errno_text(error_number));
  }
  unsigned long functions = 0;
  if (::ioctl(fd, I2C_FUNCS, &functions) < 0) {
    const int error_number = errno;
    ::close(fd);
    return make_error(ErrorCode::kIo,
                      bus + " is not an I2C bus (I2C_FUNCS: " + errno_text(error_number) + ")");
  }
  if (::ioctl(fd, I2C_SLAVE, static_cast<unsigned long>(address)) < 0) {
    const int error_number = errno;
    ::close(fd);
    return make_error(ErrorCode::kIo, bus + ": cannot select address " + std::to_string(address) +
                                          ": " + errno_text(error_number));
  }
  return std::unique_ptr<I2cTransport>(
      std::make_unique<LinuxI2cTransport>(fd, bus, address, functions));
}

}  // namespace vtol
