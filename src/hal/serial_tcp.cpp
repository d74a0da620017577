// type="tcp": the flight-controller link over one TCP connection, as a client that reconnects
// or a server that takes the newest client.
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {

namespace {

std::string tcp_name(const SerialOptions& o) {
  return "tcp:" + std::string(o.mode == "server" ? "listen " : "") + o.address + ":" +
         std::to_string(o.port);
}

// The reader's ChunkReader on a connection: all bytes there as one chunk; the peer's close is
// an error (after its last bytes), so that the link notices the loss.
Expected<std::size_t> read_stream(int fd, const std::string& what, TimeUs t_us,
                                  std::vector<TimedBytes>& out) {
  TimedBytes chunk{t_us, {}};
  std::uint8_t buf[4096];
  while (true) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      chunk.bytes.insert(chunk.bytes.end(), buf, buf + n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    const int err = errno;
    const std::size_t got = chunk.bytes.size();
    if (got > 0) {
      out.push_back(std::move(chunk));
      return got;  // a close or an error shows again on the next read
    }
    if (n == 0) return make_error(ErrorCode::kEndOfStream, what + ": closed by the peer");
    if (err == EAGAIN || err == EWOULDBLOCK) return std::size_t{0};
    return make_error(ErrorCode::kIo, what + ": recv: " + serial_io::errno_text(err));
  }
}

}  // namespace

TcpSerialLink::TcpSerialLink(const std::string& name, const SerialOptions& options)
    : SerialLink(name, serial_health_options(options)), options_(options) {}

TcpSerialLink::~TcpSerialLink() {
  close_connection();
}

Status TcpSerialLink::resolve_address() {
  Expected<sockaddr_in> address = serial_io::resolve_ipv4(options_.address, options_.port, name());
  if (!address) return address.error();
  address_ = *address;
  return ok_status();
}

void TcpSerialLink::close_connection() {
  reader_.reset();  // before the fd it reads is closed
  if (conn_fd_ >= 0) ::close(conn_fd_);
  conn_fd_ = -1;
}

void TcpSerialLink::adopt(int fd) {
  close_connection();
  conn_fd_ = fd;
  ++connections_;
  const std::string what = name();
  reader_ = std::make_unique<serial_io::StampedReader>(
      fd, what, [fd, what](TimeUs t_us, std::vector<TimedBytes>& out) {
        return read_stream(fd, what, t_us, out);
      });
  // Without the thread take() still reads, stamped at each read.
  (void)reader_->start();
}

void TcpSerialLink::drop(const std::string& why) {
  close_connection();
  ++connections_lost_;
  last_drop_reason_ = why;
  on_dropped();
}

Expected<std::size_t> TcpSerialLink::read(TimeUs now_us, std::vector<std::uint8_t>& out) {
  return read_joined(now_us, out);
}

Expected<std::size_t> TcpSerialLink::read_timed(TimeUs now_us, std::vector<TimedBytes>& out) {
  service();
  if (!reader_) return std::size_t{0};  // no connection (yet): the FC is silent, no failure
  Expected<std::size_t> n = reader_->take(now_us, out);
  if (!n) {
    // A lost connection is not the link failing: the client reconnects, the server waits.
    drop(n.error().message);
    return std::size_t{0};
  }
  return reported(now_us, std::move(n));
}

Status TcpSerialLink::write(TimeUs /*now_us*/, const std::uint8_t* data, std::size_t size) {
  service();
  if (conn_fd_ < 0) {
    ++writes_dropped_;
    return ok_status();
  }
  const int fd = conn_fd_;
  const serial_io::ByteWriter send_some = [fd](const std::uint8_t* d, std::size_t n) {
    return ::send(fd, d, n, MSG_DONTWAIT | MSG_NOSIGNAL);
  };
  Status sent = serial_io::write_all(send_some, fd, data, size, 100, name());
  if (!sent) {
    ++writes_dropped_;
    drop(sent.error().message);
  }
  return ok_status();
}

TcpClientLink::TcpClientLink(const SerialOptions& options)
    : TcpSerialLink(tcp_name(options), options) {}

TcpClientLink::~TcpClientLink() {
  if (pending_fd_ >= 0) ::close(pending_fd_);
}

Status TcpClientLink::do_open() {
  if (Status resolved = resolve_address(); !resolved) return resolved;
  // Whether the FC is there yet does not matter: service() connects when it is.
  next_attempt_us_ = clock_.now_us();
  service();
  return ok_status();
}

void TcpClientLink::start_attempt(TimeUs now_us) {
  Expected<int> fd = serial_io::open_socket(SOCK_STREAM, name());
  if (!fd) return attempt_failed(now_us, fd.error().message);
  if (::connect(*fd, reinterpret_cast<const sockaddr*>(&address_), sizeof address_) == 0) {
    backoff_us_ = kMinBackoff_us;
    return adopt(*fd);
  }
  const int err = errno;
  if (err == EINPROGRESS || err == EINTR) {
    pending_fd_ = *fd;
    return;
  }
  ::close(*fd);
  attempt_failed(now_us, "connect: " + serial_io::errno_text(err));
}

void TcpClientLink::attempt_failed(TimeUs now_us, const std::string& why) {
  ++connect_failures_;
  last_connect_error_ = why;
  next_attempt_us_ = now_us + backoff_us_;
  backoff_us_ = std::min(2 * backoff_us_, kMaxBackoff_us);
}

void TcpClientLink::service() {
  if (address_.sin_family != AF_INET || connected()) return;  // not open, or nothing to do
  const TimeUs now_us = clock_.now_us();
  if (pending_fd_ < 0) {
    if (now_us >= next_attempt_us_) start_attempt(now_us);
    return;
  }
  pollfd p{pending_fd_, POLLOUT, 0};
  if (::poll(&p, 1, 0) <= 0) return;  // still connecting
  int err = 0;
  socklen_t size = sizeof err;
  if (::getsockopt(pending_fd_, SOL_SOCKET, SO_ERROR, &err, &size) != 0) err = errno;
  const int fd = pending_fd_;
  pending_fd_ = -1;
  if (err != 0) {
    ::close(fd);
    return attempt_failed(now_us, "connect: " + serial_io::errno_text(err));
  }
  backoff_us_ = kMinBackoff_us;
  adopt(fd);
}

void TcpClientLink::on_dropped() {
  // Not at once: a server that accepts and closes straight away must not make us spin.
  next_attempt_us_ = clock_.now_us() + backoff_us_;
}

TcpServerLink::TcpServerLink(const SerialOptions& options)
    : TcpSerialLink(tcp_name(options), options) {}

TcpServerLink::~TcpServerLink() {
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

Status TcpServerLink::do_open() {
  if (Status resolved = resolve_address(); !resolved) return resolved;
  Expected<int> fd = serial_io::open_socket(SOCK_STREAM, name());
  if (!fd) return fd.error();
  // A restarted daemon can listen again while its old connections linger in TIME_WAIT.
  const int one = 1;
  (void)::setsockopt(*fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(*fd, reinterpret_cast<const sockaddr*>(&address_), sizeof address_) != 0 ||
      ::listen(*fd, 4) != 0) {
    const int err = errno;
    ::close(*fd);
    return make_error(ErrorCode::kIo, name() + ": cannot listen on " +
                                          serial_io::to_text(address_) + ": " +
                                          serial_io::errno_text(err));
  }
  listen_fd_ = *fd;
  local_port_ = serial_io::bound_port(listen_fd_);
  return ok_status();
}

void TcpServerLink::service() {
  if (listen_fd_ < 0) return;
  // Take every waiting client; the last one is the connection.
  while (true) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;  // none waiting (EAGAIN), or a client that left before we took it
    adopt(fd);
  }
}

}  // namespace vtol
