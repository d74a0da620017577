#include "vtolpilot/sense/sonar_height.hpp"

#include <cmath>

namespace vtol {

namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

JsonObject ground_json(const GroundEstimate& g) {
  JsonObject o;
  o.field("valid", g.valid).field("fit", to_string(g.fit)).field("legs_used", g.legs_used);
  if (g.valid) {
    o.field("height_m", g.height_m).field("height_sigma_m", g.height_sigma_m);
  } else {
    o.null_field("height_m").null_field("height_sigma_m");
  }
  if (g.plane_valid) {
    o.field("ground_roll_deg", g.ground_roll_rad * kDegPerRad)
        .field("ground_pitch_deg", g.ground_pitch_rad * kDegPerRad)
        .field("residual_rms_m", g.residual_rms_m);
  } else {
    o.null_field("ground_roll_deg").null_field("ground_pitch_deg").null_field("residual_rms_m");
  }
  if (g.axis_valid) {
    o.field("axis_heading_deg", std::atan2(g.axis_level.y(), g.axis_level.x()) * kDegPerRad)
        .field("axis_slope_deg", g.axis_slope_rad * kDegPerRad);
  } else {
    o.null_field("axis_heading_deg").null_field("axis_slope_deg");
  }
  return o;
}

JsonObject height_json(const SonarHeightStep& step) {
  const HeightEstimate& h = step.height;
  JsonObject o;
  o.field("started", h.started).field("valid", h.valid).field("fused", to_string(step.fused));
  if (h.started) {
    o.field("height_m", h.height_m)
        .field("rate_m_s", h.rate_m_s)
        .field("height_sigma_m", h.height_sigma_m())
        .field("rate_sigma_m_s", h.rate_sigma_m_s());
  } else {
    o.null_field("height_m")
        .null_field("rate_m_s")
        .null_field("height_sigma_m")
        .null_field("rate_sigma_m_s");
  }
  if (h.sonar_age_us) {
    o.field("sonar_age_us", *h.sonar_age_us);
  } else {
    o.null_field("sonar_age_us");
  }
  return o;
}

}  // namespace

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

void add_sonar_height_fields(JsonObject& o, const SonarOptions& options, const AdcSample& sample,
                             const SonarHeightStep& step) {
  JsonObject legs;
  for (std::size_t i = 0; i < options.legs.size() && i < step.legs.size(); ++i) {
    const SonarLegOptions& leg = options.legs[i];
    const SonarRange& r = step.legs[i];
    JsonObject l;
    l.field("channel", leg.channel);
    if (sample.valid(leg.channel)) {
      l.field("counts", static_cast<int>(sample.counts[static_cast<std::size_t>(leg.channel)]))
          .field("range_m", r.range_m);
    } else {
      l.null_field("counts").null_field("range_m");
    }
    l.field("status", to_string(r.status));
    legs.field(leg.name.c_str(), l);
  }
  o.field("legs", legs);
  o.field("ground", ground_json(step.ground));
  o.field("height", height_json(step));
}

}  // namespace vtol
