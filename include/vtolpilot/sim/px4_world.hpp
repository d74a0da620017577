// The simulator's world with PX4 SITL (SIH) as the vehicle and the flight controller, in real
// time: the daemon's real loop talks to the real PX4 over UDP (through Px4Relay), while the
// camera and the sonars are ours (SimSensors), rendered from PX4's ground truth.
//
// Truth: HIL_STATE_QUATERNION at 50 Hz, stamped on arrival; the world's NED frame is centred on
// where the vehicle stood at boot (flat-earth projection of lat/lon), the ground at z = 0 with the
// body origin standing airframe.contact_height above it (the height SIH's resting altitude
// means). A query at time t interpolates the two samples around it (position and velocity
// linearly, attitude by slerp), or extrapolates the newest by its velocity up to 100 ms.
//
// Set-up, before the run's clock starts: landing — the ground station arms PX4 and sends
// NAV_TAKEOFF to the start height (MIS_TAKEOFF_ALT), PX4 climbs and holds (AUTO.LOITER); once it
// has settled the pad is placed at a random offset (≤ max_start_offset) from below it. Take-off
// — PX4 stands on the ground, the pad is placed under it at a random offset ≤ takeoff_offset.
// Then the ground station's NAV_LAND / NAV_TAKEOFF reaches the daemon after request_delay.
//
// Time is the monotonic clock; the camera exposes at its rate on it (a late loop skips frames,
// as a real camera), delivers capture_latency after exposure, and the sonars range at their
// rate. PX4 runs lock-step at real-time speed (its clock drifts from ours by under 1 %).
// What does not apply: our wind (SIH has none here), the FC model's options, link latency and
// jitter (the real UDP path is used).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "vtolpilot/core/geodetic.hpp"
#include "vtolpilot/sim/flown_world.hpp"
#include "vtolpilot/sim/px4_sitl.hpp"
#include "vtolpilot/sim/sensors.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace vtol {

class Px4World final : public FlownWorld {
 public:
  // Boots PX4, sets the mission up and adjusts `config` so the daemon talks to it: its link to
  // the relay (type="udp"), its and the FC's system id. log: progress lines.
  static Expected<std::unique_ptr<Px4World>> start(
      SimConfig& config, std::uint64_t seed, const std::function<void(const std::string&)>& log);
  ~Px4World() override;

  const Clock& clock() const override { return clock_; }
  void advance_to(TimeUs t_us) override;
  std::optional<Frame> next_frame() override;
  AdcSample adc_sample(TimeUs now_us) override;
  const VehicleState& vehicle() const override { return vehicle_; }
  Eigen::Vector2d pad_ne_m() const override { return pad_ne_m_; }
  bool fc_armed() const override;
  bool fc_in_guided() const override;
  Eigen::Vector3d wind_ned_m_s() const override { return Eigen::Vector3d::Zero(); }
  double max_gust_m_s() const override { return 0.0; }
  const cv::Mat& last_image() const override { return sensors_->last_image(); }
  BackendRegistry backends() override;

  const Px4Process& px4() const { return *process_; }
  Px4Status px4_status() const { return relay_->status(); }
  // PX4's horizontal estimation error over the run (its local position minus the truth, less
  // the offset of the two frames at the start): rms and max, metres; a line for the log.
  std::string ekf_error_summary() const;
  // The true state at t_us (nullopt before any truth arrived).
  std::optional<VehicleState> truth_at(TimeUs t_us) const;

 private:
  Px4World(const SimConfig& config, std::uint64_t seed);
  Status boot(SimConfig& config, const std::function<void(const std::string&)>& log);
  Status take_off_to_start(const std::function<void(const std::string&)>& log);
  // Everything that happens as time passes: truth, sonars, faults, the ground station.
  void service(TimeUs now_us);
  void sleep_until(TimeUs t_us);

  const SimConfig& config_;
  SimOptions options_;
  std::uint64_t seed_;
  SimRandom random_;
  MonotonicClock clock_;
  std::unique_ptr<Px4Process> process_;
  std::unique_ptr<Px4Relay> relay_;
  std::unique_ptr<SimSensors> sensors_;
  GeodeticOrigin origin_;  // SIH's position at boot: the truth's local NED origin
  Eigen::Vector2d pad_ne_m_ = Eigen::Vector2d::Zero();
  VehicleState vehicle_;
  TimeUs t0_us_ = 0;
  bool request_sent_ = false;
  TimeUs next_exposure_us_ = 0;
  TimeUs frame_period_us_ = 0;
  TimeUs next_sonar_us_ = 0;
  TimeUs sonar_period_us_ = 100'000;
  std::function<void(const std::string&)> log_;
  // PX4's estimation error (LOCAL_POSITION_NED − truth, horizontal), sampled at each service.
  std::optional<Eigen::Vector2d> ekf_offset0_m_;  // its value at the start: the frames' offset
  double ekf_error_sum_sq_ = 0.0, ekf_error_max_m_ = 0.0;
  std::uint64_t ekf_samples_ = 0;
};

}  // namespace vtol
