// PX4 SITL (its built-in SIH physics) as the simulator's vehicle and flight controller: the
// process, and the wire between it and the daemon.
//
// Process: a fresh working directory per run holding a private bin/ (the px4 binary and its
// px4-<module> command links, which rcS calls by name: a package copied without its symbolic
// links — as ../shared/px4-sitl is on this machine, each link a 3-byte file — fails every
// `px4-param` with "Permission denied" otherwise) and etc/ linked to the package's ROMFS. The
// instance number N (ports 14580+N …, MAVLink system id N+1) is the first of 1–9 whose lock file
// /tmp/vtolpilot-px4-N.lock we can flock and whose ports are free, so parallel runs never
// collide. Started as the package's run script does (bin/px4 -d -i N -w DIR -s rcS etc), in its
// own process group, ULog off; ready when its console says "Ready for takeoff"; stopped with
// SIGTERM to the group (PX4 exits cleanly), SIGKILL after 10 s.
//
// Wire (Px4Relay): a thread between two UDP sockets on 127.0.0.1 — one the daemon's udp link
// talks to (the peer is whoever sent last, as with mavlink-router), one sending to PX4's
// offboard port 14580+N (PX4 answers the sender) — forwarding every datagram at once, both ways,
// unless the scenario's link loss is on. It reads what PX4 sends for the world: the
// HIL_STATE_QUATERNION ground truth (each stamped on arrival), the HEARTBEAT (armed, mode),
// EXTENDED_SYS_STATE, COMMAND_ACKs and STATUSTEXTs. It also speaks for the ground station
// (system 255, component 190): a 1 Hz HEARTBEAT, so that PX4 learns the address at once, and the
// commands the scenario sends to PX4 or, as PX4 would relay them, to the daemon.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/link/mavlink.hpp"

namespace vtol {

struct Px4SitlOptions {
  std::string dir = "../shared/px4-sitl";  // the package: bin/px4 and etc/
  TimeUs boot_timeout_us = 60 * kUsPerSecond;
  TimeUs setup_timeout_us = 90 * kUsPerSecond;  // landing: take-off to the start height
  std::string params;  // extra PX4 parameters at boot, "NAME=VALUE NAME=VALUE"
  bool keep_workdir = false;
};
void describe(config::Schema& s, Px4SitlOptions& o);

class Px4Process {
 public:
  // Starts an instance and waits until it is ready for take-off (or the boot timeout). A PX4
  // that exits during its boot is started once more (one in about 30 did on this machine, with
  // nothing on its console); the error says how each attempt ended.
  static Expected<std::unique_ptr<Px4Process>> start(const Px4SitlOptions& options,
                                                     const std::vector<std::string>& params);
  ~Px4Process();  // stop()
  Px4Process(const Px4Process&) = delete;
  Px4Process& operator=(const Px4Process&) = delete;

  int instance() const { return instance_; }
  int system_id() const { return instance_ + 1; }
  int offboard_port() const { return 14580 + instance_; }
  const std::string& workdir() const { return workdir_; }
  // Alive: not reaped, or (not ours to wait for) still signallable. Records how it ended.
  bool running();
  // The last lines of its console, for error messages.
  std::string console_tail(int lines) const;
  void stop();

 private:
  // Ends the process (SIGTERM, then SIGKILL) and removes what a killed PX4 leaves in /tmp.
  void stop_process();
  Px4Process() = default;
  // Forks PX4 on this instance and waits for "Ready for takeoff".
  Status boot(const Px4SitlOptions& options, const std::vector<std::string>& params);
  // "exit code N" / "killed by signal N" once reaped, else "running".
  std::string how_it_ended() const;
  int instance_ = -1;
  int lock_fd_ = -1;
  int pid_ = -1;
  std::optional<int> wait_status_;  // waitpid's status once reaped
  std::string workdir_;
  bool keep_workdir_ = false;
};

// What the relay read of PX4 and the ground truth it streams.
struct Px4Truth {
  TimeUs t_rx_us = 0;  // arrival, on the monotonic clock
  mavlink::HilStateQuaternion state;
};
struct Px4Status {
  std::optional<mavlink::Heartbeat> heartbeat;
  std::optional<Px4Truth> last_truth;
  std::optional<mavlink::LocalPositionNed> local_position;  // PX4's estimate (EKF2), the newest
  std::optional<std::uint8_t> landed_state;
  std::uint64_t frames_from_px4 = 0, frames_from_daemon = 0;
  std::uint64_t datagrams_dropped = 0;  // link loss
};

class Px4Relay {
 public:
  static Expected<std::unique_ptr<Px4Relay>> open(int px4_port, int px4_system_id);
  ~Px4Relay();
  Px4Relay(const Px4Relay&) = delete;
  Px4Relay& operator=(const Px4Relay&) = delete;

  int daemon_port() const { return daemon_port_; }  // where the daemon's udp link sends
  void set_link_down(bool down) { link_down_ = down; }

  // Ground truth samples received at or before now, oldest first (the last 4 s).
  std::deque<Px4Truth> truth() const;
  Px4Status status() const;
  // COMMAND_ACKs to the ground station since the last call, and STATUSTEXTs.
  std::vector<mavlink::CommandAck> take_gcs_acks();
  std::vector<std::string> take_statustexts();

  // As the ground station: a COMMAND_LONG to PX4, or to the daemon (as PX4 would forward it).
  void command_px4(std::uint16_t command, const std::array<float, 7>& params);
  void command_daemon(std::uint8_t system_id, std::uint8_t component_id, std::uint16_t command,
                      const std::array<float, 7>& params);

 private:
  Px4Relay() = default;
  void run();
  void from_px4(const std::uint8_t* data, std::size_t n, TimeUs t_rx_us);
  void send_to_px4(const std::vector<std::uint8_t>& bytes);
  void send_to_daemon(const std::vector<std::uint8_t>& bytes);

  int px4_fd_ = -1, daemon_fd_ = -1, wake_fd_ = -1;
  int px4_port_ = 0, daemon_port_ = 0;
  int px4_system_id_ = 1;
  std::atomic<bool> link_down_{false};
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::optional<std::vector<std::uint8_t>> daemon_addr_;  // sockaddr_in of the daemon
  mavlink::Parser parser_;
  mavlink::Encoder gcs_{255, 190};
  std::deque<Px4Truth> truth_;
  Px4Status status_;
  std::vector<mavlink::CommandAck> acks_;
  std::vector<std::string> texts_;
  std::thread thread_;
};

}  // namespace vtol
