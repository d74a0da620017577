#include "vtolpilot/sense/sonar_height.hpp"

#include <cmath>

namespace vtol {

SonarHeight::SonarHeight(const SonarOptions& sonars, const HeightFilterOptions& filter)
    : options_(sonars), sonar_(sonars), height_(filter) {}

SonarHeightStep SonarHeight::on_sample(const AdcSample& sample, double roll_rad, double pitch_rad) {
  if (sonar_.has_sample() && sample.t_us <= sonar_.last_sample_us()) return at(sample.t_us);
  SonarHeightStep step;
  step.t_us = sample.t_us;
  step.new_sample = true;
  roll_rad_ = roll_rad;
  pitch_rad_ = pitch_rad;
  step.legs = sonar_.update(sample);
  step.ground = fuse_ground(options_, step.legs, roll_rad, pitch_rad);
  if (step.ground.valid) {
    step.fused = height_.add_sonar(sample.t_us, step.ground.height_m, step.ground.height_sigma_m);
  }
  step.height = height_.estimate(sample.t_us);
  return step;
}

SonarHeightStep SonarHeight::at(TimeUs now_us) const {
  SonarHeightStep step;
  step.t_us = now_us;
  step.legs = sonar_.at(now_us);
  step.ground = fuse_ground(options_, step.legs, roll_rad_, pitch_rad_);
  step.height = height_.estimate(now_us);
  return step;
}

}  // namespace vtol
