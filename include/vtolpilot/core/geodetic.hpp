// Geodetic coordinates to a local NED frame at an origin: the equirectangular projection on a
// sphere of the WGS-84 equatorial radius, north = Δlat·R, east = Δlon·R·cos(lat0), down = −Δalt.
// Over the few hundred metres of a flight it differs from PX4's azimuthal-equidistant map
// projection by less than a millimetre.
#pragma once

#include <Eigen/Core>

namespace vtol {

struct GeodeticOrigin {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
};

Eigen::Vector3d local_ned_m(const GeodeticOrigin& origin, double lat_deg, double lon_deg,
                            double alt_m);

}  // namespace vtol
