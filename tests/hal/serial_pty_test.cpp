// The "pty" backend: an external program (here the test, with plain open(2)) connects through
// the symlink the backend makes.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <sched.h>
#include <chrono>
#include <string>
#include <vector>

#include "support/hal_test_support.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {
namespace {

using test::Bytes;
using test::read_fd;
using test::read_link;

std::string link_target(const std::string& path) {
  char buf[4096];
  const ssize_t n = ::readlink(path.c_str(), buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
}

SerialOptions pty_options(const std::string& device) {
  SerialOptions options;
  options.type = "pty";
  options.device = device;
  return options;
}

TEST(PtyLink, SimulatorConnectsThroughTheSymlinkAndBytesFlowBothWays) {
  // GIVEN the pty backend opened with its link in a temporary directory
  test::TempDir dir;
  const std::string device = dir.file("fc");
  Expected<std::unique_ptr<SerialLink>> made = make_serial_link(pty_options(device));
  ASSERT_TRUE(made) << made.error().message;
  auto* link = dynamic_cast<PtySerialLink*>(made->get());
  ASSERT_NE(link, nullptr);
  Status opened = link->open(0);
  ASSERT_TRUE(opened) << opened.error().message;
  // THEN the device path is a symlink to the slave end
  EXPECT_EQ(link_target(device), link->slave_path());
  EXPECT_EQ(link->slave_path().rfind("/dev/pts/", 0), 0u);
  EXPECT_EQ(link->link_path(), device);

  // WHEN a "simulator" opens the link path with plain open(2)
  const int sim = ::open(device.c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(sim, 0);
  Bytes bytes;
  for (int v = 0; v < 256; ++v) bytes.push_back(static_cast<std::uint8_t>(v));
  bytes.insert(bytes.end(), {'\r', '\n', 0x03, 0x11, 0x13, 0x7F});
  // AND sends every byte value
  ASSERT_EQ(::write(sim, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  // THEN the backend reads them unchanged (raw mode) and the link is healthy
  EXPECT_EQ(read_link(*link, bytes.size(), 1000), bytes);
  EXPECT_EQ(link->health().status(1000), DeviceStatus::kOk);
  // WHEN the backend writes THEN the simulator reads the same bytes
  ASSERT_TRUE(link->write(1000, bytes.data(), bytes.size()));
  EXPECT_EQ(read_fd(sim, bytes.size()), bytes);
  ::close(sim);

  // WHEN the simulator has gone, reads still just return nothing
  Bytes none;
  Expected<std::size_t> r = link->read(2000, none);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(*r, 0u);

  // WHEN the backend is destroyed THEN its symlink goes with it
  made->reset();
  struct stat st {};
  EXPECT_NE(::lstat(device.c_str(), &st), 0);
}

TEST(PtyLink, BytesAreStampedWhenTheyArriveNotWhenTheLoopReads) {
  // GIVEN the pty backend open and a "flight controller" on its slave end
  test::TempDir dir;
  const std::string device = dir.file("fc");
  PtySerialLink link(pty_options(device));
  ASSERT_TRUE(link.open(0));
  const int fc = ::open(device.c_str(), O_RDWR | O_NOCTTY);
  ASSERT_GE(fc, 0);
  // WHEN it sends a frame's worth of bytes, and the reader thread has picked them up
  const MonotonicClock clock;
  const TimeUs t_sent = clock.now_us();
  const Bytes bytes(40, 0xFD);
  ASSERT_EQ(::write(fc, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (link.stamped_chunks_waiting() == 0 && std::chrono::steady_clock::now() < deadline)
    sched_yield();
  const TimeUs t_picked = clock.now_us();
  // AND the loop reads them at a tick 300 ms later (it was blocked on the camera)
  std::vector<TimedBytes> chunks;
  const TimeUs tick = t_picked + 300'000;
  Expected<std::size_t> n = link.read_timed(tick, chunks);
  ASSERT_TRUE(n) << n.error().message;
  // THEN they carry the time they came in, not the tick's
  Bytes got;
  for (const TimedBytes& c : chunks) {
    EXPECT_GE(c.t_us, t_sent);
    EXPECT_LE(c.t_us, t_picked);
    got.insert(got.end(), c.bytes.begin(), c.bytes.end());
  }
  EXPECT_EQ(got, bytes);
  EXPECT_EQ(link.health().status(tick), DeviceStatus::kOk);
  ::close(fc);
}

TEST(PtyLink, ReplacesAStaleSymlink) {
  // GIVEN a symlink left by a previous run
  test::TempDir dir;
  const std::string device = dir.file("fc");
  ASSERT_EQ(::symlink("/dev/pts/9999", device.c_str()), 0);
  // WHEN the backend opens
  PtySerialLink link(pty_options(device));
  ASSERT_TRUE(link.open(0));
  // THEN the link points at the new slave
  EXPECT_EQ(link_target(device), link.slave_path());
}

TEST(PtyLink, RefusesToReplaceARealFile) {
  // GIVEN a regular file at the device path
  test::TempDir dir;
  const std::string device = dir.file("fc");
  test::write_file(device, "precious");
  // WHEN the backend opens
  PtySerialLink link(pty_options(device));
  Status opened = link.open(0);
  // THEN it fails, names the path, and leaves the file alone
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(opened.error().message.find(device), std::string::npos);
  EXPECT_EQ(test::read_file(device), "precious");
  EXPECT_EQ(link.health().status(0), DeviceStatus::kFailed);
}

TEST(PtyLink, MissingDirectoryFailsWithTheReason) {
  PtySerialLink link(pty_options("/nonexistent-dir-for-vtolpilot/fc"));
  Status opened = link.open(0);
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("/nonexistent-dir-for-vtolpilot/fc"), std::string::npos);
  EXPECT_NE(opened.error().message.find("No such file"), std::string::npos);
}

TEST(PtyLink, WritesNeverBlockWithoutAReader) {
  // GIVEN the backend with nobody reading the slave end
  test::TempDir dir;
  PtySerialLink link(pty_options(dir.file("fc")));
  ASSERT_TRUE(link.open(0));
  // WHEN far more is written than a pty buffers
  const Bytes chunk(4000, 0x5A);
  for (int i = 0; i < 200; ++i) {
    // THEN every write succeeds (stale bytes are dropped, as on an unread UART)
    Status s = link.write(i, chunk.data(), chunk.size());
    ASSERT_TRUE(s) << i << ": " << s.error().message;
  }
  // AND a reader that connects afterwards receives the latest bytes
  const int sim = ::open(link.slave_path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(sim, 0);
  const Bytes marker = {0xFD, 0x01, 0x02};
  ASSERT_TRUE(link.write(300, marker.data(), marker.size()));
  Bytes tail;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    std::uint8_t buf[8192];
    const ssize_t k = ::read(sim, buf, sizeof buf);
    if (k > 0) tail.insert(tail.end(), buf, buf + k);
    if (tail.size() >= 3 && Bytes(tail.end() - 3, tail.end()) == marker) break;
    if (k <= 0) sched_yield();
  }
  ASSERT_GE(tail.size(), 3u);
  EXPECT_EQ(Bytes(tail.end() - 3, tail.end()), marker);
  ::close(sim);
}

TEST(PtyLink, EmptyDeviceMakesNoLink) {
  PtySerialLink link(pty_options(""));
  ASSERT_TRUE(link.open(0));
  EXPECT_FALSE(link.slave_path().empty());
  EXPECT_TRUE(link.link_path().empty());
}

}  // namespace
}  // namespace vtol
