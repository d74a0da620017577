#include "vtolpilot/terrain/terrain_map.hpp"

// nanoflann 1.4's KDTreeBaseClass copies a bounding box it has not filled yet (an empty
// sub-tree of the dynamic index); GCC's optimiser flags it inside the library.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <nanoflann.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <functional>
#include <queue>
#include <unordered_set>
#include <utility>

#include <Eigen/Dense>

namespace vtol {

using config::Dimension;

namespace {

// |coordinate| beyond this (m) is not a point of a local frame.
constexpr double kMaxCoordinateM = 1e7;
// Lazy deletions tolerated before a compaction, whatever the live count.
constexpr std::size_t kMinDeadBeforeCompaction = 1024;
// MAD to the standard deviation of a normal distribution, and the median's standard error
// relative to the mean's (√(π/2)).
constexpr double kMadToSigma = 1.4826;
constexpr double kMedianEfficiency = 1.2533;

// The storage as nanoflann sees it: the horizontal (north, east) coordinates of every stored
// point, live or dead.
struct Cloud {
  std::vector<TerrainPoint> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t index, std::size_t dim) const {
    return points[index].p_ned_m[static_cast<Eigen::Index>(dim)];
  }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;
  }
};

using Metric = nanoflann::L2_Simple_Adaptor<double, Cloud, double, std::uint32_t>;
using Tree = nanoflann::KDTreeSingleIndexDynamicAdaptor<Metric, Cloud, 2, std::uint32_t>;

// The same point seen again: its time and its position to the millimetre.
struct PointKey {
  TimeUs t_us;
  std::int64_t n_mm, e_mm, d_mm;
  bool operator==(const PointKey& o) const {
    return t_us == o.t_us && n_mm == o.n_mm && e_mm == o.e_mm && d_mm == o.d_mm;
  }
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    std::size_t h = std::hash<std::int64_t>()(k.t_us);
    for (std::int64_t v : {k.n_mm, k.e_mm, k.d_mm})
      h ^= std::hash<std::int64_t>()(v) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    return h;
  }
};
PointKey key_of(const TerrainPoint& p) {
  return PointKey{p.t_us, std::llround(p.p_ned_m.x() * 1000.0),
                  std::llround(p.p_ned_m.y() * 1000.0), std::llround(p.p_ned_m.z() * 1000.0)};
}

// Oldest first; equal times in insertion order.
struct AgeEntry {
  TimeUs t_us;
  std::size_t index;
  bool operator>(const AgeEntry& o) const {
    return t_us != o.t_us ? t_us > o.t_us : index > o.index;
  }
};

double median_of(std::vector<double>& v) {
  assert(!v.empty());
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

}  // namespace

struct TerrainMap::Index {
  explicit Index(std::size_t capacity_points) : capacity(capacity_points) { reset_tree(); }
  void reset_tree() {
    tree =
        std::make_unique<Tree>(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10), capacity);
    in_tree = cloud.points.size();
  }

  std::size_t capacity;  // the most points the storage ever holds between compactions
  Cloud cloud;
  std::vector<char> alive;  // per stored point
  std::size_t live = 0;
  std::size_t in_tree = 0;  // cloud.points[0, in_tree) have been added to the tree
  std::unique_ptr<Tree> tree;
  std::priority_queue<AgeEntry, std::vector<AgeEntry>, std::greater<AgeEntry>> by_age;
  std::unordered_set<PointKey, PointKeyHash> keys;
};

void describe(config::Schema& s, TerrainMapOptions& o) {
  s.number("radius", o.radius_m, Dimension::kLength, 0.1, 100,
           "Horizontal radius around the query point whose map points give the ground there");
  s.choice("method", o.method, {"mean", "median", "plane"},
           "How the points in the radius give the ground's height: mean (the source design's; "
           "biased on slopes, not robust), median (robust), plane (weighted least-squares plane "
           "with outlier rejection, evaluated at the query point; also gives the gradient)");
  s.integer("min_points", o.min_points, 1, 100000,
            "Fewer points in the radius: no estimate (also the fewest inliers for a plane fit)");
  s.duration("max_age", o.max_age_us, 100'000, 3600 * kUsPerSecond,
             "Points older than this are pruned and never used");
  s.integer("max_points", o.max_points, 100, 10'000'000,
            "The most points the map holds; beyond, the oldest are dropped first");
  s.number("max_sigma", o.max_sigma_m, Dimension::kLength, 0.001, 100,
           "Points whose uncertainty (1 sigma) is above this are not added");
  s.number("outlier_sigma", o.outlier_sigma, Dimension::kRatio, 1, 100,
           "A point further from the fit than this many robust residual scales is an outlier");
  s.integer("plane_iterations", o.plane_iterations, 0, 20,
            "Rounds of outlier rejection and refit of the plane");
  s.number("plane_min_spread", o.plane_min_spread, Dimension::kRatio, 0, 1,
           "The points' smaller horizontal spread (1 sigma) below this fraction of the radius "
           "(points along a line): the plane falls back to the median");
  s.require(o.min_points <= o.max_points, "min_points must not exceed max_points");
}

const char* to_string(TerrainMethod method) {
  switch (method) {
    case TerrainMethod::kMean:
      return "mean";
    case TerrainMethod::kMedian:
      return "median";
    case TerrainMethod::kPlane:
      return "plane";
  }
  return "unknown";
}

Expected<TerrainMethod> parse_terrain_method(const std::string& name) {
  if (name == "mean") return TerrainMethod::kMean;
  if (name == "median") return TerrainMethod::kMedian;
  if (name == "plane") return TerrainMethod::kPlane;
  return make_error(ErrorCode::kInvalidArgument,
                    "unknown terrain method '" + name + "' (mean, median or plane)");
}

const char* to_string(TerrainInvalid reason) {
  switch (reason) {
    case TerrainInvalid::kNone:
      return "none";
    case TerrainInvalid::kTooFewPoints:
      return "too-few-points";
    case TerrainInvalid::kBadQuery:
      return "bad-query";
  }
  return "unknown";
}

TerrainMap::TerrainMap(const TerrainMapOptions& options) : options_(options) {
  options_.min_points = std::max(1, options_.min_points);
  options_.max_points = std::max(1, options_.max_points);
  const auto method = parse_terrain_method(options_.method);
  method_ = method ? *method : TerrainMethod::kPlane;
  const auto max_points = static_cast<std::size_t>(options_.max_points);
  index_ = std::make_unique<Index>(max_points + std::max(max_points, kMinDeadBeforeCompaction) + 1);
}

TerrainMap::~TerrainMap() = default;
TerrainMap::TerrainMap(TerrainMap&&) noexcept = default;
TerrainMap& TerrainMap::operator=(TerrainMap&&) noexcept = default;

void TerrainMap::drop(std::size_t index) {
  Index& x = *index_;
  assert(x.alive[index]);
  x.alive[index] = 0;
  --x.live;
  x.keys.erase(key_of(x.cloud.points[index]));
  if (index < x.in_tree) x.tree->removePoint(index);
}

void TerrainMap::compact() {
  Index& x = *index_;
  std::vector<TerrainPoint> kept;
  kept.reserve(x.live);
  for (std::size_t i = 0; i < x.cloud.points.size(); ++i)
    if (x.alive[i]) kept.push_back(x.cloud.points[i]);
  x.cloud.points = std::move(kept);
  x.alive.assign(x.cloud.points.size(), 1);
  std::vector<AgeEntry> ages;
  ages.reserve(x.cloud.points.size());
  for (std::size_t i = 0; i < x.cloud.points.size(); ++i)
    ages.push_back(AgeEntry{x.cloud.points[i].t_us, i});
  x.by_age = decltype(x.by_age)(std::greater<AgeEntry>(), std::move(ages));
  x.reset_tree();  // adds every stored point
  ++stats_.compactions;
}

// Compacts when the dead outnumber the live (and a minimum), else hands the new points to the
// tree and deletes there those that died before they got in.
void TerrainMap::settle() {
  Index& x = *index_;
  const std::size_t dead = x.cloud.points.size() - x.live;
  if (dead > std::max(x.live, kMinDeadBeforeCompaction)) {
    compact();
    return;
  }
  const std::size_t n = x.cloud.points.size();
  if (n > x.in_tree) {
    x.tree->addPoints(static_cast<std::uint32_t>(x.in_tree), static_cast<std::uint32_t>(n - 1));
    for (std::size_t i = x.in_tree; i < n; ++i)
      if (!x.alive[i]) x.tree->removePoint(i);
    x.in_tree = n;
  }
}

std::size_t TerrainMap::add(const std::vector<TerrainPoint>& points) {
  Index& x = *index_;
  std::size_t taken = 0;
  for (const TerrainPoint& p : points) {
    if (!(p.sigma_m > 0) || !(p.sigma_m <= options_.max_sigma_m)) {
      ++stats_.rejected_sigma;
      continue;
    }
    if (!p.p_ned_m.allFinite() || p.p_ned_m.cwiseAbs().maxCoeff() > kMaxCoordinateM) {
      ++stats_.rejected_invalid;
      continue;
    }
    if (!x.keys.insert(key_of(p)).second) {
      ++stats_.rejected_duplicate;
      continue;
    }
    x.by_age.push(AgeEntry{p.t_us, x.cloud.points.size()});
    x.cloud.points.push_back(p);
    x.alive.push_back(1);
    ++x.live;
    ++taken;
  }
  stats_.added += taken;
  while (x.live > static_cast<std::size_t>(options_.max_points)) {
    drop(x.by_age.top().index);
    x.by_age.pop();
    ++stats_.dropped_full;
  }
  settle();
  return taken;
}

std::size_t TerrainMap::prune(TimeUs now_us) {
  Index& x = *index_;
  const TimeUs oldest_us = now_us - options_.max_age_us;
  std::size_t pruned = 0;
  while (!x.by_age.empty() && x.by_age.top().t_us < oldest_us) {
    drop(x.by_age.top().index);
    x.by_age.pop();
    ++pruned;
  }
  stats_.pruned_age += pruned;
  settle();
  return pruned;
}

void TerrainMap::clear() {
  Index& x = *index_;
  x.cloud.points.clear();
  x.alive.clear();
  x.live = 0;
  x.by_age = decltype(x.by_age)();
  x.keys.clear();
  x.reset_tree();
}

std::size_t TerrainMap::size() const {
  return index_->live;
}

std::vector<TerrainPoint> TerrainMap::live_points() const {
  std::vector<TerrainPoint> points;
  points.reserve(index_->live);
  for (std::size_t i = 0; i < index_->cloud.points.size(); ++i) {
    if (index_->alive[i]) points.push_back(index_->cloud.points[i]);
  }
  return points;
}

const TerrainPoint& TerrainMap::point(std::size_t index) const {
  assert(index < index_->cloud.points.size());
  return index_->cloud.points[index];
}

std::vector<std::size_t> TerrainMap::radius_query(const Eigen::Vector2d& ne_m,
                                                  double radius_m) const {
  std::vector<std::size_t> out;
  const Index& x = *index_;
  if (x.in_tree == 0 || !ne_m.allFinite() || !(radius_m > 0)) return out;
  std::vector<std::pair<std::uint32_t, double>> matches;
  nanoflann::RadiusResultSet<double, std::uint32_t> result(radius_m * radius_m, matches);
  const double query[2] = {ne_m.x(), ne_m.y()};
  x.tree->findNeighbors(result, query, nanoflann::SearchParams(32, 0.0F, false));
  out.reserve(matches.size());
  for (const auto& m : matches)
    if (x.alive[m.first]) out.push_back(m.first);
  return out;
}

TerrainHeight TerrainMap::estimate_along(const Eigen::Vector2d& p_ne_m,
                                         const Eigen::Vector2d& v_ne_m_s, double lookahead_s,
                                         TimeUs now_us) const {
  return estimate(p_ne_m + v_ne_m_s * lookahead_s, now_us);
}

TerrainHeight TerrainMap::estimate(const Eigen::Vector2d& ne_m, TimeUs now_us) const {
  TerrainHeight h;
  h.method = method_;
  if (!ne_m.allFinite()) {
    h.invalid_reason = TerrainInvalid::kBadQuery;
    return h;
  }
  std::vector<std::size_t> indices = radius_query(ne_m, options_.radius_m);
  const TimeUs oldest_us = now_us - options_.max_age_us;
  indices.erase(std::remove_if(indices.begin(), indices.end(),
                               [&](std::size_t i) { return point(i).t_us < oldest_us; }),
                indices.end());
  h.points = static_cast<int>(indices.size());
  if (h.points < options_.min_points) {
    h.invalid_reason = TerrainInvalid::kTooFewPoints;
    return h;
  }
  return estimate_from(indices, ne_m);
}

namespace {

struct Sample {
  double dn, de, z, sigma;
};

TerrainHeight mean_height(const std::vector<Sample>& s) {
  TerrainHeight h;
  const double n = static_cast<double>(s.size());
  double sum = 0, sum_var = 0;
  for (const Sample& p : s) {
    sum += p.z;
    sum_var += p.sigma * p.sigma;
  }
  const double mean = sum / n;
  double ss = 0;
  for (const Sample& p : s) ss += (p.z - mean) * (p.z - mean);
  const double scatter_var = s.size() > 1 ? ss / (n - 1) : 0.0;
  h.ground_z_ned_m = mean;
  h.sigma_m = std::sqrt(std::max(scatter_var / n, sum_var / (n * n)));
  h.method = TerrainMethod::kMean;
  return h;
}

TerrainHeight median_height(const std::vector<Sample>& s, double outlier_sigma) {
  TerrainHeight h;
  std::vector<double> v;
  v.reserve(s.size());
  double sum_var = 0;
  for (const Sample& p : s) {
    v.push_back(p.z);
    sum_var += p.sigma * p.sigma;
  }
  const double median = median_of(v);
  for (std::size_t i = 0; i < s.size(); ++i) v[i] = std::abs(s[i].z - median);
  const double scale = kMadToSigma * median_of(v);
  const double n = static_cast<double>(s.size());
  const double rms_sigma = std::sqrt(sum_var / n);
  for (const Sample& p : s)
    if (std::abs(p.z - median) > outlier_sigma * std::max(scale, p.sigma)) ++h.outliers;
  h.ground_z_ned_m = median;
  h.sigma_m = kMedianEfficiency * std::max(scale, rms_sigma) / std::sqrt(n);
  h.method = TerrainMethod::kMedian;
  return h;
}

struct PlaneFit {
  bool ok = false;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // a, b, c
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
};

// Weighted least squares over the inliers; not ok when their horizontal spread is degenerate.
PlaneFit fit_plane(const std::vector<Sample>& s, const std::vector<char>& inlier,
                   double min_spread_m) {
  PlaneFit f;
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double sw = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!inlier[i]) continue;
    const double w = 1.0 / (s[i].sigma * s[i].sigma);
    const Eigen::Vector3d a(1.0, s[i].dn, s[i].de);
    f.normal += w * a * a.transpose();
    rhs += w * s[i].z * a;
    sw += w;
    c += w * Eigen::Vector2d(s[i].dn, s[i].de);
  }
  if (!(sw > 0)) return f;
  c /= sw;
  // Horizontal covariance of the inliers about their weighted centroid.
  Eigen::Matrix2d spread = f.normal.bottomRightCorner<2, 2>() / sw - c * c.transpose();
  const double tr = spread.trace(), det = spread.determinant();
  const double lambda_min = 0.5 * tr - std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  if (!(lambda_min >= min_spread_m * min_spread_m) || !(lambda_min > 0)) return f;
  Eigen::LDLT<Eigen::Matrix3d> ldlt(f.normal);
  if (ldlt.info() != Eigen::Success) return f;
  f.x = ldlt.solve(rhs);
  f.ok = f.x.allFinite();
  return f;
}

}  // namespace

TerrainHeight TerrainMap::estimate_from(const std::vector<std::size_t>& indices,
                                        const Eigen::Vector2d& ne_m) const {
  std::vector<Sample> s;
  s.reserve(indices.size());
  for (std::size_t i : indices) {
    const TerrainPoint& p = point(i);
    s.push_back(
        Sample{p.p_ned_m.x() - ne_m.x(), p.p_ned_m.y() - ne_m.y(), p.p_ned_m.z(), p.sigma_m});
  }
  TerrainHeight h;
  bool fell_back = false;
  if (method_ == TerrainMethod::kMean) {
    h = mean_height(s);
  } else if (method_ == TerrainMethod::kMedian) {
    h = median_height(s, options_.outlier_sigma);
  } else {
    const std::size_t min_inliers = static_cast<std::size_t>(std::max(options_.min_points, 3));
    const double min_spread_m = options_.plane_min_spread * options_.radius_m;
    std::vector<char> inlier(s.size(), 1);
    std::size_t inliers = s.size();
    PlaneFit fit = fit_plane(s, inlier, min_spread_m);
    std::vector<double> u(s.size()), abs_u(s.size());
    auto residuals = [&] {
      for (std::size_t i = 0; i < s.size(); ++i) {
        u[i] = (s[i].z - (fit.x[0] + fit.x[1] * s[i].dn + fit.x[2] * s[i].de)) / s[i].sigma;
        abs_u[i] = std::abs(u[i]);
      }
    };
    for (int it = 0; fit.ok && it < options_.plane_iterations; ++it) {
      residuals();
      std::vector<double> tmp = abs_u;
      const double threshold = options_.outlier_sigma * std::max(1.0, kMadToSigma * median_of(tmp));
      std::vector<char> next(s.size());
      std::size_t count = 0;
      for (std::size_t i = 0; i < s.size(); ++i) {
        next[i] = abs_u[i] <= threshold;
        count += next[i] ? 1 : 0;
      }
      if (next == inlier) break;
      inlier = std::move(next);
      inliers = count;
      if (inliers < min_inliers) {
        fit.ok = false;
        break;
      }
      fit = fit_plane(s, inlier, min_spread_m);
    }
    if (fit.ok && inliers >= min_inliers) {
      residuals();
      double chi2 = 0;
      for (std::size_t i = 0; i < s.size(); ++i)
        if (inlier[i]) chi2 += u[i] * u[i];
      const double m = static_cast<double>(inliers);
      const double factor = inliers > 3 ? std::max(1.0, chi2 / (m - 3.0)) : 1.0;
      const Eigen::Matrix3d cov = fit.normal.inverse() * factor;
      h.ground_z_ned_m = fit.x[0];
      h.sigma_m = std::sqrt(std::max(0.0, cov(0, 0)));
      h.gradient = Eigen::Vector2d(fit.x[1], fit.x[2]);
      h.outliers = static_cast<int>(s.size() - inliers);
      h.method = TerrainMethod::kPlane;
    } else {
      h = median_height(s, options_.outlier_sigma);
      fell_back = true;
    }
  }
  h.valid = true;
  h.invalid_reason = TerrainInvalid::kNone;
  h.points = static_cast<int>(s.size());
  h.fell_back = fell_back;
  return h;
}

}  // namespace vtol
