// `vtolpilot selftest`, and `record` then `mavlink dump`, over a udp link against a fake flight
// controller in the test: a UDP socket that, like PX4 or ArduPilot listening for a companion,
// answers whoever spoke to it with HEARTBEATs made by the project's own encoder.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "support/net_test_support.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/link/mavlink.hpp"

namespace vtol {
namespace {

// The fake FC: for every datagram that holds a v2 HEARTBEAT it answers the sender with its own
// (a quadrotor run by PX4), and once it knows the sender it streams one every 20 ms, until
// stopped or 15 s passed.
class FakeFc {
 public:
  FakeFc() : thread_([this] { run(); }) {}
  ~FakeFc() {
    stop_ = true;
    thread_.join();
  }
  FakeFc(const FakeFc&) = delete;
  FakeFc& operator=(const FakeFc&) = delete;

  int port() const { return socket_.port(); }
  int heartbeats_heard() const { return heard_; }

 private:
  void run() {
    mavlink::Encoder encoder(1, 1);
    mavlink::Heartbeat hb;
    hb.type = 2;        // MAV_TYPE_QUADROTOR
    hb.autopilot = 12;  // MAV_AUTOPILOT_PX4
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    int peer_port = 0;
    while (!stop_ && std::chrono::steady_clock::now() < deadline) {
      pollfd p{socket_.fd(), POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) {
        if (peer_port != 0) (void)socket_.send_to(peer_port, encoder.encode(hb));
        continue;
      }
      int from_port = 0;
      const std::vector<std::uint8_t> d = socket_.receive(&from_port);
      // A v2 frame: magic, length, flags, flags, seq, sys, comp, then the 24-bit message id.
      if (d.size() < 10 || d[0] != mavlink::kMagicV2 || d[7] != 0 || d[8] != 0 || d[9] != 0) {
        continue;
      }
      ++heard_;
      peer_port = from_port;
      (void)socket_.send_to(from_port, encoder.encode(hb));
    }
  }

  test::UdpPeer socket_;
  std::atomic<bool> stop_{false};
  std::atomic<int> heard_{0};
  std::thread thread_;
};

// Writes a config of the sample flight's fake camera and ADC with a udp link to fc_port on
// the live clock, and returns its path.
std::string write_udp_config(const test::TempDir& dir, int fc_port) {
  const std::string sample = test::data_dir() + "/flights/sample";
  const std::string xml = "<vtolpilot><camera type=\"images\" path=\"" + sample +
                          "/frames\" width=\"640\" height=\"480\" rate=\"10Hz\"/><adc "
                          "type=\"csv\" path=\"" +
                          sample +
                          "/adc.csv\" channel_mask=\"0x0F\"/><serial type=\"udp\" "
                          "local_address=\"127.0.0.1\" remote_address=\"127.0.0.1\" "
                          "remote_port=\"" +
                          std::to_string(fc_port) +
                          "\"/><status_light type=\"memory\"/></vtolpilot>";
  test::write_file(dir.file("udp.xml"), xml);
  return dir.file("udp.xml");
}

TEST(SelftestUdp, HearsTheFlightControllerOverUdp) {
  // GIVEN a fake FC that only speaks once spoken to, and a config whose link sends to it
  FakeFc fc;
  test::TempDir dir;
  const std::string config = write_udp_config(dir, fc.port());
  // WHEN self-tested
  const test::CommandResult r =
      test::run_command(test::binary_command() + " selftest --config " + config + " --timeout 5");
  // THEN our heartbeat reached the FC, and its answer passed the link check
  EXPECT_GE(fc.heartbeats_heard(), 1) << r.output;
  const std::size_t row = r.output.find("flight controller heartbeat");
  ASSERT_NE(row, std::string::npos) << r.output;
  const std::string line = r.output.substr(row, r.output.find('\n', row) - row);
  EXPECT_NE(line.find("PASS"), std::string::npos) << r.output;
  EXPECT_NE(line.find("autopilot 12"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("udp:0>127.0.0.1:" + std::to_string(fc.port())), std::string::npos)
      << r.output;
}

TEST(RecordUdp, TheFlightTlogHoldsBothDirectionsAndMavlinkDumpReadsIt) {
  // GIVEN the fake FC and the daemon recording over a udp link to it
  FakeFc fc;
  test::TempDir dir;
  const std::string config = write_udp_config(dir, fc.port());
  const test::CommandResult rec =
      test::run_command(test::binary_command() + " record --config " + config + " --out " +
                        dir.file("flight") + " --max-ticks 30");
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  // WHEN its tlog is dumped
  const test::CommandResult dump =
      test::run_command(test::binary_command() + " mavlink dump " + dir.file("flight/flight.tlog"));
  // THEN it holds our HEARTBEAT (1/191) and the FC's answers (1/1, PX4 quadrotor)
  ASSERT_EQ(dump.exit_code, 0) << dump.output;
  EXPECT_NE(dump.output.find("1/191 seq 0 HEARTBEAT"), std::string::npos) << dump.output;
  const std::size_t fc_line = dump.output.find(" 1/1 seq ");
  ASSERT_NE(fc_line, std::string::npos) << rec.output << dump.output;
  EXPECT_NE(dump.output.find("HEARTBEAT custom_mode=0 type=2 autopilot=12", fc_line),
            std::string::npos)
      << dump.output;
}

}  // namespace
}  // namespace vtol
