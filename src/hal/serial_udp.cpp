// type="udp": the flight-controller link over UDP (an FC on Ethernet, PX4 SITL, mavlink-router).
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {

namespace {

std::string udp_name(const SerialOptions& o) {
  std::string name = "udp:" + std::to_string(o.local_port);
  if (!o.remote_address.empty()) {
    name += ">" + o.remote_address + ":" + std::to_string(o.remote_port);
  }
  return name;
}

// The largest UDP payload: a datagram is never cut.
constexpr std::size_t kMaxDatagram = 65535;

}  // namespace

UdpSerialLink::UdpSerialLink(const SerialOptions& options)
    : SerialLink(udp_name(options), serial_health_options(options)), options_(options) {}

UdpSerialLink::~UdpSerialLink() {
  reader_.reset();  // before the fd it reads is closed
  if (fd_ >= 0) ::close(fd_);
}

Status UdpSerialLink::do_open() {
  Expected<sockaddr_in> local =
      serial_io::resolve_ipv4(options_.local_address, options_.local_port, name());
  if (!local) return local.error();
  std::optional<sockaddr_in> remote;
  if (!options_.remote_address.empty()) {
    Expected<sockaddr_in> r =
        serial_io::resolve_ipv4(options_.remote_address, options_.remote_port, name());
    if (!r) return r.error();
    remote = *r;
  }
  Expected<int> fd = serial_io::open_socket(SOCK_DGRAM, name());
  if (!fd) return fd.error();
  auto fail = [&](const std::string& call) {
    const int err = errno;
    ::close(*fd);
    return make_error(err == EADDRINUSE ? ErrorCode::kInvalidArgument : ErrorCode::kIo,
                      name() + ": " + call + ": " + serial_io::errno_text(err));
  };
  if (::bind(*fd, reinterpret_cast<const sockaddr*>(&*local), sizeof *local) != 0) {
    return fail("bind " + serial_io::to_text(*local));
  }
  // Connected: send() goes to the remote, the kernel drops strangers' datagrams, and an ICMP
  // port-unreachable comes back as ECONNREFUSED (which a plain sendto socket never sees).
  if (remote && ::connect(*fd, reinterpret_cast<const sockaddr*>(&*remote), sizeof *remote) != 0) {
    return fail("connect " + serial_io::to_text(*remote));
  }
  fd_ = *fd;
  local_port_ = serial_io::bound_port(fd_);
  connected_ = remote.has_value();
  peer_ = remote;
  reader_ = std::make_unique<serial_io::StampedReader>(
      fd_, name(),
      [this](TimeUs t_us, std::vector<TimedBytes>& out) { return read_datagram(t_us, out); });
  // Without the thread take() still reads, stamped at each read.
  (void)reader_->start();
  return ok_status();
}

Expected<std::size_t> UdpSerialLink::read_datagram(TimeUs t_us, std::vector<TimedBytes>& out) {
  // Called under the reader's lock only (its thread or take()), so one buffer serves both.
  rx_buffer_.resize(kMaxDatagram);
  while (true) {
    sockaddr_in from{};
    socklen_t from_size = sizeof from;
    const ssize_t n = ::recvfrom(fd_, rx_buffer_.data(), rx_buffer_.size(), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &from_size);
    if (n > 0) {
      out.push_back(TimedBytes{t_us, {rx_buffer_.begin(), rx_buffer_.begin() + n}});
      if (!connected_) {
        std::lock_guard<std::mutex> lock(peer_mutex_);
        peer_ = from;  // the latest sender is who we answer
      }
      return static_cast<std::size_t>(n);
    }
    if (n == 0) return std::size_t{0};  // an empty datagram carries nothing
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return std::size_t{0};
    if (errno == ECONNREFUSED) {
      ++refused_;  // the remote's port is closed: the FC is not up (yet); keep listening
      return std::size_t{0};
    }
    return make_error(ErrorCode::kIo, name() + ": recvfrom: " + serial_io::errno_text(errno));
  }
}

std::optional<sockaddr_in> UdpSerialLink::peer() {
  std::lock_guard<std::mutex> lock(peer_mutex_);
  return peer_;
}

Expected<std::size_t> UdpSerialLink::read(TimeUs now_us, std::vector<std::uint8_t>& out) {
  return read_joined(now_us, out);
}

Expected<std::size_t> UdpSerialLink::read_timed(TimeUs now_us, std::vector<TimedBytes>& out) {
  if (!reader_) return reported(now_us, make_error(ErrorCode::kIo, name() + ": not open"));
  return reported(now_us, reader_->take(now_us, out));
}

Status UdpSerialLink::write(TimeUs now_us, const std::uint8_t* data, std::size_t size) {
  if (fd_ < 0) {
    Error error = make_error(ErrorCode::kIo, name() + ": not open");
    mutable_health().on_failure(now_us, error);
    return error;
  }
  ssize_t n = 0;
  if (connected_) {
    n = ::send(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL);
  } else {
    const std::optional<sockaddr_in> to = peer();
    if (!to) {
      ++writes_without_peer_;  // a server answers; nobody has spoken to it yet
      return ok_status();
    }
    n = ::sendto(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL,
                 reinterpret_cast<const sockaddr*>(&*to), sizeof *to);
  }
  if (n >= 0) return ok_status();
  const int err = errno;
  if (err == ECONNREFUSED) {
    ++refused_;  // an earlier datagram found the port closed: the FC is not up (yet)
    return ok_status();
  }
  if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS || err == EINTR) {
    ++writes_dropped_;  // UDP is lossy anyway; waiting would stall the loop
    return ok_status();
  }
  Error error = make_error(ErrorCode::kIo, name() + ": send: " + serial_io::errno_text(err));
  mutable_health().on_failure(now_us, error);
  return error;
}

}  // namespace vtol
