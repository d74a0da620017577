#include "vtolpilot/core/geodetic.hpp"

#include <cmath>

namespace vtol {

namespace {
constexpr double kEarthRadius_m = 6378137.0;
constexpr double kDegToRad = M_PI / 180.0;
}  // namespace

Eigen::Vector3d local_ned_m(const GeodeticOrigin& origin, double lat_deg, double lon_deg,
                            double alt_m) {
  const double cos_lat0 = std::cos(origin.lat_deg * kDegToRad);
  return {(lat_deg - origin.lat_deg) * kDegToRad * kEarthRadius_m,
          (lon_deg - origin.lon_deg) * kDegToRad * kEarthRadius_m * cos_lat0,
          -(alt_m - origin.alt_m)};
}

}  // namespace vtol
