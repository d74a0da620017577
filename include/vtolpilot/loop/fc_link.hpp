// What we know of the flight controller from its MAVLink stream, and what we send it. Pure:
// frames and times in, frames out; the loop does the I/O.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "vtolpilot/core/time.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/loop/options.hpp"

namespace vtol {

struct FcLinkCounters {
  std::uint64_t frames_from_fc = 0;
  std::uint64_t frames_ignored = 0;  // from another system/component than the configured FC
  std::uint64_t heartbeats = 0;
  std::uint64_t frames_sent = 0;
};

class FcLink {
 public:
  explicit FcLink(const MavlinkOptions& options);

  // One frame received at now_us. Only the configured flight controller is listened to.
  void on_frame(const mavlink::Frame& frame, TimeUs now_us);

  // True while the FC's heartbeat is younger than the link timeout.
  bool alive(TimeUs now_us) const;
  std::optional<TimeUs> heartbeat_age_us(TimeUs now_us) const;
  const std::optional<mavlink::Heartbeat>& fc_heartbeat() const { return fc_heartbeat_; }
  const std::optional<mavlink::Attitude>& attitude() const { return attitude_; }
  const FcLinkCounters& counters() const { return counters_; }

  void queue_statustext(std::uint8_t severity, const std::string& text);

  // Encoded frames due now: our HEARTBEAT (reporting mav_state) at its rate, queued texts.
  std::vector<std::vector<std::uint8_t>> poll(TimeUs now_us, std::uint8_t mav_state);

 private:
  MavlinkOptions options_;
  mavlink::Encoder encoder_;
  std::optional<TimeUs> last_heartbeat_us_;
  std::optional<mavlink::Heartbeat> fc_heartbeat_;
  std::optional<mavlink::Attitude> attitude_;
  std::optional<TimeUs> next_heartbeat_us_;
  std::deque<mavlink::Statustext> outbox_;
  FcLinkCounters counters_;
};

}  // namespace vtol
