// The terrain stage: tracks of ground features seen from a flying camera become a map that gives
// the ground's height under the vehicle; a prior PLY map gives it before any flight and never
// ages out.
#include "vtolpilot/terrain/terrain_estimator.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace vtol {
namespace {

// Ground features on a 0.5 m grid over [-5, 40] × [-6, 6] at the terrain's z, seen through the
// default lens within the flow tracker's 60° cone from a camera flying north at 2 m/s, 3 m up,
// at 30 Hz; each visible feature is a track (its index as the id) with 0.3 px of pixel noise.
struct FlyOver {
  CameraModel camera{LensOptions{}, CameraMountOptions{}, 640, 480};
  std::function<double(double)> ground_z = [](double) { return 0.0; };  // of north
  std::vector<Eigen::Vector3d> features;
  std::vector<std::optional<Eigen::Vector2d>> last_px;
  std::mt19937_64 rng{7};

  FlyOver() {
    for (double n = -5; n <= 40; n += 0.5) {
      for (double e = -6; e <= 6; e += 0.5) features.emplace_back(n, e, 0.0);
    }
  }

  FlowResult frame(TimeUs t_us, const Eigen::Vector3d& p_ned, bool first) {
    FlowResult f;
    f.t_us = t_us;
    f.has_flow = !first;
    std::normal_distribution<double> noise(0.0, 0.3);
    last_px.resize(features.size());
    const Eigen::Matrix3d R_ned_camera =
        CameraModel::rotation_ned_body(0, 0, 0) * camera.R_body_camera();
    const Eigen::Vector3d c = p_ned + camera.p_body_camera();
    for (std::size_t i = 0; i < features.size(); ++i) {
      Eigen::Vector3d x = features[i];
      x.z() = ground_z(x.x());
      const Eigen::Vector3d ray = (R_ned_camera.transpose() * (x - c)).normalized();
      std::optional<Eigen::Vector2d> px;
      if (std::acos(ray.z()) < 60 * M_PI / 180) {
        px = camera.ray_to_pixel(ray);
        if (px) *px += Eigen::Vector2d(noise(rng), noise(rng));
      }
      if (px && last_px[i] && !first) {
        FlowVector v;
        v.id = i + 1;
        v.p0_px = *last_px[i];
        v.p1_px = *px;
        f.vectors.push_back(v);
      }
      last_px[i] = px;
    }
    f.tracked = static_cast<int>(f.vectors.size());
    return f;
  }
};

TEST(TerrainEstimator, AFlightOverFlatGroundMapsItUnderTheVehicle) {
  // GIVEN the camera map enabled and 3 s of flight north
  TerrainOptions o;
  o.enabled = true;
  FlyOver fly;
  auto est = TerrainEstimator::create(o, fly.camera);
  ASSERT_TRUE(est);
  TerrainEstimator& e = est.value();
  std::size_t added = 0;
  Eigen::Vector3d p(0, 0, -3);
  TimeUs t = 1'000'000;
  for (int i = 0; i < 90; ++i, t += 33'333) {
    p.x() = 2.0 * us_to_s(t - 1'000'000);
    added += e.add_frame(fly.frame(t, p, i == 0), t, AttitudeSample{}, p).added;
  }
  // THEN points were added, each track once, and the ground under the vehicle is at z = 0
  EXPECT_GT(added, 100u);
  EXPECT_EQ(e.map().size(), added);
  const TerrainHeight g = e.ground_at(p.head<2>(), t);
  ASSERT_TRUE(g.valid);
  EXPECT_NEAR(g.ground_z_ned_m, 0.0, std::max(0.05, 3 * g.sigma_m));
}

TEST(TerrainEstimator, AStepAheadIsSeenBeforeTheVehicleIsOverIt) {
  // GIVEN a 1 m step up 12 m north, the vehicle flying from 0 to 11 m, a 1 m query radius
  TerrainOptions o;
  o.enabled = true;
  o.map.radius_m = 1.0;
  FlyOver fly;
  fly.ground_z = [](double n) { return n >= 12 ? -1.0 : 0.0; };
  auto est = TerrainEstimator::create(o, fly.camera);
  ASSERT_TRUE(est);
  Eigen::Vector3d p(0, 0, -3);
  TimeUs t = 1'000'000;
  for (int i = 0; i < 165; ++i, t += 33'333) {
    p.x() = 2.0 * us_to_s(t - 1'000'000);
    est.value().add_frame(fly.frame(t, p, i == 0), t, AttitudeSample{}, p);
  }
  // THEN the map has the step's top 2 m ahead of the vehicle, and the level ground before it
  ASSERT_LT(p.x(), 11.0);
  const TerrainHeight top = est.value().ground_at(Eigen::Vector2d(13.0, 0), t);
  ASSERT_TRUE(top.valid);
  EXPECT_NEAR(top.ground_z_ned_m, -1.0, 0.1);
  const TerrainHeight here = est.value().ground_at(Eigen::Vector2d(9.0, 0), t);
  ASSERT_TRUE(here.valid);
  EXPECT_NEAR(here.ground_z_ned_m, 0.0, 0.1);
}

// Terrain options with a prior map written into dir: an ascii PLY of 11 × 11 points 0.5 m
// apart around the origin, z = −0.8 + slope·north.
TerrainOptions with_prior_grid(const test::TempDir& dir, double slope) {
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 121\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  for (int i = -5; i <= 5; ++i) {
    for (int j = -5; j <= 5; ++j)
      ply += std::to_string(i * 0.5) + " " + std::to_string(j * 0.5) + " " +
             std::to_string(-0.8 + slope * i * 0.5) + "\n";
  }
  test::write_file(dir.file("prior.ply"), ply);
  TerrainOptions o;
  o.enabled = true;
  o.prior_map = dir.file("prior.ply");
  return o;
}

TEST(TerrainEstimator, APriorMapAnswersAtOnceAndNeverAges) {
  // GIVEN a PLY of a plane at z = −0.8 (0.8 m up) around the origin
  test::TempDir dir;
  TerrainOptions o = with_prior_grid(dir, 0.0);
  FlyOver fly;
  auto est = TerrainEstimator::create(o, fly.camera);
  ASSERT_TRUE(est) << est.error().message;
  EXPECT_EQ(est.value().prior_points(), 121u);
  // THEN the ground is known before any frame, and an hour later still
  for (TimeUs t : {TimeUs{0}, TimeUs{3600} * kUsPerSecond}) {
    const TerrainHeight g = est.value().ground_at(Eigen::Vector2d(0.3, -0.2), t);
    ASSERT_TRUE(g.valid);
    EXPECT_NEAR(g.ground_z_ned_m, -0.8, 1e-6);
  }
  // and a missing prior is an error, not an empty map
  o.prior_map = dir.file("missing.ply");
  EXPECT_FALSE(TerrainEstimator::create(o, fly.camera));
}

TEST(TerrainEstimator, AJumpOfTheLocalFrameMovesTheMapWithIt) {
  // GIVEN a prior map of a ramp, z = −0.8 − 0.1·north, around the origin
  test::TempDir dir;
  TerrainOptions o = with_prior_grid(dir, -0.1);
  FlyOver fly;
  auto est = TerrainEstimator::create(o, fly.camera);
  ASSERT_TRUE(est) << est.error().message;
  const Eigen::Vector2d q(0.6, -0.4);
  const TerrainHeight before = est.value().ground_at(q, 0);
  ASSERT_TRUE(before.valid);
  // WHEN the FC's local frame jumps 2 m north, 1 m west, 0.5 m down
  const Eigen::Vector3d d(2.0, -1.0, 0.5);
  est.value().shift_frame(d);
  // THEN the same ground is found at the new coordinates, and still never ages
  const TerrainHeight after = est.value().ground_at(q + d.head<2>(), TimeUs{3600} * kUsPerSecond);
  ASSERT_TRUE(after.valid);
  EXPECT_NEAR(after.ground_z_ned_m, before.ground_z_ned_m + 0.5, 1e-6);
  EXPECT_EQ(est.value().map().size(), 121u);
}

}  // namespace
}  // namespace vtol
