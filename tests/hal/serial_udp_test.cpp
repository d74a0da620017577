// The "udp" backend against a UDP socket in the test, everything on 127.0.0.1 with ephemeral
// ports.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/net_test_support.hpp"
#include "vtolpilot/config/xml.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {
namespace {

using Bytes = std::vector<std::uint8_t>;
using test::UdpPeer;

// A udp link on 127.0.0.1 at an ephemeral port, sending to remote_port (0: a server).
SerialOptions udp_options(int remote_port) {
  SerialOptions options;
  options.type = "udp";
  options.local_address = "127.0.0.1";
  options.local_port = 0;
  if (remote_port != 0) {
    options.remote_address = "127.0.0.1";
    options.remote_port = remote_port;
  }
  return options;
}

Bytes joined(const std::vector<TimedBytes>& chunks) {
  Bytes all;
  for (const TimedBytes& c : chunks) all.insert(all.end(), c.bytes.begin(), c.bytes.end());
  return all;
}

TEST(UdpLink, BytesFlowBothWaysBetweenEphemeralPorts) {
  // GIVEN a peer and a link made by the factory that sends to it, on a port the kernel picks
  UdpPeer fc;
  Expected<std::unique_ptr<SerialLink>> made = make_serial_link(udp_options(fc.port()));
  ASSERT_TRUE(made) << made.error().message;
  auto* link = dynamic_cast<UdpSerialLink*>(made->get());
  ASSERT_NE(link, nullptr);
  Status opened = link->open(0);
  ASSERT_TRUE(opened) << opened.error().message;
  // THEN the port it was given is known
  ASSERT_NE(link->local_port(), 0);
  // WHEN the link writes THEN the peer receives exactly those bytes from the link's port
  const Bytes out = {0xFD, 9, 0, 0, 1, 1, 191, 0, 0, 0, 1, 2, 3};
  ASSERT_TRUE(link->write(1000, out.data(), out.size()));
  int from_port = 0;
  EXPECT_EQ(fc.receive(&from_port), out);
  EXPECT_EQ(from_port, link->local_port());
  // WHEN the peer sends every byte value THEN the link reads them unchanged and is healthy
  Bytes in;
  for (int v = 0; v < 256; ++v) in.push_back(static_cast<std::uint8_t>(v));
  ASSERT_TRUE(fc.send_to(link->local_port(), in));
  EXPECT_EQ(joined(test::read_chunks(*link, in.size(), 2000)), in);
  EXPECT_EQ(link->health().status(2000), DeviceStatus::kOk);
  EXPECT_EQ(link->writes_dropped(), 0u);
}

TEST(UdpLink, EachDatagramIsOneChunkStampedWhenItArrived) {
  // GIVEN an open link and a peer it sends to
  UdpPeer fc;
  UdpSerialLink link(udp_options(fc.port()));
  ASSERT_TRUE(link.open(0));
  // WHEN the peer sends three datagrams and the reader thread has taken them in
  const MonotonicClock clock;
  const TimeUs t_sent = clock.now_us();
  const std::vector<Bytes> sent = {{1, 2, 3}, {4}, {5, 6}};
  for (const Bytes& d : sent) ASSERT_TRUE(fc.send_to(link.local_port(), d));
  ASSERT_TRUE(test::wait_until([&] { return link.stamped_chunks_waiting() == sent.size(); }));
  const TimeUs t_picked = clock.now_us();
  // AND the loop reads them at a tick 300 ms later
  std::vector<TimedBytes> chunks;
  const TimeUs tick = t_picked + 300'000;
  Expected<std::size_t> n = link.read_timed(tick, chunks);
  ASSERT_TRUE(n) << n.error().message;
  // THEN each datagram is one chunk, in order, stamped when it came, not at the tick
  ASSERT_EQ(chunks.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(chunks[i].bytes, sent[i]);
    EXPECT_GE(chunks[i].t_us, t_sent);
    EXPECT_LE(chunks[i].t_us, t_picked);
  }
}

TEST(UdpLink, ServerAnswersTheSenderOfTheLatestDatagram) {
  // GIVEN a link with no remote (a server) on an ephemeral port
  UdpSerialLink link(udp_options(0));
  ASSERT_TRUE(link.open(0));
  const Bytes ours = {0xFD, 0x42};
  // WHEN it writes before anybody spoke to it THEN nothing goes out, counted, not an error
  ASSERT_TRUE(link.write(0, ours.data(), ours.size()));
  EXPECT_EQ(link.writes_without_peer(), 1u);
  EXPECT_FALSE(link.peer().has_value());
  EXPECT_NE(link.health().status(0), DeviceStatus::kFailed);
  // WHEN peer A sends THEN the link answers A
  UdpPeer a;
  UdpPeer b;
  ASSERT_TRUE(a.send_to(link.local_port(), {1}));
  ASSERT_EQ(joined(test::read_chunks(link, 1, 1000)), Bytes{1});
  ASSERT_TRUE(link.write(1000, ours.data(), ours.size()));
  EXPECT_EQ(a.receive(), ours);
  // WHEN B sends after it THEN the answers go to B and no longer to A
  ASSERT_TRUE(b.send_to(link.local_port(), {2}));
  ASSERT_EQ(joined(test::read_chunks(link, 1, 2000)), Bytes{2});
  ASSERT_TRUE(link.write(2000, ours.data(), ours.size()));
  EXPECT_EQ(b.receive(), ours);
  EXPECT_FALSE(a.has_datagram());
  ASSERT_TRUE(link.peer().has_value());
  EXPECT_EQ(ntohs(link.peer()->sin_port), b.port());
  EXPECT_EQ(link.writes_without_peer(), 1u);
}

TEST(UdpLink, ARemoteNotUpYetIsNoFailureAndIsHeardOnceItIs) {
  // GIVEN a port that was free a moment ago and is closed now (the FC not started yet)
  int fc_port = 0;
  {
    UdpPeer gone;
    fc_port = gone.port();
  }
  UdpSerialLink link(udp_options(fc_port));
  ASSERT_TRUE(link.open(0));
  // WHEN the link keeps writing and reading: the kernel answers with port unreachable
  const Bytes hb = {0xFD, 1, 2, 3};
  TimeUs now_us = 0;
  ASSERT_TRUE(test::wait_until([&] {
    now_us += 10'000;
    std::vector<TimedBytes> chunks;
    Status w = link.write(now_us, hb.data(), hb.size());
    Expected<std::size_t> r = link.read_timed(now_us, chunks);
    EXPECT_TRUE(w) << w.error().message;
    EXPECT_TRUE(r) << r.error().message;
    return link.refused() >= 3;
  }));
  // THEN that was counted, never a failure
  EXPECT_EQ(link.health().failure_count(), 0u);
  EXPECT_NE(link.health().status(now_us), DeviceStatus::kFailed);
  // WHEN the FC comes up on its port THEN it hears the link, and the link hears it
  UdpPeer fc(fc_port);
  ASSERT_TRUE(fc.ok()) << "port " << fc_port << " was taken meanwhile";
  ASSERT_TRUE(link.write(now_us, hb.data(), hb.size()));
  EXPECT_EQ(fc.receive(), hb);
  ASSERT_TRUE(fc.send_to(link.local_port(), {7, 7}));
  EXPECT_EQ(joined(test::read_chunks(link, 2, now_us)), (Bytes{7, 7}));
  EXPECT_EQ(link.health().status(now_us), DeviceStatus::kOk);
}

TEST(UdpLink, DatagramsFromOthersThanTheRemoteAreNotRead) {
  // GIVEN a link sending to the FC, and a stranger
  UdpPeer fc;
  UdpPeer stranger;
  UdpSerialLink link(udp_options(fc.port()));
  ASSERT_TRUE(link.open(0));
  // WHEN the stranger sends, then the FC THEN only the FC's bytes are read
  ASSERT_TRUE(stranger.send_to(link.local_port(), {6, 6, 6}));
  ASSERT_TRUE(fc.send_to(link.local_port(), {1}));
  EXPECT_EQ(joined(test::read_chunks(link, 1, 0)), Bytes{1});
}

TEST(UdpLink, BadOptionsAreErrors) {
  // GIVEN udp options without a local port and without a remote THEN the factory refuses them
  SerialOptions none = udp_options(0);
  Expected<std::unique_ptr<SerialLink>> made = make_serial_link(none);
  ASSERT_FALSE(made);
  EXPECT_EQ(made.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(made.error().message.find("local_port"), std::string::npos);
  // AND a remote address without its port, or a port without its address
  SerialOptions half = udp_options(0);
  half.local_port = 14540;
  half.remote_address = "127.0.0.1";
  EXPECT_FALSE(make_serial_link(half));
  half.remote_address.clear();
  half.remote_port = 14580;
  EXPECT_FALSE(make_serial_link(half));
  // AND an address that does not resolve fails at open, as an error
  SerialOptions unknown = udp_options(9);
  unknown.remote_address = "no-such-host.invalid";
  Expected<std::unique_ptr<SerialLink>> link = make_serial_link(unknown);
  ASSERT_TRUE(link);
  Status opened = (*link)->open(0);
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("no-such-host.invalid"), std::string::npos);
  EXPECT_EQ((*link)->health().status(0), DeviceStatus::kFailed);
  // AND a port taken by another socket fails at open, naming it
  UdpPeer taken;
  SerialOptions clash = udp_options(0);
  clash.local_port = taken.port();
  UdpSerialLink second(clash);
  Status bound = second.open(0);
  ASSERT_FALSE(bound);
  EXPECT_NE(bound.error().message.find(std::to_string(taken.port())), std::string::npos);
}

TEST(UdpLink, ThePx4SitlFormLoadsFromXml) {
  // GIVEN PX4 SITL's offboard link as a config element
  SerialOptions options;
  const Status loaded = config::load_xml_text(
      "<serial type=\"udp\" local_port=\"14540\" remote_address=\"127.0.0.1\" "
      "remote_port=\"14580\"/>",
      "test.xml", "/tmp", "serial", [&](config::Schema& s) { describe(s, options); });
  // THEN it loads into the options and the factory makes a udp link of it
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(options.local_port, 14540);
  EXPECT_EQ(options.remote_address, "127.0.0.1");
  EXPECT_EQ(options.remote_port, 14580);
  Expected<std::unique_ptr<SerialLink>> made = make_serial_link(options);
  ASSERT_TRUE(made) << made.error().message;
  EXPECT_NE(dynamic_cast<UdpSerialLink*>(made->get()), nullptr);
  // AND a udp element with neither a local port nor a remote is refused at its line
  SerialOptions bad;
  const Status refused =
      config::load_xml_text("<serial type=\"udp\"/>", "bad.xml", "/tmp", "serial",
                            [&](config::Schema& s) { describe(s, bad); });
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("bad.xml:1"), std::string::npos)
      << refused.error().message;
  EXPECT_NE(refused.error().message.find("local_port"), std::string::npos);
}

}  // namespace
}  // namespace vtol
