#include "vtolpilot/terrain/terrain_estimator.hpp"

#include <limits>

namespace vtol {

namespace {
// Prior points' time: newer than anything live, far from overflow in the age arithmetic.
constexpr TimeUs kPriorTimeUs = std::numeric_limits<TimeUs>::max() / 4;
}  // namespace

void describe(config::Schema& s, TerrainOptions& o) {
  s.flag("enabled", o.enabled,
         "Build the terrain map from the camera's tracks (and the prior map): the vision height "
         "source of terrain following");
  s.path("prior_map", o.prior_map,
         "A PLY point cloud of the terrain in local NED (x north, y east, z down, metres), "
         "loaded at start and never aged out; empty: none");
  s.number("prior_sigma", o.prior_sigma_m, config::Dimension::kLength, 0.001, 10,
           "The prior map's point uncertainty (1 sigma)");
  s.child("map", "The k-d tree of ground points and the local height estimate",
          [&o](config::Schema& c) { describe(c, o.map); });
  s.child("triangulation", "Ground points from the optical-flow tracks",
          [&o](config::Schema& c) { describe(c, o.triangulation); });
}

TerrainEstimator::TerrainEstimator(const TerrainOptions& options, const CameraModel& camera)
    : options_(options), triangulator_(options.triangulation, camera), map_(options.map) {}

Expected<TerrainEstimator> TerrainEstimator::create(const TerrainOptions& options,
                                                    const CameraModel& camera) {
  TerrainEstimator e(options, camera);
  if (!options.prior_map.empty()) {
    Expected<std::vector<TerrainPoint>> prior =
        load_ply(options.prior_map, options.prior_sigma_m, kPriorTimeUs);
    if (!prior) return prior.error();
    e.prior_points_ = e.map_.add(prior.value());
  }
  return e;
}

TerrainFrameStats TerrainEstimator::add_frame(const FlowResult& flow, TimeUs t_exposure_us,
                                              const AttitudeSample& attitude,
                                              const Eigen::Vector3d& p_ned_m) {
  TerrainFrameStats stats;
  const Eigen::Matrix3d R_ned_body =
      CameraModel::rotation_ned_body(attitude.roll_rad, attitude.pitch_rad, attitude.yaw_rad);
  const std::vector<TriangulatedPoint> points =
      triangulator_.add_frame(flow, t_exposure_us, R_ned_body, p_ned_m);
  stats.triangulated = points.size();
  // Tracks no longer followed never come back (ids are not reused): forget them.
  std::unordered_set<std::uint64_t> followed;
  for (const FlowVector& v : flow.vectors) followed.insert(v.id);
  for (auto it = added_tracks_.begin(); it != added_tracks_.end();) {
    it = followed.count(*it) ? std::next(it) : added_tracks_.erase(it);
  }
  std::vector<TerrainPoint> fresh;
  for (const TriangulatedPoint& p : points) {
    if (!added_tracks_.insert(p.track_id).second) continue;
    fresh.push_back(TerrainPoint{p.p_ned_m, p.sigma_m, p.t_us});
  }
  stats.added = map_.add(fresh);
  stats.pruned = map_.prune(t_exposure_us);
  return stats;
}

TerrainHeight TerrainEstimator::ground_at(const Eigen::Vector2d& ne_m, TimeUs now_us) const {
  return map_.estimate(ne_m, now_us);
}

void TerrainEstimator::shift_frame(const Eigen::Vector3d& d_ned_m) {
  std::vector<TerrainPoint> points = map_.live_points();
  for (TerrainPoint& p : points) p.p_ned_m += d_ned_m;
  map_.clear();
  map_.add(points);
  triangulator_.reset();
  added_tracks_.clear();
}

}  // namespace vtol
