// The wire between the daemon and PX4 SITL (sim/px4_sitl.hpp), against a fake PX4: a UDP socket
// speaking MAVLink with the project's encoder. And the clear error when the package is missing.
// The real PX4 is flown in tests/px4.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/net_test_support.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/sim/px4_sitl.hpp"

namespace vtol {
namespace {

using mavlink::Frame;

std::vector<Frame> frames_in(const std::vector<std::uint8_t>& datagram) {
  mavlink::Parser parser;
  std::vector<Frame> frames;
  parser.push(datagram.data(), datagram.size(), frames);
  return frames;
}

// The next datagram the fake PX4 gets that is not the ground station's HEARTBEAT.
std::vector<std::uint8_t> next_non_heartbeat(const test::UdpPeer& px4, int* from_port) {
  for (int i = 0; i < 10; ++i) {
    std::vector<std::uint8_t> d = px4.receive(from_port);
    const std::vector<Frame> f = frames_in(d);
    if (d.empty() || f.empty() || f[0].message_id != mavlink::kMsgIdHeartbeat) return d;
  }
  return {};
}

TEST(Px4Relay, ForwardsBothWaysReadsTheGroundTruthAndDropsDuringLinkLoss) {
  // GIVEN a fake PX4 (system 2) and the relay in front of it
  test::UdpPeer px4;
  test::UdpPeer daemon;
  Expected<std::unique_ptr<Px4Relay>> relay = Px4Relay::open(px4.port(), 2);
  ASSERT_TRUE(relay) << relay.error().message;
  // THEN the ground station's HEARTBEAT reaches PX4 first, so it learns where to send
  int relay_port = 0;
  const std::vector<Frame> hb = frames_in(px4.receive(&relay_port));
  ASSERT_FALSE(hb.empty());
  EXPECT_EQ(hb[0].message_id, mavlink::kMsgIdHeartbeat);
  EXPECT_EQ(hb[0].system_id, 255);

  // WHEN the daemon speaks THEN PX4 gets its bytes unchanged
  mavlink::Encoder companion(2, 191);
  const std::vector<std::uint8_t> from_daemon = companion.encode(mavlink::Timesync{});
  ASSERT_TRUE(daemon.send_to((*relay)->daemon_port(), from_daemon));
  EXPECT_EQ(next_non_heartbeat(px4, nullptr), from_daemon);

  // WHEN PX4 sends its ground truth THEN the daemon gets it and the relay keeps it
  mavlink::Encoder fc(2, 1);
  mavlink::HilStateQuaternion truth;
  truth.lat_1e7deg = 473977420;
  truth.alt_mm = 489400;
  ASSERT_TRUE(px4.send_to(relay_port, fc.encode(truth)));
  const std::vector<Frame> got = frames_in(daemon.receive());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].message_id, mavlink::kMsgIdHilStateQuaternion);
  ASSERT_TRUE(test::wait_until([&] { return !(*relay)->truth().empty(); }));
  EXPECT_EQ((*relay)->truth().back().state.lat_1e7deg, 473977420);

  // WHEN the link is down THEN nothing passes, either way, and the drops are counted
  (*relay)->set_link_down(true);
  ASSERT_TRUE(px4.send_to(relay_port, fc.encode(truth)));
  ASSERT_TRUE(daemon.send_to((*relay)->daemon_port(), from_daemon));
  ASSERT_TRUE(test::wait_until([&] { return (*relay)->status().datagrams_dropped >= 2; }));
  EXPECT_FALSE(daemon.has_datagram());
  // AND once it is up again, the ground station's command reaches the daemon as PX4 relays it
  (*relay)->set_link_down(false);
  (*relay)->command_daemon(2, 191, mavlink::kMavCmdNavLand, {});
  const std::vector<Frame> cmd = frames_in(daemon.receive());
  ASSERT_EQ(cmd.size(), 1u);
  const std::optional<mavlink::CommandLong> c = mavlink::unpack<mavlink::CommandLong>(cmd[0]);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->command, mavlink::kMavCmdNavLand);
  EXPECT_EQ(c->target_component, 191);
  EXPECT_EQ(cmd[0].system_id, 255);
}

TEST(Px4Process, AMissingPackageIsAClearError) {
  // GIVEN no PX4 SITL package where the options say
  Px4SitlOptions options;
  options.dir = "/nonexistent/px4-sitl";
  // WHEN a run would start it THEN the error names the path and what is expected there
  Expected<std::unique_ptr<Px4Process>> p = Px4Process::start(options, {});
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("/nonexistent/px4-sitl"), std::string::npos);
  EXPECT_NE(p.error().message.find("bin/px4"), std::string::npos);
}

// A stand-in PX4 package: bin/px4 a shell script that exits with `code` on its first
// `failures` starts (counted in a file beside it) and then boots: "Ready for takeoff", then waits
// to be stopped.
std::string fake_px4_package(const test::TempDir& dir, int failures, int code) {
  const std::string pkg = dir.file("px4-sitl");
  std::filesystem::create_directories(pkg + "/bin");
  std::filesystem::create_directories(pkg + "/etc/init.d-posix");
  test::write_file(pkg + "/etc/init.d-posix/rcS", "# not run by the stand-in\n");
  const std::string count = dir.file("starts");
  test::write_file(pkg + "/bin/px4",
                   "#!/bin/sh\n"
                   "n=$(cat '" +
                       count +
                       "' 2>/dev/null || echo 0)\n"
                       "n=$((n + 1)); echo $n > '" +
                       count +
                       "'\n"
                       "if [ $n -le " +
                       std::to_string(failures) + " ]; then exit " + std::to_string(code) +
                       "; fi\n"
                       "echo 'INFO  [commander] Ready for takeoff!'\n"
                       "exec sleep 30\n");
  std::filesystem::permissions(pkg + "/bin/px4", std::filesystem::perms::owner_all);
  return pkg;
}

TEST(Px4Process, APx4ThatExitsDuringItsBootIsStartedOnceMore) {
  // GIVEN a PX4 that exits at its first start and boots at its second
  test::TempDir dir;
  Px4SitlOptions options;
  options.dir = fake_px4_package(dir, 1, 3);
  options.boot_timeout_us = 10 * kUsPerSecond;
  // WHEN started THEN it is running after the second start
  Expected<std::unique_ptr<Px4Process>> p = Px4Process::start(options, {});
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_TRUE((*p)->running());
  EXPECT_EQ(test::read_file(dir.file("starts")), "2\n");
  (*p)->stop();
  EXPECT_FALSE((*p)->running());
}

TEST(Px4Process, APx4ThatKeepsExitingIsAnErrorSayingHowEachStartEnded) {
  // GIVEN a PX4 that always exits with code 3 during its boot
  test::TempDir dir;
  Px4SitlOptions options;
  options.dir = fake_px4_package(dir, 100, 3);
  options.boot_timeout_us = 10 * kUsPerSecond;
  // WHEN started THEN two starts, and the error has both exit codes
  Expected<std::unique_ptr<Px4Process>> p = Px4Process::start(options, {});
  ASSERT_FALSE(p);
  EXPECT_EQ(test::read_file(dir.file("starts")), "2\n");
  EXPECT_NE(p.error().message.find("attempt 1: PX4 exited during boot (exit code 3)"),
            std::string::npos)
      << p.error().message;
  EXPECT_NE(p.error().message.find("attempt 2: PX4 exited during boot (exit code 3)"),
            std::string::npos)
      << p.error().message;
}

}  // namespace
}  // namespace vtol
