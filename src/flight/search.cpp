#include "vtolpilot/flight/search.hpp"

#include <algorithm>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, SearchOptions& o) {
  s.number("leg_length", o.leg_length_m, Dimension::kLength, 0.1, 100,
           "Box search: length of the first leg and spacing of the expanding square's rings");
  s.number("speed", o.speed_m_s, Dimension::kSpeed, 0.05, 10,
           "Speed of the desired position along the search pattern");
  s.integer("legs", o.legs, 1, 100, "Legs of one pattern (north, east, south, west, ...)");
}

SearchPath::SearchPath(const Eigen::Vector2d& from, const Eigen::Vector2d& centre,
                       const SearchOptions& options) {
  waypoints_.push_back(from);
  waypoints_.push_back(centre);
  const Eigen::Vector2d directions[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};  // N, E, S, W
  Eigen::Vector2d p = centre;
  for (int i = 0; i < options.legs; ++i) {
    p += directions[i % 4] * (options.leg_length_m * (i / 2 + 1));
    waypoints_.push_back(p);
  }
  cumulative_m_.push_back(0.0);
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    cumulative_m_.push_back(cumulative_m_.back() + (waypoints_[i] - waypoints_[i - 1]).norm());
  }
  length_m_ = cumulative_m_.back();
}

Eigen::Vector2d SearchPath::point(double s_m) const {
  if (s_m <= 0) return waypoints_.front();
  if (s_m >= length_m_) return waypoints_.back();
  const auto it = std::upper_bound(cumulative_m_.begin(), cumulative_m_.end(), s_m);
  const std::size_t i = static_cast<std::size_t>(it - cumulative_m_.begin());  // ≥ 1
  const double segment = cumulative_m_[i] - cumulative_m_[i - 1];
  const double f = segment > 0 ? (s_m - cumulative_m_[i - 1]) / segment : 1.0;
  return waypoints_[i - 1] + f * (waypoints_[i] - waypoints_[i - 1]);
}

}  // namespace vtol
