// The terrain map: ground points in the local NED frame (from the triangulation, or a PLY file)
// and the ground's height under any horizontal position, for flight at a constant height above
// uneven ground.
//
// Storage: the points, searched by a nanoflann KDTreeSingleIndexDynamicAdaptor over their
// horizontal (north, east) coordinates only: the camera looks down, so the terrain under a
// position is the points within a horizontal radius of it, whatever their depth. Points enter in
// batches (add, one per tick: O(log n) amortised, no rebuild of the whole tree) and leave by age
// (prune: older than max_age) or by number (more than max_points: the oldest first); a leaving
// point is deleted lazily in the tree, and the storage is compacted (the tree rebuilt from the
// live points) once the dead outnumber the live.
//
// The estimate at a query point q = (n, e), from the points within radius of q that are no older
// than max_age at now (z is NED down, so the ground's height up is −z):
//   mean    the source design's: z = mean of z_i; σ² = max(s²/n, Σσ_i²/n²), s the sample standard
//           deviation (the scatter, or the points' own σ when they happen to agree). Biased on a
//           slope when the points are not centred on q, and not robust.
//   median  z = median of z_i; robust scale ŝ = 1.4826·MAD; σ = 1.2533·max(ŝ, rms σ_i)/√n.
//           Outliers: |z_i − z| > outlier_sigma·max(ŝ, σ_i).
//   plane   weighted least squares z_i = a + b·(n_i − n) + c·(e_i − e), weights 1/σ_i², so that
//           a is the ground at q itself and (b, c) its gradient (dz/dn, dz/de). Iterated up to
//           plane_iterations times: a point is an outlier when its standardised residual
//           |r_i|/σ_i exceeds outlier_sigma·max(1, ŝ_u), ŝ_u = 1.4826·median |r_i|/σ_i over all
//           points, and the fit is redone on the inliers. σ of a from (AᵀWA)⁻¹ scaled by
//           max(1, χ²/(m − 3)) over the m inliers. Falls back to median when fewer than
//           min_points inliers remain or the points' horizontal spread is degenerate (the
//           smaller principal spread below plane_min_spread·radius: a line of points).
// Invalid with fewer than min_points points in the radius.
//
// A look-ahead is estimate() at another point: estimate_along(p, v, T) asks at p + v·T.
// Pure: every point and query carries its time; nothing reads a clock.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

// A ground point in the local NED frame (z down: the ground's height up is −z), its 1σ
// uncertainty (m, isotropic) and when it was seen.
struct TerrainPoint {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();
  double sigma_m = 0.1;
  TimeUs t_us = 0;
};

enum class TerrainMethod { kMean, kMedian, kPlane };
const char* to_string(TerrainMethod method);
// "mean" | "median" | "plane".
Expected<TerrainMethod> parse_terrain_method(const std::string& name);

struct TerrainMapOptions {
  double radius_m = 3.0;                  // horizontal search radius around the query point
  std::string method = "plane";           // mean | median | plane
  int min_points = 8;                     // fewer in the radius: no estimate
  TimeUs max_age_us = 30 * kUsPerSecond;  // older points are pruned (and never used)
  int max_points = 60'000;                // more: the oldest are dropped first
  double max_sigma_m = 0.5;               // points less certain than this are not added
  double outlier_sigma = 3.0;             // outlier threshold in robust residual scales
  int plane_iterations = 3;               // fit, reject, refit
  double plane_min_spread = 0.1;          // of radius_m: below, the plane falls back to median
};
void describe(config::Schema& s, TerrainMapOptions& o);

enum class TerrainInvalid { kNone, kTooFewPoints, kBadQuery };
const char* to_string(TerrainInvalid reason);

struct TerrainHeight {
  bool valid = false;
  TerrainInvalid invalid_reason = TerrainInvalid::kTooFewPoints;
  double ground_z_ned_m = 0.0;  // the ground's NED z under the query point (height up = −z)
  double sigma_m = 0.0;         // 1σ of ground_z_ned_m
  int points = 0;               // in the radius and young enough (inliers and outliers)
  int outliers = 0;             // rejected by median / plane
  // dz/dn, dz/de (NED z per metre north / east) from the plane; zero for mean and median.
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  TerrainMethod method = TerrainMethod::kPlane;  // the one that produced the value
  bool fell_back = false;                        // plane asked, median used
};

struct TerrainMapStats {
  std::size_t added = 0;
  std::size_t rejected_sigma = 0;      // σ not finite, not positive or above max_sigma
  std::size_t rejected_invalid = 0;    // a coordinate not finite
  std::size_t rejected_duplicate = 0;  // the same point (time, position to 1 mm) again
  std::size_t pruned_age = 0;
  std::size_t dropped_full = 0;
  std::size_t compactions = 0;
};

class TerrainMap {
 public:
  // An unknown options.method is taken as plane; check it with parse_terrain_method (the
  // config loader's choice() already does).
  explicit TerrainMap(const TerrainMapOptions& options);
  ~TerrainMap();
  TerrainMap(TerrainMap&&) noexcept;
  TerrainMap& operator=(TerrainMap&&) noexcept;
  TerrainMap(const TerrainMap&) = delete;
  TerrainMap& operator=(const TerrainMap&) = delete;

  // Inserts a tick's points; returns how many were taken. Rejected: σ above max_sigma (or not
  // positive), coordinates not finite, and a point already stored (same t_us and position to
  // 1 mm: a batch handed twice is stored once). Then drops the oldest beyond max_points.
  std::size_t add(const std::vector<TerrainPoint>& points);
  // Removes the points older than now_us − max_age; returns how many.
  std::size_t prune(TimeUs now_us);
  void clear();

  std::size_t size() const;  // live points
  std::vector<TerrainPoint> live_points() const;
  // Indices (for point()) of the live points within radius_m horizontally of ne_m, whatever
  // their age, in no particular order; valid until the next add, prune or clear.
  std::vector<std::size_t> radius_query(const Eigen::Vector2d& ne_m, double radius_m) const;
  const TerrainPoint& point(std::size_t index) const;

  // The ground under ne_m (north, east, m) from the points no older than max_age at now_us.
  TerrainHeight estimate(const Eigen::Vector2d& ne_m, TimeUs now_us) const;
  // The ground lookahead_s ahead: estimate(p_ne_m + v_ne_m_s·lookahead_s, now_us).
  TerrainHeight estimate_along(const Eigen::Vector2d& p_ne_m, const Eigen::Vector2d& v_ne_m_s,
                               double lookahead_s, TimeUs now_us) const;

  const TerrainMapOptions& options() const { return options_; }
  TerrainMethod method() const { return method_; }
  const TerrainMapStats& stats() const { return stats_; }

 private:
  struct Index;
  void compact();
  void settle();
  void drop(std::size_t index);
  TerrainHeight estimate_from(const std::vector<std::size_t>& indices,
                              const Eigen::Vector2d& ne_m) const;

  TerrainMapOptions options_;
  TerrainMethod method_ = TerrainMethod::kPlane;
  std::unique_ptr<Index> index_;
  TerrainMapStats stats_;
};

// Reads the vertices of a PLY file (ascii, binary_little_endian or binary_big_endian 1.0, per
// the PLY format): the "vertex" element's x, y, z properties (any scalar type, in any order);
// other properties of the vertex, list properties (faces' vertex_indices) and other elements,
// before or after the vertices, are skipped. x, y, z are taken as north, east, down in the local
// NED frame, in metres: a map made in another frame (the marker's) is turned into NED by the
// caller. Every point gets sigma_m and t_us. Errors name the file and the line (header, ascii)
// or the element and byte offset (binary).
Expected<std::vector<TerrainPoint>> load_ply(const std::string& path, double sigma_m, TimeUs t_us);
// The same from the file's bytes (load_ply reads the file and calls it); source stands for the
// file in messages.
Expected<std::vector<TerrainPoint>> parse_ply(const std::string& text, const std::string& source,
                                              double sigma_m, TimeUs t_us);

}  // namespace vtol
