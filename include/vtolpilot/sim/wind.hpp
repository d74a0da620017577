// Wind at the vehicle for the simulator: a steady wind, discrete 1−cosine gusts and Dryden-like
// turbulence (a first-order Gauss–Markov process per axis). Pure and seeded: the same options
// and seed give the same wind sequence for the same steps.
//
// A gust blows along a horizontal direction drawn once per gust (within ±gust_spread of
// gust_direction, measured from north towards east, the way the air moves; a spread of 180°
// is uniform) with the shape A·(1 − cos(2π t/D))/2 over its duration D, so its magnitude never
// exceeds its peak A, drawn uniformly in [gust_min_ratio, 1]·gust_max. Gusts start after
// exponentially distributed quiet intervals of mean gust_interval.
#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

struct WindOptions {
  double steady_north_m_s = 0.0;
  double steady_east_m_s = 0.0;
  double gust_max_m_s = 0.0;                    // peak gust amplitude; 0 disables gusts
  double gust_min_ratio = 0.5;                  // gust peaks are uniform in [ratio, 1]·gust_max
  TimeUs gust_interval_us = 10 * kUsPerSecond;  // mean quiet time between gusts
  TimeUs gust_duration_us = 3 * kUsPerSecond;   // length of one 1−cosine gust
  double gust_direction_rad = 0.0;  // mean direction the gust air moves to (from north, east +)
  double gust_spread_rad = 3.14159265358979323846;  // ± around the mean; π: any direction
  double turbulence_sigma_m_s = 0.0;                // horizontal, per axis
  double turbulence_vertical_sigma_m_s = 0.0;       // down axis
  TimeUs turbulence_correlation_us = 2 * kUsPerSecond;
};
void describe(config::Schema& s, WindOptions& o);

class Wind {
 public:
  Wind(const WindOptions& options, std::uint64_t seed);

  // Advances dt_s and returns the wind (NED, m/s, the velocity of the air) at the new time.
  Eigen::Vector3d step(double dt_s);
  Eigen::Vector3d current() const { return steady_ + gust_ + turbulence_; }
  Eigen::Vector3d gust() const { return gust_; }
  Eigen::Vector3d turbulence() const { return turbulence_; }
  // Largest gust magnitude (without steady wind and turbulence) so far.
  double max_gust_m_s_seen() const { return max_gust_m_s_seen_; }
  int gusts_started() const { return gusts_started_; }
  double time_s() const { return t_s_; }

 private:
  void schedule_next_gust(double after_s);

  WindOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  double t_s_ = 0.0;
  Eigen::Vector3d steady_;
  Eigen::Vector3d gust_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d turbulence_ = Eigen::Vector3d::Zero();
  // The gust being blown, or the next one's start time.
  bool gust_active_ = false;
  double gust_start_s_ = 0.0;
  double gust_peak_m_s_ = 0.0;
  Eigen::Vector3d gust_direction_ = Eigen::Vector3d::UnitX();
  double max_gust_m_s_seen_ = 0.0;
  int gusts_started_ = 0;
};

}  // namespace vtol
