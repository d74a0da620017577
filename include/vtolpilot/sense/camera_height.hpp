// The camera's height above the ground for the vision stage, and its 1σ for a pad fix: which of
// the height sources to trust at a frame's exposure. In order:
//   1. the height filter at the exposure, while it is valid;
//   2. before that, the ground fit of the last ADC sample while the ADC is healthy (a stale
//      reading is no height);
//   3. the vehicle standing on its legs (every sonar below its minimum while the flight
//      controller says it is on the ground or disarmed): the configured standing height;
//   4. the sonars gone: the filter carried on the FC's altitude (its offset to the ground learnt
//      while they worked), as the source design falls back to the FC's height.
// Heights are of the sonar plane; the camera sits mount_z_m below it (body z down). Pure.
#pragma once

#include <optional>
#include <vector>

#include "vtolpilot/sense/ground_fusion.hpp"
#include "vtolpilot/sense/height_filter.hpp"
#include "vtolpilot/sense/sonar.hpp"

namespace vtol {

struct CameraHeightSources {
  HeightEstimate filtered;               // the height filter at the exposure
  std::optional<GroundEstimate> ground;  // the last sample's ground fit, while the ADC is healthy
  bool standing = false;                 // standing_on_legs()
  bool fc_alive = false;                 // the FC's altitude is coming in
};
std::optional<double> camera_height_m(const CameraHeightSources& sources, double mount_z_m,
                                      double standing_height_m);

// Every leg reads below its minimum range and the flight controller says the vehicle is on the
// ground or disarmed (an empty leg list is no evidence).
bool standing_on_legs(const std::vector<SonarRange>& legs, bool fc_on_ground_or_disarmed);

// 1σ of the camera height behind a pad fix: the filter's while valid, else at least a coarse one
// (a single sonar fit, or the FC's altitude without the sonars).
double camera_height_sigma_m(const HeightEstimate& filtered);

}  // namespace vtol
