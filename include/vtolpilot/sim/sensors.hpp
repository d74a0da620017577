// The simulated world's sensors and faults, whoever flies the vehicle (our vehicle model and FC
// model, or PX4 SITL): the camera image rendered from a true pose, the four sonars read through
// the ADC from a true pose over the flat ground, and the scenario's fault triggers.
//
// Faults: each starts when the vehicle first comes down to its trigger height after the ground
// station's request and lasts its duration (sonar failure: for good), so "mid-descent" means the
// same moment whatever the search took.
//
// Sonar: a beam along body +z from each configured leg to the terrain (sim/terrain.hpp), ranged
// along the beam's axis (not the nearest surface in its cone); past the beam's half angle no echo
// (the MB1210 then reads its maximum); a leg at or below the ground reads the minimum (closer
// than it can range);
// Gaussian noise, rare spikes, clamped to the sensor's range, quantised by the ADC.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/core/time.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/camera.hpp"
#include "vtolpilot/loop/config.hpp"
#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/sim/sim_options.hpp"
#include "vtolpilot/sim/terrain.hpp"
#include "vtolpilot/sim/vehicle.hpp"

namespace vtol {

// One random stream for a world: drawn from in the order the world's events happen, so that a
// seed replays the same run.
struct SimRandom {
  explicit SimRandom(std::uint64_t seed) : rng(seed) {}
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  std::uniform_real_distribution<double> uniform{0.0, 1.0};
};

enum class SimFault {
  kOcclusion = 0,
  kSonar = 1,
  kCamera = 2,
  kLink = 3,
  kGpsGlitch = 4,
  kFcReboot = 5,
  kSonarStuck = 6,
};
constexpr std::size_t kSimFaultCount = 7;

class SimSensors {
 public:
  // The scene: the pad at pad_ne_m (drawn unless the scenario hides it), the scenario's red
  // distractors around it, the ground texture from seed, on `terrain` (null: flat ground).
  SimSensors(const Config& config, const SimOptions& options, const Eigen::Vector2d& pad_ne_m,
             std::uint64_t seed, std::shared_ptr<const Terrain> terrain = nullptr);

  // Starts the faults whose trigger height the vehicle has come down to, once requested.
  void update_triggers(TimeUs t_us, bool requested, double height_m);
  bool fault_active(SimFault fault, TimeUs t_us) const;

  // One reading of every sonar from the true state v at t_us.
  void range_sonars(TimeUs t_us, const VehicleState& v, SimRandom& random);
  AdcSample adc_sample(TimeUs t_us) const;

  // The frame exposed at t_exposure_us from the true state v (the pad hidden while occluded).
  Frame render(TimeUs t_exposure_us, const VehicleState& v);
  const cv::Mat& last_image() const { return last_image_; }
  const SceneOptions& scene() const { return scene_; }
  const Terrain& terrain() const { return *terrain_; }

 private:
  const Config& config_;
  SimOptions options_;
  std::shared_ptr<const Terrain> terrain_;
  SceneOptions scene_;
  std::unique_ptr<SceneRenderer> renderer_;
  std::uint64_t frames_ = 0;
  std::array<std::uint16_t, kAdcMaxChannels> sonar_counts_{};
  std::uint8_t sonar_valid_mask_ = 0;
  // When each fault's trigger height was reached (indexed by SimFault).
  std::array<std::optional<TimeUs>, kSimFaultCount> triggered_us_{};
  std::optional<std::array<std::uint16_t, kAdcMaxChannels>> stuck_counts_;  // since stuck
  cv::Mat last_image_;
  std::array<cv::Mat, 2> buffers_;
};

}  // namespace vtol
