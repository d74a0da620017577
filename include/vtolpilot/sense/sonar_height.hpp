// The sonar chain for one ADC sample: the per-sensor filter, the ground fusion at the attitude
// and the height Kalman filter (its JSON form is in loop/decision_log.hpp). Pure: the sample's
// time drives everything.
#pragma once

#include <vector>

#include "vtolpilot/sense/ground_fusion.hpp"
#include "vtolpilot/sense/height_filter.hpp"
#include "vtolpilot/sense/sonar.hpp"

namespace vtol {

struct SonarHeightStep {
  TimeUs t_us = 0;
  std::vector<SonarRange> legs;  // SonarFilter statuses, in the order of the legs
  GroundEstimate ground;
  bool new_sample = false;        // false: from at(), no new sample, nothing fused
  Fused fused = Fused::kIgnored;  // what the height filter did with the ground's height
  HeightEstimate height;          // the filter at t_us
};

class SonarHeight {
 public:
  SonarHeight(const SonarOptions& sonars, const HeightFilterOptions& filter);
  // roll/pitch: the attitude at the sample's time (0, 0 when unknown: level assumed). A sample
  // not newer than the last one is at(sample.t_us).
  SonarHeightStep on_sample(const AdcSample& sample, double roll_rad, double pitch_rad);
  // The state as of now_us without a new sample: stale legs drop out of the ground estimate,
  // the height filter is predicted to now_us; nothing is fused.
  SonarHeightStep at(TimeUs now_us) const;
  // The other measurements of the height filter (FC altitude, time-to-contact) go here.
  HeightFilter& height_filter() { return height_; }
  const SonarFilter& sonar_filter() const { return sonar_; }

 private:
  SonarOptions options_;
  SonarFilter sonar_;
  HeightFilter height_;
  double roll_rad_ = 0.0, pitch_rad_ = 0.0;  // of the last sample
};

}  // namespace vtol
