// `vtolpilot selftest` over a udp link against a fake flight controller in the test: a UDP
// socket that, like PX4 or ArduPilot listening for a companion, answers whoever spoke to it
// with HEARTBEATs made by the project's own encoder.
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
// (a quadrotor run by PX4), until stopped or 15 s passed.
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
    while (!stop_ && std::chrono::steady_clock::now() < deadline) {
      pollfd p{socket_.fd(), POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      int from_port = 0;
      const std::vector<std::uint8_t> d = socket_.receive(&from_port);
      // A v2 frame: magic, length, flags, flags, seq, sys, comp, then the 24-bit message id.
      if (d.size() < 10 || d[0] != mavlink::kMagicV2 || d[7] != 0 || d[8] != 0 || d[9] != 0) {
        continue;
      }
      ++heard_;
      (void)socket_.send_to(from_port, encoder.encode(hb));
    }
  }

  test::UdpPeer socket_;
  std::atomic<bool> stop_{false};
  std::atomic<int> heard_{0};
  std::thread thread_;
};

TEST(SelftestUdp, HearsTheFlightControllerOverUdp) {
  // GIVEN a fake FC that only speaks once spoken to, and a config whose link sends to it
  FakeFc fc;
  test::TempDir dir;
  const std::string sample = test::data_dir() + "/flights/sample";
  test::write_file(dir.file("udp.xml"), "<vtolpilot><camera type=\"images\" path=\"" + sample +
                                            "/frames\" width=\"640\" height=\"480\" rate=\"10Hz\"/>"
                                            "<adc type=\"csv\" path=\"" +
                                            sample +
                                            "/adc.csv\" channel_mask=\"0x0F\"/>"
                                            "<serial type=\"udp\" local_address=\"127.0.0.1\" "
                                            "remote_address=\"127.0.0.1\" remote_port=\"" +
                                            std::to_string(fc.port()) +
                                            "\"/>"
                                            "<status_light type=\"memory\"/></vtolpilot>");
  // WHEN self-tested
  const test::CommandResult r = test::run_command(test::binary_command() + " selftest --config " +
                                                  dir.file("udp.xml") + " --timeout 5");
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

}  // namespace
}  // namespace vtol
