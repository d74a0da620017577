// The SerialLink backends behind make_serial_link(): a real UART (LibSerial), a pseudo-terminal
// for simulators/MAVProxy, and .tlog replay. Declared here so tests and tools can reach their
// extra accessors; the loop only sees vtol::SerialLink.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_link.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace LibSerial {
class SerialPort;
}

namespace vtol {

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
  // Writes every byte, waiting at most ~100 ms for room in the driver's buffer.
  Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) override;

 protected:
  Status do_open() override;

 private:
  SerialOptions options_;
  std::unique_ptr<LibSerial::SerialPort> port_;
};

// type="pty": a pseudo-terminal pair; the slave end is linked at options.device for an
// external flight controller simulator or MAVProxy. I/O is on the master end, non-blocking.
class PtySerialLink final : public SerialLink {
 public:
  explicit PtySerialLink(const SerialOptions& options);
  ~PtySerialLink() override;  // closes both ends and removes the symlink it made

  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override;
  // Never blocks: if nobody drains the slave end, the stale unread bytes are discarded first
  // (as a UART with no listener would lose them).
  Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) override;

  // /dev/pts/N once open, else empty.
  const std::string& slave_path() const { return slave_path_; }
  // The symlink made at options.device (empty when device is empty).
  const std::string& link_path() const { return link_path_; }

 protected:
  Status do_open() override;

 private:
  SerialOptions options_;
  int master_fd_ = -1;
  int slave_fd_ = -1;  // kept open so the master never sees a hang-up between peers
  std::string slave_path_;
  std::string link_path_;
};

// type="tlog": replays the frames a recorded flight.tlog holds from options.replay_system_id
// (and options.replay_component_id unless 0), each once its time on the recording's monotonic
// clock (t_epoch - options.tlog_epoch_offset_us) is due. Writes are accepted and discarded.
class TlogReplayLink final : public SerialLink {
 public:
  explicit TlogReplayLink(const SerialOptions& options);

  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override;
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
