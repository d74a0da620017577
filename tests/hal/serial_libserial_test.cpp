// The real "serial" backend (LibSerial) against a pseudo-terminal pair made by the test: the
// backend opens the slave by name like a UART, the test plays the flight controller on the
// master end.
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/hal_test_support.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {
namespace {

using test::Bytes;
using test::read_fd;
using test::read_link;

// A pty pair owned by the test.
struct PtyPair {
  int master = -1;
  int slave = -1;
  std::string slave_name;
  PtyPair() {
    char name[256] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) == 0) slave_name = name;
  }
  ~PtyPair() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
};

// Every byte value, twice, in an order that puts line-discipline specials (CR, LF, ^C, ^S, ^Q,
// DEL, ESC) next to each other: a cooked or XON/XOFF port would mangle them.
Bytes all_byte_values() {
  Bytes bytes;
  for (int round = 0; round < 2; ++round) {
    for (int v = 0; v < 256; ++v) bytes.push_back(static_cast<std::uint8_t>(v));
  }
  const Bytes specials = {'\r', '\n', 0x03, 0x13, 0x11, 0x7F, 0x1B, 0x04, 0x1A, 0x00, 0xFF};
  bytes.insert(bytes.end(), specials.begin(), specials.end());
  return bytes;
}

void write_fd(int fd, const Bytes& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t k = ::write(fd, bytes.data() + done, bytes.size() - done);
    ASSERT_GT(k, 0);
    done += static_cast<std::size_t>(k);
  }
}

class LibSerialAtBaud : public ::testing::TestWithParam<int> {};

TEST_P(LibSerialAtBaud, PassesEveryByteBothWaysAndSetsTheLine) {
  // GIVEN a pty pair and the serial backend opened on its slave end at the baud under test
  PtyPair pty;
  ASSERT_FALSE(pty.slave_name.empty());
  SerialOptions options;
  options.type = "serial";
  options.device = pty.slave_name;
  options.baud = GetParam();
  Expected<std::unique_ptr<SerialLink>> made = make_serial_link(options);
  ASSERT_TRUE(made) << made.error().message;
  SerialLink& link = **made;
  Status opened = link.open(1000);
  ASSERT_TRUE(opened) << opened.error().message;

  // THEN the line is raw 8N1 at that rate without flow control
  termios tio{};
  ASSERT_EQ(::tcgetattr(pty.slave, &tio), 0);
  const speed_t expected_speed = GetParam() == 57600 ? B57600 : B115200;
  EXPECT_EQ(::cfgetospeed(&tio), expected_speed);
  EXPECT_EQ(::cfgetispeed(&tio), expected_speed);
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG), 0u);
  EXPECT_EQ(tio.c_iflag & (IXON | IXOFF | ICRNL | INLCR | ISTRIP), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);

  // WHEN nothing was sent, a read returns at once with nothing
  Bytes none;
  Expected<std::size_t> empty = link.read(2000, none);
  ASSERT_TRUE(empty);
  EXPECT_EQ(*empty, 0u);
  EXPECT_EQ(link.health().status(2000), DeviceStatus::kNoData);

  // WHEN the "flight controller" sends every byte value
  const Bytes bytes = all_byte_values();
  write_fd(pty.master, bytes);
  // THEN the backend reads them unchanged, and the link counts as healthy
  EXPECT_EQ(read_link(link, bytes.size(), 3000), bytes);
  EXPECT_EQ(link.health().status(3000), DeviceStatus::kOk);

  // WHEN the backend writes every byte value
  ASSERT_TRUE(link.write(4000, bytes.data(), bytes.size()));
  // THEN the flight controller receives them unchanged
  EXPECT_EQ(read_fd(pty.master, bytes.size()), bytes);
}

INSTANTIATE_TEST_SUITE_P(Bauds, LibSerialAtBaud, ::testing::Values(57600, 115200));

TEST(LibSerial, NonStandardBaudIsRejected) {
  // GIVEN a baud that is not one of the standard rates
  for (int baud : {0, 12345, 100000, 1000000}) {
    SerialOptions options;
    options.type = "serial";
    options.device = "/dev/null";
    options.baud = baud;
    // WHEN the link is made THEN it is refused as an invalid argument
    Expected<std::unique_ptr<SerialLink>> made = make_serial_link(options);
    ASSERT_FALSE(made) << baud;
    EXPECT_EQ(made.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(made.error().message.find(std::to_string(baud)), std::string::npos);
  }
  for (int baud : standard_bauds()) EXPECT_TRUE(is_standard_baud(baud)) << baud;
  EXPECT_EQ(standard_bauds().front(), 9600);
  EXPECT_EQ(standard_bauds().back(), 921600);
}

TEST(LibSerial, MissingDeviceFailsOpenWithItsNameAndTheReason) {
  // GIVEN a device path that does not exist
  SerialOptions options;
  options.type = "serial";
  options.device = "/dev/vtolpilot-no-such-tty";
  Expected<std::unique_ptr<SerialLink>> made = make_serial_link(options);
  ASSERT_TRUE(made);
  // WHEN opened
  Status opened = (*made)->open(0);
  // THEN it fails naming the device and the errno text, and the health record says failed
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kNotFound);
  EXPECT_NE(opened.error().message.find("/dev/vtolpilot-no-such-tty"), std::string::npos);
  EXPECT_NE(opened.error().message.find("No such file"), std::string::npos);
  EXPECT_EQ((*made)->health().status(0), DeviceStatus::kFailed);
}

TEST(LibSerial, NotATtyFailsOpen) {
  // GIVEN a device that exists but is no terminal
  SerialOptions options;
  options.type = "serial";
  options.device = "/dev/null";
  Expected<std::unique_ptr<SerialLink>> made = make_serial_link(options);
  ASSERT_TRUE(made);
  // THEN opening fails with the device named
  Status opened = (*made)->open(0);
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("/dev/null"), std::string::npos);
}

TEST(LibSerial, ReadBeforeOpenIsAFailure) {
  LibSerialLink link(SerialOptions{});
  Bytes out;
  EXPECT_FALSE(link.read(0, out));
  const std::uint8_t b = 1;
  EXPECT_FALSE(link.write(0, &b, 1));
  EXPECT_EQ(link.health().failure_count(), 2u);
}

}  // namespace
}  // namespace vtol
