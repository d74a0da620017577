// What we know of the flight controller from its MAVLink stream, and what we send it. Pure:
// frames and times in, frames out; the loop does the I/O.
//
// Listening: only the configured flight controller (system and component id). Its heartbeat
// tells whether the link is alive; ATTITUDE and LOCAL_POSITION_NED go into short histories
// stamped on our clock — through the TIMESYNC offset when one is known, else at arrival minus
// an assumed latency — so that each frame is fused with the state at its exposure time. We
// answer its TIMESYNC requests and run our own exchange to estimate the offset.
//
// Sending: our HEARTBEAT, STATUSTEXTs, TIMESYNC, and — each selectable in <mavlink> —
// LANDING_TARGET (PX4 or ArduPilot form), DISTANCE_SENSOR, SET_POSITION_TARGET_LOCAL_NED and
// COMMAND_LONG, queued by the loop and encoded at the next poll.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/core/time.hpp"
#include "vtolpilot/link/autopilot_modes.hpp"
#include "vtolpilot/link/link_options.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/link/timesync.hpp"
#include "vtolpilot/state/fc_state.hpp"
#include "vtolpilot/state/history.hpp"
#include "vtolpilot/state/pad_target.hpp"

namespace vtol {

using LinkParserStats = mavlink::ParserStats;

struct FcLinkCounters {
  std::uint64_t frames_from_fc = 0;
  std::uint64_t frames_ignored = 0;  // from another system/component than the configured FC
  std::uint64_t heartbeats = 0;
  std::uint64_t attitudes = 0;
  std::uint64_t local_positions = 0;
  std::uint64_t timesync_answered = 0;  // the FC's requests we answered
  std::uint64_t frames_sent = 0;
  std::uint64_t landing_targets = 0;
  std::uint64_t landing_targets_unsent = 0;  // PX4 form without a local position to put it in
  std::uint64_t command_acks = 0;            // the FC's answers to our commands
  std::uint64_t companion_commands = 0;      // COMMAND_LONGs addressed to us
};

// A COMMAND_LONG addressed to us (the companion) by anyone on the link — a ground station's
// NAV_LAND relayed by the flight controller, say. The loop decides and answers it.
struct CompanionCommand {
  TimeUs t_us = 0;
  mavlink::CommandLong command;
  std::uint8_t from_system = 0;
  std::uint8_t from_component = 0;
};

// A landing or take-off asked of us (NAV_LAND 21 / NAV_TAKEOFF 22), with what it carried.
enum class RequestKind { kLand, kTakeoff };
struct CompanionRequest {
  RequestKind kind = RequestKind::kLand;
  std::optional<Eigen::Vector2d> lat_lon_deg;  // NAV_LAND param5/param6, when given (not 0, 0)
  std::optional<double> altitude_m;            // param7, when finite
  CompanionCommand command;                    // who asked, to answer
};
enum class RequestAnswer { kAccepted, kDenied, kCancelled };

// The flight controller's altitude, for the height filter (up positive, metres, on our clock).
struct FcAltitude {
  TimeUs t_us = 0;
  double altitude_m = 0.0;  // ALTITUDE.altitude_local, else GLOBAL_POSITION_INT.relative_alt
};

class FcLink {
 public:
  explicit FcLink(const MavlinkOptions& options);

  // Bytes read from the link at now_us: parsed, each whole frame handed to `record` (its raw
  // bytes, when given) and then taken in by on_frame.
  void receive(const std::vector<std::uint8_t>& bytes, TimeUs now_us,
               const std::function<void(const std::vector<std::uint8_t>&)>& record = {});
  // One frame received at now_us. Only the configured flight controller is listened to.
  void on_frame(const mavlink::Frame& frame, TimeUs now_us);
  const mavlink::ParserStats& parser_stats() const { return parser_.stats(); }

  // True while the FC's heartbeat is younger than the link timeout.
  bool alive(TimeUs now_us) const;
  std::optional<TimeUs> heartbeat_age_us(TimeUs now_us) const;
  const std::optional<mavlink::Heartbeat>& fc_heartbeat() const { return fc_heartbeat_; }
  // The state at t_us on our clock (e.g. a frame's exposure), interpolated; nullopt outside
  // the history.
  std::optional<AttitudeSample> attitude_at(TimeUs t_us) const { return attitude_.at(t_us); }
  std::optional<LocalPositionSample> local_position_at(TimeUs t_us) const {
    return local_position_.at(t_us);
  }
  const std::optional<FcAltitude>& altitude() const { return altitude_; }
  const std::optional<mavlink::CommandAck>& last_command_ack() const { return command_ack_; }
  mavlink::Autopilot autopilot() const {
    return fc_heartbeat_ ? mavlink::autopilot_of(*fc_heartbeat_) : mavlink::Autopilot::kUnknown;
  }
  // EXTENDED_SYS_STATE.landed_state while younger than the link timeout.
  std::optional<std::uint8_t> landed_state(TimeUs now_us) const;
  // A latitude/longitude (degrees) as local NED north/east, by the flat-earth offset from the
  // FC's latest GLOBAL_POSITION_INT and its local position at the same time; nullopt without them.
  std::optional<Eigen::Vector2d> global_to_local_ne(double lat_deg, double lon_deg) const;
  // The commands addressed to us since the last call.
  std::vector<CompanionCommand> take_companion_commands();
  void queue_command_ack(const CompanionCommand& to, std::uint8_t result);

  // ---- Typed: what the flight logic reads and asks, with no MAVLink in the caller ----
  // What the FC says of itself now; command_denied when it refused the arm, disarm or mode
  // command we sent (its COMMAND_ACK since the last call).
  FcState fc_state(TimeUs now_us);
  // Its land detector says on the ground, or it is disarmed.
  bool on_ground_or_disarmed(TimeUs now_us) const;
  // The landings and take-offs asked of us since the last call, oldest first. The newest
  // replaces `pending` (a request not yet answered), which is answered cancelled; any other
  // command addressed to us is answered unsupported. Answers go out in the commands' order.
  std::vector<CompanionRequest> take_requests(std::optional<CompanionRequest>& pending);
  void answer(const CompanionRequest& request, RequestAnswer answer);
  // Asks for the mode that takes our setpoints (PX4 OFFBOARD, ArduPilot GUIDED), remembering
  // the pilot's mode; arms or disarms; hands back to the remembered mode, or to the FC's
  // position hold when there was none.
  void request_control();
  void arm(bool on);
  void hand_back();
  const TimesyncEstimator& timesync() const { return timesync_; }
  const FcLinkCounters& counters() const { return counters_; }

  void queue_statustext(std::uint8_t severity, const std::string& text);
  // The pad seen in the frame exposed at t_capture_us, in the configured form.
  void queue_landing_target(const PadTarget& target, TimeUs t_capture_us, TimeUs now_us);
  // The fused height above ground measured at t_us.
  void queue_distance_sensor(double height_m, double min_m, double max_m, TimeUs t_us,
                             TimeUs now_us);
  // A desired position (and heading) in local NED: velocity, acceleration and yaw rate ignored.
  void queue_setpoint(const Eigen::Vector3d& p_ned_m, double yaw_rad, TimeUs now_us);
  void queue_command(std::uint16_t command, const std::array<float, 7>& params);

  // Encoded frames due now: our HEARTBEAT (reporting mav_state) at its rate, a TIMESYNC request
  // when due, answers and everything queued.
  // While `engaged` the HEARTBEAT says MAV_STATE_ACTIVE whatever mav_state is.
  std::vector<std::vector<std::uint8_t>> poll(TimeUs now_us, std::uint8_t mav_state,
                                              bool engaged = false);

 private:
  // A flight-controller time_boot_ms on our clock.
  TimeUs local_time_us(std::uint32_t time_boot_ms, TimeUs now_us) const;
  // Our time (µs) as the FC's clock would show it, when the offset is known, else ours.
  TimeUs fc_time_us(TimeUs t_us, TimeUs now_us) const;
  std::uint32_t fc_time_boot_ms(TimeUs now_us) const;
  // Queued as payloads and encoded at poll, so that sequence numbers follow the sending order.
  template <class Message>
  void queue(const Message& m) {
    outbox_.push_back(Outgoing{Message::kId, mavlink::pack(m)});
  }
  struct Outgoing {
    std::uint32_t id;
    std::vector<std::uint8_t> payload;
  };

  MavlinkOptions options_;
  mavlink::Encoder encoder_;
  TimesyncEstimator timesync_;
  std::optional<TimeUs> last_heartbeat_us_;
  std::optional<mavlink::Heartbeat> fc_heartbeat_;
  TimeHistory<AttitudeSample> attitude_;
  TimeHistory<LocalPositionSample> local_position_;
  bool history_synced_ = false;  // the histories' stamps came through the TIMESYNC offset
  std::optional<FcAltitude> altitude_;
  std::optional<mavlink::CommandAck> command_ack_;
  std::optional<std::pair<TimeUs, std::uint8_t>> landed_state_;
  struct GlobalFix {
    TimeUs t_us = 0;
    double lat_deg = 0.0, lon_deg = 0.0;
  };
  std::optional<GlobalFix> global_;
  std::vector<CompanionCommand> companion_commands_;
  std::optional<TimeUs> next_heartbeat_us_;
  std::deque<Outgoing> outbox_;
  std::uint16_t statustext_id_ = 0;  // of the last chunked STATUSTEXT
  FcLinkCounters counters_;
  mavlink::Parser parser_;
  std::vector<mavlink::Frame> rx_frames_;
  std::uint64_t acks_seen_ = 0;
  // The FC's mode when we asked for control: where a hand-back returns it to.
  std::optional<std::uint32_t> hand_back_mode_;
};

}  // namespace vtol
