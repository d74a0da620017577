#include "vtolpilot/sense/laser_height.hpp"

#include <cmath>

namespace vtol {

void describe(config::Schema& s, LaserHeightOptions& o) {
  s.choice("source", o.source, {"fc", "device", "none"},
           "Where the laser range comes from: the flight controller's downward DISTANCE_SENSOR "
           "(orientation PITCH_270), our own <rangefinder> device (a LIDAR-Lite v3 on I2C), or "
           "none");
  s.duration("max_age", o.max_age_us, 1'000, 10 * kUsPerSecond,
             "A range older than this is not a height");
  s.number("max_tilt", o.max_tilt_rad, config::Dimension::kAngle, 0, 1.2,
           "No height from the range while the vehicle tilts more than this");
  s.number("sigma", o.sigma_m, config::Dimension::kLength, 0.001, 5,
           "Range noise (1 sigma) when the sensor reports no covariance");
  s.number("offset", o.offset_m, config::Dimension::kLength, -2, 2,
           "The sensor's mounting below the body origin");
}

std::optional<LaserHeight> laser_height(const std::optional<RangeReading>& reading, double roll_rad,
                                        double pitch_rad, TimeUs now_us,
                                        const LaserHeightOptions& options) {
  if (options.source == "none" || !reading) return std::nullopt;
  const RangeReading& r = *reading;
  if (now_us - r.t_us > options.max_age_us || r.t_us > now_us + options.max_age_us) {
    return std::nullopt;
  }
  if (!(r.distance_m >= r.min_m && r.distance_m <= r.max_m) || r.distance_m <= 0) {
    return std::nullopt;
  }
  const double cos_tilt = std::cos(roll_rad) * std::cos(pitch_rad);
  if (cos_tilt < std::cos(options.max_tilt_rad)) return std::nullopt;
  const double sigma = r.sigma_m > 0 ? r.sigma_m : options.sigma_m;
  return LaserHeight{r.distance_m * cos_tilt + options.offset_m, sigma * cos_tilt};
}

}  // namespace vtol
