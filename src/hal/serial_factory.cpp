// Options, the shared fd helpers and the factory of the flight-controller link backends.
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {

const std::vector<int>& standard_bauds() {
  static const std::vector<int> kBauds = {9600,   19200,  38400,  57600,
                                          115200, 230400, 460800, 921600};
  return kBauds;
}

bool is_standard_baud(int baud) {
  for (int b : standard_bauds()) {
    if (b == baud) return true;
  }
  return false;
}

HealthOptions serial_health_options(const SerialOptions& options) {
  HealthOptions health;
  health.timeout_us = options.timeout_us;
  health.max_consecutive_failures = options.max_consecutive_failures;
  return health;
}

void describe(config::Schema& s, SerialOptions& o) {
  s.choice("type", o.type, {"serial", "tlog", "pty", "udp", "tcp", "sim"},
           "Link backend: serial = a real UART; udp = MAVLink over UDP (an FC on Ethernet, PX4 "
           "SITL, mavlink-router); tcp = MAVLink over a TCP connection (client or server); tlog = "
           "replay a recorded flight.tlog; pty = a pseudo-terminal for a flight controller "
           "simulator or MAVProxy; sim = the closed-loop simulator's flight controller (vtolpilot "
           "sim only)");
  s.path("device", o.device,
         "serial: the tty device; pty: where to create a symlink to the pseudo-terminal "
         "(an existing symlink is replaced, any other file is an error)");
  s.integer("baud", o.baud, 9600, 921600,
            "serial: line rate in bit/s, one of 9600, 19200, 38400, 57600, 115200, 230400, "
            "460800, 921600 (8N1, no flow control)");
  s.text("local_address", o.local_address,
         "udp: the IPv4 address (or host name) to bind; 0.0.0.0 = every interface");
  s.integer("local_port", o.local_port, 0, 65535,
            "udp: the port to bind (0 = any free port; then a remote is needed)");
  s.text("remote_address", o.remote_address,
         "udp: where datagrams go (IPv4 address or host name); only datagrams from there are "
         "read. Empty = server: reply to the sender of the latest datagram, send nothing "
         "before one came");
  s.integer("remote_port", o.remote_port, 0, 65535,
            "udp: the remote's port (given with remote_address)");
  s.choice("mode", o.mode, {"client", "server"},
           "tcp: client = connect to address:port, reconnecting with a back-off (0.1 s doubling "
           "to 2 s) while it is not there; server = listen on address:port for one client, a "
           "newer connection replacing the older");
  s.text("address", o.address,
         "tcp: the IPv4 address (or host name) to connect to (client) or listen on (server; "
         "0.0.0.0 = every interface)");
  s.integer("port", o.port, 0, 65535, "tcp: the port to connect to or listen on (needed)");
  s.path("path", o.path, "tlog: the recording to replay");
  s.integer("replay_system_id", o.replay_system_id, 1, 255,
            "tlog: replay only the frames sent by this MAVLink system id (the flight controller)");
  s.integer("replay_component_id", o.replay_component_id, 0, 255,
            "tlog: and only those from this component id (0 = any): keeps our own frames out "
            "when the companion shares the flight controller's system id");
  s.duration("epoch_offset", o.tlog_epoch_offset_us, 0, 4'000'000'000LL * kUsPerSecond,
             "tlog: Unix-epoch time minus monotonic time when the recording was made; a frame "
             "stamped t_epoch is replayed at monotonic time t_epoch - epoch_offset");
  s.duration("timeout", o.timeout_us, 100'000, 60 * kUsPerSecond,
             "the link is reported timed out after this long without a byte");
  s.integer("max_consecutive_failures", o.max_consecutive_failures, 1, 1000,
            "this many read/write errors in a row mark the link failed");
  const Status rules = check_serial_options(o);
  s.require(bool(rules), rules ? std::string() : rules.error().message);
}

Status check_serial_options(const SerialOptions& o) {
  auto invalid = [](const std::string& what) {
    return make_error(ErrorCode::kInvalidArgument, what);
  };
  if (o.type == "serial") {
    if (o.device.empty()) return invalid("serial link: no device given");
    if (!is_standard_baud(o.baud)) {
      return invalid("serial link " + o.device + ": baud " + std::to_string(o.baud) +
                     " is not a standard rate (9600, 19200, 38400, 57600, 115200, 230400, "
                     "460800, 921600)");
    }
  } else if (o.type == "tlog") {
    if (o.path.empty()) return invalid("tlog link: no path given");
  } else if (o.type == "udp") {
    if (o.remote_address.empty() != (o.remote_port == 0)) {
      return invalid("udp link: remote_address and remote_port go together");
    }
    if (o.local_port == 0 && o.remote_address.empty()) {
      return invalid("udp link: needs a local_port to listen on or a remote to send to");
    }
    if (o.local_address.empty()) return invalid("udp link: local_address is empty");
  } else if (o.type == "tcp") {
    if (o.mode != "client" && o.mode != "server") {
      return invalid("tcp link: mode \"" + o.mode + "\" is neither client nor server");
    }
    if (o.port == 0) return invalid("tcp link: needs a port");
    if (o.address.empty()) return invalid("tcp link: needs an address");
  }
  return ok_status();
}

Expected<std::unique_ptr<SerialLink>> make_serial_link(const SerialOptions& options) {
  if (options.type == "sim") return make_error(ErrorCode::kInvalidArgument, kSimOnly);
  if (Status rules = check_serial_options(options); !rules) return rules.error();
  if (options.type == "serial") return std::unique_ptr<SerialLink>(new LibSerialLink(options));
  if (options.type == "pty") return std::unique_ptr<SerialLink>(new PtySerialLink(options));
  if (options.type == "tlog") return std::unique_ptr<SerialLink>(new TlogReplayLink(options));
  if (options.type == "udp") return std::unique_ptr<SerialLink>(new UdpSerialLink(options));
  if (options.type == "tcp") {
    if (options.mode == "server") return std::unique_ptr<SerialLink>(new TcpServerLink(options));
    return std::unique_ptr<SerialLink>(new TcpClientLink(options));
  }
  return make_error(ErrorCode::kInvalidArgument, "unknown serial link type \"" + options.type +
                                                     "\" (serial, udp, tcp, tlog or pty)");
}

namespace serial_io {

std::string errno_text(int err) {
  return std::strerror(err);
}

Expected<std::size_t> read_available(int fd, std::vector<std::uint8_t>& out,
                                     const std::string& what) {
  std::size_t total = 0;
  std::uint8_t buf[4096];
  while (true) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      out.insert(out.end(), buf, buf + n);
      total += static_cast<std::size_t>(n);
      continue;
    }
    if (n == 0) return total;  // no writer (pty hang-up) reads as nothing available
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return total;
    const int err = errno;
    if (total > 0) return total;  // report the error on the next call, after delivering data
    return make_error(ErrorCode::kIo, what + ": read failed: " + errno_text(err));
  }
}

Status write_all(int fd, const std::uint8_t* data, std::size_t size, int wait_ms,
                 const std::string& what, std::size_t* written) {
  const ByteWriter write_some = [fd](const std::uint8_t* d, std::size_t n) {
    return ::write(fd, d, n);
  };
  return write_all(write_some, fd, data, size, wait_ms, what, written);
}

Status write_all(const ByteWriter& write_some, int fd, const std::uint8_t* data, std::size_t size,
                 int wait_ms, const std::string& what, std::size_t* written) {
  std::size_t unused = 0;
  std::size_t& done = written != nullptr ? *written : unused;  // progress, also on failure
  done = 0;
  int waited_ms = 0;
  while (done < size) {
    const ssize_t n = write_some(data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      return make_error(ErrorCode::kIo, what + ": write failed: " + errno_text(errno));
    }
    // The driver's buffer is full: wait for room, in slices, within the budget.
    if (waited_ms >= wait_ms) {
      return make_error(ErrorCode::kTimeout, what + ": output buffer full, " +
                                                 std::to_string(size - done) + " of " +
                                                 std::to_string(size) + " bytes not sent");
    }
    pollfd p{fd, POLLOUT, 0};
    const int slice_ms = 10;
    ::poll(&p, 1, slice_ms);
    waited_ms += slice_ms;
  }
  return ok_status();
}

}  // namespace serial_io

}  // namespace vtol
