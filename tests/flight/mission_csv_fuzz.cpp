// libFuzzer target for the mission CSV (parse_mission_csv, read by the loop when a terrain-
// following mission names a file), with and without a latitude/longitude converter (the
// flight controller's flat-earth one about a home, as FcLink::global_to_local_ne).
// Properties, for any input:
// - it parses or gives an error naming the file ("mission.csv…");
// - an accepted mission has waypoints, each at a finite north/east, its height in
//   [0.5, 100] m, its speed in [0.05, 10] m/s and its hold in [0, 600] s (what the CSV allows,
//   or the options' defaults).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "vtolpilot/flight/terrain_following.hpp"

namespace vtol {
namespace {

struct Home {
  double lat_deg = 47.397742;
  double lon_deg = 8.545594;
};

std::optional<Eigen::Vector2d> flat_earth(double lat_deg, double lon_deg, const void* context) {
  const Home& home = *static_cast<const Home*>(context);
  constexpr double kEarthRadius_m = 6378137.0;
  constexpr double kDegToRad = M_PI / 180.0;
  return Eigen::Vector2d(
      (lat_deg - home.lat_deg) * kDegToRad * kEarthRadius_m,
      (lon_deg - home.lon_deg) * kDegToRad * kEarthRadius_m * std::cos(home.lat_deg * kDegToRad));
}

void check_mission(const Expected<std::vector<MissionWaypoint>>& mission) {
  if (!mission) {
    fuzz::require(mission.error().message.rfind("mission.csv", 0) == 0, "an error names the file");
    return;
  }
  fuzz::require(!mission->empty(), "an accepted mission has waypoints");
  for (const MissionWaypoint& w : *mission) {
    fuzz::require(w.ne_m.allFinite(), "a waypoint is at a finite north/east");
    fuzz::require(w.height_m >= 0.5 && w.height_m <= 100, "height in [0.5, 100] m");
    fuzz::require(w.speed_m_s >= 0.05 && w.speed_m_s <= 10, "speed in [0.05, 10] m/s");
    fuzz::require(w.hold_us >= 0 && w.hold_us <= 600 * kUsPerSecond, "hold in [0, 600] s");
  }
}

void check(const std::string& text) {
  const MissionOptions options;
  const Home home;
  check_mission(parse_mission_csv(text, "mission.csv", options));
  check_mission(parse_mission_csv(text, "mission.csv", options, flat_earth, &home));
}

}  // namespace
}  // namespace vtol

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vtol::check(vtol::fuzz::text_of(data, size));
  return 0;
}
