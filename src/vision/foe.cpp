#include "vtolpilot/vision/foe.hpp"

#include "vtolpilot/vision/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, FoeOptions& o) {
  s.integer("design_cell", o.design_cell_px, 4, 64,
            "Design FOE: cell size in pixels the flow magnitude is down-sampled to");
  s.number("design_threshold", o.design_threshold_ratio, Dimension::kRatio, 0.01, 1.0,
           "Design FOE: a cell is low-flow below this fraction of the 90th percentile magnitude");
  s.number("design_min_flow", o.design_min_flow_px, Dimension::kPixels, 0, 100,
           "Design FOE: none when the 90th percentile flow (normalised × k, ≈ px) is below this");
  s.integer("design_min_area", o.design_min_area_cells, 1, 10000,
            "Design FOE: smallest component kept, in cells");
  s.number("design_min_solidity", o.design_min_solidity, Dimension::kRatio, 0, 1,
           "Design FOE: smallest area / convex-hull area of a component");
  s.number("design_min_circularity", o.design_min_circularity, Dimension::kRatio, 0, 1,
           "Design FOE: smallest 4π·area/perimeter² of a component (a digital disc scores ≈ 0.6)");
  s.number("lsq_min_flow", o.lsq_min_flow_px, Dimension::kPixels, 0, 50,
           "Least-squares FOE: shortest flow vector used (shorter ones have no direction)");
  s.number("lsq_inlier", o.lsq_inlier_px, Dimension::kPixels, 0.01, 20,
           "Least-squares FOE: largest flow across the ray from the FOE of an inlier");
  s.number("lsq_min_radius", o.lsq_min_radius_px, Dimension::kPixels, 0.1, 500,
           "Least-squares FOE: distances to the FOE below this count as this (no division by 0)");
  s.integer("lsq_iterations", o.lsq_iterations, 1, 10000, "Least-squares FOE: RANSAC draws");
  s.integer("lsq_min_inliers", o.lsq_min_inliers, 2, 100000,
            "Least-squares FOE: fewest inliers for a valid FOE");
  s.number("lsq_min_inlier_ratio", o.lsq_min_inlier_ratio, Dimension::kRatio, 0, 1,
           "Least-squares FOE: smallest inlier fraction for a valid FOE");
  s.integer("divergence_min_vectors", o.divergence_min_vectors, 3, 100000,
            "Divergence: fewest consistent vectors for a valid time-to-contact");
  s.number("divergence_min_radius", o.divergence_min_radius_px, Dimension::kPixels, 0, 500,
           "Divergence: vectors closer than this to the FOE are not used");
}

// ---- (a) the source design's FOE -------------------------------------------------------------

namespace {

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

double median(std::vector<double> values) {
  return percentile(std::move(values), 0.5);
}

}  // namespace

FoeEstimate foe_design(const std::vector<FlowVector>& vectors, const CameraModel& camera,
                       const FoeOptions& options) {
  FoeEstimate out;
  const cv::Size image_size(camera.width_px(), camera.height_px());
  const int cell = std::max(1, options.design_cell_px);
  const int cols = (image_size.width + cell - 1) / cell;
  const int rows = (image_size.height + cell - 1) / cell;
  if (cols <= 0 || rows <= 0) return out;

  // 1–3. Down-sample: mean flow magnitude of the vectors ending in each cell.
  cv::Mat sum(rows, cols, CV_64F, cv::Scalar(0)), count(rows, cols, CV_32S, cv::Scalar(0));
  for (const FlowVector& f : vectors) {
    const int c = static_cast<int>(std::lround(f.p1_px.x())) / cell;
    const int r = static_cast<int>(std::lround(f.p1_px.y())) / cell;
    if (c < 0 || r < 0 || c >= cols || r >= rows) continue;
    sum.at<double>(r, c) += f.flow().norm();
    count.at<int>(r, c) += 1;
  }
  cv::Mat magnitude(rows, cols, CV_64F, cv::Scalar(0));
  cv::Mat has_data(rows, cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (count.at<int>(r, c) == 0) continue;
      magnitude.at<double>(r, c) = sum.at<double>(r, c) / count.at<int>(r, c);
      has_data.at<uchar>(r, c) = 1;
    }
  }
  // Sparse points leave holes: grow the measured area into cells with at least three measured
  // neighbours (interior holes fill, the outer edge barely moves), then a 3×3 median removes
  // isolated bad tracks (the source design's optional morphological clean-up, on magnitudes).
  cv::Mat filled = magnitude.clone(), filled_data = has_data.clone();
  for (int pass = 0; pass < 2; ++pass) {
    const cv::Mat src = filled.clone(), src_data = filled_data.clone();
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (src_data.at<uchar>(r, c)) continue;
        double s = 0;
        int n = 0;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr < 0 || cc < 0 || rr >= rows || cc >= cols || !src_data.at<uchar>(rr, cc))
              continue;
            s += src.at<double>(rr, cc);
            ++n;
          }
        }
        if (n >= 3) {
          filled.at<double>(r, c) = s / n;
          filled_data.at<uchar>(r, c) = 1;
        }
      }
    }
  }
  {
    const cv::Mat src = filled.clone();
    std::vector<double> window;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (!filled_data.at<uchar>(r, c)) continue;
        window.clear();
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr < 0 || cc < 0 || rr >= rows || cc >= cols || !filled_data.at<uchar>(rr, cc))
              continue;
            window.push_back(src.at<double>(rr, cc));
          }
        }
        filled.at<double>(r, c) = median(window);
      }
    }
  }
  std::vector<double> measured;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (filled_data.at<uchar>(r, c)) measured.push_back(filled.at<double>(r, c));
  if (measured.size() < 10) return out;

  // 4–5. Threshold (adaptive: the fixed one of the source design needed tuning per video), invert.
  // A hover has only noise for flow; its "low" components would be anywhere.
  const double p90 = percentile(measured, 0.9);
  if (!(p90 * camera.scale_px() >= options.design_min_flow_px)) return out;
  const double threshold = options.design_threshold_ratio * p90;
  if (!(threshold > 0)) return out;
  cv::Mat low(rows, cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (filled_data.at<uchar>(r, c) && filled.at<double>(r, c) < threshold)
        low.at<uchar>(r, c) = 255;

  // 6. Label.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(low, labels, stats, centroids, 8, CV_32S);

  // 7. Discard the unreliable, keep the largest.
  int best = -1, best_area = 0, passed = 0;
  double best_solidity = 0, best_circularity = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < options.design_min_area_cells) continue;
    std::vector<cv::Point2f> corners;
    int perimeter = 0;  // cell edges between the component and the rest
    const int x0 = stats.at<int>(i, cv::CC_STAT_LEFT), y0 = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    for (int r = y0; r < y0 + h; ++r) {
      for (int c = x0; c < x0 + w; ++c) {
        if (labels.at<int>(r, c) != i) continue;
        for (int k = 0; k < 4; ++k) {
          corners.emplace_back(static_cast<float>(c + (k & 1)), static_cast<float>(r + (k >> 1)));
        }
        const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
        for (int k = 0; k < 4; ++k) {
          const int rr = r + dr[k], cc = c + dc[k];
          if (rr < 0 || cc < 0 || rr >= rows || cc >= cols || labels.at<int>(rr, cc) != i)
            ++perimeter;
        }
      }
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(corners, hull);
    const double hull_area = cv::contourArea(hull);
    const double solidity = hull_area > 0 ? area / hull_area : 0;
    const double circularity = 4 * M_PI * area / (static_cast<double>(perimeter) * perimeter);
    if (solidity < options.design_min_solidity || circularity < options.design_min_circularity)
      continue;
    ++passed;
    if (area > best_area) {
      best = i;
      best_area = area;
      best_solidity = solidity;
      best_circularity = circularity;
    }
  }
  out.candidates = passed;
  if (best < 0) return out;

  // 8. Centroid. The magnitude is |x − foe|·Tz/Z in normalised coordinates, so the low region
  // is a disc there, not in the fisheye image: average the cells' normalised positions weighted
  // by their normalised area, which removes the pull towards the image centre.
  Eigen::Vector2d sum_xy = Eigen::Vector2d::Zero();
  double sum_w = 0;
  const double half = 0.5 * cell;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (labels.at<int>(r, c) != best) continue;
      const double u = c * cell + 0.5 * (cell - 1), v = r * cell + 0.5 * (cell - 1);
      const auto xy = camera.pixel_to_normalised(u, v, M_PI);
      const auto xu0 = camera.pixel_to_normalised(u - half, v, M_PI);
      const auto xu1 = camera.pixel_to_normalised(u + half, v, M_PI);
      const auto xv0 = camera.pixel_to_normalised(u, v - half, M_PI);
      const auto xv1 = camera.pixel_to_normalised(u, v + half, M_PI);
      if (!xy || !xu0 || !xu1 || !xv0 || !xv1) continue;
      const Eigen::Vector2d du = *xu1 - *xu0, dv = *xv1 - *xv0;
      const double w = std::abs(du.x() * dv.y() - du.y() * dv.x());
      sum_xy += w * *xy;
      sum_w += w;
    }
  }
  out.inliers = best_area;
  out.solidity = best_solidity;
  out.circularity = best_circularity;
  if (!(sum_w > 0)) return out;
  out.xy = sum_xy / sum_w;
  const Eigen::Vector2d px = camera.normalised_to_pixel(out.xy);
  out.u_px = px.x();
  out.v_px = px.y();
  out.valid = true;
  return out;
}

// ---- (b) robust least squares ----------------------------------------------------------------

namespace {

struct FoeLine {
  Eigen::Vector2d n;  // unit normal of the flow direction
  double c;           // n·f = c for the FOE f
  Eigen::Vector2d p;  // point on the line (mid-point of the vector)
  Eigen::Vector2d d;  // flow
};

// The flow component across the ray from f, |d × (p − f)| / |p − f|: what tracking noise moves
// (in normalised units); closer than min_r to f the distance is taken as min_r.
double cross_flow(const FoeLine& l, const Eigen::Vector2d& f, double min_r) {
  const Eigen::Vector2d r = l.p - f;
  return std::abs(l.d.x() * r.y() - l.d.y() * r.x()) / std::max(r.norm(), min_r);
}

// Inliers of f: small cross flow, all on the same side — every vector expanding away from f, or
// every one contracting towards it.
std::vector<int> foe_inliers(const std::vector<FoeLine>& lines, const Eigen::Vector2d& f,
                             double tol, double min_r) {
  std::vector<int> out_expand, out_contract;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    const FoeLine& l = lines[static_cast<std::size_t>(i)];
    if (cross_flow(l, f, min_r) > tol) continue;
    (l.d.dot(l.p - f) >= 0 ? out_expand : out_contract).push_back(i);
  }
  return out_expand.size() >= out_contract.size() ? out_expand : out_contract;
}

// Least squares on the rows v·x_f − u·y_f = v·x − u·y, each divided by the distance to the
// previous estimate so that every row's residual is its cross flow (equal noise per vector).
bool solve_lines(const std::vector<FoeLine>& lines, const std::vector<int>& idx,
                 const Eigen::Vector2d& previous, double min_r, Eigen::Vector2d& f,
                 double& conditioning) {
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  for (int i : idx) {
    const FoeLine& l = lines[static_cast<std::size_t>(i)];
    const double w = 1.0 / std::max((l.p - previous).norm(), min_r);
    const Eigen::Vector2d row(l.d.y() * w, -l.d.x() * w);
    ata += row * row.transpose();
    atb += row * (w * (l.d.y() * l.p.x() - l.d.x() * l.p.y()));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(ata);
  const double lo = eig.eigenvalues()(0), hi = eig.eigenvalues()(1);
  conditioning = hi > 0 ? lo / hi : 0;
  if (!(lo > 0)) return false;
  f = ata.ldlt().solve(atb);
  return f.allFinite();
}

}  // namespace

FoeEstimate foe_least_squares(const std::vector<FlowVector>& vectors, const CameraModel& camera,
                              const FoeOptions& options) {
  FoeEstimate out;
  const double scale = camera.scale_px();
  std::vector<FoeLine> lines;
  lines.reserve(vectors.size());
  for (const FlowVector& v : vectors) {
    const Eigen::Vector2d d = v.flow();
    const double len = d.norm();
    // In image pixels: the fisheye stretches normalised coordinates towards the rim, where a
    // tiny pixel jitter would otherwise pass for flow.
    const double len_px =
        (camera.normalised_to_pixel(v.x1) - camera.normalised_to_pixel(v.x0)).norm();
    if (len_px < options.lsq_min_flow_px || len <= 0) continue;
    FoeLine l;
    l.d = d;
    l.n = Eigen::Vector2d(d.y(), -d.x()) / len;
    l.p = 0.5 * (v.x0 + v.x1);
    l.c = l.n.dot(l.p);
    lines.push_back(l);
  }
  out.candidates = static_cast<int>(lines.size());
  if (lines.size() < 2) return out;

  const double tol = options.lsq_inlier_px / scale;
  const double min_r = options.lsq_min_radius_px / scale;
  std::mt19937 rng(0x5eed);  // fixed seed: identical inputs give identical outputs
  std::uniform_int_distribution<int> pick(0, static_cast<int>(lines.size()) - 1);
  std::vector<int> best;
  Eigen::Vector2d f = Eigen::Vector2d::Zero();
  for (int it = 0; it < options.lsq_iterations; ++it) {
    const int i = pick(rng), j = pick(rng);
    if (i == j) continue;
    const FoeLine& a = lines[static_cast<std::size_t>(i)];
    const FoeLine& b = lines[static_cast<std::size_t>(j)];
    Eigen::Matrix2d m;
    m << a.n.transpose(), b.n.transpose();
    if (std::abs(m.determinant()) < 0.05) continue;  // near-parallel lines fix no point
    const Eigen::Vector2d candidate = m.inverse() * Eigen::Vector2d(a.c, b.c);
    std::vector<int> in = foe_inliers(lines, candidate, tol, min_r);
    if (in.size() > best.size()) {
      best = std::move(in);
      f = candidate;
    }
  }
  if (best.size() < 2) return out;

  double conditioning = 0;
  for (int pass = 0; pass < 3; ++pass) {  // reweighted refits, re-selecting the inliers
    const Eigen::Vector2d previous = f;
    if (!solve_lines(lines, best, previous, min_r, f, conditioning)) return out;
    std::vector<int> in = foe_inliers(lines, f, tol, min_r);
    if (in.size() < 2) return out;
    best = std::move(in);
  }
  double ss = 0;
  for (int i : best) ss += std::pow(cross_flow(lines[static_cast<std::size_t>(i)], f, min_r), 2);
  // Conditioning is of the weighted normal matrix: all lines parallel (sideways flight) → 0.
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  for (int i : best) {
    const FoeLine& l = lines[static_cast<std::size_t>(i)];
    ata += l.n * l.n.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(ata);
  conditioning = eig.eigenvalues()(1) > 0 ? eig.eigenvalues()(0) / eig.eigenvalues()(1) : 0;
  out.xy = f;
  out.inliers = static_cast<int>(best.size());
  out.residual_px = std::sqrt(ss / static_cast<double>(best.size())) * scale;
  const Eigen::Vector2d px = camera.normalised_to_pixel(f);
  out.u_px = px.x();
  out.v_px = px.y();
  // All lines nearly parallel (pure sideways motion) put the FOE at infinity: not valid.
  out.valid = out.inliers >= options.lsq_min_inliers &&
              out.inliers >= options.lsq_min_inlier_ratio * out.candidates && conditioning > 1e-3 &&
              f.norm() < std::tan(89.0 * M_PI / 180.0);
  return out;
}

// ---- divergence and time-to-contact -----------------------------------------------------------

DivergenceEstimate estimate_divergence(const std::vector<FlowVector>& vectors,
                                       const Eigen::Vector2d& foe_xy, double dt_s,
                                       const CameraModel& camera, const FoeOptions& options) {
  DivergenceEstimate out;
  if (!(dt_s > 0)) return out;
  const double scale = camera.scale_px();
  const double min_r = options.divergence_min_radius_px / scale;
  std::vector<Eigen::Vector2d> rs, ds;
  std::vector<double> ratios;
  for (const FlowVector& v : vectors) {
    const Eigen::Vector2d r = v.x0 - foe_xy;
    const double rr = r.squaredNorm();
    if (rr < min_r * min_r) continue;
    rs.push_back(r);
    ds.push_back(v.flow());
    ratios.push_back(v.flow().dot(r) / rr);
  }
  if (static_cast<int>(rs.size()) < options.divergence_min_vectors) return out;
  // Robust: start from the median expansion rate, keep the vectors it explains, refit.
  const double a_med = median(ratios);
  std::vector<double> residuals(rs.size());
  for (std::size_t i = 0; i < rs.size(); ++i) residuals[i] = (ds[i] - a_med * rs[i]).norm() * scale;
  const double tol = std::max(0.3, 3.0 * median(residuals));
  double num = 0, den = 0;
  int inliers = 0;
  for (std::size_t i = 0; i < rs.size(); ++i) {
    if (residuals[i] > tol) continue;
    num += ds[i].dot(rs[i]);
    den += rs[i].squaredNorm();
    ++inliers;
  }
  out.inliers = inliers;
  if (inliers < options.divergence_min_vectors || !(den > 0)) return out;
  const double a = num / den;  // x1 − foe = (1 + a)·(x0 − foe)
  out.divergence_per_s = 2 * a / dt_s;
  out.tau_s = std::abs(a) > 1e-9 ? dt_s / a : 0;
  out.valid = std::abs(a) > 1e-9;
  return out;
}

// ---- velocity over the ground ---------------------------------------------------------------

GroundVelocity estimate_ground_velocity(const std::vector<FlowVector>& vectors, double dt_s,
                                        double height_m, double roll_rad, double pitch_rad,
                                        const CameraModel& camera) {
  GroundVelocity out;
  if (!(dt_s > 0) || !(height_m > 0)) return out;
  const double scale = camera.scale_px();
  const Eigen::Matrix3d& r_body_camera = camera.R_body_camera();
  const Eigen::Matrix3d r_ned_body = (Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
  // Ground normal (NED down) in the camera frame; ground points P satisfy n·P = height.
  const Eigen::Vector3d n_camera =
      (r_ned_body * r_body_camera).transpose() * Eigen::Vector3d::UnitZ();

  struct Row {
    Eigen::Matrix<double, 2, 3> a;
    Eigen::Vector2d b;
  };
  std::vector<Row> rows;
  rows.reserve(vectors.size());
  for (const FlowVector& v : vectors) {
    const double inv_depth = n_camera.dot(Eigen::Vector3d(v.x1.x(), v.x1.y(), 1)) / height_m;
    if (!(inv_depth > 0)) continue;  // above the horizon
    Row row;
    const double k = dt_s * inv_depth;
    row.a << -k, 0, k * v.x0.x(),  //
        0, -k, k * v.x0.y();
    row.b = v.flow();
    rows.push_back(row);
  }
  if (rows.size() < 10) return out;

  std::vector<bool> use(rows.size(), true);
  Eigen::Vector3d t_camera = Eigen::Vector3d::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (!use[i]) continue;
      ata += rows[i].a.transpose() * rows[i].a;
      atb += rows[i].a.transpose() * rows[i].b;
      ++n;
    }
    if (n < 10) return out;
    t_camera = ata.ldlt().solve(atb);
    if (!t_camera.allFinite()) return out;
    std::vector<double> residuals(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i)
      residuals[i] = (rows[i].a * t_camera - rows[i].b).norm() * scale;
    if (pass == 0) {
      const double tol = std::max(0.3, 3.0 * median(residuals));
      for (std::size_t i = 0; i < rows.size(); ++i) use[i] = residuals[i] <= tol;
    } else {
      double ss = 0;
      int m = 0;
      for (std::size_t i = 0; i < rows.size(); ++i) {
        if (!use[i]) continue;
        ss += residuals[i] * residuals[i];
        ++m;
      }
      out.inliers = m;
      out.residual_px = std::sqrt(ss / std::max(1, m));
    }
  }
  out.v_body_m_s = r_body_camera * t_camera;
  out.valid = true;
  return out;
}

}  // namespace vtol
