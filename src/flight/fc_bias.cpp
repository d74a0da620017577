#include "vtolpilot/flight/fc_bias.hpp"

#include <cmath>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, FcBiasOptions& o) {
  s.duration("time_constant", o.time_constant_us, 10'000, 30 * kUsPerSecond,
             "Low-pass time constant of the velocity bias (flight controller's velocity minus "
             "optical flow's velocity over the ground)");
  s.duration("stale_after", o.stale_after_us, 10'000, 10 * kUsPerSecond,
             "Without a flow measurement for this long the bias is unknown and restarts");
  s.integer("min_samples", o.min_samples, 1, 1000, "Flow measurements before the bias is used");
  s.number("max_bias", o.max_bias_m_s, Dimension::kSpeed, 0.01, 10,
           "A measurement this far from a valid estimate is rejected as a bad flow field");
}

std::optional<Eigen::Vector2d> FcBiasFilter::step(TimeUs t_us,
                                                  const std::optional<FlowMeasurement>& flow) {
  if (last_us_ && t_us - *last_us_ > options_.stale_after_us) {
    samples_ = 0;
    last_us_.reset();
  }
  if (flow && flow->ground.valid && (!last_us_ || flow->t_us > *last_us_)) {
    const Eigen::Vector3d& v_fc = flow->v_fc_reported_ned_m_s.value_or(flow->v_fc_ned_m_s);
    const Eigen::Vector2d z = v_fc.head<2>() - flow->ground_velocity_ne_m_s();
    if (samples_ == 0) {
      b_ = z;
      samples_ = 1;
      last_us_ = flow->t_us;
    } else if (samples_ >= options_.min_samples && (z - b_).norm() > options_.max_bias_m_s) {
      ++rejected_;
    } else {
      const double dt_s = us_to_s(flow->t_us - *last_us_);
      b_ += (1.0 - std::exp(-dt_s / us_to_s(options_.time_constant_us))) * (z - b_);
      ++samples_;
      last_us_ = flow->t_us;
    }
  }
  if (samples_ < options_.min_samples) return std::nullopt;
  return b_;
}

}  // namespace vtol
