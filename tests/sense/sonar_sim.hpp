// Test geometry for the sonar tests: exact beam ranges of a tilted vehicle over a plane, and ADC
// samples built from ranges. Independent of the code under test: the ray–plane intersection is
// written out here, the rotation from elementary matrices.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "support/random.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/sense/sonar.hpp"

namespace vtol::test {

// Seeded random numbers: every run draws the same.

// Ground plane in the level frame (x forward, y right, z down, origin at the body origin):
// depth z = height + slope_x·x + slope_y·y.
struct Plane {
  double height_m = 0.0;
  double slope_x = 0.0;
  double slope_y = 0.0;
};

// Body → level for roll then pitch (FRD, ZYX Euler without yaw), from elementary rotations.
inline Eigen::Matrix3d level_from_body(double roll_rad, double pitch_rad) {
  const double cr = std::cos(roll_rad), sr = std::sin(roll_rad);
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  Eigen::Matrix3d rx, ry;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  return ry * rx;
}

// Range along body z from each leg to the plane.
inline std::vector<double> beam_ranges(const SonarOptions& options, const Plane& g, double roll_rad,
                                       double pitch_rad) {
  const Eigen::Matrix3d R = level_from_body(roll_rad, pitch_rad);
  const Eigen::Vector3d d = R.col(2);
  std::vector<double> ranges;
  for (const SonarLegOptions& leg : options.legs) {
    const Eigen::Vector3d o = R * Eigen::Vector3d(leg.x_m, leg.y_m, leg.z_m);
    const double t = (g.height_m + g.slope_x * o.x() + g.slope_y * o.y() - o.z()) /
                     (d.z() - g.slope_x * d.x() - g.slope_y * d.y());
    ranges.push_back(t);
  }
  return ranges;
}

// Valid SonarRange readings with exactly these ranges (no quantisation), at t_us.
inline std::vector<SonarRange> readings(const std::vector<double>& ranges_m, TimeUs t_us = 0) {
  std::vector<SonarRange> out;
  for (double r : ranges_m) out.push_back({r, SonarStatus::kOk, t_us});
  return out;
}

// An ADC sample of the default four legs (channels 0..3) from counts.
inline AdcSample sample_of(TimeUs t_us, std::vector<int> counts) {
  AdcSample s;
  s.t_us = t_us;
  for (std::size_t c = 0; c < counts.size(); ++c) {
    if (counts[c] < 0) continue;  // negative: channel not read
    s.counts[c] = static_cast<std::uint16_t>(counts[c]);
    s.valid_mask = static_cast<std::uint8_t>(s.valid_mask | (1U << c));
  }
  return s;
}

}  // namespace vtol::test
