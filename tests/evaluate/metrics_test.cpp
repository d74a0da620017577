// The errors against numbers worked out by hand from the formulas of docs/evaluate.md (the ones
// evo documents: APE per pair, RPE over a travelled distance, the usual statistics), and known
// noise giving its expected RMSE.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/test_support.hpp"
#include "vtolpilot/evaluate/metrics.hpp"
#include "vtolpilot/evaluate/report.hpp"
#include "vtolpilot/evaluate/trajectory.hpp"

namespace vtol::evaluate {
namespace {

// ref: five poses 1 m apart along x, 1 s apart; est: the same with errors written by hand, pose
// 2 yawed 10°.
const char* kRefTum =
    "# t x y z qx qy qz qw\n"
    "0 0 0 0 0 0 0 1\n"
    "1 1 0 0 0 0 0 1\n"
    "2 2 0 0 0 0 0 1\n"
    "3 3 0 0 0 0 0 1\n"
    "4 4 0 0 0 0 0 1\n";
const char* kEstTum =
    "0 0 0 0 0 0 0 1\n"
    "1 1 0.1 0 0 0 0 1\n"
    "2 2 0 0 0 0 0.0871557427 0.9961946981\n"
    "3 3 -0.2 0 0 0 0 1\n"
    "4 4 0 0.3 0 0 0 1\n";

struct TumPair {
  test::TempDir dir;
  Trajectory ref, est;
  TumPair() {
    test::write_file(dir.file("ref.txt"), kRefTum);
    test::write_file(dir.file("est.txt"), kEstTum);
    ref = *read_trajectory({dir.file("ref.txt"), "", "", 0, "record"});
    est = *read_trajectory({dir.file("est.txt"), "tum", "", 0, "record"});
  }
};

TEST(Stats, AreTheTextbookOnes) {
  // GIVEN errors 1, 2, 3, 4 WHEN summarised THEN RMSE √7.5, mean 2.5, median 2.5 (the middle
  // two), population std √1.25, SSE 30
  const ErrorStats s = stats_of({4, 1, 3, 2});
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 4);
  EXPECT_DOUBLE_EQ(s.sse, 30);
}

TEST(Ape, OnAHandWrittenTumPairIsWhatTheFormulasGive) {
  // GIVEN the TUM pair; WHEN evaluated unaligned
  const TumPair p;
  const Expected<Evaluation> e = evaluate(p.ref, p.est, EvaluateOptions{});
  ASSERT_TRUE(e);
  // THEN translation errors 0, 0.1, 0, 0.2, 0.3: RMSE √(0.14/5), mean 0.12, median 0.1
  ASSERT_EQ(e->pairs.size(), 5u);
  EXPECT_NEAR(e->ape_trans_m.rmse, std::sqrt(0.14 / 5), 1e-9);
  EXPECT_NEAR(e->ape_trans_m.mean, 0.12, 1e-9);
  EXPECT_NEAR(e->ape_trans_m.median, 0.1, 1e-9);
  EXPECT_NEAR(e->ape_trans_m.max, 0.3, 1e-9);
  // AND rotation errors 0 but 10° at pose 2
  ASSERT_TRUE(e->ape_rot_deg);
  EXPECT_NEAR(e->ape_rot_deg->max, 10.0, 1e-6);
  EXPECT_NEAR(e->ape_rot_deg->mean, 2.0, 1e-6);
}

TEST(Rpe, OverOneMetreIsWhatTheFormulasGive) {
  // GIVEN the TUM pair; WHEN the RPE is taken over 1 m of the reference's path
  const TumPair p;
  const Expected<Evaluation> e = evaluate(p.ref, p.est, EvaluateOptions{});
  ASSERT_TRUE(e);
  // THEN the pairs are (0,1) (1,2) (2,3) (3,4), E = (P_ref,i⁻¹P_ref,j)⁻¹(P_est,i⁻¹P_est,j):
  //   (0,1): est step (1, 0.1, 0) against (1, 0, 0)                      → 0.1
  //   (1,2): q_i = I, step (1, −0.1, 0)                                   → 0.1, 10°
  //   (2,3): step R(−10°)(1, −0.2, 0) = (0.950078, −0.370610, 0) − (1,0,0) → 0.373957, 10°
  //   (3,4): step (1, 0.2, 0.3)                                           → √0.13 = 0.360555
  ASSERT_EQ(e->rpe_trans_m.n, 4u);
  const double expected_sse = 0.01 + 0.01 + 0.373957 * 0.373957 + 0.13;
  EXPECT_NEAR(e->rpe_trans_m.sse, expected_sse, 1e-5);
  EXPECT_NEAR(e->rpe_trans_m.max, 0.373957, 1e-5);
  ASSERT_TRUE(e->rpe_rot_deg);
  EXPECT_NEAR(e->rpe_rot_deg->sse, 200.0, 1e-4);
  // AND over 2 s the pairs are (0,2) (2,4)
  EvaluateOptions o;
  o.rpe_delta = 2.0;
  o.rpe_unit = RpeUnit::kSeconds;
  const Expected<Evaluation> by_time = evaluate(p.ref, p.est, o);
  ASSERT_TRUE(by_time);
  EXPECT_EQ(by_time->rpe_trans_m.n, 2u);
}

TEST(Ape, KnownNoiseGivesItsRmse) {
  // GIVEN an estimate with Gaussian noise of σ = 5 cm per axis (20 000 poses, seed 7)
  Trajectory ref, est;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(0.01 * i, std::sin(0.01 * i), 0.0);
    ref.poses.push_back({0.01 * i, p, Eigen::Quaterniond::Identity()});
    est.poses.push_back({0.01 * i, p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)),
                         Eigen::Quaterniond::Identity()});
  }
  // WHEN evaluated THEN the RMSE is σ√3 within 2 % (its sampling spread is 0.4 %)
  const Expected<Evaluation> e = evaluate(ref, est, EvaluateOptions{});
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->ape_trans_m.rmse, 0.05 * std::sqrt(3.0), 0.02 * 0.05 * std::sqrt(3.0));
}

TEST(Bins, SplitTheErrorBySpeedAndArea) {
  // GIVEN a reference standing 5 s then moving at 2.5 m/s for 5 s, the estimate 0.1 m off while
  // standing and 0.3 m off while moving
  Trajectory ref, est;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    const double x = t < 5.0 ? 0.0 : 2.5 * (t - 5.0);
    ref.poses.push_back({t, {x, 0.0, 0.0}, Eigen::Quaterniond::Identity()});
    est.poses.push_back({t, {x, t < 5.0 ? 0.1 : 0.3, 0.0}, Eigen::Quaterniond::Identity()});
  }
  EvaluateOptions o;
  o.speed_bin_m_s = 1.0;
  o.cell_m = 1.0;
  const Expected<Evaluation> e = evaluate(ref, est, o);
  ASSERT_TRUE(e);
  // THEN the 0–1 m/s bin holds the standing poses (0.1 m) and the 2–3 m/s bin the moving ones
  ASSERT_GE(e->by_speed.size(), 2u);
  EXPECT_EQ(e->by_speed.front().lo, 0.0);
  EXPECT_NEAR(e->by_speed.front().stats.median, 0.1, 1e-9);
  EXPECT_EQ(e->by_speed.back().lo, 2.0);
  EXPECT_NEAR(e->by_speed.back().stats.rmse, 0.3, 1e-9);
  // AND the cell at the origin holds the standing poses (and the first of the moving ones)
  ASSERT_FALSE(e->grid.empty());
  EXPECT_EQ(e->grid.front().x0_m, 0.0);
  EXPECT_GE(e->grid.front().stats.n, 50u);
}

TEST(Report, WritesTheJsonTheSummaryAndFourPlots) {
  // GIVEN an evaluation of the TUM pair
  const TumPair p;
  const Expected<Evaluation> e = evaluate(p.ref, p.est, EvaluateOptions{});
  ASSERT_TRUE(e);
  // WHEN reported
  const std::string json = to_json(*e).str();
  const Expected<JsonValue> parsed = parse_json(json);
  const Expected<std::vector<std::string>> plots = write_plots(*e, p.dir.path());
  // THEN the JSON reads back with the APE in it, the summary names it, and the four PNGs exist
  ASSERT_TRUE(parsed) << parsed.error().message;
  EXPECT_NEAR(*parsed->path({"ape", "trans_m", "rmse"})->as_number(), std::sqrt(0.14 / 5), 1e-12);
  EXPECT_EQ(parsed->path({"alignment", "mode"})->as_string(), "none");
  EXPECT_NE(text_summary(*e).find("APE translation  n 5"), std::string::npos);
  ASSERT_TRUE(plots);
  ASSERT_EQ(plots->size(), 4u);
  for (const std::string& png : *plots) EXPECT_GT(test::read_file(png).size(), 1000u) << png;
}

}  // namespace
}  // namespace vtol::evaluate
