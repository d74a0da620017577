// The SerialLink backends behind make_serial_link(): a real UART (LibSerial), a pseudo-terminal
// for simulators/MAVProxy, and .tlog replay. Declared here so tests and tools can reach their
// extra accessors; the loop only sees vtol::SerialLink.
#pragma once

#include <cstddef>
#include <cstdint>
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
// A thread that waits on a non-blocking fd (poll) and reads its bytes the moment they come,
// each chunk stamped on the monotonic clock — the loop's live clock — before the read: the loop
// spends most of a tick blocked on the camera, and a message stamped at the tick that reads it
// is up to a tick late (issue 11). take() hands over what the thread read, then reads whatever
// is left on the fd itself, both under one lock so the bytes keep their order. A stamp later
// than the caller's now or over a second older (the caller runs on another clock, as tests
// do) is replaced by now.
class StampedReader {
 public:
  StampedReader(int fd, std::string what);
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

namespace serial_io {
// Shared fd helpers of the backends. Appends all bytes readable now (non-blocking fd).
Expected<std::size_t> read_available(int fd, std::vector<std::uint8_t>& out,
                                     const std::string& what);
// Writes all bytes, polling for room for at most wait_ms in total; *written (if given) says how
// many went out, also on failure.
Status write_all(int fd, const std::uint8_t* data, std::size_t size, int wait_ms,
                 const std::string& what, std::size_t* written = nullptr);
std::string errno_text(int err);
}  // namespace serial_io

}  // namespace vtol
