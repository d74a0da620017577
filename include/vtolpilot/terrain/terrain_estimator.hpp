// The loop's terrain stage: where the ground is, under the vehicle and ahead of it, for terrain
// following. Ground points come from the flow tracker's tracks, triangulated with the vehicle's
// pose at each frame's exposure (vision/track_triangulation.hpp), and from a prior map file
// (PLY, local NED); the terrain map (terrain_map.hpp) indexes them in a k-d tree and answers the
// radius query around any point with the ground's z and its σ.
//
// A track's point is added once, on its first emission (the triangulator refines it later under
// the same id; the map has no removal by id, and the first good point already passed the
// parallax and reprojection checks). Prior points never age: they carry the newest possible
// time, so that neither age nor the map's size drops them before live points.
// Pure: frames' flow and poses in, heights out; the prior file is read once at creation.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_set>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/state/history.hpp"
#include "vtolpilot/terrain/terrain_map.hpp"
#include "vtolpilot/vision/camera_model.hpp"
#include "vtolpilot/vision/optical_flow.hpp"
#include "vtolpilot/vision/track_triangulation.hpp"

namespace vtol {

struct TerrainOptions {
  bool enabled = false;   // build the map from the camera (and the prior) at all
  std::string prior_map;  // PLY point cloud in local NED (x north, y east, z down), optional
  double prior_sigma_m = 0.05;
  TerrainMapOptions map;
  TriangulationOptions triangulation;
};
// The <terrain> block: <map>, <triangulation>.
void describe(config::Schema& s, TerrainOptions& o);

struct TerrainFrameStats {
  std::size_t triangulated = 0;  // points the triangulator gave out on this frame
  std::size_t added = 0;         // new ones the map took
  std::size_t pruned = 0;
};

class TerrainEstimator {
 public:
  // Fails when the prior map cannot be read.
  static Expected<TerrainEstimator> create(const TerrainOptions& options,
                                           const CameraModel& camera);

  // One tracker frame (every one, in order) with the vehicle's attitude and position at its
  // exposure.
  TerrainFrameStats add_frame(const FlowResult& flow, TimeUs t_exposure_us,
                              const AttitudeSample& attitude, const Eigen::Vector3d& p_ned_m);
  // The ground under ne_m at now_us (radius query and the configured method).
  TerrainHeight ground_at(const Eigen::Vector2d& ne_m, TimeUs now_us) const;
  const TerrainMap& map() const { return map_; }
  // The FC's local frame jumped by d (new − old): the map's points are the same ground in new
  // coordinates; the tracks being triangulated, whose camera positions are in the old frame,
  // start again.
  void shift_frame(const Eigen::Vector3d& d_ned_m);
  std::size_t prior_points() const { return prior_points_; }

 private:
  TerrainEstimator(const TerrainOptions& options, const CameraModel& camera);

  TerrainOptions options_;
  TrackTriangulator triangulator_;
  TerrainMap map_;
  std::unordered_set<std::uint64_t> added_tracks_;  // of the tracks still followed
  std::size_t prior_points_ = 0;
};

}  // namespace vtol
