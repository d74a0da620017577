// Association and alignment against closed forms: a known similarity recovered, degenerate
// geometry refused, clock offsets and drops associated, the offset found.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vtolpilot/evaluate/align.hpp"
#include "vtolpilot/evaluate/metrics.hpp"

namespace vtol::evaluate {
namespace {

// A figure-of-eight at 1 m, climbing: positions that span all three axes.
Trajectory eight(double rate_hz, double duration_s, double t0_s = 0.0) {
  Trajectory t;
  for (int i = 0; i < static_cast<int>(duration_s * rate_hz); ++i) {
    const double s = i / rate_hz;
    t.poses.push_back({t0_s + s,
                       {3.0 * std::sin(0.5 * s), 2.0 * std::sin(1.0 * s), -1.0 - 0.1 * s},
                       Eigen::Quaterniond::Identity()});
  }
  return t;
}

Trajectory transformed_by(const Trajectory& t, const Similarity& T) {
  return transformed(t, T);
}

Similarity known_similarity() {
  Similarity T;
  T.R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  T.t = Eigen::Vector3d(12.5, -3.25, 0.75);
  T.s = 1.7;
  return T;
}

TEST(Umeyama, RecoversAKnownSimilarityTo1e9) {
  // GIVEN a trajectory and its image under a known similarity (rotation 0.7 rad, scale 1.7)
  const Trajectory ref = eight(50, 20);
  const Similarity known = known_similarity();
  const Trajectory moved = transformed_by(ref, known);
  std::vector<Eigen::Vector3d> from, to;
  for (std::size_t i = 0; i < ref.poses.size(); ++i) {
    from.push_back(moved.poses[i].p_m);
    to.push_back(ref.poses[i].p_m);
  }
  // WHEN the moved one is aligned back with scale
  const Expected<Similarity> T = umeyama(from, to, true);
  ASSERT_TRUE(T) << T.error().message;
  // THEN the inverse is recovered: s = 1/1.7, R = Rᵀ, t = −Rᵀt/s, each to 1e-9
  EXPECT_NEAR(T->s, 1.0 / 1.7, 1e-9);
  EXPECT_LT((T->R - known.R.transpose()).norm(), 1e-9);
  EXPECT_LT((T->t - (-(known.R.transpose() * known.t) / 1.7)).norm(), 1e-9);
  for (std::size_t i = 0; i < from.size(); ++i) EXPECT_LT((T->apply(from[i]) - to[i]).norm(), 1e-9);
}

TEST(Umeyama, Se3KeepsTheScaleAtOneAndRecoversARigidMotion) {
  // GIVEN a rigid motion (scale 1)
  const Trajectory ref = eight(50, 20);
  Similarity known = known_similarity();
  known.s = 1.0;
  const Trajectory moved = transformed_by(ref, known);
  const Association all = one_to_one(ref.poses.size());
  // WHEN aligned in SE(3)
  const Expected<Similarity> T = align(ref, moved, all, {AlignMode::kSe3, 0});
  ASSERT_TRUE(T);
  // THEN scale 1, the inverse motion to 1e-9, and the APE is zero
  EXPECT_EQ(T->s, 1.0);
  EXPECT_LT((T->R - known.R.transpose()).norm(), 1e-9);
  const Expected<Evaluation> e = evaluate(ref, moved, {{0.001, 0.0}, 0.0, {AlignMode::kSe3, 0}});
  ASSERT_TRUE(e);
  EXPECT_LT(e->ape_trans_m.max, 1e-9);
}

TEST(Umeyama, RefusesPointsOnALine) {
  // GIVEN points on one line (a height-only estimate)
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(0, 0, i * 0.5);
  // WHEN aligned THEN it is refused, pointing at the translation mode
  const Expected<Similarity> T = umeyama(line, line, false);
  ASSERT_FALSE(T);
  EXPECT_NE(T.error().message.find("translation"), std::string::npos);
}

TEST(Align, OriginPutsTheFirstPoseOnTheFirstPoseWithItsRotation) {
  // GIVEN an estimate rotated 90° about z and moved, with orientations
  Trajectory ref = eight(10, 5);
  ref.has_orientation = true;
  Similarity known;
  known.R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  known.t = Eigen::Vector3d(5, 6, 7);
  const Trajectory est = transformed_by(ref, known);
  const Association all = one_to_one(ref.poses.size());
  // WHEN aligned by the origin THEN the whole trajectory is back (a rigid motion)
  const Expected<Similarity> T = align(ref, est, all, {AlignMode::kOrigin, 0});
  ASSERT_TRUE(T);
  const Trajectory back = transformed(est, *T);
  for (std::size_t i = 0; i < ref.poses.size(); ++i) {
    EXPECT_LT((back.poses[i].p_m - ref.poses[i].p_m).norm(), 1e-9);
  }
}

TEST(Associate, PairsAcrossAClockOffsetAndDrops) {
  // GIVEN a reference at 100 Hz and an estimate at 30 Hz whose clock reads 0.25 s early, every
  // fifth estimate dropped
  const Trajectory ref = eight(100, 10);
  Trajectory est;
  const Trajectory est_full = eight(30, 9.5, -0.25);
  for (std::size_t i = 0; i < est_full.poses.size(); ++i) {
    if (i % 5 != 4) est.poses.push_back(est_full.poses[i]);
  }
  // WHEN associated with the offset +0.25 s and max_diff 4 ms
  const Association a = associate(ref, est, {0.004, 0.25});
  // THEN every estimate whose shifted time falls in the reference pairs, each within 4 ms
  ASSERT_EQ(a.est_index.size(), est.poses.size());
  for (std::size_t k = 0; k < a.est_index.size(); ++k) {
    EXPECT_LE(std::abs(ref.poses[a.ref_index[k]].t_s - (est.poses[a.est_index[k]].t_s + 0.25)),
              0.004 + 1e-12);
  }
  // AND without the offset the pairs carry the 0.25 s lag as error; with it the error is that
  // of the nearest-sample time difference only
  const Expected<Evaluation> lagged = evaluate(ref, est, {{0.004, 0.0}, 0.0, {}});
  const Expected<Evaluation> right = evaluate(ref, est, {{0.004, 0.25}, 0.0, {}});
  ASSERT_TRUE(lagged && right);
  EXPECT_GT(lagged->ape_trans_m.rmse, 0.3);
  EXPECT_LT(right->ape_trans_m.rmse, 0.02);
}

TEST(Associate, FindsTheOffsetItWasNotTold) {
  // GIVEN the same pair with a 0.137 s offset nobody states
  const Trajectory ref = eight(100, 10);
  const Trajectory est = eight(30, 9.0, -0.137);
  // WHEN the offset is searched within ±1 s
  EvaluateOptions o;
  o.association.max_diff_s = 0.01;
  o.offset_search_s = 1.0;
  const Expected<Evaluation> e = evaluate(ref, est, o);
  ASSERT_TRUE(e) << e.error().message;
  // THEN it is found to 1 ms
  EXPECT_TRUE(e->offset_estimated);
  EXPECT_NEAR(e->offset_s, 0.137, 1e-3);
}

}  // namespace
}  // namespace vtol::evaluate
