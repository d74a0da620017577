// Helpers for the network link tests: a UDP peer and TCP ends on 127.0.0.1 with ephemeral
// ports, and reads bounded by a deadline (poll, no sleeps). Header-only.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "vtolpilot/hal/serial_link.hpp"

namespace vtol::test {

inline sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

inline int port_of(int fd) {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  return ntohs(a.sin_port);
}

// Keeps calling step until it returns true or 5 s passed; between calls waits up to 10 ms on
// fd (when given) so that the loop does not spin. Returns the last result.
inline bool wait_until(const std::function<bool()>& step, int fd = -1) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!step()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    pollfd p{fd, POLLIN, 0};
    ::poll(fd >= 0 ? &p : nullptr, fd >= 0 ? 1 : 0, 10);
  }
  return true;
}

// Reads from the link at now_us until n bytes came or 5 s passed; each call's chunks are kept.
inline std::vector<TimedBytes> read_chunks(SerialLink& link, std::size_t n, TimeUs now_us) {
  std::vector<TimedBytes> chunks;
  std::size_t got = 0;
  wait_until([&] {
    Expected<std::size_t> r = link.read_timed(now_us, chunks);
    if (r) got += *r;
    return got >= n;
  });
  return chunks;
}

// A UDP socket on 127.0.0.1 at an ephemeral port: the far end of a udp link.
class UdpPeer {
 public:
  // port 0: an ephemeral one; another: come back on a port a closed peer had (ok() says).
  explicit UdpPeer(int port = 0) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    const sockaddr_in a = loopback(port);
    ok_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  }
  ~UdpPeer() { close(); }
  UdpPeer(const UdpPeer&) = delete;
  UdpPeer& operator=(const UdpPeer&) = delete;

  bool ok() const { return ok_; }
  int fd() const { return fd_; }
  int port() const { return port_of(fd_); }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool send_to(int port, const std::vector<std::uint8_t>& bytes) const {
    const sockaddr_in to = loopback(port);
    return ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to),
                    sizeof to) == static_cast<ssize_t>(bytes.size());
  }
  // The next datagram within 5 s (empty if none) and the port it came from.
  std::vector<std::uint8_t> receive(int* from_port = nullptr) const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) return {};
    std::vector<std::uint8_t> buf(65536);
    sockaddr_in from{};
    socklen_t n = sizeof from;
    const ssize_t k =
        ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &n);
    if (k < 0) return {};
    buf.resize(static_cast<std::size_t>(k));
    if (from_port != nullptr) *from_port = ntohs(from.sin_port);
    return buf;
  }
  // Whether a datagram is waiting now.
  bool has_datagram() const {
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, 0) > 0;
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

// A TCP listener on 127.0.0.1 at an ephemeral port (or a given one, to come back on it).
class TcpListener {
 public:
  explicit TcpListener(int port = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    const sockaddr_in a = loopback(port);
    ok_ =
        ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0 && ::listen(fd_, 4) == 0;
  }
  ~TcpListener() { ::close(fd_); }
  TcpListener(const TcpListener&) = delete;
  TcpListener& operator=(const TcpListener&) = delete;

  bool ok() const { return ok_; }
  int port() const { return port_of(fd_); }
  // The next connection within 5 s, or -1; the caller closes it.
  int accept_one() const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 5000) <= 0) return -1;
    return ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

// A blocking TCP connection to 127.0.0.1:port, or -1.
inline int tcp_connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const sockaddr_in a = loopback(port);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Writes all bytes to a blocking socket.
inline bool send_all(int fd, const std::vector<std::uint8_t>& bytes) {
  return ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(bytes.size());
}

// Reads from a socket until n bytes came or 5 s passed.
inline std::vector<std::uint8_t> recv_bytes(int fd, std::size_t n) {
  std::vector<std::uint8_t> got;
  wait_until(
      [&] {
        std::uint8_t buf[4096];
        const ssize_t k = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
        if (k > 0) got.insert(got.end(), buf, buf + k);
        return got.size() >= n || k == 0;
      },
      fd);
  return got;
}

}  // namespace vtol::test
