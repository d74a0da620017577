#include "vtolpilot/evaluate/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace vtol::evaluate {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kMaxInterpolationGap_s = 0.5;

double angle_deg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w())) * kRadToDeg;
}

// The reference's position linearly interpolated at t_s; nullopt outside it or across a gap.
std::optional<Eigen::Vector3d> interpolate_at(const std::vector<PoseSample>& poses, double t_s) {
  const auto it = std::lower_bound(poses.begin(), poses.end(), t_s,
                                   [](const PoseSample& p, double t) { return p.t_s < t; });
  if (it == poses.end()) return std::nullopt;
  if (it->t_s == t_s) return it->p_m;
  if (it == poses.begin()) return std::nullopt;
  const PoseSample& b = *it;
  const PoseSample& a = *(it - 1);
  if (b.t_s - a.t_s > kMaxInterpolationGap_s) return std::nullopt;
  const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.p_m + f * (b.p_m - a.p_m);
}

// The aligned RMSE with the reference interpolated at the estimate's times + offset_s.
std::optional<double> rmse_at_offset(const Trajectory& ref, const Trajectory& est, double offset_s,
                                     const AlignOptions& align_options) {
  Trajectory r, e;
  r.has_orientation = false;
  e.has_orientation = false;
  for (const PoseSample& p : est.poses) {
    const std::optional<Eigen::Vector3d> at = interpolate_at(ref.poses, p.t_s + offset_s);
    if (!at) continue;
    r.poses.push_back({p.t_s + offset_s, *at, Eigen::Quaterniond::Identity()});
    e.poses.push_back(p);
  }
  if (r.poses.size() < 3) return std::nullopt;
  const Expected<Similarity> T = align(r, e, one_to_one(r.poses.size()), align_options);
  if (!T) return std::nullopt;
  double sse = 0.0;
  for (std::size_t k = 0; k < r.poses.size(); ++k) {
    sse += (r.poses[k].p_m - T->apply(e.poses[k].p_m)).squaredNorm();
  }
  return std::sqrt(sse / static_cast<double>(r.poses.size()));
}

// Grid search over [centre − half, centre + half], refined twice by 10 around the best.
std::optional<double> search_offset(const Trajectory& ref, const Trajectory& est, double range_s,
                                    const AlignOptions& align_options) {
  double centre = 0.0, half = range_s;
  std::optional<double> best_offset;
  for (int level = 0; level < 3; ++level) {
    double best = std::numeric_limits<double>::infinity();
    const double step = half / 20.0;
    for (int i = -20; i <= 20; ++i) {
      const double o = centre + i * step;
      const std::optional<double> rmse = rmse_at_offset(ref, est, o, align_options);
      if (rmse && *rmse < best) {
        best = *rmse;
        best_offset = o;
      }
    }
    if (!best_offset) return std::nullopt;
    centre = *best_offset;
    half = step;
  }
  return best_offset;
}

// Speed and acceleration of poses[i] by differences over ±window (the neighbours when closer).
std::pair<double, double> motion_at(const std::vector<PoseSample>& poses, std::size_t i,
                                    double window_s) {
  if (poses.size() < 3) return {0.0, 0.0};
  std::size_t lo = i, hi = i;
  while (lo > 0 && poses[i].t_s - poses[lo].t_s < window_s) --lo;
  while (hi + 1 < poses.size() && poses[hi].t_s - poses[i].t_s < window_s) ++hi;
  if (lo == i || hi == i) {
    // An end: one-sided speed, no acceleration.
    const std::size_t a = lo == i ? i : lo, b = hi == i ? i : hi;
    if (a == b) return {0.0, 0.0};
    return {(poses[b].p_m - poses[a].p_m).norm() / (poses[b].t_s - poses[a].t_s), 0.0};
  }
  const double dt_minus = poses[i].t_s - poses[lo].t_s, dt_plus = poses[hi].t_s - poses[i].t_s;
  const Eigen::Vector3d v_minus = (poses[i].p_m - poses[lo].p_m) / dt_minus;
  const Eigen::Vector3d v_plus = (poses[hi].p_m - poses[i].p_m) / dt_plus;
  const double speed = (poses[hi].p_m - poses[lo].p_m).norm() / (dt_minus + dt_plus);
  const double accel = (v_plus - v_minus).norm() / (0.5 * (dt_minus + dt_plus));
  return {speed, accel};
}

std::vector<Bin> binned(const std::vector<PairError>& pairs, double width,
                        double PairError::*quantity) {
  std::map<long, std::vector<double>> bins;
  for (const PairError& p : pairs) {
    bins[static_cast<long>(std::floor(p.*quantity / width))].push_back(p.trans_m);
  }
  std::vector<Bin> out;
  for (auto& [index, errors] : bins) {
    out.push_back({index * width, (index + 1) * width, stats_of(std::move(errors))});
  }
  return out;
}

}  // namespace

ErrorStats stats_of(std::vector<double> errors) {
  ErrorStats s;
  s.n = errors.size();
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  const double n = static_cast<double>(errors.size());
  double sum = 0.0;
  for (const double e : errors) {
    sum += e;
    s.sse += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(s.sse / n);
  double var = 0.0;
  for (const double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  s.min = errors.front();
  s.max = errors.back();
  const std::size_t mid = errors.size() / 2;
  s.median = errors.size() % 2 == 1 ? errors[mid] : 0.5 * (errors[mid - 1] + errors[mid]);
  return s;
}

Expected<Evaluation> evaluate(const Trajectory& ref, const Trajectory& est,
                              const EvaluateOptions& options) {
  Evaluation e;
  e.ref_name = ref.name;
  e.est_name = est.name;
  e.ref_poses = ref.poses.size();
  e.est_poses = est.poses.size();
  e.align = options.align;
  e.rpe_delta = options.rpe_delta;
  e.rpe_unit = options.rpe_unit;
  e.cell_m = options.cell_m;
  AssociationOptions association = options.association;
  if (options.offset_search_s > 0.0) {
    const std::optional<double> o = search_offset(ref, est, options.offset_search_s, options.align);
    if (!o) {
      return make_error(ErrorCode::kInvalidArgument,
                        "no time offset within the range overlaps the two trajectories");
    }
    association.offset_s = *o;
    e.offset_estimated = true;
  }
  e.offset_s = association.offset_s;
  const Association pairs = associate(ref, est, association);
  if (pairs.ref_index.empty()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "no pose pairs within --max-diff: are both on one clock (--offset)?");
  }
  Expected<Similarity> T = align(ref, est, pairs, options.align);
  if (!T) return T.error();
  e.transform = *T;
  const Trajectory aligned = transformed(est, *T);
  const bool rotations = ref.has_orientation && est.has_orientation;

  std::vector<double> trans, rot;
  for (std::size_t k = 0; k < pairs.ref_index.size(); ++k) {
    const PoseSample& r = ref.poses[pairs.ref_index[k]];
    const PoseSample& a = aligned.poses[pairs.est_index[k]];
    PairError p;
    p.t_s = r.t_s;
    p.p_ref_m = r.p_m;
    p.p_est_m = a.p_m;
    p.trans_m = (r.p_m - a.p_m).norm();
    if (rotations) p.rot_deg = angle_deg(r.q, a.q);
    std::tie(p.speed_m_s, p.accel_m_s2) =
        motion_at(ref.poses, pairs.ref_index[k], options.diff_window_s);
    trans.push_back(p.trans_m);
    if (p.rot_deg) rot.push_back(*p.rot_deg);
    e.pairs.push_back(p);
  }
  e.ape_trans_m = stats_of(trans);
  if (rotations) e.ape_rot_deg = stats_of(rot);

  // RPE over the pairs: from i, the first j past delta, then on from j.
  std::vector<double> rpe_t, rpe_r;
  std::size_t i = 0;
  double travelled = 0.0;
  for (std::size_t j = 1; j < pairs.ref_index.size(); ++j) {
    const PoseSample& ri = ref.poses[pairs.ref_index[i]];
    const PoseSample& rj = ref.poses[pairs.ref_index[j]];
    travelled += (rj.p_m - ref.poses[pairs.ref_index[j - 1]].p_m).norm();
    const double progress = options.rpe_unit == RpeUnit::kMetres ? travelled : rj.t_s - ri.t_s;
    if (progress < options.rpe_delta) continue;
    const PoseSample& ei = aligned.poses[pairs.est_index[i]];
    const PoseSample& ej = aligned.poses[pairs.est_index[j]];
    if (rotations) {
      // E = (P_ref,i⁻¹ P_ref,j)⁻¹ (P_est,i⁻¹ P_est,j)
      const Eigen::Quaterniond qa = ri.q.conjugate() * rj.q, qb = ei.q.conjugate() * ej.q;
      const Eigen::Vector3d pa = ri.q.conjugate() * (rj.p_m - ri.p_m);
      const Eigen::Vector3d pb = ei.q.conjugate() * (ej.p_m - ei.p_m);
      rpe_t.push_back((qa.conjugate() * (pb - pa)).norm());
      rpe_r.push_back(angle_deg(qa, qb));
    } else {
      rpe_t.push_back(((ej.p_m - ei.p_m) - (rj.p_m - ri.p_m)).norm());
    }
    i = j;
    travelled = 0.0;
  }
  e.rpe_trans_m = stats_of(rpe_t);
  if (rotations) e.rpe_rot_deg = stats_of(rpe_r);

  e.by_speed = binned(e.pairs, options.speed_bin_m_s, &PairError::speed_m_s);
  e.by_accel = binned(e.pairs, options.accel_bin_m_s2, &PairError::accel_m_s2);
  std::map<std::pair<long, long>, std::vector<double>> cells;
  for (const PairError& p : e.pairs) {
    cells[{static_cast<long>(std::floor(p.p_ref_m.x() / options.cell_m)),
           static_cast<long>(std::floor(p.p_ref_m.y() / options.cell_m))}]
        .push_back(p.trans_m);
  }
  for (auto& [cell, errors] : cells) {
    e.grid.push_back(
        {cell.first * options.cell_m, cell.second * options.cell_m, stats_of(std::move(errors))});
  }
  return e;
}

}  // namespace vtol::evaluate
