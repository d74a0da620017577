// The box search of the source design (an expanding square): from the vehicle to the landing
// coordinates, then legs north, east, south, west, ... of lengths L, L, 2L, 2L, 3L, 3L, ... so
// that successive rings are L apart — with a downward camera seeing the pad within about L of
// the track, nothing inside the square is missed. Pure geometry; the flight logic moves a point
// along it at the search speed.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"

namespace vtol {

struct SearchOptions {
  double leg_length_m = 3.0;  // L: the first leg, and the spacing of the rings
  double speed_m_s = 1.0;     // the desired position moves along the pattern at this speed
  int legs = 8;               // legs per pattern (8: a square of ±2L around the start)
};
void describe(config::Schema& s, SearchOptions& o);

class SearchPath {
 public:
  // from: where the vehicle is when the search starts; centre: the landing coordinates.
  SearchPath(const Eigen::Vector2d& from, const Eigen::Vector2d& centre,
             const SearchOptions& options);
  // The point at arc length s along the path (clamped to its ends).
  Eigen::Vector2d point(double s_m) const;
  double length_m() const { return length_m_; }
  const std::vector<Eigen::Vector2d>& waypoints() const { return waypoints_; }
  // The local frame moved by d (new − old): the same path, new coordinates.
  void shift(const Eigen::Vector2d& d_ne_m) {
    for (Eigen::Vector2d& w : waypoints_) w += d_ne_m;
  }

 private:
  std::vector<Eigen::Vector2d> waypoints_;
  std::vector<double> cumulative_m_;  // arc length at each waypoint
  double length_m_ = 0.0;
};

}  // namespace vtol
