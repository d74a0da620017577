// What the autopilot decides: the landing and take-off state machines of the source design with
// their failsafes, over the pad filter and the bounded proportional controller. Pure: one
// timestamped FlightInput per loop tick in, a FlightOutput (state, desired position, commands,
// STATUSTEXT-worthy events) out. The loop maps the commands to MAVLink and sends the setpoint.
//
// Landing:   standby → search → align → descend → touchdown → landed → disarm → standby
// Take-off:  standby → arm → ascend → hover → hand-back → standby
// Terrain following (terrain_following.hpp, follow.cpp): standby → follow → hand-back | search
//            (in the air), or standby → arm → ascend → hover → follow (from a pad on the ground)
//
// Where the flight stacks differ (FcState::stack; unknown is treated as PX4):
// - Finishing a landing (disarm): PX4 refuses DISARM (temporarily rejected) until its land
//   detector decides and then disarms itself after COM_DISARM_LAND, so we send DISARM only
//   while it reports on-ground and take a refusal as "not yet"; ArduPilot's GUIDED never detects
//   a landing with the setpoint below the ground, so we switch it to LAND for the final
//   centimetres, which lands and disarms by itself. PX4 still armed after land_mode_delay gets
//   AUTO.LAND too. Never a hand-back (hold/BRAKE) while armed on the ground: after
//   disarm_timeout still armed, we leave the FC in its land mode and warn (critical).
//   No force-disarm (21196) on the ground: it cuts the motors of a vehicle that may not be down.
// - Take-off: PX4 OFFBOARD climbs from our position setpoints; ArduPilot ignores position
//   targets while landed, so after arming in GUIDED we send NAV_TAKEOFF to h1 above home and
//   withhold the setpoints until it is airborne. Until it has risen climb_min the horizontal
//   setpoint is the vehicle's own position (no sideways push on its legs), the pad above that.
//   On every stack ascend and hover check that
//   the FC is armed and the vehicle climbs (climb_min within climb_timeout), else abort; a
//   take-off is reported complete only armed and in the air at h1.
// An abort or hand-back while armed on the ground asks for the land mode instead of the
// pilot's mode, on every stack.
// Failsafes: align/descend/ascend → lost → (pad back) resume | (timeout) return → search/hover;
//            after max_retries, or on a stalled camera, a refused command, no local position,
//            no control or no valid height at h2: abort → standby; pilot mode change or link
//            lost: standby at once. The table is in the README ("Flight logic").
// The transitions live by mission: landing.cpp, takeoff.cpp and failsafes.cpp (lost, return,
// abort and the hand-back wait, and the failsafes every engaged state checks first);
// flight_logic.cpp has the requests, entering a state, the setpoint demand and step().
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/core/severity.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/flight/controller.hpp"
#include "vtolpilot/flight/options.hpp"
#include "vtolpilot/flight/pad_filter.hpp"
#include "vtolpilot/flight/search.hpp"
#include "vtolpilot/flight/terrain_following.hpp"
#include "vtolpilot/sense/height_filter.hpp"
#include "vtolpilot/state/fc_state.hpp"
#include "vtolpilot/state/history.hpp"

namespace vtol {

enum class FlightState {
  kStandby,    // not engaged: the flight controller has control, no setpoints
  kSearch,     // landing: box search around the landing coordinates at h1
  kAlign,      // landing: hover at h1 centring the pad for align_dwell
  kDescend,    // landing: h1 → h2 over the pad, pausing while the error is large
  kTouchdown,  // landing: below h2, slow, on the sonar height
  kLanded,     // landing: touchdown detected, pressing down for disarm_delay
  kDisarm,     // landing: disarm requested, waiting for the flight controller
  kArm,        // take-off: control and arming requested, on the ground over the pad
  kAscend,     // take-off: climb to h1 over the pad
  kHover,      // take-off: hold over the pad at h1 for hover_dwell
  kHandBack,   // take-off done: mode hand-back requested, waiting for it
  kLost,       // failsafe: pad lost, holding the position and waiting
  kReturn,     // failsafe: climbing to h1 over the start point
  kAbort,      // failsafe: holding the position, control handed back
  kFollow,     // terrain following: the mission's legs at a height above the terrain
};
const char* to_string(FlightState state);

enum class FlightRequest { kNone, kLand, kTakeoff, kAbort, kFollow };
const char* to_string(FlightRequest request);

// MAV_LANDED_STATE (EXTENDED_SYS_STATE), when the flight controller reports it.
// Abstract commands; the loop maps them: kArm/kDisarm → COMMAND_LONG 400 (param1 1/0);
// kRequestControl → 176 to the mode that takes our setpoints (PX4 OFFBOARD, ArduPilot GUIDED);
// kHandBack → 176 back to the mode the pilot had before; kLandMode → 176 to the FC's land mode
// (PX4 AUTO.LAND, ArduPilot LAND 9); kTakeoff → NAV_TAKEOFF 22 with param7 =
// FlightOutput::takeoff_altitude_m (ArduPilot).
enum class FlightCommand { kRequestControl, kArm, kDisarm, kHandBack, kLandMode, kTakeoff };
const char* to_string(FlightCommand command);

// Where to land (or the pad to take off from) in local NED, and the heights above the ground.
// p_ned_m.z is the ground's z at the landing coordinates (the height reference while the sonar
// height is not valid). For a take-off the pad's position comes from the pad filter; p_ned_m
// gives the ground's z only.
struct FlightStart {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();
  double h1_m = 5.0;
  double h2_m = 2.0;
};
FlightStart default_start(const LandingOptions& options, const Eigen::Vector3d& p_ned_m);

struct FlightInput {
  TimeUs t_us = 0;
  bool may_engage = false;     // the supervisor is in standby (checked when a request comes)
  std::string engage_blocker;  // why not, for the refusal message
  FcState fc;
  std::optional<LocalPositionSample> local;  // the vehicle now
  std::optional<AttitudeSample> attitude;    // now
  std::optional<PadMeasurement> pad;         // a pad found in this tick's frame
  std::optional<FlowMeasurement> flow;       // this tick's flow ground velocity
  std::optional<TimeUs> last_frame_us;       // exposure of the newest frame processed
  HeightEstimate height;                     // at t_us
  // The FC's local frame jumped by this since the last step (a GPS glitch, an EKF reset; new
  // frame − old): the setpoints, the pad, the ground and the paths held in it move with it.
  std::optional<Eigen::Vector3d> local_frame_shift_ned_m;
  FlightRequest request = FlightRequest::kNone;
  FlightStart start;  // with kLand / kTakeoff / kFollow (the take-off's, from the ground)
  // With kFollow: the waypoints (empty: the configured pattern from here and the heading).
  std::vector<MissionWaypoint> mission;
  // Terrain following: the height above the terrain from each source at t_us, and the terrain
  // map's ground z (local NED) at a point, for the look-ahead (nullopt: not known there).
  HeightReadings terrain_heights;
  std::function<std::optional<double>(const Eigen::Vector2d& ne_m)> terrain_z_ned_m;
};

// Warnings for what ends or holds a manoeuvre, information for the rest (core/severity.hpp).
struct FlightEvent {
  Severity severity = kSeverityInfo;
  std::string text;
};

struct FlightOutput {
  FlightState state = FlightState::kStandby;
  bool changed = false;
  bool engaged = false;
  std::optional<Setpoint> setpoint;  // the desired position to send, while engaged
  // The setpoint starts from the vehicle this tick: control is not ours yet (OFFBOARD / GUIDED
  // not seen), so the profile waits where the vehicle is instead of running ahead of it.
  bool setpoint_at_vehicle = false;
  std::vector<FlightCommand> commands;
  double takeoff_altitude_m = 0.0;  // with kTakeoff: above home (the pad), metres
  std::vector<FlightEvent> events;  // to log and send as STATUSTEXT
  // For the decisions log.
  std::optional<LocalPositionSample> local;  // the vehicle's state as this step saw it
  std::optional<AttitudeSample> attitude;
  PadEstimate pad;
  // Where the pad should be while landing or taking off (north/east, local NED): the pad
  // estimate once it has one, else the request's point. The vision takes the pad-like disc
  // nearest it, so a second red disc is not mistaken for the pad.
  std::optional<Eigen::Vector2d> expected_pad_ne_m;
  std::optional<Eigen::Vector2d> fc_bias_m_s;
  std::optional<double> height_m;  // the height used (sonar when valid, else from ground_z)
  bool height_valid = false;
  std::optional<double> ground_z_ned_m;  // the ground's z in local NED (last valid height)
  std::optional<double> height_target_m;
  std::optional<double> horizontal_error_m;  // |pad − vehicle|
  bool descent_paused = false;
  int retries = 0;  // returns to the start made so far (at most max_retries)
  ControllerReport controller;
  // Terrain following (kFollow): the height source chosen, the mission's progress, the PID.
  std::optional<HeightReadings> terrain_readings;  // what each source said
  std::optional<HeightChoice> terrain_height;
  std::optional<MissionProgress> mission;
  std::optional<TerrainPidReport> terrain_pid;
};

class FlightLogic {
 public:
  explicit FlightLogic(const FlightOptions& options);
  FlightOutput step(const FlightInput& in);
  FlightState state() const { return state_; }
  const PadFilter& pad_filter() const { return pad_filter_; }
  const FlightOptions& options() const { return options_; }

 private:
  enum class Mission { kNone, kLanding, kTakeoff, kFollow };
  struct Tick;  // the per-step context (src/flight/flight_tick.hpp)

  void enter(FlightState next, Tick& k, const std::string& reason = "",
             Severity severity = kSeverityInfo);
  void handle_request(Tick& k);
  bool global_failsafes(Tick& k);          // failsafes.cpp
  void transition(Tick& k);                // dispatches to one of:
  void landing(Tick& k);                   // landing.cpp: search … disarm
  void takeoff(Tick& k);                   // takeoff.cpp: arm, ascend, hover
  void failsafe(Tick& k);                  // failsafes.cpp: lost, return, abort, hand-back
  void follow(Tick& k);                    // follow.cpp: terrain following
  void follow_demand(Tick& k, Demand& d);  // follow.cpp: its setpoint demand
  void start_follow(Tick& k);              // follow.cpp: the mission laid out, the PID reset
  Demand demand(Tick& k);
  void command(Tick& k, FlightCommand c);
  bool pad_found(const Tick& k) const;
  bool camera_stalled(const Tick& k) const;
  bool blind_touchdown(const Tick& k) const;
  // Armed with the vehicle on the ground (the FC's land detector, or our own height).
  bool armed_on_ground(const Tick& k) const;
  // The hand-back, or the land mode when armed on the ground (never hold there).
  void hand_back(Tick& k);
  // Abort and the take-off's end: braking is over (slow enough, braked long enough, nothing to
  // brake with, or on the ground), so the hand-back may go.
  bool braked(const Tick& k) const;
  void land_mode(Tick& k);
  // ArduPilot before it is airborne: no position targets (they would cancel NAV_TAKEOFF).
  bool withhold_setpoints(const Tick& k) const;
  void shift_frame(Tick& k, const Eigen::Vector3d& d_ned_m);  // a jump of the FC's local frame
  void disarm(Tick& k);        // landing.cpp: the disarm state's ladder
  bool climb_failed(Tick& k);  // takeoff.cpp: not armed or not climbing → abort

  FlightOptions options_;
  PadFilter pad_filter_;
  FcBiasFilter fc_bias_;
  Controller controller_;
  FlightState state_ = FlightState::kStandby;
  Mission mission_ = Mission::kNone;
  FlightStart start_;
  Eigen::Vector2d start_xy_ = Eigen::Vector2d::Zero();  // landing coordinates, or the pad
  TimeUs entered_us_ = 0;
  TimeUs engaged_us_ = 0;
  std::optional<TimeUs> prev_t_us_;
  std::optional<TimeUs> local_seen_us_;       // the newest tick with a local position
  FlightState resume_ = FlightState::kAlign;  // where kLost goes back to
  int retries_ = 0;
  double height_target_m_ = 0.0;
  std::optional<double> ground_z_ned_m_;
  std::optional<double> last_valid_height_m_;
  Eigen::Vector2d hold_xy_ = Eigen::Vector2d::Zero();
  std::optional<SearchPath> search_;
  double search_s_m_ = 0.0;
  std::optional<TimeUs> since_us_;  // align dwell, landed dwell, invalid height at h2
  bool paused_ = false;
  // Touchdown: the sonars saw the ground within landed_height (they go blind below their
  // minimum range, and the FC's local z drifts on the ground by tens of cm: PX4 SITL), and the
  // FC's vertical speed low-passed (its estimate is noisy at rest). Reset on entering touchdown.
  std::optional<TimeUs> contact_us_;
  std::optional<TimeUs> land_mode_wait_since_us_;  // at land_mode_height, waiting to be centred
  double v_down_lp_m_s_ = 0.0;
  bool control_requested_ = false;
  TimeUs control_request_us_ = 0;
  TimeUs control_attempt_us_ = 0;  // the newest (re-)sending of the control request
  bool guided_seen_ = false;
  std::uint64_t mode_changes_at_engage_ = 0;  // the FC's mode changes counted when engaging
  bool land_mode_requested_ = false;       // we asked for the land mode: leaving guided is expected
  double climb_start_z_ned_m_ = 0.0;       // the local z at the start of the ascent
  bool climbed_ = false;                   // risen climb_min since
  bool withheld_ = false;                  // no setpoint sent last tick (ArduPilot before airborne)
  std::optional<TimeUs> last_command_us_;  // of the state's repeated command
  std::optional<TimeUs> hand_back_us_;     // the first hand-back request of this abort
  // Standby left armed on the ground by disarm_timeout: the pilot is told when the FC disarms.
  std::optional<TimeUs> left_armed_us_;
  // Terrain following.
  std::vector<MissionWaypoint> follow_waypoints_;  // as requested (empty: the pattern)
  MissionTracker mission_tracker_;
  HeightSourceSwitch height_switch_;
  TerrainPid terrain_pid_;
  std::optional<HeightChoice> terrain_choice_;    // this tick's
  std::optional<TimeUs> terrain_height_lost_us_;  // no valid source since
};

}  // namespace vtol
