// The height above the terrain from a downward laser rangefinder (the flight controller's own,
// reported by DISTANCE_SENSOR, or a LIDAR-Lite on our I2C bus): the range along the body's z axis
// projected on the vertical, h = r·cos(roll)·cos(pitch) + offset, with the sensor mounted
// `offset` below the body origin (the projection is exact over level ground; over a slope the
// beam hits the ground off the vertical, and the error grows with tilt·slope, so tilts beyond
// max_tilt are not used). Valid while the reading is younger than max_age and inside the
// sensor's own range. Pure.
#pragma once

#include <optional>
#include <string>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

struct LaserHeightOptions {
  std::string source = "fc";  // fc: the FC's DISTANCE_SENSOR; device: <rangefinder>; none
  TimeUs max_age_us = 300'000;
  double max_tilt_rad = 20.0 * 3.14159265358979323846 / 180.0;
  double sigma_m = 0.03;  // when the sensor gives no covariance
  double offset_m = 0.0;  // the sensor below the body origin (metres, down)
};
void describe(config::Schema& s, LaserHeightOptions& o);

struct RangeReading {
  TimeUs t_us = 0;
  double distance_m = 0.0;
  double min_m = 0.0, max_m = 0.0;  // the sensor's own range
  double sigma_m = -1.0;            // < 0: unknown
};

struct LaserHeight {
  double height_m = 0.0;
  double sigma_m = 0.0;
};

std::optional<LaserHeight> laser_height(const std::optional<RangeReading>& reading, double roll_rad,
                                        double pitch_rad, TimeUs now_us,
                                        const LaserHeightOptions& options);

}  // namespace vtol
