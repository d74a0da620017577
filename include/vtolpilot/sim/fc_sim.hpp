// A simulated flight controller (PX4 or ArduPilot copter, as seen over MAVLink v2) for the
// software-in-the-loop simulator. It reads the companion's bytes, streams telemetry, answers
// COMMAND_LONG and TIMESYNC, flies the vehicle model with a cascaded multicopter controller and
// detects landings. Pure: times, bytes and the vehicle's true state in; motor commands and bytes
// out.
//
// Estimator: the controller and the telemetry see the TRUE state plus errors, as from an EKF
// with GPS: a local-position bias (horizontal magnitude position_bias, random direction from the
// seed; a small vertical part) that drifts (its rate is a Gauss–Markov process), plus
// band-limited noise on position, velocity and attitude. The local frame is otherwise the true
// NED frame (ground at z = 0). Setpoints are in this ESTIMATED frame, so the vehicle truly
// ends up offset by the bias, as a real one does.
//
// Modes: the named mavlink::FlightMode values, with the daemon's custom_mode numbers
// (link/autopilot_modes.hpp); kOther is never flown. Hold and position keep the estimated
// position (and heading) where the mode was entered; the pilot's sticks are centred. Guided
// (PX4 OFFBOARD, ArduPilot GUIDED) flies to the last SET_POSITION_TARGET_LOCAL_NED (or holds
// where it was entered while none has arrived). Land descends at land_speed over the entry point
// and disarms when the land detector says landed.
//
// Land detector (both): true ground contact, |vz| < land_max_vz and collective below
// land_thrust_ratio of hover, all held for land_detect_time (1 s: PX4's LNDMC_TRIG_TIME, its
// three stages of a third each; ArduPilot's LAND_DETECTOR_TRIGGER_SEC). ArduPilot in GUIDED
// with the position target below the vehicle (> 0.1 m) never decides: its position controller
// keeps the throttle above the detector's limit (as seen against the real one).
//
// Take-off. PX4: an armed, landed vehicle in OFFBOARD takes off towards a setpoint above.
// ArduPilot: position targets are ignored while landed (and one arriving during a NAV_TAKEOFF
// still on the ground cancels it, as the real one's switch to position control does); NAV_TAKEOFF
// in GUIDED, armed and landed, climbs at max_speed_up to param7 above home (where it armed),
// landed_state TAKEOFF, until within 0.1 m or a position target arrives in the air.
//
// Auto-disarm. PX4: disarm_after_landing (COM_DISARM_LAND, 2 s) after a landing,
// disarm_preflight (COM_DISARM_PRFLT, 10 s) armed without taking off. ArduPilot: disarm_preflight
// (DISARM_DELAY, 10 s) landed and armed, whether it flew or not. Land mode (both): at once when
// the detector decides.
//
// Rangefinder (off unless `rangefinder`): a downward laser on the FC (Garmin LIDAR-Lite v3:
// 5 cm … 40 m) streamed as DISTANCE_SENSOR at rangefinder_rate on the FC's clock — type laser,
// orientation PITCH_270, current_distance in cm: the true pose's body +z ray against the terrain
// (tilt included) plus Gaussian noise; no return within 40 m reads max + 1 cm with
// signal_quality 1 (invalid), closer than 5 cm reads 5 cm.
//
// Offboard loss: PX4 switches to AUTO_LOITER when no setpoint arrived for setpoint_timeout;
// ArduPilot's GUIDED keeps flying to the last position target (as the real one does).
//
// LANDING_TARGET: PX4 takes only MAV_FRAME_LOCAL_NED with position_valid; ArduPilot only
// BODY_FRD (12) or LOCAL_FRD (20), any other frame answered once with STATUSTEXT
// "Plnd: Frame not supported". Neither is used for flying (counted, kept as the last one).
//
// Commands (COMMAND_LONG to this system, component or broadcast), each answered by COMMAND_ACK to
// the sender (PX4: DO_SET_MODE answered twice, the same result, as the real one does):
//   400 ARM_DISARM  arm: accepted on the ground in any mode but land (already armed: accepted),
//                   else 1; disarm: accepted when the land detector says landed or with
//                   param2 = 21196; else PX4 1 with STATUSTEXT "Disarming denied: not landed",
//                   ArduPilot 4.
//   176 DO_SET_MODE param1 bit 0 set, param2 = PX4 main mode (param3 sub mode) or ArduPilot
//                   mode number; a mode FlightMode does not name 4. PX4 OFFBOARD needs
//                   setpoints at > 2 Hz over the last 0.5 s (else 1); ArduPilot GUIDED is
//                   always accepted.
//   22 NAV_TAKEOFF  ArduPilot: in GUIDED, armed and landed, param7 > 0 (else 4). PX4: 3.
//   anything else   3 (unsupported).
// PX4 also sends on this link the ACKs it gives the ground station (gcs_system_id/component),
// at gcs_ack_rate, for commands the companion uses too (176 denied, 400 temporarily rejected,
// 512 unsupported in turn): the companion must not take them as its own.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/link/autopilot_modes.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/sim/terrain.hpp"
#include "vtolpilot/sim/vehicle.hpp"

namespace vtol {

// MAV_CMD_COMPONENT_ARM_DISARM param2 that disarms in flight (PX4 and ArduPilot).
constexpr float kForceDisarmMagic = 21196.0f;

struct FcSimOptions {
  std::string flavour = "px4";  // "px4" | "ardupilot"
  int system_id = 1;
  int component_id = 1;
  int companion_system_id = 1;
  int companion_component_id = 191;
  TimeUs boot_time_offset_us = 0;  // added to the sim time since construction in time_boot_ms
  double clock_skew = 0.0;         // its clock's rate error (0.01: 1 % fast; PX4 SITL lockstep
                                   // ran 0.8 % slow, −0.008)

  double heartbeat_rate_hz = 1.0;
  double attitude_rate_hz = 50.0;
  double local_position_rate_hz = 30.0;
  double altitude_rate_hz = 10.0;
  double extended_sys_state_rate_hz = 5.0;

  // The downward laser rangefinder (DISTANCE_SENSOR), off by default.
  bool rangefinder = false;
  double rangefinder_rate_hz = 20.0;
  double rangefinder_noise_m = 0.02;  // 1σ
  double rangefinder_min_m = 0.05;
  double rangefinder_max_m = 40.0;
  int rangefinder_id = 1;  // DISTANCE_SENSOR.id

  // Estimator errors.
  double position_bias_m = 2.0;           // horizontal magnitude of the initial bias
  double position_bias_vertical_m = 0.1;  // sigma of its vertical part
  double bias_drift_sigma_m_s = 0.02;     // sigma of the bias rate (Gauss–Markov, per axis)
  TimeUs bias_drift_correlation_us = 60 * kUsPerSecond;
  double position_noise_m = 0.05;
  double velocity_noise_m_s = 0.05;
  double attitude_noise_rad = 0.2 * 3.14159265358979323846 / 180.0;
  // An EKF's output error wanders slowly (it is smooth from frame to frame): 1 s. At 20 ms, the
  // old value, 5 cm of white noise between two frames 33 ms apart left no parallax check
  // standing for the terrain map's triangulation, a disagreement no real EKF shows.
  TimeUs noise_correlation_us = 1 * kUsPerSecond;
  double altitude_bias_m = 0.0;  // extra (baro) offset of ALTITUDE.altitude_local

  // Controller (cascade: position P → velocity PI → acceleration → tilt and collective →
  // attitude P → rate P → torque).
  double position_p_xy = 0.95;  // 1/s
  double position_p_z = 1.0;
  double velocity_p_xy = 1.8;  // (m/s²)/(m/s)
  double velocity_i_xy = 0.4;
  double velocity_p_z = 4.0;
  double velocity_i_z = 2.0;
  double attitude_p_rp = 6.5;  // (rad/s)/rad
  double attitude_p_yaw = 2.8;
  double rate_p_rp = 20.0;  // (rad/s²)/(rad/s)
  double rate_p_yaw = 8.0;
  double max_rate_rp_rad_s = 220.0 * 3.14159265358979323846 / 180.0;
  double max_rate_yaw_rad_s = 120.0 * 3.14159265358979323846 / 180.0;
  double max_tilt_rad = 25.0 * 3.14159265358979323846 / 180.0;
  double max_speed_xy_m_s = 3.0;
  double max_speed_up_m_s = 2.0;
  double max_speed_down_m_s = 1.0;
  double land_speed_m_s = 0.7;
  double idle_command = 0.05;  // armed on the ground

  TimeUs setpoint_timeout_us = kUsPerSecond;  // PX4 COM_OF_LOSS_T
  // Land detector: true contact, |vz| below land_max_vz and collective below land_thrust_ratio
  // of the hover thrust, all for land_detect_time.
  double land_max_vz_m_s = 0.3;
  double land_thrust_ratio = 0.85;
  TimeUs land_detect_time_us = 1 * kUsPerSecond;
  TimeUs disarm_after_landing_us = 2 * kUsPerSecond;  // PX4 COM_DISARM_LAND; 0 never
  TimeUs disarm_preflight_us = 10 * kUsPerSecond;     // armed without take-off; 0 never
  // PX4: ACKs to the ground station seen on the companion's link.
  double gcs_ack_rate_hz = 0.5;
  int gcs_system_id = 255;
  int gcs_component_id = 190;
};
void describe(config::Schema& s, FcSimOptions& o);

struct FcSimCounters {
  std::uint64_t frames_received = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t companion_heartbeats = 0;
  std::uint64_t setpoints_received = 0;
  std::uint64_t setpoints_ignored = 0;  // wrong frame, target or type mask
  std::uint64_t commands_received = 0;
  std::uint64_t acks_sent = 0;
  std::uint64_t timesync_answered = 0;
  std::uint64_t landing_targets = 0;
  std::uint64_t landing_targets_rejected = 0;  // a frame this stack does not take
  std::uint64_t distance_sensors = 0;
  std::uint64_t gcs_acks_sent = 0;
  std::uint64_t frames_sent = 0;
};

// A COMMAND_LONG the FC took, with the result it answered.
struct FcCommandRecord {
  TimeUs t_us = 0;
  mavlink::CommandLong command;
  std::uint8_t result = 0;
};

// The FC's estimate of the vehicle (what the telemetry reports).
struct FcEstimate {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ned_m_s = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_ned_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body_rad_s = Eigen::Vector3d::Zero();
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
};

class FcSim {
 public:
  // Disarmed in kPosition, assuming the vehicle on the ground; call start() for another state.
  FcSim(const FcSimOptions& options, const AirframeOptions& airframe, std::uint64_t seed,
        TimeUs t0_us);

  // Initial condition: mode and arming at t_us for a vehicle in `truth` (hovering — e.g.
  // hover_state() — or resting). The hold point is the estimate of truth; the controller starts
  // settled (the FC knows the mass, so hover needs no integrator). kOther keeps the mode.
  void start(mavlink::FlightMode mode, bool armed, const VehicleState& truth, TimeUs t_us);

  // The ground its rangefinder sees (null or never set: flat z = 0).
  void set_terrain(std::shared_ptr<const Terrain> terrain) { terrain_ = std::move(terrain); }

  // Bytes from the companion, received at t_us. Answers go out at the next step.
  void receive(TimeUs t_us, const std::uint8_t* data, std::size_t n);

  // One control step at t_us (dt_s since the last) with the vehicle's true state: returns the
  // motor commands (0..1) and appends the bytes due at t_us (telemetry, answers) to `out`.
  std::array<double, 4> step(TimeUs t_us, double dt_s, const VehicleState& truth,
                             std::vector<std::uint8_t>& out);

  // The pilot or GCS side. A pilot mode switch (RC) is not checked, as on the real ones;
  // kOther is ignored (no mode this FC flies).
  void set_mode(mavlink::FlightMode mode, TimeUs t_us);
  // A flight controller that denies the switch to OFFBOARD / GUIDED (a fault to be met).
  void refuse_control(bool refuse) { refuse_control_ = refuse; }
  // A GPS glitch: the local position estimate jumps by d_ne_m and stays there (the bias).
  void jump_position_estimate(const Eigen::Vector2d& d_ne_m) { bias_ned_m_.head<2>() += d_ne_m; }
  // A flight controller that refuses to arm (a failed pre-arm check): ARM answered DENIED with
  // a STATUSTEXT.
  void refuse_arming(bool refuse) { refuse_arming_ = refuse; }
  // A reboot in flight (a watchdog reset, like ArduPilot's, that comes back armed): silent both
  // ways for gap_us (what arrives is lost), then a new boot clock from 0, a new local origin
  // where the vehicle is then (x, y and z ≈ 0 there), a new sequence, position hold. The
  // vehicle model keeps hovering through the gap (a real one would drop: this fault is about
  // what the companion does when the FC comes back).
  void reboot(TimeUs t_us, TimeUs gap_us);
  bool rebooting(TimeUs t_us) const { return t_us < rebooting_until_us_; }
  // A GCS COMMAND_LONG routed to the companion (e.g. 21 NAV_LAND, 22 NAV_TAKEOFF), sent with
  // the FC's system/component ids at the next step.
  void send_companion_command(std::uint16_t command, const std::array<float, 7>& params);

  // Introspection.
  mavlink::Autopilot autopilot() const { return autopilot_; }
  mavlink::FlightMode mode() const { return mode_; }
  bool armed() const { return armed_; }
  bool landed() const { return landed_; }
  std::uint8_t landed_state() const;  // MAV_LANDED_STATE (mavlink::kMavLandedState*)
  const FcEstimate& estimate() const { return estimate_; }
  Eigen::Vector3d position_error_ned_m() const { return position_error_ned_m_; }  // est − true
  Eigen::Vector3d position_bias_ned_m() const { return bias_ned_m_; }  // without the noise
  // Where the controller flies to now, in the estimated frame.
  Eigen::Vector3d target_ned_m() const { return target_ned_m_; }
  double target_yaw_rad() const { return target_yaw_rad_; }
  std::optional<mavlink::SetPositionTargetLocalNed> last_setpoint() const { return setpoint_; }
  std::optional<TimeUs> last_setpoint_us() const { return last_setpoint_us_; }
  double collective_thrust_n() const { return collective_n_; }
  std::uint32_t time_boot_ms(TimeUs t_us) const;
  TimeUs fc_clock_us(TimeUs t_us) const;  // its boot clock at our t_us
  const FcSimCounters& counters() const { return counters_; }
  const std::vector<FcCommandRecord>& commands() const { return commands_; }
  const std::vector<mavlink::CommandAck>& companion_acks() const { return companion_acks_; }
  const std::vector<std::string>& statustexts() const { return statustexts_; }
  // The STATUSTEXTs this FC sent.
  const std::vector<std::string>& sent_statustexts() const { return sent_statustexts_; }
  bool taking_off() const { return takeoff_active_; }
  const std::optional<mavlink::LandingTarget>& last_landing_target() const {
    return landing_target_;
  }
  const std::optional<mavlink::DistanceSensor>& last_distance_sensor() const {
    return distance_sensor_;
  }
  // The last DISTANCE_SENSOR its rangefinder sent (nullopt before any, or when off).
  const std::optional<mavlink::DistanceSensor>& last_rangefinder() const { return rangefinder_; }

 private:
  struct Stream {
    TimeUs period_us = 0;
    TimeUs next_us = 0;
    bool due(TimeUs t_us);
  };
  void handle(const mavlink::Frame& frame, TimeUs t_us);
  void handle_command(const mavlink::CommandLong& c, const mavlink::Frame& frame, TimeUs t_us);
  std::uint8_t command_arm(const mavlink::CommandLong& c, TimeUs t_us);
  std::uint8_t command_set_mode(const mavlink::CommandLong& c, TimeUs t_us);
  std::uint8_t command_takeoff(const mavlink::CommandLong& c);
  void handle_landing_target(const mavlink::Frame& frame);
  void handle_setpoint(const mavlink::SetPositionTargetLocalNed& sp, TimeUs t_us);
  void send_statustext(std::uint8_t severity, const std::string& text);
  bool land_detector_blocked() const;
  bool px4() const { return autopilot_ == mavlink::Autopilot::kPx4; }
  bool offboard_stream_ok(TimeUs t_us) const;
  void enter_mode(mavlink::FlightMode mode, TimeUs t_us);
  void arm(TimeUs t_us);
  void disarm();
  void update_estimate(double dt_s, const VehicleState& truth);
  void update_land_detector(TimeUs t_us, double dt_s, const VehicleState& truth);
  std::array<double, 4> control(double dt_s);
  void emit_telemetry(TimeUs t_us, std::vector<std::uint8_t>& out);
  mavlink::DistanceSensor measure_range(TimeUs t_us, const VehicleState& truth);
  template <class Message>
  void send(const Message& m, std::vector<std::uint8_t>& out);
  Eigen::Vector3d gauss_markov(const Eigen::Vector3d& x, double sigma, double tau_s, double dt_s);

  FcSimOptions options_;
  AirframeOptions airframe_;
  mavlink::Autopilot autopilot_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  mavlink::Parser parser_;
  mavlink::Encoder encoder_;
  std::vector<mavlink::Frame> frames_;
  std::vector<std::uint8_t> pending_;  // encoded answers, sent at the next step
  Stream heartbeat_, attitude_, local_position_, altitude_, extended_sys_state_, gcs_ack_,
      rangefinder_stream_;
  std::shared_ptr<const Terrain> terrain_;
  std::mt19937_64 rangefinder_rng_;
  std::normal_distribution<double> normal_rangefinder_{
      0.0, 1.0};  // its own stream: the rest draws the same with it on or off
  std::optional<mavlink::DistanceSensor> rangefinder_;
  std::uint64_t gcs_acks_cycle_ = 0;

  // Estimator.
  Eigen::Vector3d bias_ned_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_rate_ned_m_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d noise_p_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d noise_v_m_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d noise_att_rad_ = Eigen::Vector3d::Zero();
  FcEstimate estimate_;
  Eigen::Vector3d position_error_ned_m_ = Eigen::Vector3d::Zero();
  bool estimate_valid_ = false;

  // Modes and arming.
  mavlink::FlightMode mode_ = mavlink::FlightMode::kPosition;
  bool armed_ = false;
  bool refuse_control_ = false;
  bool refuse_arming_ = false;
  TimeUs rebooting_until_us_ = 0;
  bool reboot_pending_ = false;  // the boot after the gap is still to happen
  TimeUs boot_us_ = 0;           // our time of its (last) boot
  TimeUs boot_offset_us_ = 0;    // its uptime then
  bool flown_since_arming_ = false;
  TimeUs armed_us_ = 0;
  bool landed_ = true;
  TimeUs land_condition_us_ = 0;  // how long the land conditions have held
  TimeUs landed_since_us_ = 0;
  TimeUs airborne_since_us_ = 0;
  bool hold_pending_ = true;  // hold point to be taken from the next estimate
  Eigen::Vector3d hold_ned_m_ = Eigen::Vector3d::Zero();
  double hold_yaw_rad_ = 0.0;
  std::optional<mavlink::SetPositionTargetLocalNed> setpoint_;
  std::optional<TimeUs> last_setpoint_us_;
  std::deque<TimeUs> setpoint_times_us_;  // the last second of setpoint arrivals
  double setpoint_yaw_rad_ = 0.0;
  TimeUs now_us_ = 0;
  // ArduPilot's NAV_TAKEOFF: climbing to takeoff_ned_m_; home is where it armed.
  bool takeoff_active_ = false;
  Eigen::Vector3d takeoff_ned_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d home_ned_m_ = Eigen::Vector3d::Zero();
  bool plnd_frame_warned_ = false;
  std::vector<std::string> sent_statustexts_;

  // Controller.
  Eigen::Vector3d target_ned_m_ = Eigen::Vector3d::Zero();
  double target_yaw_rad_ = 0.0;
  Eigen::Vector3d velocity_integral_ = Eigen::Vector3d::Zero();  // m/s² of correction
  double collective_n_ = 0.0;
  bool xy_limited_ = false;  // the tilt limit cut the last horizontal demand

  FcSimCounters counters_;
  std::vector<FcCommandRecord> commands_;
  std::vector<mavlink::CommandAck> companion_acks_;
  std::vector<std::string> statustexts_;
  std::uint16_t statustext_chunk_id_ = 0;
  std::optional<mavlink::LandingTarget> landing_target_;
  std::optional<mavlink::DistanceSensor> distance_sensor_;
};

}  // namespace vtol
