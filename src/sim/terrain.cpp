#include "vtolpilot/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, FeaturePoorPatch& o) {
  s.choice("shape", o.shape, {"disc", "rectangle"}, "Disc or rectangle");
  s.number("north", o.ne_m.x(), Dimension::kLength, -1e4, 1e4, "Centre, north");
  s.number("east", o.ne_m.y(), Dimension::kLength, -1e4, 1e4, "Centre, east");
  s.number("size", o.size_m, Dimension::kLength, 0.01, 1000,
           "Disc: radius; rectangle: half length along angle");
  s.number("half_width", o.half_width_m, Dimension::kLength, 0.01, 1000,
           "Rectangle: half width across angle");
  s.number("angle", o.angle_rad, Dimension::kAngle, -2 * M_PI, 2 * M_PI,
           "Rectangle: heading of its length, from north");
}

void describe(config::Schema& s, SimTerrainOptions& o) {
  s.choice("kind", o.kind, {"flat", "hills", "step", "slope", "ridge", "plane", "dem"},
           "The ground's shape: flat (z = 0), hills (random Gaussian hills), step, slope (a "
           "ramp), ridge, plane (tilted through the pad), dem (an elevation image); every kind "
           "but flat keeps the ground level around the pad unless pad_level is false");
  s.integer("seed", o.seed, 0, 1 << 30,
            "Seed of the hills and of the generated feature-poor patches (0: the run's seed)");
  s.number("direction", o.direction_rad, Dimension::kAngle, -2 * M_PI, 2 * M_PI,
           "step, slope, ridge: heading (from north) along which their positions are measured "
           "from the pad centre");
  s.number("hill_amplitude", o.hill_amplitude_m, Dimension::kLength, 0, 100,
           "hills: largest hill height (each ½…1 of it)");
  s.number("hill_wavelength", o.hill_wavelength_m, Dimension::kLength, 0.5, 1000,
           "hills: size of a hill (1σ width ¼…½ of it)");
  s.integer("hill_count", o.hill_count, 0, 64, "hills: how many");
  s.number("hill_extent", o.hill_extent_m, Dimension::kLength, 1, 500,
           "hills: centres in a square of this half side around the pad");
  s.number("step_height", o.step_height_m, Dimension::kLength, -20, 20,
           "step: height of the ground beyond the step");
  s.number("step_position", o.step_position_m, Dimension::kLength, -1000, 1000,
           "step: distance of the step's face from the pad centre along direction");
  s.number("slope_grade", o.slope_grade, Dimension::kRatio, -2, 2,
           "slope: rise per metre (0.3 = 30 %)");
  s.number("slope_start", o.slope_start_m, Dimension::kLength, -1000, 1000,
           "slope: where the ramp starts, from the pad centre along direction");
  s.number("ridge_height", o.ridge_height_m, Dimension::kLength, -100, 100, "ridge: crest height");
  s.number("ridge_width", o.ridge_width_m, Dimension::kLength, 0.05, 1000,
           "ridge: 1σ half width of its Gaussian cross-section");
  s.number("ridge_position", o.ridge_position_m, Dimension::kLength, -1000, 1000,
           "ridge: distance of the crest from the pad centre along direction");
  s.number("plane_slope", o.plane_slope_rad, Dimension::kAngle, -1.2, 1.2,
           "plane: its angle from the horizontal, rising along direction");
  s.path("dem_path", o.dem_path, "dem: grey image (8 or 16 bit) of heights, north up");
  s.number("dem_m_per_px", o.dem_m_per_px, Dimension::kLength, 0.001, 1000,
           "dem: ground size of one pixel");
  s.number("dem_height_scale", o.dem_height_scale_m, Dimension::kLength, 0, 100,
           "dem: height per grey level");
  s.number("dem_origin_north", o.dem_origin_north_m, Dimension::kLength, -1e5, 1e5,
           "dem: north of the image centre");
  s.number("dem_origin_east", o.dem_origin_east_m, Dimension::kLength, -1e5, 1e5,
           "dem: east of the image centre");
  s.flag("pad_level", o.pad_level,
         "The ground is levelled under the pad (false: the pad lies on the ground as it is)");
  s.number("pad_margin", o.pad_margin_m, Dimension::kLength, 0, 100,
           "Level ground this far beyond the pad's rim (not flat kind)");
  s.number("pad_blend", o.pad_blend_m, Dimension::kLength, 0.01, 100,
           "Then back to the terrain over this distance");
  s.integer("feature_poor_count", o.feature_poor_count, 0, 1000,
            "Generated patches of uniform ground (no texture: optical flow starves there)");
  s.number("feature_poor_size", o.feature_poor_size_m, Dimension::kLength, 0.05, 100,
           "Generated patches: disc radius, rectangle half length");
  s.number("feature_poor_spread", o.feature_poor_spread_m, Dimension::kLength, 0, 1000,
           "Generated patches: in a square of this half side around the pad");
  s.list("feature_poor", "A patch of uniform ground", 0, 256,
         config::list_of(o.feature_poor,
                         [](config::Schema& item, FeaturePoorPatch& p) { describe(item, p); }));
  s.require(o.kind != "dem" || !o.dem_path.empty(), "kind dem needs dem_path");
}

namespace {

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

bool in_patch(const FeaturePoorPatch& p, double north_m, double east_m) {
  const double dn = north_m - p.ne_m.x(), de = east_m - p.ne_m.y();
  if (p.shape == "rectangle") {
    const double c = std::cos(p.angle_rad), s = std::sin(p.angle_rad);
    return std::abs(c * dn + s * de) <= p.size_m && std::abs(-s * dn + c * de) <= p.half_width_m;
  }
  return dn * dn + de * de <= p.size_m * p.size_m;
}

}  // namespace

double Terrain::Grid::at(double north_m, double east_m, bool clamp) const {
  double x = (north_m - north0) / cell, y = (east_m - east0) / cell;
  const double x_max = n_north - 1, y_max = n_east - 1;
  if (!clamp && (x < 0 || y < 0 || x > x_max || y > y_max))
    return std::numeric_limits<double>::quiet_NaN();
  x = std::clamp(x, 0.0, x_max);
  y = std::clamp(y, 0.0, y_max);
  const int i = std::min(static_cast<int>(x), n_north - 2);
  const int j = std::min(static_cast<int>(y), n_east - 2);
  const double tx = x - i, ty = y - j;
  const float* r0 = &h[static_cast<std::size_t>(i) * n_east + j];
  const float* r1 = r0 + n_east;
  return (1 - tx) * ((1 - ty) * r0[0] + ty * r0[1]) + tx * ((1 - ty) * r1[0] + ty * r1[1]);
}

double Terrain::grid_grade() const {
  // Bilinear interpolation is steepest along a cell edge: the largest neighbour difference, on
  // both axes at once at worst.
  double grade = 0.0;
  for (int i = 0; i < grid_.n_north; ++i) {
    for (int j = 0; j < grid_.n_east; ++j) {
      const std::size_t k = static_cast<std::size_t>(i) * grid_.n_east + j;
      if (i + 1 < grid_.n_north)
        grade =
            std::max(grade, static_cast<double>(std::abs(grid_.h[k + grid_.n_east] - grid_.h[k])));
      if (j + 1 < grid_.n_east)
        grade = std::max(grade, static_cast<double>(std::abs(grid_.h[k + 1] - grid_.h[k])));
    }
  }
  return std::sqrt(2.0) * grade / grid_.cell;
}

Terrain::Terrain() = default;

Terrain::Terrain(const SimTerrainOptions& options, const Eigen::Vector2d& pad_ne_m,
                 double pad_radius_m, std::uint64_t seed)
    : options_(options), pad_ne_m_(pad_ne_m) {
  const SimTerrainOptions& o = options_;
  const std::uint64_t s = o.seed != 0 ? static_cast<std::uint64_t>(o.seed) : seed;
  std::mt19937_64 rng(s ^ 0x7E44A1B5C0FFEE11ULL);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  along_ = Eigen::Vector2d(std::cos(o.direction_rad), std::sin(o.direction_rad));
  level_radius_m_ = pad_radius_m + o.pad_margin_m;
  blend_m_ = std::max(o.pad_blend_m, 1e-3);

  if (o.kind == "hills") {
    kind_ = Kind::kHills;
    double sigma_max = 0.0;
    for (int k = 0; k < o.hill_count; ++k) {
      Hill hill;
      hill.ne_m = pad_ne_m + o.hill_extent_m * Eigen::Vector2d(2 * u(rng) - 1, 2 * u(rng) - 1);
      hill.height_m = o.hill_amplitude_m * (0.5 + 0.5 * u(rng));
      const double sigma = o.hill_wavelength_m * (0.25 + 0.25 * u(rng));
      sigma_max = std::max(sigma_max, sigma);
      hill.inv_two_sigma2 = 1.0 / (2.0 * sigma * sigma);
      hills_.push_back(hill);
    }
    const double half = o.hill_extent_m + 3.0 * sigma_max;
    grid_.cell = kGridCell_m;
    grid_.north0 = pad_ne_m.x() - half;
    grid_.east0 = pad_ne_m.y() - half;
    grid_.n_north = grid_.n_east = static_cast<int>(std::ceil(2 * half / kGridCell_m)) + 1;
    grid_.h.resize(static_cast<std::size_t>(grid_.n_north) * grid_.n_east);
    for (int i = 0; i < grid_.n_north; ++i)
      for (int j = 0; j < grid_.n_east; ++j)
        grid_.h[static_cast<std::size_t>(i) * grid_.n_east + j] = static_cast<float>(
            hills_exact_m(grid_.north0 + i * grid_.cell, grid_.east0 + j * grid_.cell));
    // The field's maximum lies among the centres, inside the grid (plus the interpolation's
    // margin); outside it the hills only decay.
    min_height_m_ = 0.0;
    max_height_m_ = 1e-3 + *std::max_element(grid_.h.begin(), grid_.h.end());
    grade_bound_ = grid_grade();
  } else if (o.kind == "step") {
    kind_ = Kind::kStep;
    min_height_m_ = std::min(0.0, o.step_height_m);
    max_height_m_ = std::max(0.0, o.step_height_m);
    grade_bound_ = 0.0;  // a cliff: no bound, only the step cap
  } else if (o.kind == "slope") {
    kind_ = Kind::kSlope;
    const double inf = std::numeric_limits<double>::infinity();
    min_height_m_ = o.slope_grade >= 0 ? 0.0 : -inf;
    max_height_m_ = o.slope_grade >= 0 ? inf : 0.0;
    grade_bound_ = std::abs(o.slope_grade);
  } else if (o.kind == "ridge") {
    kind_ = Kind::kRidge;
    min_height_m_ = std::min(0.0, o.ridge_height_m);
    max_height_m_ = std::max(0.0, o.ridge_height_m);
    grade_bound_ = std::abs(o.ridge_height_m) / (o.ridge_width_m * std::sqrt(std::exp(1.0)));
  } else if (o.kind == "plane") {
    kind_ = Kind::kPlane;
    const double inf = std::numeric_limits<double>::infinity();
    min_height_m_ = -inf;
    max_height_m_ = inf;
    grade_bound_ = std::abs(std::tan(o.plane_slope_rad));
  } else if (o.kind == "dem") {
    cv::Mat image = cv::imread(o.dem_path, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH);
    if (image.empty() || image.rows < 2 || image.cols < 2) {
      status_ = make_error(ErrorCode::kNotFound, "cannot read the terrain's DEM " + o.dem_path);
    } else {
      kind_ = Kind::kDem;
      cv::Mat heights;
      image.convertTo(heights, CV_32F, o.dem_height_scale_m);
      grid_.cell = o.dem_m_per_px;
      grid_.n_north = heights.rows;
      grid_.n_east = heights.cols;
      // Row 0 is the northernmost: grid index i = rows − 1 − row.
      grid_.north0 = o.dem_origin_north_m - 0.5 * (heights.rows - 1) * grid_.cell;
      grid_.east0 = o.dem_origin_east_m - 0.5 * (heights.cols - 1) * grid_.cell;
      grid_.h.resize(static_cast<std::size_t>(heights.rows) * heights.cols);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (int i = 0; i < heights.rows; ++i) {
        const float* row = heights.ptr<float>(heights.rows - 1 - i);
        std::copy(row, row + heights.cols, &grid_.h[static_cast<std::size_t>(i) * heights.cols]);
      }
      for (const float v : grid_.h) {
        lo = std::min(lo, static_cast<double>(v));
        hi = std::max(hi, static_cast<double>(v));
      }
      min_height_m_ = lo;
      max_height_m_ = hi;
      grade_bound_ = grid_grade();
    }
  }
  if (kind_ != Kind::kFlat) pad_height_m_ = raw_height_m(pad_ne_m.x(), pad_ne_m.y());
  if (kind_ != Kind::kFlat && !o.pad_level) level_radius_m_ = -1.0;  // no level disc, no blend
  if (kind_ != Kind::kFlat && o.pad_level) {
    min_height_m_ = std::min(min_height_m_, pad_height_m_);
    max_height_m_ = std::max(max_height_m_, pad_height_m_);
    // The blend ring adds (w·(raw − pad))' ≤ 1.5 / blend · max |raw − pad| over the ring to the
    // raw field's own grade (sampled, with a margin; a step has no bound anyway).
    if (kind_ != Kind::kStep) {
      double deviation = 0.0;
      for (int k = 0; k <= 16; ++k) {
        const double r = level_radius_m_ + blend_m_ * k / 16.0;
        for (int a = 0; a < 128; ++a) {
          const double angle = 2.0 * M_PI * a / 128.0;
          deviation =
              std::max(deviation, std::abs(raw_height_m(pad_ne_m.x() + r * std::cos(angle),
                                                        pad_ne_m.y() + r * std::sin(angle)) -
                                           pad_height_m_));
        }
      }
      grade_bound_ += 1.5 * 1.2 * deviation / blend_m_;
    }
  }

  patches_ = o.feature_poor;
  for (int k = 0; k < o.feature_poor_count; ++k) {
    FeaturePoorPatch p;
    p.shape = k % 2 == 0 ? "disc" : "rectangle";
    p.size_m = o.feature_poor_size_m;
    p.half_width_m = o.feature_poor_size_m * (0.3 + 0.3 * u(rng));
    p.angle_rad = M_PI * u(rng);
    const double clearance = pad_radius_m + p.size_m + 0.2;
    for (int attempt = 0; attempt < 50; ++attempt) {
      p.ne_m = pad_ne_m + o.feature_poor_spread_m * Eigen::Vector2d(2 * u(rng) - 1, 2 * u(rng) - 1);
      if ((p.ne_m - pad_ne_m).norm() > clearance) break;
    }
    patches_.push_back(p);
  }
}

double Terrain::hills_exact_m(double north_m, double east_m) const {
  double h = 0.0;
  for (const Hill& hill : hills_) {
    const double dn = north_m - hill.ne_m.x(), de = east_m - hill.ne_m.y();
    const double x = (dn * dn + de * de) * hill.inv_two_sigma2;
    if (x < 40.0) h += hill.height_m * std::exp(-x);  // beyond, below 1e-17 of its height
  }
  return h;
}

double Terrain::raw_height_m(double north_m, double east_m) const {
  const SimTerrainOptions& o = options_;
  const double s = (north_m - pad_ne_m_.x()) * along_.x() + (east_m - pad_ne_m_.y()) * along_.y();
  switch (kind_) {
    case Kind::kFlat:
      return 0.0;
    case Kind::kHills: {
      const double g = grid_.at(north_m, east_m, false);
      return std::isnan(g) ? hills_exact_m(north_m, east_m) : g;
    }
    case Kind::kStep:
      return s >= o.step_position_m ? o.step_height_m : 0.0;
    case Kind::kSlope:
      return o.slope_grade * std::max(0.0, s - o.slope_start_m);
    case Kind::kRidge: {
      const double d = (s - o.ridge_position_m) / o.ridge_width_m;
      return o.ridge_height_m * std::exp(-0.5 * d * d);
    }
    case Kind::kPlane:
      return std::tan(o.plane_slope_rad) * s;
    case Kind::kDem:
      return grid_.at(north_m, east_m, true);
  }
  return 0.0;
}

double Terrain::height_m(double north_m, double east_m) const {
  if (kind_ == Kind::kFlat) return 0.0;
  if (level_radius_m_ < 0.0) return raw_height_m(north_m, east_m);
  const double dn = north_m - pad_ne_m_.x(), de = east_m - pad_ne_m_.y();
  const double r2 = dn * dn + de * de;
  if (r2 <= level_radius_m_ * level_radius_m_) return pad_height_m_;
  const double raw = raw_height_m(north_m, east_m);
  const double outer = level_radius_m_ + blend_m_;
  if (r2 >= outer * outer) return raw;
  const double w = smoothstep((std::sqrt(r2) - level_radius_m_) / blend_m_);
  return pad_height_m_ + w * (raw - pad_height_m_);
}

Eigen::Vector2d Terrain::gradient(const Eigen::Vector2d& ne_m) const {
  if (kind_ == Kind::kFlat) return Eigen::Vector2d::Zero();
  constexpr double kH = 0.005;
  const double n = ne_m.x(), e = ne_m.y();
  return Eigen::Vector2d((height_m(n + kH, e) - height_m(n - kH, e)) / (2 * kH),
                         (height_m(n, e + kH) - height_m(n, e - kH)) / (2 * kH));
}

bool Terrain::feature_poor(double north_m, double east_m) const {
  for (const FeaturePoorPatch& p : patches_) {
    if (in_patch(p, north_m, east_m)) return true;
  }
  return false;
}

std::optional<double> Terrain::ray_range_m(const Eigen::Vector3d& origin_ned_m,
                                           const Eigen::Vector3d& dir_ned, double max_range_m,
                                           double march_step_m, double march_step_per_range,
                                           double start_hint_m) const {
  if (kind_ == Kind::kFlat) {
    if (origin_ned_m.z() >= 0.0 || dir_ned.z() <= 0.0) return std::nullopt;
    const double t = (0.0 - origin_ned_m.z()) / dir_ned.z();
    if (!(t <= max_range_m)) return std::nullopt;
    return t;
  }
  if (kind_ == Kind::kPlane) {
    return plane_ray_range_m(origin_ned_m, dir_ned, max_range_m, march_step_m, march_step_per_range,
                             start_hint_m);
  }
  return march_ray_range_m(origin_ned_m, dir_ned, max_range_m, march_step_m, march_step_per_range,
                           start_hint_m);
}

std::optional<double> Terrain::plane_ray_range_m(const Eigen::Vector3d& origin_ned_m,
                                                 const Eigen::Vector3d& dir_ned, double max_range_m,
                                                 double march_step_m, double march_step_per_range,
                                                 double start_hint_m) const {
  // On the plane g(t) = g(0) + t·(tan α·(r_h·along) + r_z) (g: the ground's height minus the
  // ray point's): linear, one division.
  const double tan_a = std::tan(options_.plane_slope_rad);
  const double g0 = raw_height_m(origin_ned_m.x(), origin_ned_m.y()) + origin_ned_m.z();
  const double rate = tan_a * dir_ned.head<2>().dot(along_) + dir_ned.z();
  const auto on_plane = [&]() -> std::optional<double> {
    if (rate <= 0.0) return std::nullopt;
    const double t = -g0 / rate;
    if (!(t >= 0.0 && t <= max_range_m)) return std::nullopt;
    return t;
  };
  // The level disc and its blend bend the plane inside their vertical cylinder only: the ray
  // meets the plane before it enters, the march inside, the plane again after it leaves.
  double t_in = max_range_m, t_out = max_range_m;
  if (level_radius_m_ >= 0.0) {
    const Eigen::Vector2d o = origin_ned_m.head<2>() - pad_ne_m_;
    const Eigen::Vector2d d = dir_ned.head<2>();
    const double outer = level_radius_m_ + blend_m_;
    const double dd = d.squaredNorm(), b = o.dot(d), c = o.squaredNorm() - outer * outer;
    if (dd <= 1e-18) {
      if (c < 0.0) t_in = 0.0;  // straight down inside it
    } else if (b * b - dd * c > 0.0) {
      const double root = std::sqrt(b * b - dd * c);
      t_in = std::max(0.0, (-b - root) / dd);
      t_out = std::min(max_range_m, (-b + root) / dd);
      if (t_out <= t_in) t_in = t_out = max_range_m;
    }
  }
  if (height_m(origin_ned_m.x(), origin_ned_m.y()) + origin_ned_m.z() >= 0.0) return std::nullopt;
  if (t_in >= max_range_m) return on_plane();
  if (t_in > 0.0) {
    if (const std::optional<double> t = on_plane(); t && *t < t_in) return t;
  }
  if (start_hint_m < t_out) {
    if (const std::optional<double> t =
            march_ray_range_m(origin_ned_m, dir_ned, t_out, march_step_m, march_step_per_range,
                              std::max(start_hint_m, t_in))) {
      return t;
    }
  }
  if (dir_ned.head<2>().squaredNorm() <= 1e-18) return std::nullopt;  // never leaves it
  // Out of the cylinder above the ground: the plane's crossing beyond (at its edge at the
  // latest, the blend meeting the plane there).
  if (const std::optional<double> t = on_plane()) return std::max(*t, t_out);
  return std::nullopt;
}

std::optional<double> Terrain::march_ray_range_m(const Eigen::Vector3d& origin_ned_m,
                                                 const Eigen::Vector3d& dir_ned, double max_range_m,
                                                 double march_step_m, double march_step_per_range,
                                                 double start_hint_m) const {
  // g(t): the ground's height minus the ray point's (negative above the ground).
  const auto g = [&](double t) {
    return height_m(origin_ned_m.x() + t * dir_ned.x(), origin_ned_m.y() + t * dir_ned.y()) +
           (origin_ned_m.z() + t * dir_ned.z());
  };
  double t0 = 0.0;
  double g0 = g(0.0);
  if (g0 >= 0.0) return std::nullopt;  // at or under the ground
  const double rz = dir_ned.z();
  const double rh = dir_ned.head<2>().norm();
  if (rz > 0.0) {
    // Down from above the highest ground: start at its plane; past the lowest ground's plane the
    // ray is under the ground, so the crossing comes before it.
    if (std::isfinite(max_height_m_)) {
      t0 = std::max(0.0, (-max_height_m_ - origin_ned_m.z()) / rz);
      if (t0 > max_range_m) return std::nullopt;
      g0 = g(t0);
      if (g0 == 0.0) return t0;  // on a plateau at the highest ground
    }
    if (std::isfinite(min_height_m_))
      max_range_m = std::min(max_range_m, (-min_height_m_ - origin_ned_m.z()) / rz + 1e-9);
  }
  if (start_hint_m > t0 && start_hint_m < max_range_m) {
    const double g_hint = g(start_hint_m);
    if (g_hint < 0.0) {
      t0 = start_hint_m;
      g0 = g_hint;
    }
  }
  const double inv_rh = rh > 1e-12 ? 1.0 / rh : std::numeric_limits<double>::infinity();
  const double safe_rate = std::max(rz, 0.0) + grade_bound_ * rh;
  while (t0 < max_range_m) {
    // Where the ground would be met were it level at its height here, at most one march step
    // on horizontally; or further when the grade bound says the ground cannot be met sooner.
    const double cap = std::max(march_step_m, march_step_per_range * t0) * inv_rh;
    const double level = rz > 0.0 ? std::min(-g0 / rz, cap) : cap;
    const double safe = grade_bound_ > 0.0 ? -g0 / safe_rate : 0.0;
    const double dt = std::max({level, safe, 0.25 * kRayTolerance_m});
    const double t1 = std::min(t0 + dt, max_range_m);
    const double g1 = g(t1);
    if (g1 == 0.0) return t1;
    if (g1 > 0.0) {
      // Bracketed between t0 (above) and t1 (under): regula falsi, Illinois-style (the side
      // that stays has its value halved), down to the tolerance.
      double lo = t0, hi = t1, g_lo = g0, g_hi = g1;
      int side = 0;
      for (int i = 0; i < 60 && hi - lo > kRayTolerance_m; ++i) {
        double t = lo + (hi - lo) * (-g_lo) / (g_hi - g_lo);
        if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
        const double gt = g(t);
        if (std::abs(gt) < 1e-6) return t;
        if (gt > 0.0) {
          hi = t;
          g_hi = gt;
          if (side == -1) g_lo *= 0.5;
          side = -1;
        } else {
          lo = t;
          g_lo = gt;
          if (side == +1) g_hi *= 0.5;
          side = +1;
        }
      }
      return 0.5 * (lo + hi);
    }
    if (t1 >= max_range_m) break;
    // Going up and above the highest ground: it never comes back down to the ray.
    if (rz < 0.0 && -(origin_ned_m.z() + t1 * rz) > max_height_m_) break;
    t0 = t1;
    g0 = g1;
  }
  return std::nullopt;
}

}  // namespace vtol
