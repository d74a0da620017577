#include "vtolpilot/sim/sensors.hpp"

#include "vtolpilot/hal/adc_backends.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace vtol {

SimSensors::SimSensors(const Config& config, const SimOptions& options,
                       const Eigen::Vector2d& pad_ne_m, std::uint64_t seed,
                       std::shared_ptr<const Terrain> terrain)
    : config_(config),
      options_(options),
      terrain_(terrain ? std::move(terrain) : std::make_shared<const Terrain>()) {
  scene_.width_px = config_.camera.width_px;
  scene_.height_px = config_.camera.height_px;
  scene_.pad_ne_m = pad_ne_m;
  scene_.pad_radius_m = config_.detector.pad_radius_m;  // the pad the detector looks for
  scene_.texture_seed = static_cast<std::uint32_t>(seed & 0xFFFFFFFFu) | 1u;
  scene_.seed = seed;
  scene_.noise_sigma = 2.0;
  scene_.draw_pad = options_.faults.pad_visible;
  scene_.terrain = terrain_;
  if (options_.faults.distractors > 0) {
    add_random_distractors(scene_, options_.faults.distractors, pad_ne_m, 4.0,
                           seed ^ 0xD1B54A32D192ED03ULL);
  }
  if (options_.faults.decoy_distance_m >= 0) {
    // A second pad: the same disc in the same red, in a direction of the seed's.
    const double angle = 2.0 * M_PI * static_cast<double>((seed * 0x9E3779B97F4A7C15ULL) >> 11) *
                         (1.0 / 9007199254740992.0);
    RedDistractor decoy;
    decoy.shape = RedDistractor::Shape::kDisc;
    decoy.size_m = scene_.pad_radius_m;
    decoy.bgr = scene_.pad_bgr;
    decoy.ne_m = pad_ne_m + options_.faults.decoy_distance_m *
                                Eigen::Vector2d(std::cos(angle), std::sin(angle));
    scene_.distractors.push_back(decoy);
  }
  // 2 cm per texel: finer than the ground texture's finest blobs (about 3 cm).
  renderer_ = std::make_unique<SceneRenderer>(scene_, config_.lens, config_.mount, 0.02);
}

void SimSensors::update_triggers(TimeUs t_us, bool requested, double height_m) {
  if (!requested) return;
  const SimFaultOptions& f = options_.faults;
  const double heights[kSimFaultCount] = {f.occlusion_height_m,    f.sonar_failure_height_m,
                                          f.camera_stall_height_m, f.link_loss_height_m,
                                          f.gps_glitch_height_m,   f.fc_reboot_height_m,
                                          f.sonar_stuck_height_m};
  for (std::size_t i = 0; i < kSimFaultCount; ++i) {
    if (!triggered_us_[i] && heights[i] >= 0 && height_m <= heights[i]) triggered_us_[i] = t_us;
  }
}

bool SimSensors::fault_active(SimFault fault, TimeUs t_us) const {
  const SimFaultOptions& f = options_.faults;
  const double durations_s[kSimFaultCount] = {
      f.occlusion_duration_s, -1.0, f.camera_stall_duration_s, f.link_loss_duration_s, -1.0,
      f.fc_reboot_gap_s,      -1.0};
  const auto i = static_cast<std::size_t>(fault);
  const std::optional<TimeUs>& t = triggered_us_[i];
  return t && t_us >= *t && (durations_s[i] < 0 || t_us < *t + s_to_us(durations_s[i]));
}

void SimSensors::range_sonars(TimeUs t_us, const VehicleState& v, SimRandom& random) {
  const Eigen::Matrix3d R = v.R_ned_body();
  const Eigen::Vector3d beam = R * Eigen::Vector3d::UnitZ();
  const bool failed = fault_active(SimFault::kSonar, t_us);
  // Stuck: the reading the legs had when the fault came, from then on.
  if (!stuck_counts_ && fault_active(SimFault::kSonarStuck, t_us)) stuck_counts_ = sonar_counts_;
  const SonarOptions& so = config_.sonars;
  int leg_index = 0;
  sonar_valid_mask_ = 0;
  for (const SonarLegOptions& leg : so.legs) {
    const Eigen::Vector3d p_leg = v.p_ned_m + R * Eigen::Vector3d(leg.x_m, leg.y_m, leg.z_m);
    double range_m = so.max_range_m;  // no echo: the MB1210 reports its maximum
    if (p_leg.z() >= terrain_->ground_z_ned_m(p_leg.head<2>())) {
      range_m = so.min_range_m;  // the transducer at or in the ground: closer than its minimum
    } else if (beam.z() > std::cos(options_.sonar.beam_half_angle_rad)) {
      // Along the beam's axis to the ground (no limit here: past the maximum it clamps below).
      const std::optional<double> axis_m =
          terrain_->ray_range_m(p_leg, beam, std::numeric_limits<double>::infinity());
      const double noise_m = options_.sonar.noise_sigma_m * random.normal(random.rng);
      if (axis_m) range_m = *axis_m + noise_m;
    }
    if (random.uniform(random.rng) < options_.sonar.spike_probability)
      range_m = so.min_range_m + random.uniform(random.rng) * (so.max_range_m - so.min_range_m);
    // Closer than its minimum it reads the minimum; past its maximum, the maximum.
    range_m = std::clamp(range_m, so.min_range_m, so.max_range_m);
    if (failed && leg_index < options_.faults.sonar_failed_legs) range_m = 0.0;  // 0 V
    const long counts = std::lround(range_m / so.m_per_count);  // the ADC's quantisation
    const auto ch = static_cast<std::size_t>(leg.channel);
    sonar_counts_[ch] = static_cast<std::uint16_t>(std::clamp(counts, 0L, long{kAdcMaxCounts}));
    if (stuck_counts_ && leg_index < options_.faults.sonar_stuck_legs)
      sonar_counts_[ch] = (*stuck_counts_)[ch];
    sonar_valid_mask_ = static_cast<std::uint8_t>(sonar_valid_mask_ | (1U << leg.channel));
    ++leg_index;
  }
}

AdcSample SimSensors::adc_sample(TimeUs t_us) const {
  AdcSample s;
  s.t_us = t_us;
  s.counts = sonar_counts_;
  s.valid_mask = sonar_valid_mask_;
  return s;
}

Frame SimSensors::render(TimeUs t_exposure_us, const VehicleState& v) {
  VehiclePose pose;
  pose.p_ned_m = v.p_ned_m;
  pose.roll_rad = v.roll_rad();
  pose.pitch_rad = v.pitch_rad();
  pose.yaw_rad = v.yaw_rad();
  const bool covered = fault_active(SimFault::kOcclusion, t_exposure_us);
  const bool draw_pad = scene_.draw_pad && !covered;
  // Two buffers in turn: the loop is done with a frame by the next grab, the last image is kept
  // for the video; a buffer somebody still holds is replaced, not overwritten.
  cv::Mat& buffer = buffers_[frames_ % buffers_.size()];
  if (buffer.u != nullptr && buffer.u->refcount > 1) buffer = cv::Mat();
  renderer_->render_into(pose, draw_pad, frames_, buffer);
  Frame frame;
  frame.image = buffer;
  last_image_ = frame.image;
  frame.t_capture_us = t_exposure_us;
  frame.sequence = frames_++;
  return frame;
}

}  // namespace vtol
