// What we know of the flight controller from its MAVLink stream, and what we send it. Pure:
// frames and times in, frames out; the loop does the I/O.
//
// Listening: only the configured flight controller (system and component id). The link is alive
// while its frames come (link_timeout) and its HEARTBEAT does (heartbeat_timeout: mode and
// arming are known only from it, so a lossy link that lets telemetry through but no heartbeat
// for that long is lost too). Its mode is its newest HEARTBEAT's, or the one it accepted
// (COMMAND_ACK to our DO_SET_MODE) after that heartbeat, until the next; ATTITUDE and
// LOCAL_POSITION_NED go into short histories kept on the FC's own clock (their time_boot_ms), and a
// query on our clock (a frame's exposure) is put on the FC's through ClockSync: the offset and skew
// from every FC stamp against the arrival time of its bytes (minimum delay), bounded by our
// TIMESYNC exchange when the FC answers it. So a change of what the offset is known from never
// restarts the histories; only a new FC clock (a reboot) does. We answer the FC's TIMESYNC
// requests.
//
// Clocks of what we send: LANDING_TARGET.time_usec is the exposure on OUR clock, whatever the
// sync state — PX4 puts it on its own through the TIMESYNC exchange it runs with us (we answer
// with our clock; until it has converged it takes the arrival time), ArduPilot ignores it.
// DISTANCE_SENSOR and SET_POSITION_TARGET_LOCAL_NED time_boot_ms are on the FC's clock.
//
// Sending: our HEARTBEAT, STATUSTEXTs, TIMESYNC, and — each selectable in <mavlink> —
// LANDING_TARGET (PX4 or ArduPilot form, or `auto`: the form of the stack the FC's HEARTBEAT
// names), DISTANCE_SENSOR, SET_POSITION_TARGET_LOCAL_NED and COMMAND_LONG, queued by the loop
// and encoded at the next poll.
//
// COMMAND_ACK rule: an ACK is ours only when it comes from the FC, its target_system and
// target_component (MAVLink 2 extensions) are exactly our ids, and its command is one we sent
// and still await. 0 / absent targets count as "not addressed", not as ours: PX4 sends every
// ACK on every link (those to the ground station too), so an unaddressed ACK could be anyone's;
// a stack that never fills the targets loses only the early refusal, the flight logic's
// timeouts still end the manoeuvre. A final answer (anything but IN_PROGRESS) ends the wait, so
// PX4's second ACK of a mode change, or a late duplicate, is ignored and counts once.
//
// Signing (<mavlink><signing>, mavlink_signing.hpp): every frame parsed from the link is judged
// before it is recorded or read (a refused one is neither, only counted); every frame we send
// is signed in modes sign and require. Signing times come from a Unix clock, injected (the
// real-time clock by default): the monotonic loop time cannot say how old a stamp is.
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
#include "vtolpilot/core/timed_bytes.hpp"
#include "vtolpilot/link/autopilot_modes.hpp"
#include "vtolpilot/link/clock_sync.hpp"
#include "vtolpilot/link/link_options.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/link/mavlink_signing.hpp"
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
  std::uint64_t command_acks_ignored = 0;    // addressed to someone else, or not awaited
  std::uint64_t companion_commands = 0;      // COMMAND_LONGs addressed to us
  std::uint64_t local_frame_resets = 0;      // jumps of LOCAL_POSITION_NED (local_jump)
  std::uint64_t mode_changes = 0;            // heartbeats with another custom_mode than before
};

// A COMMAND_LONG addressed to us (the companion) by anyone on the link — a ground station's
// NAV_LAND relayed by the flight controller, say. The loop decides and answers it.
struct CompanionCommand {
  TimeUs t_us = 0;
  mavlink::CommandLong command;
  std::uint8_t from_system = 0;
  std::uint8_t from_component = 0;
};

// A landing, take-off or terrain-following mission asked of us (NAV_LAND 21 / NAV_TAKEOFF 22 /
// MISSION_START 300), with what it carried.
enum class RequestKind { kLand, kTakeoff, kFollow };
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

// The flight controller's own downward rangefinder (DISTANCE_SENSOR, orientation PITCH_270: a
// laser altimeter, say), on our clock.
struct FcRange {
  TimeUs t_us = 0;
  double distance_m = 0.0;  // along the sensor's axis (body down)
  double min_m = 0.0, max_m = 0.0;
  std::uint8_t type = 0;        // MAV_DISTANCE_SENSOR
  double covariance_m2 = -1.0;  // < 0: unknown
};

// How old the FC's state is at one of our times (a frame's exposure), and how well its clock is
// known: the loop's latency budget.
struct FcTiming {
  std::optional<ClockEstimate> clock;
  // Our time on the FC's clock minus its newest sample's stamp: > 0 the answer is extrapolated
  // that far, ≤ 0 interpolated.
  std::optional<TimeUs> attitude_age_us;
  std::optional<TimeUs> position_age_us;
};

using RecordFrame = std::function<void(TimeUs t_rx_us, const std::vector<std::uint8_t>& raw)>;
// Microseconds since the Unix epoch.
using UnixClock = std::function<TimeUs()>;

// The signing of the options: their key file read (its failure kept in key_status()) and the
// reservation written back to it.
mavlink::Signing signing_of(const SigningOptions& options);

class FcLink {
 public:
  explicit FcLink(const MavlinkOptions& options);
  // Tests: the signing state and the Unix clock given.
  FcLink(const MavlinkOptions& options, mavlink::Signing signing, UnixClock unix_clock);

  // Bytes read from the link, each chunk stamped with its arrival: parsed, each whole frame
  // handed to `record` (with the arrival of the chunk that completed it) and to on_frame.
  void receive(const std::vector<TimedBytes>& chunks, const RecordFrame& record = {});
  // The same for bytes that all arrived at t_rx_us.
  void receive(const std::vector<std::uint8_t>& bytes, TimeUs t_rx_us,
               const RecordFrame& record = {});
  // One frame whose bytes arrived at t_rx_us, taken as already judged by signing (receive()
  // judges; tests and replays call this directly). Only the configured flight controller is
  // listened to.
  void on_frame(const mavlink::Frame& frame, TimeUs t_rx_us);
  const mavlink::ParserStats& parser_stats() const { return parser_.stats(); }
  const mavlink::Signing& signing() const { return signing_; }

  // True while the FC's newest frame is younger than link_timeout and its newest heartbeat
  // younger than heartbeat_timeout.
  bool alive(TimeUs now_us) const;
  std::optional<TimeUs> heartbeat_age_us(TimeUs now_us) const;
  const std::optional<mavlink::Heartbeat>& fc_heartbeat() const { return fc_heartbeat_; }
  // The state at t_us on our clock (e.g. a frame's exposure), interpolated, or extrapolated up
  // to history_max_hold past the newest sample; nullopt outside, or before the FC's clock is
  // known.
  std::optional<AttitudeSample> attitude_at(TimeUs t_us) const;
  std::optional<LocalPositionSample> local_position_at(TimeUs t_us) const;
  // The sum of the FC's local-frame jumps seen so far (new frame − old; counters'
  // local_frame_resets counts them): what was said in the old frame plus this is the same
  // place in the new one. The kept local positions are re-expressed already.
  const Eigen::Vector3d& local_frame_shift_ned_m() const { return local_frame_shift_ned_m_; }
  // Its velocity at t_us as its position follows it over the window before (state/history.hpp).
  std::optional<Eigen::Vector3d> position_following_velocity_at(TimeUs t_us,
                                                                TimeUs window_us) const;
  FcTiming timing_at(TimeUs t_us) const;
  const std::optional<FcAltitude>& altitude() const { return altitude_; }
  // Its newest downward DISTANCE_SENSOR (any other orientation is not a height).
  const std::optional<FcRange>& downward_range() const { return downward_range_; }
  // The last ACK taken as ours (see the rule above).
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
  // What the FC says of itself now; command_denied when it refused an arm, disarm, mode or
  // take-off command we sent, by an ACK of ours since the last call (the first refusal when
  // there were several).
  FcState fc_state(TimeUs now_us);
  // Its land detector says on the ground, or it is disarmed.
  bool on_ground_or_disarmed(TimeUs now_us) const;
  // The landings, take-offs and terrain-following missions asked of us since the last call, oldest
  // first. The newest replaces `pending` (a request not yet answered), which is answered cancelled;
  // any other command addressed to us is answered unsupported. Answers go out in the commands'
  // order.
  std::vector<CompanionRequest> take_requests(std::optional<CompanionRequest>& pending);
  void answer(const CompanionRequest& request, RequestAnswer answer);
  // Asks for the mode that takes our setpoints (PX4 OFFBOARD, ArduPilot GUIDED), remembering
  // the pilot's mode; arms or disarms; hands back to the remembered mode, or to the FC's
  // position hold when there was none.
  // The take-off ArduPilot needs in GUIDED before it flies position targets: NAV_TAKEOFF with
  // param7 the altitude above home (metres). The FC's land mode (PX4 AUTO.LAND, ArduPilot LAND),
  // which lands and disarms by itself.
  void request_control();
  void arm(bool on);
  void hand_back();
  void takeoff(double altitude_above_home_m);
  void land_mode();
  const ClockSync& clock_sync() const { return clock_; }
  const FcLinkCounters& counters() const { return counters_; }

  void queue_statustext(std::uint8_t severity, const std::string& text);
  // The pad seen in the frame exposed at t_capture_us, in the configured form.
  void queue_landing_target(const PadTarget& target, TimeUs t_capture_us, TimeUs now_us);
  // The fused height above ground measured at t_us.
  void queue_distance_sensor(double height_m, double min_m, double max_m, TimeUs t_us,
                             TimeUs now_us);
  // A desired position (and heading) in local NED: velocity, acceleration and yaw rate ignored.
  // v and a are sent as the options' setpoint_feedforward says (else marked ignored).
  void queue_setpoint(const Eigen::Vector3d& p_ned_m, const Eigen::Vector3d& v_ned_m_s,
                      const Eigen::Vector3d& a_ned_m_s2, double yaw_rad, TimeUs now_us);
  void queue_command(std::uint16_t command, const std::array<float, 7>& params);

  // Encoded frames due now: our HEARTBEAT (reporting mav_state) at its rate, a TIMESYNC request
  // when due, answers and everything queued.
  // While `engaged` the HEARTBEAT says MAV_STATE_ACTIVE whatever mav_state is.
  std::vector<std::vector<std::uint8_t>> poll(TimeUs now_us, std::uint8_t mav_state,
                                              bool engaged = false);

 private:
  // A flight-controller time (µs) on our clock; before its clock is known, arrival minus the
  // assumed latency. Never later than the arrival.
  TimeUs local_time_us(TimeUs fc_us, TimeUs t_rx_us) const;
  // Our time (µs) as the FC's clock would show it, when the offset is known, else ours.
  TimeUs fc_time_us(TimeUs t_us) const;
  std::uint32_t fc_time_boot_ms(TimeUs t_us) const;
  // An FC-stamped sample: feeds the clock, restarts the histories on a new FC clock; false when
  // the sample is an outlier not to be kept.
  bool take_fc_stamp(TimeUs fc_us, TimeUs t_rx_us);
  void restart_histories();
  // A jump of the next LOCAL_POSITION_NED from the newest kept: re-express the kept ones.
  void detect_local_jump(TimeUs dt_us, const LocalPositionSample& next);
  // Queued as payloads and encoded at poll, so that sequence numbers follow the sending order.
  std::vector<std::uint8_t> encode(std::uint32_t id, const std::vector<std::uint8_t>& payload);
  template <class Message>
  void queue(const Message& m) {
    outbox_.push_back(Outgoing{Message::kId, mavlink::pack(m)});
  }
  struct Outgoing {
    std::uint32_t id;
    std::vector<std::uint8_t> payload;
  };

  MavlinkOptions options_;
  enum class FeedForward { kNone, kVelocity, kAcceleration };
  enum class LandingTargetForm { kAuto, kNone, kPx4, kArduPilot };
  FeedForward feedforward_ = FeedForward::kNone;
  LandingTargetForm landing_target_ = LandingTargetForm::kAuto;
  mavlink::Encoder encoder_;
  ClockSync clock_;
  std::uint64_t clock_epoch_ = 0;
  std::optional<TimeUs> last_heartbeat_us_;
  std::optional<TimeUs> last_frame_us_;  // any frame from the FC
  std::optional<mavlink::Heartbeat> fc_heartbeat_;
  // On the FC's clock (µs since its boot).
  TimeHistory<AttitudeSample> attitude_;
  TimeHistory<LocalPositionSample> local_position_;
  // The FC's TIMESYNC requests not answered yet: their ts1, who asked, when they arrived.
  struct TimesyncRequest {
    std::int64_t ts1_ns;
    std::uint8_t system, component;
    TimeUs t_rx_us;
  };
  std::vector<TimesyncRequest> timesync_requests_;
  std::optional<FcAltitude> altitude_;
  std::optional<FcRange> downward_range_;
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
  Eigen::Vector3d local_frame_shift_ned_m_ = Eigen::Vector3d::Zero();
  mavlink::Parser parser_;
  std::vector<mavlink::Frame> rx_frames_;
  mavlink::Signing signing_;
  UnixClock unix_clock_;
  // The commands sent and not finally answered yet, by command id (one wait per id: a repeated
  // command restarts it), and the first refusal not yet read by fc_state().
  struct AwaitedCommand {
    std::uint16_t command = 0;
    FcCommand kind = FcCommand::kNone;
    std::optional<std::uint32_t> custom_mode;  // DO_SET_MODE: the mode asked for
    std::array<float, 7> params{};
    std::uint8_t confirmation = 0;  // 0 the first sending; each identical re-send one more
  };
  std::vector<AwaitedCommand> awaited_;
  // A mode change the FC accepted (COMMAND_ACK) after its newest heartbeat: its mode until the
  // next heartbeat says (the ACK comes after the switch, on the same ordered stream).
  std::optional<std::uint32_t> accepted_mode_;
  std::optional<std::pair<FcCommand, std::uint8_t>> refusal_;
  void on_command_ack(const mavlink::CommandAck& ack);
  // The FC's mode when we asked for control: where a hand-back returns it to.
  std::optional<std::uint32_t> hand_back_mode_;
};

}  // namespace vtol
