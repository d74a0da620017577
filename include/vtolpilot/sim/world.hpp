// The simulated world the autopilot flies in, in lock-step simulated time: the quadrotor and its
// flight controller (MAVLink over a simulated serial link), the wind, the ground with the pad,
// the camera rendering frames from the true pose and the four sonars read through the ADC, and
// the scenario's faults. The simulator backends (SimCamera, SimAdc, SimSerial) are the HAL's
// `type="sim"` devices over one SimWorld; the loop runs on them exactly as on hardware.
//
// Time: the world owns a SimClock. Only the devices move it, as real time would move while they
// wait: the camera's grab advances the world to the next exposure, renders it there and returns
// it `capture_latency` later; the loop's idle wait (no frame) advances it too. Physics, the FC's
// controller and its telemetry run at `physics_rate` in between.
//
// Ground: the terrain of <sim><terrain> (sim/terrain.hpp; flat z = 0 in NED by default), with the
// pad a level disc on it at `pad_ne_m`. The vehicle stands on the highest ground under its
// centre and its four rotors (the legs' footprint); the start height, the faults' trigger
// heights and the judge's heights are above the ground under the vehicle. The FC's local frame
// is the true NED frame plus its estimator's error (FcSim), so where the FC thinks it is differs
// from where it is by about 2 m, as with GPS.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/core/timed_bytes.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/camera.hpp"
#include "vtolpilot/hal/devices.hpp"
#include "vtolpilot/hal/serial_link.hpp"
#include "vtolpilot/loop/config.hpp"
#include "vtolpilot/sim/fc_sim.hpp"
#include "vtolpilot/sim/flown_world.hpp"
#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/sim/sensors.hpp"
#include "vtolpilot/sim/sim_options.hpp"
#include "vtolpilot/sim/terrain.hpp"
#include "vtolpilot/sim/vehicle.hpp"
#include "vtolpilot/sim/wind.hpp"

namespace vtol {

// Where a vehicle at (north, east) with this heading stands: the highest ground (least z, NED)
// under its centre and its rotors.
double ground_contact_z_ned_m(const Terrain& terrain, const AirframeOptions& airframe,
                              const Eigen::Vector2d& ne_m, double yaw_rad);

class SimWorld final : public FlownWorld {
 public:
  // The vehicle starts where the mission says (hovering at start_height over a random offset
  // from the pad, or standing on it), drawn from seed.
  SimWorld(const Config& config, const SimOptions& options, std::uint64_t seed);

  const Clock& clock() const override { return clock_; }
  double elapsed_s() const { return us_to_s(clock_.now_us() - t0_us_); }
  // Runs physics, the FC and the scenario up to t_us (never backwards).
  void advance_to(TimeUs t_us) override;

  // Camera: the next frame exposed at the camera rate, rendered from the true pose at exposure.
  // Advances the world to the delivery time (capture_latency after the exposure, plus the
  // scenario's jitter: frames behind a late one wait in a 4-buffer queue, a fifth is lost).
  // nullopt while the camera is stalled or a frame is dropped (the world still advances).
  std::optional<Frame> next_frame() override;
  // ADC: what the sonars' analog outputs read at now.
  AdcSample adc_sample(TimeUs now_us) override;
  // Serial: bytes from the FC that have arrived by now_us, each chunk with its arrival time;
  // bytes to the FC.
  std::size_t read_serial(TimeUs now_us, std::vector<TimedBytes>& out);
  void read_serial(TimeUs now_us, std::vector<std::uint8_t>& out);
  void write_serial(TimeUs now_us, const std::uint8_t* data, std::size_t size);

  // Truth, for the judge and the logs.
  const VehicleState& vehicle() const override { return vehicle_.state(); }
  Eigen::Vector2d pad_ne_m() const override { return options_.pad_ne_m; }
  double ground_z_ned_m(const Eigen::Vector2d& ne_m) const override {
    return terrain_->ground_z_ned_m(ne_m);
  }
  const Terrain& terrain() const { return *terrain_; }
  bool fc_armed() const override { return fc_.armed(); }
  bool fc_in_guided() const override { return fc_.mode() == mavlink::FlightMode::kGuided; }
  const FcSim& fc() const { return fc_; }
  FcSim& fc() { return fc_; }
  Eigen::Vector3d wind_ned_m_s() const override { return wind_.current(); }
  const SimOptions& options() const { return options_; }
  const SceneOptions& scene() const { return sensors_.scene(); }
  double max_gust_m_s() const override { return wind_.max_gust_m_s_seen(); }
  const cv::Mat& last_image() const override { return sensors_.last_image(); }
  bool pilot_takeover(TimeUs t_us) override {
    fc_.set_mode(mavlink::FlightMode::kPosition, t_us);
    return true;
  }
  bool link_down(TimeUs t_us) const;
  // The type="sim" camera, ADC and serial link over this world.
  BackendRegistry backends() override;

 private:
  void physics_step(TimeUs t_us, double dt_s);
  // The camera's next exposure, rendered now, queued for its delivery.
  void expose_frame();
  // The scenario's serial faults on bytes about to cross the link (dt_s since the last).
  void damage_serial(std::vector<std::uint8_t>& bytes, double dt_s);

  const Config& config_;
  SimOptions options_;
  SimClock clock_;
  TimeUs t0_us_ = 0;
  std::shared_ptr<const Terrain> terrain_;  // shared with the sensors and the FC
  SimRandom random_;
  Vehicle vehicle_;
  Wind wind_;
  FcSim fc_;
  SimSensors sensors_;
  TimeUs physics_us_ = 0;  // the time physics has reached
  TimeUs physics_dt_us_ = 2'000;
  bool gps_glitched_ = false;
  bool fc_rebooted_ = false;
  static constexpr int kRequestRetries = 5;
  std::optional<TimeUs> request_sent_us_;  // the ground station's last request
  int request_attempts_ = 0;
  int frames_to_drop_ = 0;  // of the current drop burst
  struct QueuedFrame {
    TimeUs delivery_us = 0;
    std::optional<Frame> frame;  // nullopt: stalled or dropped
  };
  static constexpr std::size_t kCameraBuffers = 4;  // a V4L2 driver's queue
  std::deque<QueuedFrame> camera_queue_;            // exposed, not yet delivered
  TimeUs last_write_us_ = 0;                        // to the FC
  TimeUs next_exposure_us_ = 0;
  TimeUs frame_period_us_ = 0;
  TimeUs next_sonar_us_ = 0;
  TimeUs sonar_period_us_ = 100'000;
  std::deque<std::pair<TimeUs, std::vector<std::uint8_t>>> from_fc_;  // (arrival, bytes)
  std::deque<std::pair<TimeUs, std::vector<std::uint8_t>>> to_fc_;
  std::vector<std::uint8_t> fc_out_;
};

// The type="sim" serial link over one world.
std::unique_ptr<SerialLink> make_sim_serial(SimWorld& world);

}  // namespace vtol
