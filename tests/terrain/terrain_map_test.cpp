// The terrain map: the ground's height on flat ground, a slope, a step and with outliers for
// each method; ageing and the point limit; validity; the search radius; the incremental k-d
// tree against a brute-force search; the configuration block.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <tuple>
#include <vector>

#include "support/random.hpp"
#include "vtolpilot/config/xml.hpp"
#include "vtolpilot/terrain/terrain_map.hpp"

namespace vtol {
namespace {

using Ground = std::function<double(double n_m, double e_m)>;  // NED z of the ground

// Points on a square grid over [n0, n1] × [e0, e1], z from the ground plus N(0, noise).
std::vector<TerrainPoint> grid(const Ground& ground, double n0, double n1, double e0, double e1,
                               double step_m, double sigma_m, double noise_m, TimeUs t_us,
                               test::Rng* rng = nullptr) {
  std::vector<TerrainPoint> out;
  for (double n = n0; n <= n1 + 1e-9; n += step_m) {
    for (double e = e0; e <= e1 + 1e-9; e += step_m) {
      TerrainPoint p;
      p.p_ned_m = Eigen::Vector3d(n, e, ground(n, e) + (rng ? rng->normal(noise_m) : 0.0));
      p.sigma_m = sigma_m;
      p.t_us = t_us;
      out.push_back(p);
    }
  }
  return out;
}

TerrainMapOptions with_method(const char* method) {
  TerrainMapOptions o;
  o.method = method;
  return o;
}

TerrainHeight estimate_with(const char* method, const std::vector<TerrainPoint>& points,
                            const Eigen::Vector2d& at, TimeUs now_us = 0) {
  TerrainMap map(with_method(method));
  map.add(points);
  return map.estimate(at, now_us);
}

const char* const kMethods[] = {"mean", "median", "plane"};

TEST(TerrainMap, FlatGroundEveryMethodFindsIt) {
  // GIVEN flat ground 2 m below the origin (NED z = 2), points every 0.25 m with 5 cm noise
  test::Rng rng(1);
  const auto points =
      grid([](double, double) { return 2.0; }, -10, 10, -10, 10, 0.25, 0.05, 0.05, 0, &rng);
  for (const char* method : kMethods) {
    // WHEN estimated at a point of the map
    const TerrainHeight h = estimate_with(method, points, Eigen::Vector2d(1.3, -2.1));
    // THEN valid, within 3 σ of the ground, σ about 5 cm / √n, no slope
    ASSERT_TRUE(h.valid) << method;
    EXPECT_EQ(h.invalid_reason, TerrainInvalid::kNone);
    EXPECT_GT(h.points, 400) << method;  // π·3²/0.25² ≈ 452
    EXPECT_LT(h.points, 500) << method;
    EXPECT_NEAR(h.ground_z_ned_m, 2.0, 3 * h.sigma_m + 1e-3) << method;
    EXPECT_GT(h.sigma_m, 0.0015) << method;
    EXPECT_LT(h.sigma_m, 0.005) << method;
    EXPECT_LT(h.gradient.norm(), 0.02) << method;
    EXPECT_FALSE(h.fell_back) << method;
  }
}

TEST(TerrainMap, OnASlopeThePlaneIsExactAtTheQueryAndTheMeanIsBiased) {
  // GIVEN a 30 % slope falling to the north (z = 1 + 0.3·n), mapped only up to 0.5 m ahead of
  // the query point (the vehicle flies north over ground it has just seen), no noise
  const Ground slope = [](double n, double e) { return 1.0 + 0.3 * n + 0.0 * e; };
  const auto points = grid(slope, -10, 0.5, -10, 10, 0.2, 0.05, 0, 0);
  const Eigen::Vector2d at(0.0, 0.0);
  // WHEN estimated at the map's leading edge
  const TerrainHeight plane = estimate_with("plane", points, at);
  const TerrainHeight mean = estimate_with("mean", points, at);
  const TerrainHeight median = estimate_with("median", points, at);
  // THEN the plane gives the ground under the vehicle and the slope itself
  ASSERT_TRUE(plane.valid && mean.valid && median.valid);
  EXPECT_EQ(plane.method, TerrainMethod::kPlane);
  EXPECT_NEAR(plane.ground_z_ned_m, 1.0, 1e-9);
  EXPECT_NEAR(plane.gradient.x(), 0.3, 1e-9);
  EXPECT_NEAR(plane.gradient.y(), 0.0, 1e-9);
  EXPECT_EQ(plane.outliers, 0);
  // ... the mean (the source design's) reads the ground behind: over 0.25 m too high (too
  // small a z), the median likewise
  EXPECT_LT(mean.ground_z_ned_m, 1.0 - 0.25);
  EXPECT_LT(median.ground_z_ned_m, 1.0 - 0.25);
  // ... far outside the σ the mean claims
  EXPECT_GT(std::abs(mean.ground_z_ned_m - 1.0), 5 * mean.sigma_m);
  std::printf(
      "[ figures  ] 30 %% slope, leading edge: plane error %.2g m, mean %.3f m, "
      "median %.3f m\n",
      plane.ground_z_ned_m - 1.0, mean.ground_z_ned_m - 1.0, median.ground_z_ned_m - 1.0);
}

TEST(TerrainMap, TwoMetresFromAOneMetreStepTheRobustMethodsKeepTheNearSide) {
  // GIVEN a step: the ground drops 1 m (z 0 → 1) from n = 0 on, points with 2 cm noise
  test::Rng rng(2);
  const Ground step = [](double n, double) { return n >= 0 ? 1.0 : 0.0; };
  const auto points = grid(step, -10, 10, -10, 10, 0.2, 0.02, 0.02, 0, &rng);
  // WHEN estimated 2 m before the step (about 11 % of the 3 m disc lies beyond it)
  const Eigen::Vector2d at(-2.0, 0.0);
  const TerrainHeight mean = estimate_with("mean", points, at);
  const TerrainHeight median = estimate_with("median", points, at);
  const TerrainHeight plane = estimate_with("plane", points, at);
  ASSERT_TRUE(mean.valid && median.valid && plane.valid);
  // THEN the median and the plane (which rejects the far side) give the near ground, the mean
  // is pulled towards the step
  EXPECT_NEAR(median.ground_z_ned_m, 0.0, 0.01);
  EXPECT_NEAR(plane.ground_z_ned_m, 0.0, 0.01);
  EXPECT_GT(plane.outliers, 50);
  EXPECT_GT(mean.ground_z_ned_m, 0.07);
  // ... and far from the step every method reads it exactly
  for (const char* method : kMethods) {
    EXPECT_NEAR(estimate_with(method, points, Eigen::Vector2d(-5, 0)).ground_z_ned_m, 0.0, 0.01)
        << method;
    EXPECT_NEAR(estimate_with(method, points, Eigen::Vector2d(5, 0)).ground_z_ned_m, 1.0, 0.01)
        << method;
  }
  std::printf("[ figures  ] 2 m before a 1 m step: mean %.3f m, median %.3f m, plane %.3f m\n",
              mean.ground_z_ned_m, median.ground_z_ned_m, plane.ground_z_ned_m);
}

TEST(TerrainMap, TenPercentOutliersTwoMetresOffMoveOnlyTheMean) {
  // GIVEN flat ground at z = 1 with 3 cm noise, and one point in ten 2 m above it (a branch,
  // a bad triangulation), on a 5 % slope for the plane to find as well
  test::Rng rng(3);
  const Ground ground = [](double n, double e) { return 1.0 + 0.05 * n - 0.02 * e; };
  auto points = grid(ground, -6, 6, -6, 6, 0.2, 0.03, 0.03, 0, &rng);
  int outliers_in_radius = 0;
  for (TerrainPoint& p : points) {
    if (!rng.chance(0.1)) continue;
    p.p_ned_m.z() -= 2.0;
    if (p.p_ned_m.head<2>().norm() < 3.0) ++outliers_in_radius;
  }
  const Eigen::Vector2d at(0, 0);
  const TerrainHeight mean = estimate_with("mean", points, at);
  const TerrainHeight median = estimate_with("median", points, at);
  const TerrainHeight plane = estimate_with("plane", points, at);
  ASSERT_TRUE(mean.valid && median.valid && plane.valid);
  // THEN the mean is off by about 0.2 m; the median by a few cm only (the outliers still take
  // ranks on one side: it moves to the good points' 56 % quantile), the plane by under 1 cm
  EXPECT_LT(mean.ground_z_ned_m, 1.0 - 0.15);
  EXPECT_NEAR(median.ground_z_ned_m, 1.0, 0.04);
  EXPECT_NEAR(plane.ground_z_ned_m, 1.0, 0.01);
  EXPECT_NEAR(plane.gradient.x(), 0.05, 0.01);
  EXPECT_NEAR(plane.gradient.y(), -0.02, 0.01);
  // ... the plane rejected every outlier and hardly any good point
  EXPECT_GE(plane.outliers, outliers_in_radius);
  EXPECT_LE(plane.outliers, outliers_in_radius + 5);
  EXPECT_GE(median.outliers, outliers_in_radius);
  // ... and claims a σ that covers its error
  EXPECT_LT(std::abs(plane.ground_z_ned_m - 1.0), 4 * plane.sigma_m);
  std::printf(
      "[ figures  ] 10 %% outliers 2 m off: mean %.3f m, median %.3f m, plane %.4f m "
      "(sigma %.4f m, %d of %d outliers rejected)\n",
      mean.ground_z_ned_m - 1.0, median.ground_z_ned_m - 1.0, plane.ground_z_ned_m - 1.0,
      plane.sigma_m, plane.outliers, outliers_in_radius);
}

TEST(TerrainMap, ThePlaneSigmaMatchesItsError) {
  // GIVEN 300 maps of random points (5 cm noise) on a random plane
  test::Rng rng(4);
  double sum_z2 = 0, sum_mean_z2 = 0;
  const int trials = 300;
  for (int k = 0; k < trials; ++k) {
    const double a = rng.uniform(-3, 3), b = rng.uniform(-0.5, 0.5), c = rng.uniform(-0.5, 0.5);
    std::vector<TerrainPoint> points(150);
    for (TerrainPoint& p : points) {
      const double n = rng.uniform(-3, 3), e = rng.uniform(-3, 3);
      p.p_ned_m = Eigen::Vector3d(n, e, a + b * n + c * e + rng.normal(0.05));
      p.sigma_m = 0.05;
    }
    const TerrainHeight plane = estimate_with("plane", points, Eigen::Vector2d::Zero());
    const TerrainHeight mean = estimate_with("mean", points, Eigen::Vector2d::Zero());
    ASSERT_TRUE(plane.valid && mean.valid);
    sum_z2 += std::pow((plane.ground_z_ned_m - a) / plane.sigma_m, 2);
    sum_mean_z2 += std::pow((mean.ground_z_ned_m - a) / mean.sigma_m, 2);
  }
  // WHEN each error is divided by the σ claimed THEN the RMS is about 1
  const double plane_rms = std::sqrt(sum_z2 / trials), mean_rms = std::sqrt(sum_mean_z2 / trials);
  EXPECT_GT(plane_rms, 0.8);
  EXPECT_LT(plane_rms, 1.2);
  // ... and the mean's too on points spread evenly around the query (its scatter includes the
  // slope's; one-sided points are another matter: see the slope test)
  EXPECT_LT(mean_rms, 1.5);
  std::printf("[ figures  ] normalised error RMS over %d planes: plane %.2f, mean %.2f\n", trials,
              plane_rms, mean_rms);
}

TEST(TerrainMap, PointsAlongALineFallBackToTheMedian) {
  // GIVEN points only along the north axis (one pass of a narrow strip)
  std::vector<TerrainPoint> points;
  for (int i = -20; i <= 20; ++i) {
    TerrainPoint p;
    p.p_ned_m = Eigen::Vector3d(0.1 * i, 0.0, 1.5);
    p.sigma_m = 0.05;
    points.push_back(p);
  }
  // WHEN the plane is asked THEN the median answers, and says so
  const TerrainHeight h = estimate_with("plane", points, Eigen::Vector2d(0.0, 1.0));
  ASSERT_TRUE(h.valid);
  EXPECT_TRUE(h.fell_back);
  EXPECT_EQ(h.method, TerrainMethod::kMedian);
  EXPECT_NEAR(h.ground_z_ned_m, 1.5, 1e-12);
  EXPECT_EQ(h.gradient, Eigen::Vector2d::Zero());
}

TEST(TerrainMap, TooFewPointsIsInvalid) {
  // GIVEN 7 points in the radius, min_points 8
  std::vector<TerrainPoint> points;
  for (int i = 0; i < 7; ++i) {
    TerrainPoint p;
    p.p_ned_m = Eigen::Vector3d(0.3 * i, 0.2 * (i % 3), 1.0);
    points.push_back(p);
  }
  for (const char* method : kMethods) {
    TerrainMap map(with_method(method));
    // WHEN the map is empty THEN invalid
    EXPECT_FALSE(map.estimate(Eigen::Vector2d::Zero(), 0).valid);
    EXPECT_EQ(map.add(points), 7u);
    // ... and with 7 points too, naming why and how many there were
    const TerrainHeight h = map.estimate(Eigen::Vector2d::Zero(), 0);
    EXPECT_FALSE(h.valid) << method;
    EXPECT_EQ(h.invalid_reason, TerrainInvalid::kTooFewPoints);
    EXPECT_EQ(h.points, 7);
    // ... a not finite query is a bad query
    EXPECT_EQ(map.estimate(Eigen::Vector2d(NAN, 0), 0).invalid_reason, TerrainInvalid::kBadQuery);
    // ... and the eighth makes it valid
    TerrainPoint eighth;
    eighth.p_ned_m = Eigen::Vector3d(-1.0, -1.0, 1.0);
    map.add({eighth});
    EXPECT_TRUE(map.estimate(Eigen::Vector2d::Zero(), 0).valid) << method;
  }
}

TEST(TerrainMap, OnlyPointsInsideTheHorizontalRadiusCount) {
  // GIVEN a ring of points at 2.9 m (z = 1) and one at 3.1 m (z = 10) from the query, and
  // points right under the query but 5 m lower (the radius is horizontal: they count)
  std::vector<TerrainPoint> points;
  for (int k = 0; k < 36; ++k) {
    const double a = k * 10.0 * M_PI / 180.0;
    TerrainPoint in, out;
    in.p_ned_m = Eigen::Vector3d(10 + 2.9 * std::cos(a), 20 + 2.9 * std::sin(a), 1.0);
    out.p_ned_m = Eigen::Vector3d(10 + 3.1 * std::cos(a), 20 + 3.1 * std::sin(a), 10.0);
    points.push_back(in);
    points.push_back(out);
  }
  for (int k = 0; k < 4; ++k) {
    TerrainPoint under;
    under.p_ned_m = Eigen::Vector3d(10 + 0.1 * k, 20, 6.0);
    points.push_back(under);
  }
  TerrainMap map(with_method("mean"));
  ASSERT_EQ(map.add(points), points.size());
  // WHEN queried at (10, 20) THEN exactly the 36 + 4 points inside 3 m
  const auto idx = map.radius_query(Eigen::Vector2d(10, 20), 3.0);
  EXPECT_EQ(idx.size(), 40u);
  for (std::size_t i : idx) EXPECT_LT(map.point(i).p_ned_m.z(), 7.0);
  const TerrainHeight h = map.estimate(Eigen::Vector2d(10, 20), 0);
  ASSERT_TRUE(h.valid);
  EXPECT_EQ(h.points, 40);
  EXPECT_NEAR(h.ground_z_ned_m, (36 * 1.0 + 4 * 6.0) / 40, 1e-12);
  // ... and a 3.2 m query takes the outer ring too
  EXPECT_EQ(map.radius_query(Eigen::Vector2d(10, 20), 3.2).size(), 76u);
}

TEST(TerrainMap, OldPointsAreIgnoredThenPruned) {
  // GIVEN ground seen at z = 5 at t = 0 and, after it changed, at z = 1 at t = 20 s
  TerrainMapOptions o = with_method("median");
  o.max_age_us = 30 * kUsPerSecond;
  TerrainMap map(o);
  const auto old_points = grid([](double, double) { return 5.0; }, -3, 3, -3, 3, 0.5, 0.05, 0, 0);
  const auto new_points =
      grid([](double, double) { return 1.0; }, -3, 3, -3, 3, 0.5, 0.05, 0, 20 * kUsPerSecond);
  map.add(old_points);
  map.add(new_points);
  const TimeUs now_us = 35 * kUsPerSecond;
  // WHEN estimated at 35 s before any prune THEN only the young points count
  TerrainHeight h = map.estimate(Eigen::Vector2d::Zero(), now_us);
  ASSERT_TRUE(h.valid);
  EXPECT_DOUBLE_EQ(h.ground_z_ned_m, 1.0);
  // ... pruning at 35 s removes exactly the old ones
  EXPECT_EQ(map.size(), old_points.size() + new_points.size());
  EXPECT_EQ(map.prune(now_us), old_points.size());
  EXPECT_EQ(map.size(), new_points.size());
  EXPECT_EQ(map.prune(now_us), 0u);
  for (std::size_t i : map.radius_query(Eigen::Vector2d::Zero(), 100.0))
    EXPECT_EQ(map.point(i).t_us, 20 * kUsPerSecond);
  // ... and the live points are the young ones, each once
  const std::vector<TerrainPoint> live = map.live_points();
  ASSERT_EQ(live.size(), new_points.size());
  for (const TerrainPoint& p : live) EXPECT_EQ(p.t_us, 20 * kUsPerSecond);
  // ... a point exactly max_age old stays, one a microsecond older goes
  EXPECT_EQ(map.prune(50 * kUsPerSecond), 0u);
  EXPECT_TRUE(map.estimate(Eigen::Vector2d::Zero(), 50 * kUsPerSecond).valid);
  EXPECT_FALSE(map.estimate(Eigen::Vector2d::Zero(), 50 * kUsPerSecond + 1).valid);
  EXPECT_EQ(map.size(), new_points.size());
  // ... and at 51 s everything is gone and the estimate invalid
  EXPECT_FALSE(map.estimate(Eigen::Vector2d::Zero(), 51 * kUsPerSecond).valid);
  EXPECT_EQ(map.prune(51 * kUsPerSecond), new_points.size());
  EXPECT_EQ(map.size(), 0u);
  EXPECT_TRUE(map.radius_query(Eigen::Vector2d::Zero(), 100.0).empty());
  EXPECT_EQ(map.stats().pruned_age, old_points.size() + new_points.size());
}

TEST(TerrainMap, BeyondMaxPointsTheOldestAreDropped) {
  // GIVEN room for 100 points and three batches of 60 at t = 1, 2, 3 s
  TerrainMapOptions o;
  o.max_points = 100;
  TerrainMap map(o);
  for (int b = 1; b <= 3; ++b) {
    const auto batch = grid([b](double, double) { return static_cast<double>(b); }, 0, 5, 0, 4, 0.5,
                            0.05, 0, b * kUsPerSecond);  // 11 × 9 = 99 → take 60
    std::vector<TerrainPoint> sixty(batch.begin(), batch.begin() + 60);
    EXPECT_EQ(map.add(sixty), 60u);
  }
  // THEN 100 are kept: none of the first batch, the newest 40 of the second, all of the third
  EXPECT_EQ(map.size(), 100u);
  EXPECT_EQ(map.stats().dropped_full, 80u);
  int count[4] = {0, 0, 0, 0};
  for (std::size_t i : map.radius_query(Eigen::Vector2d(2, 2), 50.0))
    ++count[map.point(i).t_us / kUsPerSecond];
  EXPECT_EQ(count[1], 0);
  EXPECT_EQ(count[2], 40);
  EXPECT_EQ(count[3], 60);
}

TEST(TerrainMap, ABatchHandedTwiceIsStoredOnceAndBadPointsAreRefused) {
  // GIVEN a tick's batch
  const auto batch = grid([](double, double) { return 1.0; }, 0, 2, 0, 2, 0.5, 0.05, 0, 7);
  TerrainMapOptions o;
  o.max_sigma_m = 0.2;
  TerrainMap map(o);
  // WHEN added twice THEN taken once
  EXPECT_EQ(map.add(batch), batch.size());
  EXPECT_EQ(map.add(batch), 0u);
  EXPECT_EQ(map.size(), batch.size());
  EXPECT_EQ(map.stats().rejected_duplicate, batch.size());
  // ... the same place seen at another time is a new point
  auto later = batch;
  for (TerrainPoint& p : later) p.t_us = 8;
  EXPECT_EQ(map.add(later), batch.size());
  // ... and too uncertain, zero σ or not finite points are refused
  TerrainPoint vague, exact, nan_point;
  vague.sigma_m = 0.3;
  exact.sigma_m = 0.0;
  nan_point.p_ned_m.x() = NAN;
  EXPECT_EQ(map.add({vague, exact, nan_point}), 0u);
  EXPECT_EQ(map.stats().rejected_sigma, 2u);
  EXPECT_EQ(map.stats().rejected_invalid, 1u);
}

TEST(TerrainMap, LookAheadIsTheEstimateFurtherOn) {
  // GIVEN a slope and a vehicle at (0, 0) flying north-east at (2, 1) m/s
  const auto points =
      grid([](double n, double e) { return 0.2 * n + 0.1 * e; }, -10, 10, -10, 10, 0.5, 0.05, 0, 0);
  TerrainMap map(TerrainMapOptions{});
  map.add(points);
  // WHEN asked 1.5 s ahead THEN the ground at (3, 1.5)
  const TerrainHeight ahead =
      map.estimate_along(Eigen::Vector2d::Zero(), Eigen::Vector2d(2, 1), 1.5, 0);
  ASSERT_TRUE(ahead.valid);
  EXPECT_NEAR(ahead.ground_z_ned_m, 0.2 * 3 + 0.1 * 1.5, 1e-9);
  EXPECT_DOUBLE_EQ(ahead.ground_z_ned_m, map.estimate(Eigen::Vector2d(3, 1.5), 0).ground_z_ned_m);
}

// A point as compared between the map and the brute force.
using PointTuple = std::tuple<double, double, double, TimeUs>;
PointTuple tuple_of(const TerrainPoint& p) {
  return {p.p_ned_m.x(), p.p_ned_m.y(), p.p_ned_m.z(), p.t_us};
}

TEST(TerrainMap, IncrementalQueriesEqualABruteForceSearch) {
  // GIVEN random ticks of points (random sizes and times), random prunes and a small point
  // limit (so that points are dropped and the storage compacted), over 12 seeds
  std::size_t compactions = 0, queries = 0, found = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    test::Rng rng(seed);
    TerrainMapOptions o;
    o.max_points = 700 + static_cast<int>(rng.uniform(0, 600));
    // About 2 s of points fit the limit: the age and the limit both remove points.
    o.max_age_us = 2 * kUsPerSecond;
    TerrainMap map(o);
    // The reference: live points in insertion order, dropped oldest first (ties: inserted
    // first), pruned by age.
    std::vector<TerrainPoint> reference;
    TimeUs now_us = 0;
    for (int tick = 0; tick < 120; ++tick) {
      now_us += static_cast<TimeUs>(rng.uniform(0.05, 0.3) * kUsPerSecond);
      std::vector<TerrainPoint> batch(static_cast<std::size_t>(rng.uniform(0, 150)));
      for (TerrainPoint& p : batch) {
        p.p_ned_m = Eigen::Vector3d(rng.uniform(-15, 15), rng.uniform(-15, 15), rng.normal(1.0));
        p.sigma_m = 0.05;
        // Times jitter up to 1 s into the past: not in insertion order.
        p.t_us = now_us - static_cast<TimeUs>(rng.uniform(0, 1) * kUsPerSecond);
      }
      // WHEN added (and sometimes pruned)
      ASSERT_EQ(map.add(batch), batch.size());
      reference.insert(reference.end(), batch.begin(), batch.end());
      while (reference.size() > static_cast<std::size_t>(o.max_points)) {
        std::size_t oldest = 0;
        for (std::size_t i = 1; i < reference.size(); ++i)
          if (reference[i].t_us < reference[oldest].t_us) oldest = i;
        reference.erase(reference.begin() + static_cast<std::ptrdiff_t>(oldest));
      }
      if (rng.chance(0.3)) {
        const TimeUs prune_us = now_us + static_cast<TimeUs>(rng.uniform(0, 2) * kUsPerSecond);
        map.prune(prune_us);
        reference.erase(
            std::remove_if(reference.begin(), reference.end(),
                           [&](const TerrainPoint& p) { return p.t_us < prune_us - o.max_age_us; }),
            reference.end());
      }
      ASSERT_EQ(map.size(), reference.size()) << "seed " << seed << " tick " << tick;
      // THEN every radius query returns exactly the brute force's points
      for (int q = 0; q < 4; ++q) {
        const Eigen::Vector2d c(rng.uniform(-16, 16), rng.uniform(-16, 16));
        const double r = rng.uniform(0.5, 6.0);
        std::vector<PointTuple> got, want;
        for (std::size_t i : map.radius_query(c, r)) got.push_back(tuple_of(map.point(i)));
        for (const TerrainPoint& p : reference) {
          const double dn = c.x() - p.p_ned_m.x(), de = c.y() - p.p_ned_m.y();
          if (dn * dn + de * de < r * r) want.push_back(tuple_of(p));
        }
        std::sort(got.begin(), got.end());
        std::sort(want.begin(), want.end());
        ASSERT_EQ(got, want) << "seed " << seed << " tick " << tick;
        ++queries;
        found += got.size();
      }
    }
    compactions += map.stats().compactions;
  }
  // ... and the runs did exercise the compaction
  EXPECT_GT(compactions, 0u);
  std::printf(
      "[ figures  ] %zu queries (%zu points found) equal to brute force, %zu "
      "compactions\n",
      queries, found, compactions);
}

TEST(TerrainMap, TheConfigBlockLoadsInSi) {
  // GIVEN a <terrain> element with every value set in mixed units
  TerrainMapOptions o;
  const Status s = config::load_xml_text(
      "<terrain radius=\"250cm\" method=\"median\" min_points=\"12\" max_age=\"10s\"\n"
      "         max_points=\"5000\" max_sigma=\"20cm\" outlier_sigma=\"2.5\"\n"
      "         plane_iterations=\"4\" plane_min_spread=\"0.2\"/>\n",
      "terrain.xml", ".", "terrain", [&o](config::Schema& schema) { describe(schema, o); });
  // THEN loaded in SI
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_DOUBLE_EQ(o.radius_m, 2.5);
  EXPECT_EQ(o.method, "median");
  EXPECT_EQ(o.min_points, 12);
  EXPECT_EQ(o.max_age_us, 10 * kUsPerSecond);
  EXPECT_EQ(o.max_points, 5000);
  EXPECT_DOUBLE_EQ(o.max_sigma_m, 0.2);
  EXPECT_DOUBLE_EQ(o.outlier_sigma, 2.5);
  EXPECT_EQ(o.plane_iterations, 4);
  EXPECT_DOUBLE_EQ(o.plane_min_spread, 0.2);
  EXPECT_EQ(TerrainMap(o).method(), TerrainMethod::kMedian);
  // ... and an unknown method is refused by the loader and by the parser
  TerrainMapOptions bad;
  const Status b =
      config::load_xml_text("<terrain method=\"mode\"/>\n", "terrain.xml", ".", "terrain",
                            [&bad](config::Schema& schema) { describe(schema, bad); });
  EXPECT_FALSE(b);
  EXPECT_FALSE(parse_terrain_method("mode"));
  EXPECT_EQ(*parse_terrain_method("plane"), TerrainMethod::kPlane);
  EXPECT_STREQ(to_string(TerrainMethod::kMean), "mean");
}

}  // namespace
}  // namespace vtol
