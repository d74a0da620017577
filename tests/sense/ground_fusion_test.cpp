// Ground fusion: tilt-corrected beams, the plane through the legs' ground points, and the
// graceful degradation with fewer legs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

#include "sonar_sim.hpp"
#include "vtolpilot/sense/ground_fusion.hpp"

namespace vtol {
namespace {

using test::beam_ranges;
using test::Plane;
using test::readings;

constexpr double kDeg = M_PI / 180.0;

// The ground's upward unit normal for depth z = h + sx·x + sy·y, from two vectors in the plane.
Eigen::Vector3d true_normal_up(const Plane& g) {
  const Eigen::Vector3d along_x(1, 0, g.slope_x), along_y(0, 1, g.slope_y);
  Eigen::Vector3d n = along_x.cross(along_y).normalized();  // points down (z > 0)
  return -n;
}

TEST(GroundFusion, PlaneIsExactForATiltedVehicleOverASlope) {
  // GIVEN the four default legs, the vehicle rolled 8° and pitched -6°, 2.0 m above a ground that
  // falls away 0.10 forward and rises 0.05 to the right
  const SonarOptions options;
  const Plane ground{2.0, 0.10, -0.05};
  const double roll = 8 * kDeg, pitch = -6 * kDeg;
  const auto ranges = readings(beam_ranges(options, ground, roll, pitch));
  // WHEN fused with the attitude
  const GroundEstimate g = fuse_ground(options, ranges, roll, pitch);
  // THEN a plane through 4 legs, the height at the centre and the slope exact
  EXPECT_TRUE(g.valid);
  EXPECT_EQ(g.fit, GroundFit::kPlane);
  EXPECT_EQ(g.legs_used, 4);
  EXPECT_NEAR(g.height_m, 2.0, 1e-12);
  EXPECT_NEAR(g.residual_rms_m, 0.0, 1e-12);
  ASSERT_TRUE(g.plane_valid);
  EXPECT_NEAR((g.normal_up_level - true_normal_up(ground)).norm(), 0.0, 1e-12);
  // ... and standing on the ground at (ground_roll, ground_pitch), body z is the ground's normal
  const Eigen::Vector3d body_z =
      test::level_from_body(g.ground_roll_rad, g.ground_pitch_rad).col(2);
  EXPECT_NEAR((body_z + true_normal_up(ground)).norm(), 0.0, 1e-12);
  // ... falling away forward is nose down; rising to the right is the right side higher
  EXPECT_LT(g.ground_pitch_rad, 0);
  EXPECT_LT(g.ground_roll_rad, 0);
  // ... and four legs of 2 cm noise give 1 cm on the height at the centre of their square (level),
  // more when the tilt moves the ground points off-centre
  const GroundEstimate level =
      fuse_ground(options, readings(beam_ranges(options, ground, 0, 0)), 0, 0);
  EXPECT_NEAR(level.height_sigma_m, 0.01, 1e-12);
  EXPECT_GT(g.height_sigma_m, level.height_sigma_m);
}

TEST(GroundFusion, PlaneIsExactOverManyPosesAndSlopes) {
  // GIVEN 1000 random attitudes (tilt up to 25°), heights 0.5–7 m and slopes up to 15°
  const SonarOptions options;
  test::Rng rng(3);
  double worst_height = 0, worst_normal = 0;
  for (int i = 0; i < 1000; ++i) {
    const Plane ground{rng.uniform(0.5, 7.0), std::tan(rng.uniform(-15, 15) * kDeg),
                       std::tan(rng.uniform(-15, 15) * kDeg)};
    const double roll = rng.uniform(-17, 17) * kDeg, pitch = rng.uniform(-17, 17) * kDeg;
    // WHEN fused
    const GroundEstimate g =
        fuse_ground(options, readings(beam_ranges(options, ground, roll, pitch)), roll, pitch);
    ASSERT_TRUE(g.plane_valid);
    worst_height = std::max(worst_height, std::abs(g.height_m - ground.height_m));
    worst_normal = std::max(worst_normal, (g.normal_up_level - true_normal_up(ground)).norm());
  }
  std::printf("[ figures  ] plane fit, 1000 poses: worst height error %.2e m, normal %.2e\n",
              worst_height, worst_normal);
  // THEN exact to rounding
  EXPECT_LT(worst_height, 1e-9);
  EXPECT_LT(worst_normal, 1e-9);
}

TEST(GroundFusion, WithoutTiltCorrectionTheHeightIsWrong) {
  // GIVEN a vehicle rolled 15° over flat ground 3 m below
  const SonarOptions options;
  const double roll = 15 * kDeg;
  const auto ranges = readings(beam_ranges(options, Plane{3.0, 0, 0}, roll, 0));
  // WHEN fused with and without the attitude
  const GroundEstimate corrected = fuse_ground(options, ranges, roll, 0);
  const GroundEstimate level = fuse_ground(options, ranges, 0, 0);
  // THEN only the corrected one is right; the other sees a tilted ground and too much height
  EXPECT_NEAR(corrected.height_m, 3.0, 1e-12);
  EXPECT_NEAR(corrected.ground_roll_rad, 0.0, 1e-12);
  EXPECT_GT(level.height_m - 3.0, 0.05);
  EXPECT_NEAR(level.ground_roll_rad, -roll, 1e-9);
}

TEST(GroundFusion, DegradesFromFourLegsToNone) {
  // GIVEN a tilted vehicle (5°, -4°) 1.5 m over a ground sloping 0.08 forward, -0.04 right
  const SonarOptions options;
  const Plane ground{1.5, 0.08, -0.04};
  const double roll = 5 * kDeg, pitch = -4 * kDeg;
  const auto exact = readings(beam_ranges(options, ground, roll, pitch));
  auto without = [&](std::vector<int> dropped) {
    auto r = exact;
    for (int i : dropped) r[static_cast<std::size_t>(i)].status = SonarStatus::kSpike;
    return fuse_ground(options, r, roll, pitch);
  };

  // WHEN one leg drops out THEN the exact plane through the other three
  const GroundEstimate three = without({2});
  EXPECT_EQ(three.legs_used, 3);
  EXPECT_EQ(three.fit, GroundFit::kPlane);
  EXPECT_NEAR(three.height_m, 1.5, 1e-12);
  EXPECT_NEAR((three.normal_up_level - true_normal_up(ground)).norm(), 0.0, 1e-12);
  EXPECT_GT(three.height_sigma_m, 0.0125);  // fewer legs, less certain than 4 (0.010)

  // WHEN two diagonal legs remain THEN a line: the slope along it exact, the height within the
  // reported uncertainty (the line misses the centre by the tilt's shift only)
  const GroundEstimate diagonal = without({1, 3});
  EXPECT_EQ(diagonal.legs_used, 2);
  EXPECT_EQ(diagonal.fit, GroundFit::kLine);
  EXPECT_FALSE(diagonal.plane_valid);
  ASSERT_TRUE(diagonal.axis_valid);
  const Eigen::Vector2d axis = diagonal.axis_level;
  EXPECT_NEAR(std::tan(diagonal.axis_slope_rad),
              ground.slope_x * axis.x() + ground.slope_y * axis.y(), 1e-12);
  EXPECT_LT(std::abs(diagonal.height_m - 1.5), diagonal.height_sigma_m);

  // WHEN two legs on one side remain THEN a line along x, the height at the side's centre
  // assumed level across: wrong by the cross slope × 0.2 m, which the sigma covers (5° prior)
  const GroundEstimate side = without({2, 3});
  EXPECT_EQ(side.fit, GroundFit::kLine);
  EXPECT_NEAR(std::abs(side.axis_level.x()), 1.0, 0.1);
  EXPECT_LT(std::abs(side.height_m - 1.5), 2 * side.height_sigma_m);
  EXPECT_GT(std::abs(side.height_m - 1.5), 1e-3);  // the unmodelled slope shows

  // WHEN one leg remains THEN its depth, no slope
  const GroundEstimate one = without({1, 2, 3});
  EXPECT_EQ(one.legs_used, 1);
  EXPECT_EQ(one.fit, GroundFit::kPoint);
  EXPECT_TRUE(one.valid);
  EXPECT_FALSE(one.plane_valid || one.axis_valid);
  EXPECT_LT(std::abs(one.height_m - 1.5), 2 * one.height_sigma_m);
  EXPECT_GT(one.height_sigma_m, side.height_sigma_m);

  // WHEN none remains THEN no estimate
  const GroundEstimate none = without({0, 1, 2, 3});
  EXPECT_FALSE(none.valid);
  EXPECT_EQ(none.legs_used, 0);
  EXPECT_EQ(none.fit, GroundFit::kNone);
  std::printf(
      "[ figures  ] height error/sigma (m) by legs: 4 %.1e/%.3f, 3 %.1e/%.3f, 2 diagonal "
      "%.4f/%.3f, 2 side %.4f/%.3f, 1 %.4f/%.3f\n",
      std::abs(fuse_ground(options, exact, roll, pitch).height_m - 1.5),
      fuse_ground(options, exact, roll, pitch).height_sigma_m, std::abs(three.height_m - 1.5),
      three.height_sigma_m, std::abs(diagonal.height_m - 1.5), diagonal.height_sigma_m,
      std::abs(side.height_m - 1.5), side.height_sigma_m, std::abs(one.height_m - 1.5),
      one.height_sigma_m);
}

TEST(GroundFusion, OnLevelGroundEveryDegradedFitIsExact) {
  // GIVEN a tilted vehicle over flat ground 2.5 m below
  const SonarOptions options;
  const double roll = -7 * kDeg, pitch = 9 * kDeg;
  auto r = readings(beam_ranges(options, Plane{2.5, 0, 0}, roll, pitch));
  // WHEN legs drop out one by one THEN the height stays exact while one is left
  for (int left = 4; left >= 1; --left) {
    const GroundEstimate g = fuse_ground(options, r, roll, pitch);
    EXPECT_EQ(g.legs_used, left);
    EXPECT_NEAR(g.height_m, 2.5, 1e-12) << left << " legs";
    r[static_cast<std::size_t>(left - 1)].status = SonarStatus::kStale;
  }
}

TEST(GroundFusion, ThreeLegsInALineGiveALine) {
  // GIVEN a custom array of three legs along the body x axis, level over a slope along x
  SonarOptions options;
  options.legs = {{"a", 0, 0.3, 0, 0.1}, {"b", 1, 0, 0, 0.1}, {"c", 2, -0.3, 0, 0.1}};
  const Plane ground{1.0, 0.2, 0.0};
  // WHEN fused
  const GroundEstimate g = fuse_ground(options, readings(beam_ranges(options, ground, 0, 0)), 0, 0);
  // THEN a line along x with the exact slope and height (the centre is on it)
  EXPECT_EQ(g.fit, GroundFit::kLine);
  EXPECT_NEAR(g.axis_level.x(), 1.0, 1e-12);
  EXPECT_NEAR(std::tan(g.axis_slope_rad), 0.2, 1e-12);
  EXPECT_NEAR(g.height_m, 1.0, 1e-12);
}

TEST(GroundFusion, AnUnevenGroundWidensTheHeightUncertainty) {
  // GIVEN flat ground 2 m below but one leg seeing a 0.3 m box
  const SonarOptions options;
  auto r = readings(beam_ranges(options, Plane{2.0, 0, 0}, 0, 0));
  const GroundEstimate flat = fuse_ground(options, r, 0, 0);
  r[0].range_m -= 0.3;
  // WHEN fused
  const GroundEstimate box = fuse_ground(options, r, 0, 0);
  // THEN the residual shows it and the sigma grows beyond the leg noise's
  EXPECT_NEAR(box.residual_rms_m, 0.3 / 4, 1e-9);
  EXPECT_GT(box.height_sigma_m, 5 * flat.height_sigma_m);
}

TEST(GroundFusion, NoEstimateBeyondTheMaximumTilt) {
  // GIVEN a vehicle tilted 35° (max_tilt 30°)
  const SonarOptions options;
  const auto r = readings(beam_ranges(options, Plane{2.0, 0, 0}, 35 * kDeg, 0));
  // WHEN fused THEN invalid
  const GroundEstimate g = fuse_ground(options, r, 35 * kDeg, 0);
  EXPECT_FALSE(g.valid);
  EXPECT_EQ(g.legs_used, 0);
  EXPECT_TRUE(fuse_ground(options, r, 29 * kDeg, 0).valid);
}

}  // namespace
}  // namespace vtol
