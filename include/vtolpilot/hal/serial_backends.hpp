// The SerialLink backends behind make_serial_link(): a real UART (LibSerial), UDP and TCP
// (an FC on Ethernet, PX4 SITL, mavlink-router), a pseudo-terminal for simulators/MAVProxy, and
// .tlog replay. Declared here so tests and tools can reach their
// extra accessors; the loop only sees vtol::SerialLink.
#pragma once

#include <netinet/in.h>
#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_link.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace LibSerial {
class SerialPort;
}

namespace vtol {

namespace serial_io {
// Reads one chunk of what a non-blocking fd holds now into out, stamped t_us (a byte stream:
// every byte available; a datagram socket: one datagram) and returns its size, 0 when nothing
// is there (nothing is appended then).
using ChunkReader = std::function<Expected<std::size_t>(TimeUs t_us, std::vector<TimedBytes>& out)>;

// A thread that waits on a non-blocking fd (poll) and reads its bytes the moment they come,
// each chunk stamped on the monotonic clock — the loop's live clock — before the read: the loop
// spends most of a tick blocked on the camera, and a message stamped at the tick that reads it
// is up to a tick late (issue 11). take() hands over what the thread read, then reads whatever
// is left on the fd itself, both under one lock so the bytes keep their order. A stamp later
// than the caller's now or over a second older (the caller runs on another clock, as tests
// do) is replaced by now. The reads go through a ChunkReader: by default read(2) of all that
// is available; a socket backend passes its own (recvfrom, one datagram a chunk).
class StampedReader {
 public:
  StampedReader(int fd, std::string what);
  StampedReader(int fd, std::string what, ChunkReader read_chunk);
  ~StampedReader();  // stops and joins the thread; the fd stays open (the backend owns it)
  StampedReader(const StampedReader&) = delete;
  StampedReader& operator=(const StampedReader&) = delete;

  Status start();
  void stop();
  Expected<std::size_t> take(TimeUs now_us, std::vector<TimedBytes>& out);
  std::size_t chunks_waiting();  // read by the thread, not taken yet

 private:
  void run();

  int fd_;
  std::string what_;
  ChunkReader read_chunk_;
  MonotonicClock clock_;
  int wake_fd_ = -1;  // eventfd: stop() wakes the thread's poll through it
  std::mutex mutex_;
  std::vector<TimedBytes> chunks_;  // read by the thread, not taken yet
  std::optional<Error> error_;      // the thread's first read error, reported by take()
  std::thread thread_;
};
}  // namespace serial_io

// The baud rates the "serial" backend accepts: 9600, 19200, 38400, 57600, 115200, 230400,
// 460800, 921600.
bool is_standard_baud(int baud);
const std::vector<int>& standard_bauds();

HealthOptions serial_health_options(const SerialOptions& options);

// type="serial": a real port opened with LibSerial, raw 8N1, no flow control.
class LibSerialLink final : public SerialLink {
 public:
  explicit LibSerialLink(const SerialOptions& options);
  ~LibSerialLink() override;

  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override;
  // Chunks stamped by the reader thread when their bytes came in.
  Expected<std::size_t> read_timed(TimeUs now_us, std::vector<TimedBytes>& out) override;
  // Writes every byte, waiting at most ~100 ms for room in the driver's buffer.
  Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) override;

 protected:
  Status do_open() override;

 private:
  SerialOptions options_;
  std::unique_ptr<LibSerial::SerialPort> port_;
  std::unique_ptr<serial_io::StampedReader> reader_;
};

// type="pty": a pseudo-terminal pair; the slave end is linked at options.device for an
// external flight controller simulator or MAVProxy. I/O is on the master end, non-blocking.
class PtySerialLink final : public SerialLink {
 public:
  explicit PtySerialLink(const SerialOptions& options);
  ~PtySerialLink() override;  // closes both ends and removes the symlink it made

  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override;
  // Chunks stamped by the reader thread when their bytes came in.
  Expected<std::size_t> read_timed(TimeUs now_us, std::vector<TimedBytes>& out) override;
  // Never blocks: if nobody drains the slave end, the stale unread bytes are discarded first
  // (as a UART with no listener would lose them).
  Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) override;

  // /dev/pts/N once open, else empty.
  const std::string& slave_path() const { return slave_path_; }
  // The symlink made at options.device (empty when device is empty).
  const std::string& link_path() const { return link_path_; }
  // Chunks its reader thread has read and stamped, not yet taken (0 without the thread).
  std::size_t stamped_chunks_waiting() { return reader_ ? reader_->chunks_waiting() : 0; }

 protected:
  Status do_open() override;

 private:
  SerialOptions options_;
  int master_fd_ = -1;
  int slave_fd_ = -1;  // kept open so the master never sees a hang-up between peers
  std::string slave_path_;
  std::string link_path_;
  std::unique_ptr<serial_io::StampedReader> reader_;
};

// type="tlog": replays the frames a recorded flight.tlog holds from options.replay_system_id
// (and options.replay_component_id unless 0), each once its time on the recording's monotonic
// clock (t_epoch - options.tlog_epoch_offset_us) is due; read_timed gives each frame its
// recorded time, so that a replay (of a third-party tlog too) arrives as on the live link.
// Writes are accepted and discarded.
class TlogReplayLink final : public SerialLink {
 public:
  explicit TlogReplayLink(const SerialOptions& options);

  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override;
  Expected<std::size_t> read_timed(TimeUs now_us, std::vector<TimedBytes>& out) override;
  Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) override;

  std::uint64_t frames_delivered() const { return frames_delivered_; }
  std::uint64_t bytes_discarded() const { return bytes_discarded_; }
  std::uint64_t writes_discarded() const { return writes_discarded_; }
  bool finished() const { return finished_; }  // past the last record
  bool recording_ended(TimeUs /*now_us*/) const override { return finished_; }

 protected:
  Status do_open() override;

 private:
  SerialOptions options_;
  std::optional<mavlink::TlogReader> reader_;
  std::optional<mavlink::TlogRecord> pending_;  // read ahead, not yet due
  bool finished_ = false;
  std::uint64_t frames_delivered_ = 0;
  std::uint64_t bytes_discarded_ = 0;
  std::uint64_t writes_discarded_ = 0;
};

// type="udp": MAVLink over UDP, each datagram one chunk stamped at its arrival by the reader
// thread. Bound to local_address:local_port (port 0: a free one, see local_port()). With a
// remote the socket is connected to it: writes go there, only its datagrams are read, and an
// ICMP port-unreachable (ECONNREFUSED: the FC is not up yet) is counted, not a failure. Without
// one it is a server: writes go to the sender of the latest datagram, and are dropped (counted)
// until one came. Writes never block: a full send buffer drops the datagram (counted).
class UdpSerialLink final : public SerialLink {
 public:
  explicit UdpSerialLink(const SerialOptions& options);
  ~UdpSerialLink() override;

  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override;
  Expected<std::size_t> read_timed(TimeUs now_us, std::vector<TimedBytes>& out) override;
  // One datagram per write (FcLink writes one frame at a time).
  Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) override;

  // The port bound once open (the one the kernel picked for local_port 0), else 0.
  int local_port() const { return local_port_; }
  // Where writes go now: the remote, or the latest sender; empty before either is known.
  std::optional<sockaddr_in> peer();
  std::uint64_t writes_without_peer() const { return writes_without_peer_; }
  std::uint64_t writes_dropped() const { return writes_dropped_; }
  std::uint64_t refused() const { return refused_; }  // ICMP port-unreachable seen
  std::size_t stamped_chunks_waiting() { return reader_ ? reader_->chunks_waiting() : 0; }

 protected:
  Status do_open() override;

 private:
  // The reader's ChunkReader: one datagram, its sender remembered as the peer (server).
  Expected<std::size_t> read_datagram(TimeUs t_us, std::vector<TimedBytes>& out);

  SerialOptions options_;
  int fd_ = -1;
  int local_port_ = 0;
  bool connected_ = false;  // a remote was given: the socket is connected to it
  std::mutex peer_mutex_;   // the reader thread learns the peer, the loop sends to it
  std::optional<sockaddr_in> peer_;
  std::atomic<std::uint64_t> refused_{0};
  std::uint64_t writes_without_peer_ = 0;
  std::uint64_t writes_dropped_ = 0;
  std::vector<std::uint8_t> rx_buffer_;  // read_datagram's, used under the reader's lock
  std::unique_ptr<serial_io::StampedReader> reader_;  // kept without its thread too
};

// type="tcp": MAVLink over one TCP connection, read by a reader thread per connection (chunks
// stamped at arrival). The link stays open while there is no connection: the client and the
// server below work towards one inside read_timed()/write() without blocking; meanwhile reads
// give nothing and writes are dropped (counted) — neither is a failure, the health record's
// timeout tells that the FC is silent. A write that cannot go out within 100 ms closes the
// connection (a frame cut in two would garble the stream anyway).
class TcpSerialLink : public SerialLink {
 public:
  ~TcpSerialLink() override;

  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override;
  Expected<std::size_t> read_timed(TimeUs now_us, std::vector<TimedBytes>& out) override;
  Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) override;

  bool connected() const { return conn_fd_ >= 0; }
  std::uint64_t connections() const { return connections_; }  // made (client), taken (server)
  std::uint64_t connections_lost() const { return connections_lost_; }
  std::uint64_t writes_dropped() const { return writes_dropped_; }
  const std::string& last_drop_reason() const { return last_drop_reason_; }
  std::size_t stamped_chunks_waiting() { return reader_ ? reader_->chunks_waiting() : 0; }

 protected:
  TcpSerialLink(const std::string& name, const SerialOptions& options);
  // Works towards a connection without blocking (connect or accept), calling adopt() for one.
  virtual void service() = 0;
  // Takes a connected socket as the connection, closing the one before (if any).
  void adopt(int fd);
  // Closes the connection (counted as lost), then tells the subclass.
  void drop(const std::string& why);
  virtual void on_dropped() {}
  // Resolves options_.address:port into address_.
  Status resolve_address();

  SerialOptions options_;
  sockaddr_in address_{};  // resolved by do_open

 private:
  void close_connection();

  int conn_fd_ = -1;
  std::unique_ptr<serial_io::StampedReader> reader_;
  std::uint64_t connections_ = 0;
  std::uint64_t connections_lost_ = 0;
  std::uint64_t writes_dropped_ = 0;
  std::string last_drop_reason_;
};

// mode="client": connects to address:port with a non-blocking connect; after a failed attempt
// or a lost connection it tries again after a back-off of 0.1 s, doubling up to 2 s (on the
// monotonic clock), reset once connected.
class TcpClientLink final : public TcpSerialLink {
 public:
  explicit TcpClientLink(const SerialOptions& options);
  ~TcpClientLink() override;

  std::uint64_t connect_failures() const { return connect_failures_; }
  const std::string& last_connect_error() const { return last_connect_error_; }

  static constexpr TimeUs kMinBackoff_us = 100'000;
  static constexpr TimeUs kMaxBackoff_us = 2'000'000;

 protected:
  Status do_open() override;
  void service() override;
  void on_dropped() override;

 private:
  void start_attempt(TimeUs now_us);
  void attempt_failed(TimeUs now_us, const std::string& why);

  MonotonicClock clock_;
  int pending_fd_ = -1;  // a connect in progress
  TimeUs next_attempt_us_ = 0;
  TimeUs backoff_us_ = kMinBackoff_us;
  std::uint64_t connect_failures_ = 0;
  std::string last_connect_error_;
};

// mode="server": listens on address:port (0: a free one, see local_port()) and takes one
// client; a newer connection replaces the older (the FC or router restarted, its old
// connection may not have closed yet).
class TcpServerLink final : public TcpSerialLink {
 public:
  explicit TcpServerLink(const SerialOptions& options);
  ~TcpServerLink() override;

  int local_port() const { return local_port_; }  // the bound port once open, else 0

 protected:
  Status do_open() override;
  void service() override;

 private:
  int listen_fd_ = -1;
  int local_port_ = 0;
};

namespace serial_io {
// Shared fd helpers of the backends. Appends all bytes readable now (non-blocking fd).
Expected<std::size_t> read_available(int fd, std::vector<std::uint8_t>& out,
                                     const std::string& what);
// Writes all bytes, polling for room for at most wait_ms in total; *written (if given) says how
// many went out, also on failure.
Status write_all(int fd, const std::uint8_t* data, std::size_t size, int wait_ms,
                 const std::string& what, std::size_t* written = nullptr);
// The same through write_some (a write(2) of part of the bytes: a socket's send with
// MSG_NOSIGNAL, so that a closed peer is an error and not SIGPIPE).
using ByteWriter = std::function<ssize_t(const std::uint8_t* data, std::size_t size)>;
Status write_all(const ByteWriter& write_some, int fd, const std::uint8_t* data, std::size_t size,
                 int wait_ms, const std::string& what, std::size_t* written = nullptr);
std::string errno_text(int err);

// IPv4 socket helpers of the udp and tcp backends.
// host (a dotted address or a name, resolved once) and port as a socket address.
Expected<sockaddr_in> resolve_ipv4(const std::string& host, int port, const std::string& what);
std::string to_text(const sockaddr_in& address);  // "a.b.c.d:port"
// A non-blocking, close-on-exec socket (SOCK_DGRAM or SOCK_STREAM).
Expected<int> open_socket(int type, const std::string& what);
// The port a socket is bound to (0 if it cannot tell).
int bound_port(int fd);
}  // namespace serial_io

}  // namespace vtol
