#include "vtolpilot/sim/wind.hpp"

#include <algorithm>
#include <cmath>

namespace vtol {

using config::Dimension;

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void describe(config::Schema& s, WindOptions& o) {
  s.number("steady_north", o.steady_north_m_s, Dimension::kSpeed, -50, 50,
           "Steady wind, north component (the velocity of the air)");
  s.number("steady_east", o.steady_east_m_s, Dimension::kSpeed, -50, 50,
           "Steady wind, east component");
  s.number("gust_max", o.gust_max_m_s, Dimension::kSpeed, 0, 50,
           "Peak amplitude of the strongest gust; 0 disables gusts");
  s.number("gust_min_ratio", o.gust_min_ratio, Dimension::kRatio, 0, 1,
           "Gust peaks are drawn uniformly between this fraction of gust_max and gust_max");
  s.duration("gust_interval", o.gust_interval_us, 100'000, 3600 * kUsPerSecond,
             "Mean quiet time between gusts (exponentially distributed)");
  s.duration("gust_duration", o.gust_duration_us, 100'000, 600 * kUsPerSecond,
             "Length of one 1-cosine gust");
  s.number("gust_direction", o.gust_direction_rad, Dimension::kAngle, -2 * kPi, 2 * kPi,
           "Mean direction the gust air moves to, from north towards east");
  s.number("gust_spread", o.gust_spread_rad, Dimension::kAngle, 0, kPi,
           "Gust directions are uniform within this angle either side of gust_direction (180 "
           "deg: any direction)");
  s.number("turbulence_sigma", o.turbulence_sigma_m_s, Dimension::kSpeed, 0, 20,
           "Standard deviation of the horizontal turbulence, per axis");
  s.number("turbulence_vertical_sigma", o.turbulence_vertical_sigma_m_s, Dimension::kSpeed, 0, 20,
           "Standard deviation of the vertical turbulence");
  s.duration("turbulence_correlation", o.turbulence_correlation_us, 10'000, 600 * kUsPerSecond,
             "Correlation time of the turbulence (first-order Gauss-Markov)");
}

Wind::Wind(const WindOptions& options, std::uint64_t seed)
    : options_(options),
      rng_(seed),
      steady_(options.steady_north_m_s, options.steady_east_m_s, 0.0) {
  // Start in the stationary distribution so the turbulence has its sigma from the first step.
  turbulence_ = Eigen::Vector3d(options_.turbulence_sigma_m_s * normal_(rng_),
                                options_.turbulence_sigma_m_s * normal_(rng_),
                                options_.turbulence_vertical_sigma_m_s * normal_(rng_));
  schedule_next_gust(0.0);
}

void Wind::schedule_next_gust(double after_s) {
  gust_active_ = false;
  const double mean_s = std::max(us_to_s(options_.gust_interval_us), 1e-3);
  gust_start_s_ = after_s - mean_s * std::log(1.0 - uniform_(rng_));
}

Eigen::Vector3d Wind::step(double dt_s) {
  if (dt_s <= 0.0) return current();
  t_s_ += dt_s;

  const double tau_s = std::max(us_to_s(options_.turbulence_correlation_us), 1e-6);
  const double a = std::exp(-dt_s / tau_s);
  const double b = std::sqrt(1.0 - a * a);
  turbulence_.x() = a * turbulence_.x() + b * options_.turbulence_sigma_m_s * normal_(rng_);
  turbulence_.y() = a * turbulence_.y() + b * options_.turbulence_sigma_m_s * normal_(rng_);
  turbulence_.z() =
      a * turbulence_.z() + b * options_.turbulence_vertical_sigma_m_s * normal_(rng_);

  gust_.setZero();
  if (options_.gust_max_m_s > 0.0) {
    const double duration_s = std::max(us_to_s(options_.gust_duration_us), 1e-3);
    if (!gust_active_ && t_s_ >= gust_start_s_) {
      gust_active_ = true;
      ++gusts_started_;
      const double ratio =
          options_.gust_min_ratio + (1.0 - options_.gust_min_ratio) * uniform_(rng_);
      gust_peak_m_s_ = std::min(ratio, 1.0) * options_.gust_max_m_s;
      const double heading =
          options_.gust_direction_rad + options_.gust_spread_rad * (2.0 * uniform_(rng_) - 1.0);
      gust_direction_ = Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
    }
    if (gust_active_) {
      const double phase = (t_s_ - gust_start_s_) / duration_s;
      if (phase >= 1.0) {
        schedule_next_gust(gust_start_s_ + duration_s);
      } else {
        const double magnitude = 0.5 * gust_peak_m_s_ * (1.0 - std::cos(2.0 * kPi * phase));
        gust_ = magnitude * gust_direction_;
        max_gust_m_s_seen_ = std::max(max_gust_m_s_seen_, magnitude);
      }
    }
  }
  return current();
}

}  // namespace vtol
