// The "tcp" backends, client and server, against each other and against sockets in the test,
// everything on 127.0.0.1 with ephemeral ports.
#include <unistd.h>

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/net_test_support.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {
namespace {

using Bytes = std::vector<std::uint8_t>;
using test::TcpListener;

SerialOptions tcp_options(const std::string& mode, int port) {
  SerialOptions options;
  options.type = "tcp";
  options.mode = mode;
  options.address = "127.0.0.1";
  options.port = port;
  return options;
}

// Reads from the link until n bytes came or 5 s passed.
Bytes read_bytes(SerialLink& link, std::size_t n, TimeUs now_us) {
  Bytes got;
  for (const TimedBytes& c : test::read_chunks(link, n, now_us)) {
    got.insert(got.end(), c.bytes.begin(), c.bytes.end());
  }
  return got;
}

// Reads (which drives connecting and accepting) until done() or 5 s passed.
bool drive_until(const std::vector<SerialLink*>& links, const std::function<bool()>& done) {
  return test::wait_until([&] {
    for (SerialLink* l : links) {
      std::vector<TimedBytes> ignored;
      (void)l->read_timed(0, ignored);
    }
    return done();
  });
}

TEST(TcpLink, ClientAndServerTalkBothWays) {
  // GIVEN our server on an ephemeral port and our client made for it by the factory
  TcpServerLink server(tcp_options("server", 0));
  ASSERT_TRUE(server.open(0));
  ASSERT_NE(server.local_port(), 0);
  Expected<std::unique_ptr<SerialLink>> made =
      make_serial_link(tcp_options("client", server.local_port()));
  ASSERT_TRUE(made) << made.error().message;
  auto* client = dynamic_cast<TcpClientLink*>(made->get());
  ASSERT_NE(client, nullptr);
  ASSERT_TRUE(client->open(0));
  // WHEN both are driven THEN they connect without any call blocking
  ASSERT_TRUE(
      drive_until({client, &server}, [&] { return client->connected() && server.connected(); }));
  // WHEN each writes THEN the other reads the same bytes, and both are healthy
  Bytes to_server;
  for (int v = 0; v < 256; ++v) to_server.push_back(static_cast<std::uint8_t>(v));
  const Bytes to_client = {0xFD, 1, 2, 3};
  ASSERT_TRUE(client->write(1000, to_server.data(), to_server.size()));
  ASSERT_TRUE(server.write(1000, to_client.data(), to_client.size()));
  EXPECT_EQ(read_bytes(server, to_server.size(), 1000), to_server);
  EXPECT_EQ(read_bytes(*client, to_client.size(), 1000), to_client);
  EXPECT_EQ(server.health().status(1000), DeviceStatus::kOk);
  EXPECT_EQ(client->health().status(1000), DeviceStatus::kOk);
  EXPECT_EQ(client->writes_dropped(), 0u);
}

TEST(TcpLink, BytesAreStampedWhenTheyArriveNotWhenTheLoopReads) {
  // GIVEN our server with a client connected
  TcpServerLink server(tcp_options("server", 0));
  ASSERT_TRUE(server.open(0));
  const int fc = test::tcp_connect(server.local_port());
  ASSERT_GE(fc, 0);
  ASSERT_TRUE(drive_until({&server}, [&] { return server.connected(); }));
  // WHEN the client sends and the reader thread has picked the bytes up
  const MonotonicClock clock;
  const TimeUs t_sent = clock.now_us();
  const Bytes bytes(40, 0xFD);
  ASSERT_TRUE(test::send_all(fc, bytes));
  ASSERT_TRUE(test::wait_until([&] { return server.stamped_chunks_waiting() > 0; }));
  const TimeUs t_picked = clock.now_us();
  // AND the loop reads them 300 ms later THEN they carry the time they came in
  std::vector<TimedBytes> chunks;
  const TimeUs tick = t_picked + 300'000;
  ASSERT_TRUE(server.read_timed(tick, chunks));
  ASSERT_FALSE(chunks.empty());
  EXPECT_GE(chunks.front().t_us, t_sent);
  EXPECT_LE(chunks.front().t_us, t_picked);
  ::close(fc);
}

TEST(TcpLink, ClientReconnectsAfterTheServerGoesAwayAndComesBack) {
  // GIVEN a port where nobody listens yet (the FC not started)
  int port = 0;
  { port = TcpListener().port(); }
  TcpClientLink client(tcp_options("client", port));
  // WHEN the client opens and is driven for a while THEN it opens all the same, and neither
  // the failed attempts nor the writes meanwhile (dropped, counted) are failures
  ASSERT_TRUE(client.open(0));
  const Bytes frame = {0xFD, 7, 7, 7};
  ASSERT_TRUE(drive_until({&client}, [&] { return client.connect_failures() >= 2; }));
  ASSERT_TRUE(client.write(0, frame.data(), frame.size()));
  EXPECT_EQ(client.writes_dropped(), 1u);
  EXPECT_FALSE(client.last_connect_error().empty());
  EXPECT_EQ(client.health().failure_count(), 0u);
  // WHEN the server comes up THEN the client connects and its bytes arrive
  auto server = std::make_unique<TcpListener>(port);
  ASSERT_TRUE(server->ok()) << "port " << port << " was taken meanwhile";
  ASSERT_TRUE(drive_until({&client}, [&] { return client.connected(); }));
  int conn = server->accept_one();
  ASSERT_GE(conn, 0);
  ASSERT_TRUE(client.write(0, frame.data(), frame.size()));
  EXPECT_EQ(test::recv_bytes(conn, frame.size()), frame);
  // WHEN the server goes away THEN the client notices, drops writes meanwhile without a
  // failure or a SIGPIPE, and tries again
  ::close(conn);
  server.reset();
  ASSERT_TRUE(drive_until({&client}, [&] {
    EXPECT_TRUE(client.write(0, frame.data(), frame.size()));
    return client.connections_lost() == 1;
  }));
  EXPECT_FALSE(client.connected());
  EXPECT_NE(client.health().status(0), DeviceStatus::kFailed);
  // WHEN it comes back on the same port THEN the client is connected again and reads from it
  server = std::make_unique<TcpListener>(port);
  ASSERT_TRUE(server->ok());
  ASSERT_TRUE(drive_until({&client}, [&] { return client.connected(); }));
  conn = server->accept_one();
  ASSERT_GE(conn, 0);
  ASSERT_TRUE(test::send_all(conn, {1, 2, 3}));
  EXPECT_EQ(read_bytes(client, 3, 5000), (Bytes{1, 2, 3}));
  EXPECT_EQ(client.connections(), 2u);
  EXPECT_EQ(client.health().failure_count(), 0u);
  ::close(conn);
}

TEST(TcpLink, ServerReplacesItsClientWithTheNewerOne) {
  // GIVEN our server with client A connected and heard
  TcpServerLink server(tcp_options("server", 0));
  ASSERT_TRUE(server.open(0));
  const int a = test::tcp_connect(server.local_port());
  ASSERT_GE(a, 0);
  ASSERT_TRUE(test::send_all(a, {0xA}));
  EXPECT_EQ(read_bytes(server, 1, 0), Bytes{0xA});
  // WHEN client B connects (the FC restarted while A's connection still looks open)
  const int b = test::tcp_connect(server.local_port());
  ASSERT_GE(b, 0);
  ASSERT_TRUE(drive_until({&server}, [&] { return server.connections() == 2; }));
  // THEN B is the one heard and answered, and A is closed
  ASSERT_TRUE(test::send_all(b, {0xB}));
  EXPECT_EQ(read_bytes(server, 1, 0), Bytes{0xB});
  const Bytes answer = {0xFD, 0};
  ASSERT_TRUE(server.write(0, answer.data(), answer.size()));
  EXPECT_EQ(test::recv_bytes(b, answer.size()), answer);
  EXPECT_TRUE(test::recv_bytes(a, 1).empty());  // end of stream
  // WHEN B leaves THEN the server waits for the next, without failing
  ::close(b);
  ASSERT_TRUE(drive_until({&server}, [&] { return !server.connected(); }));
  EXPECT_EQ(server.health().failure_count(), 0u);
  ::close(a);
}

TEST(TcpLink, BadOptionsAreErrors) {
  // GIVEN tcp options without a port THEN the factory refuses them, whatever the mode
  for (const char* mode : {"client", "server"}) {
    Expected<std::unique_ptr<SerialLink>> made = make_serial_link(tcp_options(mode, 0));
    ASSERT_FALSE(made) << mode;
    EXPECT_EQ(made.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(made.error().message.find("port"), std::string::npos);
  }
  // AND a mode that is neither
  EXPECT_FALSE(make_serial_link(tcp_options("peer", 5760)));
  // AND a host that does not resolve fails at open, as an error
  SerialOptions unknown = tcp_options("client", 5760);
  unknown.address = "no-such-host.invalid";
  TcpClientLink client(unknown);
  Status opened = client.open(0);
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("no-such-host.invalid"), std::string::npos);
  // AND a server on a port another socket listens on fails at open, naming the port
  TcpListener taken;
  TcpServerLink server(tcp_options("server", taken.port()));
  Status listening = server.open(0);
  ASSERT_FALSE(listening);
  EXPECT_NE(listening.error().message.find(std::to_string(taken.port())), std::string::npos);
  EXPECT_EQ(server.health().status(0), DeviceStatus::kFailed);
}

}  // namespace
}  // namespace vtol
