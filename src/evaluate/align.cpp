#include "vtolpilot/evaluate/align.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

namespace vtol::evaluate {

namespace {

// The index in poses (sorted by time) nearest to t_s.
std::size_t nearest(const std::vector<PoseSample>& poses, double t_s) {
  const auto it = std::lower_bound(poses.begin(), poses.end(), t_s,
                                   [](const PoseSample& p, double t) { return p.t_s < t; });
  if (it == poses.begin()) return 0;
  if (it == poses.end()) return poses.size() - 1;
  const std::size_t i = static_cast<std::size_t>(it - poses.begin());
  return t_s - poses[i - 1].t_s <= poses[i].t_s - t_s ? i - 1 : i;
}

}  // namespace

Association associate(const Trajectory& ref, const Trajectory& est,
                      const AssociationOptions& options) {
  Association a;
  if (ref.poses.empty() || est.poses.empty()) return a;
  // Every pose of the shorter one, to the nearest of the longer one.
  const bool ref_shorter = ref.poses.size() <= est.poses.size();
  const std::vector<PoseSample>& shorter = ref_shorter ? ref.poses : est.poses;
  const std::vector<PoseSample>& longer = ref_shorter ? est.poses : ref.poses;
  // Times on the reference's clock: est + offset.
  const double shift_shorter = ref_shorter ? 0.0 : options.offset_s;
  const double shift_longer = ref_shorter ? options.offset_s : 0.0;
  for (std::size_t i = 0; i < shorter.size(); ++i) {
    const double t = shorter[i].t_s + shift_shorter;
    const std::size_t j = nearest(longer, t - shift_longer);
    if (std::abs(longer[j].t_s + shift_longer - t) > options.max_diff_s) continue;
    a.ref_index.push_back(ref_shorter ? i : j);
    a.est_index.push_back(ref_shorter ? j : i);
  }
  return a;
}

Association one_to_one(std::size_t n) {
  Association a;
  for (std::size_t k = 0; k < n; ++k) {
    a.ref_index.push_back(k);
    a.est_index.push_back(k);
  }
  return a;
}

Expected<Similarity> umeyama(const std::vector<Eigen::Vector3d>& from,
                             const std::vector<Eigen::Vector3d>& to, bool with_scale) {
  if (from.size() != to.size() || from.size() < 3) {
    return make_error(ErrorCode::kInvalidArgument, "alignment needs 3 pairs or more");
  }
  const double n = static_cast<double>(from.size());
  Eigen::Vector3d mu_from = Eigen::Vector3d::Zero(), mu_to = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) {
    mu_from += from[i];
    mu_to += to[i];
  }
  mu_from /= n;
  mu_to /= n;
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double var_from = 0.0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d a = from[i] - mu_from;
    sigma += (to[i] - mu_to) * a.transpose();
    var_from += a.squaredNorm();
  }
  sigma /= n;
  var_from /= n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  if (!(d(1) > 1e-12 * d(0))) {
    return make_error(ErrorCode::kInvalidArgument,
                      "alignment impossible: the points lie on a line (use --align translation "
                      "or none)");
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) S(2, 2) = -1.0;
  Similarity T;
  T.R = svd.matrixU() * S * svd.matrixV().transpose();
  T.s = with_scale ? (d.asDiagonal() * S).trace() / var_from : 1.0;
  T.t = mu_to - T.s * T.R * mu_from;
  return T;
}

Expected<AlignMode> parse_align_mode(const std::string& name) {
  for (const AlignMode m : {AlignMode::kNone, AlignMode::kSe3, AlignMode::kSim3, AlignMode::kOrigin,
                            AlignMode::kTranslation}) {
    if (name == to_string(m)) return m;
  }
  return make_error(ErrorCode::kInvalidArgument,
                    "--align: none, se3, sim3, origin or translation, not '" + name + "'");
}

const char* to_string(AlignMode mode) {
  switch (mode) {
    case AlignMode::kNone:
      return "none";
    case AlignMode::kSe3:
      return "se3";
    case AlignMode::kSim3:
      return "sim3";
    case AlignMode::kOrigin:
      return "origin";
    case AlignMode::kTranslation:
      return "translation";
  }
  return "none";
}

Expected<Similarity> align(const Trajectory& ref, const Trajectory& est, const Association& pairs,
                           const AlignOptions& options) {
  if (pairs.ref_index.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "no associated pairs to align");
  }
  Similarity T;
  const PoseSample& r0 = ref.poses[pairs.ref_index.front()];
  const PoseSample& e0 = est.poses[pairs.est_index.front()];
  switch (options.mode) {
    case AlignMode::kNone:
      return T;
    case AlignMode::kOrigin:
      if (ref.has_orientation && est.has_orientation)
        T.R = (r0.q * e0.q.conjugate()).toRotationMatrix();
      T.t = r0.p_m - T.R * e0.p_m;
      return T;
    case AlignMode::kTranslation: {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < pairs.ref_index.size(); ++k) {
        sum += ref.poses[pairs.ref_index[k]].p_m - est.poses[pairs.est_index[k]].p_m;
      }
      T.t = sum / static_cast<double>(pairs.ref_index.size());
      return T;
    }
    case AlignMode::kSe3:
    case AlignMode::kSim3: {
      std::size_t n = pairs.ref_index.size();
      if (options.first_n > 0) n = std::min(n, options.first_n);
      std::vector<Eigen::Vector3d> from, to;
      for (std::size_t k = 0; k < n; ++k) {
        from.push_back(est.poses[pairs.est_index[k]].p_m);
        to.push_back(ref.poses[pairs.ref_index[k]].p_m);
      }
      return umeyama(from, to, options.mode == AlignMode::kSim3);
    }
  }
  return T;
}

Trajectory transformed(const Trajectory& est, const Similarity& T) {
  Trajectory out = est;
  const Eigen::Quaterniond qR(T.R);
  for (PoseSample& p : out.poses) {
    p.p_m = T.apply(p.p_m);
    p.q = (qR * p.q).normalized();
  }
  return out;
}

}  // namespace vtol::evaluate
