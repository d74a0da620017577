// The simulated ground: a height field h(north, east) (metres, up) that everything in the world
// touching the ground uses — the camera's renderer, the sonars, the FC's rangefinder, the
// vehicle's contact and the judge. Pure and deterministic from its options and seed.
//
// Frames: world NED; h is up, so the ground surface is z_ned = −h(n, e).
//
// Kinds (`kind`):
//   flat   h = 0 everywhere: today's world, bit for bit (no pad disc, no grid).
//   hills  a sum of hill_count Gaussian hills, heights uniform in ½…1 of hill_amplitude,
//          1σ widths uniform in ¼…½ of hill_wavelength, centres uniform in the square of
//          half-side hill_extent around the pad, all drawn from the seed. Sampled once on a
//          kGridCell_m grid over the square plus 3σ (bilinear inside, error < 1 mm for the
//          default sizes); the exact sum outside.
//   step   h = step_height where s ≥ step_position, else 0 (s: distance along `direction` from
//          the pad centre; the step's face runs across the track).
//   slope  h = slope_grade · max(0, s − slope_start) (a ramp; 0.3 = 30 %).
//   ridge  h = ridge_height · exp(−(s − ridge_position)² / (2 ridge_width²)).
//   plane  h = tan(plane_slope) · s: one tilted plane through the pad centre.
//   dem    a grey image (8 or 16 bit) as a digital elevation model: h = value · dem_height_scale,
//          one pixel per dem_m_per_px, north up, the image centre at (dem_origin_north,
//          dem_origin_east); bilinear between pixel centres, the edge value beyond the image.
// Pad disc (every kind but flat): within pad radius + pad_margin of the pad centre the ground is
// level at the raw field's height at the centre, and blends back to the raw field over the next
// pad_blend metres (smoothstep), so the pad lies flat — unless pad_level is false: then the pad
// lies on the ground as it is (on a plane, tilted with it; drawn as its disc seen from above).
//
// Feature-poor patches: discs or rectangles where the ground texture is uniform (optical flow
// starves there): the listed <feature_poor> elements plus feature_poor_count generated ones
// (uniform in a square of half-side feature_poor_spread around the pad, clear of it; half discs
// of radius feature_poor_size, half rectangles of half length feature_poor_size).
//
// Rays: ray_range_m starts on the plane of the highest ground (or at the origin when below it)
// and marches: each step goes to where the ray would meet the ground were it level at the
// height under the current point (clearance / rz), at most march_step (kMarchStep_m) on
// horizontally — or, when longer, as far as the kind's grade bound L guarantees no crossing
// (clearance / (rz + L·|r_horizontal|)) — until the ray is under the ground; the crossing,
// bracketed, is refined by regula falsi (Illinois) to kRayTolerance_m. Ground narrower than the
// march step can be stepped over by a slanted ray; the ray ends at the lowest ground's plane. Exact
// (one division) for flat ground, and for a plane outside the vertical cylinder over the pad's
// level disc and blend (the march only inside it).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/expected.hpp"

namespace vtol {

// A patch of uniform ground: a disc (size = radius) or a rectangle (size = half length along
// angle, half_width across) rotated by angle about down, at (north, east).
struct FeaturePoorPatch {
  std::string shape = "disc";  // disc | rectangle
  Eigen::Vector2d ne_m = Eigen::Vector2d::Zero();
  double size_m = 1.0;
  double half_width_m = 0.5;
  double angle_rad = 0.0;
};
void describe(config::Schema& s, FeaturePoorPatch& o);

struct SimTerrainOptions {
  std::string kind = "flat";  // flat | hills | step | slope | ridge | plane | dem
  int seed = 0;               // hills and generated patches; 0: the run's seed
  // step, slope, ridge: the heading (from north, about down) along which s is measured.
  double direction_rad = 0.0;
  double hill_amplitude_m = 1.5;
  double hill_wavelength_m = 16.0;
  int hill_count = 8;
  double hill_extent_m = 25.0;
  double step_height_m = 1.0;
  double step_position_m = 3.0;
  double slope_grade = 0.3;
  double slope_start_m = 3.0;
  double ridge_height_m = 2.0;
  double ridge_width_m = 2.0;
  double ridge_position_m = 6.0;
  double plane_slope_rad = 10.0 * 3.14159265358979323846 / 180.0;
  std::string dem_path;
  double dem_m_per_px = 0.5;
  double dem_height_scale_m = 0.05;  // metres per grey level
  double dem_origin_north_m = 0.0;   // where the image centre lies
  double dem_origin_east_m = 0.0;
  bool pad_level = true;      // false: the pad lies on the ground as it is
  double pad_margin_m = 0.5;  // level ground this far beyond the pad's rim
  double pad_blend_m = 1.0;   // then back to the raw field over this distance
  int feature_poor_count = 0;
  double feature_poor_size_m = 1.5;
  double feature_poor_spread_m = 8.0;
  std::vector<FeaturePoorPatch> feature_poor;
};
void describe(config::Schema& s, SimTerrainOptions& o);

class Terrain {
 public:
  static constexpr double kGridCell_m = 0.1;   // hills' sampling grid
  static constexpr double kMarchStep_m = 0.1;  // largest horizontal step of a ray march
  static constexpr double kRayTolerance_m = 1e-3;

  // Flat ground, no patches.
  Terrain();
  // The pad (centre, radius) sets the level disc; seed is used when options.seed is 0. A DEM that
  // cannot be read gives flat ground and a failed status().
  Terrain(const SimTerrainOptions& options, const Eigen::Vector2d& pad_ne_m, double pad_radius_m,
          std::uint64_t seed);

  const Status& status() const { return status_; }
  const SimTerrainOptions& options() const { return options_; }
  // kind flat (or a DEM that failed): h = 0 everywhere.
  bool flat() const { return kind_ == Kind::kFlat; }
  bool has_feature_poor() const { return !patches_.empty(); }
  const std::vector<FeaturePoorPatch>& feature_poor_patches() const { return patches_; }

  // Height of the ground (up, metres) at (north, east).
  double height_m(const Eigen::Vector2d& ne_m) const { return height_m(ne_m.x(), ne_m.y()); }
  double height_m(double north_m, double east_m) const;
  // The ground's z in NED (= −height).
  double ground_z_ned_m(const Eigen::Vector2d& ne_m) const { return 0.0 - height_m(ne_m); }
  // ∂h/∂north, ∂h/∂east (central differences over 1 cm; 0 on flat ground).
  Eigen::Vector2d gradient(const Eigen::Vector2d& ne_m) const;
  // Distance along the unit direction dir_ned from origin_ned_m to the first ground crossing,
  // nullopt when none within max_range_m (or the origin is at or under the ground). Ground
  // narrower than the march step, max(march_step_m, march_step_per_range · range) horizontally,
  // can be stepped over by a slanted ray (the renderer grows it with the range, as its pixels).
  // start_hint_m: where the caller knows the ray is still in the air (the renderer: a little
  // short of its neighbouring rays' ranges); the march starts there when the ray is above the
  // ground at that range, from the start otherwise. A crossing before the hint is not looked for.
  std::optional<double> ray_range_m(const Eigen::Vector3d& origin_ned_m,
                                    const Eigen::Vector3d& dir_ned, double max_range_m,
                                    double march_step_m = kMarchStep_m,
                                    double march_step_per_range = 0.0,
                                    double start_hint_m = 0.0) const;
  bool feature_poor(const Eigen::Vector2d& ne_m) const { return feature_poor(ne_m.x(), ne_m.y()); }
  bool feature_poor(double north_m, double east_m) const;

  // Bounds of h over the world (+infinity above a slope) and the grade bound L (|∇h| ≤ L, 0 for
  // a step: only the horizontal step cap holds there), for ray marches.
  double min_height_m() const { return min_height_m_; }
  double max_height_m() const { return max_height_m_; }
  double grade_bound() const { return grade_bound_; }
  double pad_height_m() const { return pad_height_m_; }

 private:
  enum class Kind { kFlat, kHills, kStep, kSlope, kRidge, kPlane, kDem };
  // A plane: in closed form but inside the cylinder over the level disc and its blend.
  std::optional<double> plane_ray_range_m(const Eigen::Vector3d& origin_ned_m,
                                          const Eigen::Vector3d& dir_ned, double max_range_m,
                                          double march_step_m, double march_step_per_range,
                                          double start_hint_m) const;
  std::optional<double> march_ray_range_m(const Eigen::Vector3d& origin_ned_m,
                                          const Eigen::Vector3d& dir_ned, double max_range_m,
                                          double march_step_m, double march_step_per_range,
                                          double start_hint_m) const;
  struct Hill {
    Eigen::Vector2d ne_m;
    double height_m, inv_two_sigma2;
  };
  struct Grid {  // value(i, j) at north = north0 + i·cell, east = east0 + j·cell
    double north0 = 0, east0 = 0, cell = 1;
    int n_north = 0, n_east = 0;
    std::vector<float> h;
    double at(double north_m, double east_m, bool clamp) const;  // NaN outside unless clamp
  };
  double raw_height_m(double north_m, double east_m) const;
  double hills_exact_m(double north_m, double east_m) const;
  double grid_grade() const;

  SimTerrainOptions options_;
  Status status_;
  Kind kind_ = Kind::kFlat;
  Eigen::Vector2d pad_ne_m_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d along_ = Eigen::Vector2d::UnitX();  // unit vector of `direction`
  double level_radius_m_ = 0.0;                       // the pad disc
  double blend_m_ = 1.0;
  double pad_height_m_ = 0.0;
  std::vector<Hill> hills_;
  Grid grid_;
  std::vector<FeaturePoorPatch> patches_;
  double min_height_m_ = 0.0, max_height_m_ = 0.0, grade_bound_ = 0.0;
};

}  // namespace vtol
