// The simulated terrain: each kind's heights at known points, rays against it (exact on flat
// ground, analytic on a slope), the level disc under the pad, feature-poor patches, and what
// touches it — the renderer (the texture where the geometry puts it), the sonars, the vehicle's
// contact and the FC's DISTANCE_SENSOR.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/quiet_config.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/sim/fc_sim.hpp"
#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/sim/sensors.hpp"
#include "vtolpilot/sim/sim_config.hpp"
#include "vtolpilot/sim/terrain.hpp"
#include "vtolpilot/sim/vehicle.hpp"
#include "vtolpilot/sim/world.hpp"

namespace vtol {
namespace {

const Eigen::Vector2d kPad(0, 0);
constexpr double kPadRadius_m = 0.75;

Terrain make(const SimTerrainOptions& o, std::uint64_t seed = 7) {
  return Terrain(o, kPad, kPadRadius_m, seed);
}

SimTerrainOptions kind(const std::string& k) {
  SimTerrainOptions o;
  o.kind = k;
  return o;
}

using test::quiet_config;

std::vector<mavlink::DistanceSensor> distance_sensors(const std::vector<std::uint8_t>& bytes) {
  mavlink::Parser parser;
  std::vector<mavlink::Frame> frames;
  parser.push(bytes.data(), bytes.size(), frames);
  std::vector<mavlink::DistanceSensor> out;
  for (const mavlink::Frame& f : frames) {
    if (auto d = mavlink::unpack_distance_sensor(f)) out.push_back(*d);
  }
  return out;
}

TEST(Terrain, FlatIsTheOldGroundExactly) {
  // GIVEN the default options (flat) and the default-constructed ground
  const Terrain flat = make(SimTerrainOptions{});
  const Terrain plain;
  ASSERT_TRUE(flat.flat());
  for (const Eigen::Vector2d& ne : {Eigen::Vector2d(0, 0), Eigen::Vector2d(13.2, -7.5)}) {
    // THEN the height is zero, the gradient too, the ground at z = 0
    EXPECT_EQ(flat.height_m(ne), 0.0);
    EXPECT_EQ(flat.ground_z_ned_m(ne), 0.0);
    EXPECT_EQ(flat.gradient(ne), Eigen::Vector2d::Zero());
    EXPECT_FALSE(flat.feature_poor(ne));
  }
  // AND a ray's range is the plane's one division, to the bit
  const Eigen::Vector3d origin(1.0, 2.0, -4.7);
  const Eigen::Vector3d dir = Eigen::Vector3d(0.3, -0.2, 0.9).normalized();
  const std::optional<double> t = flat.ray_range_m(origin, dir, 100.0);
  ASSERT_TRUE(t);
  EXPECT_EQ(*t, -origin.z() / dir.z());
  EXPECT_EQ(*plain.ray_range_m(origin, dir, 100.0), *t);
  // AND nothing upwards, nothing past the maximum, nothing from under the ground
  EXPECT_FALSE(flat.ray_range_m(origin, -dir, 100.0));
  EXPECT_FALSE(flat.ray_range_m(origin, dir, 4.0));
  EXPECT_FALSE(flat.ray_range_m(Eigen::Vector3d(0, 0, 0.1), dir, 100.0));
}

TEST(Terrain, StepIsItsHeightBeyondItsPositionAndThePadLiesLevel) {
  SimTerrainOptions o = kind("step");
  o.step_height_m = 1.0;
  o.step_position_m = 4.0;
  const Terrain t = make(o);
  EXPECT_EQ(t.height_m(Eigen::Vector2d(3.9, 5.0)), 0.0);
  EXPECT_EQ(t.height_m(Eigen::Vector2d(4.0, 5.0)), 1.0);
  EXPECT_EQ(t.height_m(Eigen::Vector2d(-20.0, 0.0)), 0.0);
  EXPECT_EQ(t.height_m(Eigen::Vector2d(30.0, -3.0)), 1.0);
  EXPECT_EQ(t.pad_height_m(), 0.0);
  // AND turned by direction (east), the step runs north–south
  o.direction_rad = M_PI / 2;
  const Terrain east = make(o);
  EXPECT_NEAR(east.height_m(Eigen::Vector2d(0.0, 4.5)), 1.0, 1e-12);
  EXPECT_NEAR(east.height_m(Eigen::Vector2d(4.5, 0.0)), 0.0, 1e-12);
}

TEST(Terrain, SlopeRisesAtItsGradeAndRaysHitItWhereAlgebraSays) {
  // GIVEN a 30 % ramp starting 3 m north of the pad
  SimTerrainOptions o = kind("slope");
  o.slope_grade = 0.3;
  o.slope_start_m = 3.0;
  const Terrain t = make(o);
  EXPECT_NEAR(t.height_m(Eigen::Vector2d(13.0, 2.0)), 3.0, 1e-12);
  EXPECT_EQ(t.height_m(Eigen::Vector2d(2.9, 2.0)), 0.0);
  EXPECT_EQ(t.height_m(Eigen::Vector2d(-15.0, 2.0)), 0.0);
  const Eigen::Vector2d g = t.gradient(Eigen::Vector2d(10.0, 3.0));
  EXPECT_NEAR(g.x(), 0.3, 1e-9);
  EXPECT_NEAR(g.y(), 0.0, 1e-9);
  // WHEN a ray goes down and north over the ramp from 10 m north, 6 m up
  const Eigen::Vector3d origin(10.0, 1.0, -6.0);
  const Eigen::Vector3d dir = Eigen::Vector3d(0.5, 0.2, 1.0).normalized();
  // THEN it meets −(z0 + t dz) = g (n0 + t dn − start): t = (−z0 − g (n0 − start)) / (dz + g dn)
  const double expected = (-origin.z() - 0.3 * (origin.x() - 3.0)) / (dir.z() + 0.3 * dir.x());
  const std::optional<double> range = t.ray_range_m(origin, dir, 100.0);
  ASSERT_TRUE(range);
  EXPECT_NEAR(*range, expected, Terrain::kRayTolerance_m);
  // AND a ray towards the ramp from below its crest, nearly level, reaches it uphill
  const Eigen::Vector3d level = Eigen::Vector3d(1.0, 0.0, 0.05).normalized();
  const Eigen::Vector3d low(5.0, 0.0, -2.0);
  const double expected_low = (-low.z() - 0.3 * (low.x() - 3.0)) / (level.z() + 0.3 * level.x());
  ASSERT_TRUE(t.ray_range_m(low, level, 100.0));
  EXPECT_NEAR(*t.ray_range_m(low, level, 100.0), expected_low, Terrain::kRayTolerance_m);
}

// The first crossing of a ray with the ground by brute force: 1 cm steps, then bisection.
std::optional<double> brute_range_m(const Terrain& t, const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& dir, double max_range_m) {
  const auto under = [&](double s) {
    const Eigen::Vector3d p = origin + s * dir;
    return t.height_m(p.head<2>()) + p.z() >= 0.0;
  };
  for (double s = 0.0; s < max_range_m; s += 0.01) {
    if (!under(s + 0.01)) continue;
    double lo = s, hi = s + 0.01;
    for (int i = 0; i < 40; ++i) (under(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
    return hi;
  }
  return std::nullopt;
}

TEST(Terrain, APlaneTiltsThroughThePadAndRaysMeetItAsBruteForceDoes) {
  for (const bool level : {true, false}) {
    // GIVEN a 12° plane rising to the north-east, the pad level on it or lying on it
    SimTerrainOptions o = kind("plane");
    o.plane_slope_rad = 12.0 * M_PI / 180.0;
    o.direction_rad = M_PI / 4;
    o.pad_level = level;
    const Terrain t = make(o);
    const Eigen::Vector2d far(8.0, 3.0);
    EXPECT_NEAR(t.height_m(far),
                std::tan(o.plane_slope_rad) * far.dot(Eigen::Vector2d(1, 1)) / std::sqrt(2.0),
                1e-12);
    EXPECT_NEAR(t.height_m(Eigen::Vector2d(0.3, 0.3)),
                level ? 0.0 : std::tan(o.plane_slope_rad) * 0.6 / std::sqrt(2.0), 1e-12);
    // WHEN rays leave a cone from over the pad and from off it, over the disc and away from it
    int hits = 0;
    for (const Eigen::Vector3d& origin :
         {Eigen::Vector3d(0.2, -0.1, -5.0), Eigen::Vector3d(6.0, -4.0, -3.0)}) {
      for (int k = 0; k < 60; ++k) {
        const double off_axis = 1.45 * (k % 12) / 12.0, around = 1.1 * k;
        const Eigen::Vector3d dir(std::sin(off_axis) * std::cos(around),
                                  std::sin(off_axis) * std::sin(around), std::cos(off_axis));
        // THEN each meets the ground where brute force finds it, or neither does
        const std::optional<double> range = t.ray_range_m(origin, dir, 60.0);
        const std::optional<double> brute = brute_range_m(t, origin, dir, 60.0);
        ASSERT_EQ(range.has_value(), brute.has_value()) << level << " ray " << k;
        if (!range) continue;
        ++hits;
        EXPECT_NEAR(*range, *brute, 2 * Terrain::kRayTolerance_m) << level << " ray " << k;
      }
    }
    EXPECT_GT(hits, 80);
  }
}

TEST(Terrain, AStartHintInTheAirGivesTheSameCrossingOneUnderTheGroundIsIgnored) {
  // GIVEN the default hills and rays from 5 m over the pad in every direction of a cone
  const Terrain t = make(kind("hills"));
  const Eigen::Vector3d origin(0.5, -0.5, -5.0 - t.pad_height_m());
  int compared = 0, under = 0;
  for (int k = 0; k < 200; ++k) {
    const double off_axis = 1.4 * (k % 20) / 20.0, around = 0.7 * k;
    const Eigen::Vector3d dir(std::sin(off_axis) * std::cos(around),
                              std::sin(off_axis) * std::sin(around), std::cos(off_axis));
    const std::optional<double> plain = t.ray_range_m(origin, dir, 1e4, 0.25, 0.01);
    if (!plain) continue;
    ++compared;
    // WHEN the march starts at a hint short of the crossing THEN it finds the same one
    const std::optional<double> hinted = t.ray_range_m(origin, dir, 1e4, 0.25, 0.01, 0.9 * *plain);
    ASSERT_TRUE(hinted);
    EXPECT_NEAR(*hinted, *plain, 2 * Terrain::kRayTolerance_m);
    // AND a hint past it under the ground is ignored: the march starts from the camera
    const Eigen::Vector3d beyond = origin + 1.5 * *plain * dir;
    if (t.height_m(beyond.head<2>()) <= -beyond.z()) continue;  // out of a hill's far side
    ++under;
    const std::optional<double> past = t.ray_range_m(origin, dir, 1e4, 0.25, 0.01, 1.5 * *plain);
    ASSERT_TRUE(past);
    EXPECT_NEAR(*past, *plain, 2 * Terrain::kRayTolerance_m);
  }
  EXPECT_GT(compared, 150);
  EXPECT_GT(under, 100);
}

TEST(Terrain, RidgeHasItsCrestAtItsPositionAndItsWidth) {
  SimTerrainOptions o = kind("ridge");
  o.ridge_height_m = 2.0;
  o.ridge_width_m = 1.5;
  o.ridge_position_m = 8.0;
  const Terrain t = make(o);
  EXPECT_NEAR(t.height_m(Eigen::Vector2d(8.0, -4.0)), 2.0, 1e-12);
  EXPECT_NEAR(t.height_m(Eigen::Vector2d(9.5, -4.0)), 2.0 * std::exp(-0.5), 1e-12);
  EXPECT_NEAR(t.gradient(Eigen::Vector2d(8.0, 3.0)).norm(), 0.0, 1e-6);
  EXPECT_LT(t.height_m(Eigen::Vector2d(-20.0, 0.0)), 1e-6);
}

TEST(Terrain, HillsAreDeterministicFromTheSeedAndLevelUnderThePad) {
  SimTerrainOptions o = kind("hills");
  const Terrain a = make(o, 11), b = make(o, 11), c = make(o, 12);
  double max_diff_ab = 0.0, max_diff_ac = 0.0, max_h = 0.0;
  for (int i = -30; i <= 30; ++i) {
    for (int j = -30; j <= 30; ++j) {
      const Eigen::Vector2d ne(i * 1.3, j * 1.1);
      max_diff_ab = std::max(max_diff_ab, std::abs(a.height_m(ne) - b.height_m(ne)));
      max_diff_ac = std::max(max_diff_ac, std::abs(a.height_m(ne) - c.height_m(ne)));
      max_h = std::max(max_h, a.height_m(ne));
      EXPECT_GE(a.height_m(ne), 0.0);
      EXPECT_LE(a.height_m(ne), a.max_height_m());
    }
  }
  EXPECT_EQ(max_diff_ab, 0.0);
  EXPECT_GT(max_diff_ac, 0.1);
  EXPECT_GT(max_h, 0.5 * o.hill_amplitude_m);
  // THEN within the pad's radius plus the margin the ground is level
  EXPECT_EQ(a.height_m(Eigen::Vector2d(0.9, -0.7)), a.pad_height_m());
  EXPECT_EQ(a.height_m(kPad), a.pad_height_m());
  // AND a fixed seed overrides the run's
  o.seed = 5;
  EXPECT_EQ(make(o, 1).height_m(Eigen::Vector2d(4, 4)), make(o, 2).height_m(Eigen::Vector2d(4, 4)));
  // AND the grid agrees with the exact sum, the gradient with the heights
  const Eigen::Vector2d p(6.03, -4.51);
  const Eigen::Vector2d g = a.gradient(p);
  EXPECT_NEAR(a.height_m(Eigen::Vector2d(p.x() + 0.02, p.y())) - a.height_m(p), 0.02 * g.x(), 2e-3);
}

TEST(Terrain, DemReadsAnImageNorthUpAroundItsOrigin) {
  // GIVEN a 16-bit 3×4 image whose value is 100·row + col, 2 m per pixel, 1 cm per level
  test::TempDir dir;
  cv::Mat image(3, 4, CV_16UC1);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      image.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(100 * r + c);
  ASSERT_TRUE(cv::imwrite(dir.file("dem.png"), image));
  SimTerrainOptions o = kind("dem");
  o.dem_path = dir.file("dem.png");
  o.dem_m_per_px = 2.0;
  o.dem_height_scale_m = 0.01;
  o.dem_origin_north_m = 100.0;
  o.dem_origin_east_m = 50.0;
  const Terrain t = make(o);
  ASSERT_TRUE(t.status());
  // THEN row 0 is the north edge (north = 100 + 2), column 0 the west (east = 50 − 3)
  EXPECT_NEAR(t.height_m(Eigen::Vector2d(102.0, 47.0)), 0.00, 1e-6);
  EXPECT_NEAR(t.height_m(Eigen::Vector2d(98.0, 47.0)), 2.00, 1e-6);
  EXPECT_NEAR(t.height_m(Eigen::Vector2d(98.0, 53.0)), 2.03, 1e-6);
  EXPECT_NEAR(t.height_m(Eigen::Vector2d(100.0, 48.0)), 1.005, 1e-6);  // bilinear
  EXPECT_NEAR(t.height_m(Eigen::Vector2d(500.0, 500.0)), 0.03, 1e-6);  // the edge beyond
  // AND an unreadable file fails as a value, the ground flat
  o.dem_path = dir.file("missing.png");
  const Terrain missing = make(o);
  EXPECT_FALSE(missing.status());
  EXPECT_TRUE(missing.flat());
}

TEST(Terrain, FeaturePoorPatchesListedAndGeneratedClearOfThePad) {
  SimTerrainOptions o;
  FeaturePoorPatch disc;
  disc.ne_m = Eigen::Vector2d(5, 5);
  disc.size_m = 1.0;
  FeaturePoorPatch rect;
  rect.shape = "rectangle";
  rect.ne_m = Eigen::Vector2d(-5, 0);
  rect.size_m = 2.0;
  rect.half_width_m = 0.5;
  rect.angle_rad = M_PI / 2;  // long east–west
  o.feature_poor = {disc, rect};
  o.feature_poor_count = 10;
  const Terrain t = make(o);
  EXPECT_TRUE(t.feature_poor(Eigen::Vector2d(5.5, 5.5)));
  EXPECT_FALSE(t.feature_poor(Eigen::Vector2d(5.8, 5.8)));
  EXPECT_TRUE(t.feature_poor(Eigen::Vector2d(-5.0, 1.9)));
  EXPECT_FALSE(t.feature_poor(Eigen::Vector2d(-4.0, 0.0)));
  ASSERT_EQ(t.feature_poor_patches().size(), 12u);
  // THEN none covers the pad, and the ground stays flat (patches are texture only)
  EXPECT_FALSE(t.feature_poor(kPad));
  EXPECT_TRUE(t.flat());
}

TEST(TerrainRender, FlatTerrainRendersTheOldImageBitForBit) {
  // GIVEN a tilted view with distractors, rendered with no terrain and with the flat terrain
  SceneOptions scene;
  scene.noise_sigma = 2.0;
  add_random_distractors(scene, 4, kPad, 3.0, 9);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0.4, -0.3, -3.0);
  pose.roll_rad = 0.1;
  pose.pitch_rad = -0.15;
  const SceneRenderer old_renderer(scene, LensOptions{}, CameraMountOptions{}, 0.02);
  scene.terrain = std::make_shared<const Terrain>(make(SimTerrainOptions{}));
  const SceneRenderer flat_renderer(scene, LensOptions{}, CameraMountOptions{}, 0.02);
  const cv::Mat a = old_renderer.render(pose, true, 3);
  const cv::Mat b = flat_renderer.render(pose, true, 3);
  // THEN every pixel is the same
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

// Mean absolute difference over the rows [v0, v1) of pixels inside the field of view of both.
double mean_diff(const cv::Mat& a, const cv::Mat& b, int v0, int v1) {
  double sum = 0.0;
  int n = 0;
  for (int v = v0; v < v1; ++v) {
    for (int u = 0; u < a.cols; ++u) {
      const cv::Vec3b pa = a.at<cv::Vec3b>(v, u), pb = b.at<cv::Vec3b>(v, u);
      if (pa == cv::Vec3b(0, 0, 0) || pb == cv::Vec3b(0, 0, 0)) continue;
      for (int c = 0; c < 3; ++c) sum += std::abs(pa[c] - pb[c]);
      n += 3;
    }
  }
  return n > 0 ? sum / n : 1e9;
}

TEST(TerrainRender, OverAStepEachSideShowsTheTextureItsHeightPuts) {
  // GIVEN a 1 m step 2 m north of the origin (the pad far away, not drawn), a level camera
  // 5 m above the low side right over the step's face
  SceneOptions scene;
  scene.draw_pad = false;
  scene.pad_ne_m = Eigen::Vector2d(-50, 0);
  SimTerrainOptions o = kind("step");
  o.step_height_m = 1.0;
  o.step_position_m = 52.0;  // from the pad: north = 2 m
  const Terrain step(o, scene.pad_ne_m, 0.1, 1);
  VehiclePose pose;
  const CameraMountOptions mount;
  pose.p_ned_m = Eigen::Vector3d(2.0 - mount.x_m, -mount.y_m, -5.0 - mount.z_m);
  const cv::Mat flat5 = render_view(scene, LensOptions{}, mount, pose);
  VehiclePose lower = pose;
  lower.p_ned_m.z() += 1.0;  // 4 m above the ground
  const cv::Mat flat4 = render_view(scene, LensOptions{}, mount, lower);
  // WHEN it is rendered over the step
  scene.terrain = std::make_shared<const Terrain>(step);
  const cv::Mat stepped = render_view(scene, LensOptions{}, mount, pose);
  // THEN the image's top (north, on the step) is the ground seen from 4 m, its bottom (south,
  // below it) the ground seen from 5 m
  const int top0 = 40, top1 = 220, bottom0 = 260, bottom1 = 440;
  EXPECT_LT(mean_diff(stepped, flat4, top0, top1), 1.0);
  EXPECT_GT(mean_diff(stepped, flat5, top0, top1), 8.0);
  EXPECT_LT(mean_diff(stepped, flat5, bottom0, bottom1), 1.0);
  EXPECT_GT(mean_diff(stepped, flat4, bottom0, bottom1), 8.0);
  // AND the truth's height is above the ground under the camera
  pose.p_ned_m.x() = 4.0;
  EXPECT_NEAR(scene_truth(scene, LensOptions{}, mount, pose).height_m, 4.0, 1e-9);
}

TEST(TerrainRender, FeaturePoorPatchesAreUniformButForTheNoise) {
  // GIVEN a disc patch of 2 m radius straight under the camera, noise 2 grey levels
  SceneOptions scene;
  scene.draw_pad = false;
  scene.pad_ne_m = Eigen::Vector2d(-30, 0);
  SimTerrainOptions o;
  FeaturePoorPatch p;
  p.ne_m = Eigen::Vector2d(0, 0);
  p.size_m = 2.0;
  o.feature_poor = {p};
  scene.terrain = std::make_shared<const Terrain>(o, scene.pad_ne_m, 0.75, 1);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -3);
  const SceneRenderer renderer(scene, LensOptions{}, CameraMountOptions{}, 0.02);
  const cv::Mat textured_scene_image = [&] {
    SceneOptions plain = scene;
    plain.terrain.reset();
    return SceneRenderer(plain, LensOptions{}, CameraMountOptions{}, 0.02).render(pose, false, 0);
  }();
  const cv::Mat img = renderer.render(pose, false, 0);
  // THEN the centre's spread is the noise only, the texture's is far wider
  cv::Scalar mean, sd, mean_t, sd_t;
  const cv::Rect centre(300, 220, 40, 40);
  cv::meanStdDev(img(centre), mean, sd);
  cv::meanStdDev(textured_scene_image(centre), mean_t, sd_t);
  EXPECT_LT(sd[1], 3.0);
  EXPECT_GT(sd_t[1], 3.0 * sd[1]);
}

TEST(TerrainSonar, OverAOneMetreStepReadsOneMetreLess) {
  // GIVEN a 1 m step 6 m north of the pad and the quiet sonars
  SimConfig config = quiet_config();
  SimTerrainOptions o = kind("step");
  o.step_position_m = 6.0;
  auto terrain = std::make_shared<const Terrain>(o, kPad, config.detector.pad_radius_m, 1);
  SimSensors sensors(config, config.sim, kPad, 1, terrain);
  SimRandom random(1);
  // WHEN the vehicle hovers level at z = −5 over the low side, then over the high side
  const AirframeOptions airframe;
  sensors.range_sonars(0, hover_state(airframe, Eigen::Vector3d(3.0, 0.0, -5.0)), random);
  const AdcSample low = sensors.adc_sample(0);
  sensors.range_sonars(0, hover_state(airframe, Eigen::Vector3d(9.0, 0.0, -5.0)), random);
  const AdcSample high = sensors.adc_sample(0);
  // THEN every leg reads 100 counts (1 m) less over the step
  for (const SonarLegOptions& leg : config.sonars.legs) {
    const auto ch = static_cast<std::size_t>(leg.channel);
    EXPECT_NEAR(low.counts[ch], (5.0 - leg.z_m) * 100.0, 1.0);
    EXPECT_EQ(low.counts[ch] - high.counts[ch], 100);
  }
}

TEST(TerrainVehicle, StandsOnAHillTopAndLandsOnIt) {
  // GIVEN the default ridge: its crest 2 m high, 6 m north
  SimTerrainOptions o = kind("ridge");
  const Terrain t = make(o);
  const AirframeOptions airframe;
  const Eigen::Vector2d top(6.0, 1.0);
  const double ground_z = ground_contact_z_ned_m(t, airframe, top, 0.0);
  EXPECT_NEAR(ground_z, -2.0, 1e-9);  // the crest under its centre is the highest foot
  // WHEN it stands there with its rotors off for a second
  Vehicle standing(airframe, resting_state(airframe, top, 0.0, ground_z));
  for (int i = 0; i < 500; ++i)
    standing.step(0.002, {0, 0, 0, 0}, Eigen::Vector3d::Zero(), ground_z);
  // THEN it stays on the crest, on its legs
  EXPECT_TRUE(standing.state().on_ground);
  EXPECT_NEAR(standing.state().p_ned_m.z(), -2.0 - airframe.contact_height_m, 1e-9);
  // AND dropped from 3 m above the crest, it comes to rest on it, not at z = 0
  Vehicle falling(airframe, hover_state(airframe, Eigen::Vector3d(6.0, 1.0, -5.0)));
  for (int i = 0; i < 1500; ++i)
    falling.step(0.002, {0, 0, 0, 0}, Eigen::Vector3d::Zero(), ground_z);
  EXPECT_TRUE(falling.state().on_ground);
  EXPECT_NEAR(falling.state().p_ned_m.z(), -2.0 - airframe.contact_height_m, 1e-9);
  EXPECT_EQ(falling.touchdowns(), 1);
}

TEST(TerrainWorld, TakeOffStartsStandingOnThePadOnARamp) {
  // GIVEN a take-off from a pad half-way up a 30 % ramp (level around the pad)
  SimConfig config = quiet_config();
  config.sim.mission = "takeoff";
  config.sim.takeoff_offset_m = 0.0;
  config.sim.terrain = kind("slope");
  config.sim.terrain.slope_start_m = -10.0;
  SimWorld world(config, config.sim, 3);
  // THEN the pad's ground is 3 m up and the vehicle stands on it, height above ground its legs
  EXPECT_NEAR(world.terrain().pad_height_m(), 3.0, 1e-9);
  EXPECT_NEAR(world.ground_z_ned_m(world.pad_ne_m()), -3.0, 1e-9);
  world.advance_to(world.now_us() + kUsPerSecond);
  EXPECT_TRUE(world.vehicle().on_ground);
  EXPECT_NEAR(world.height_above_ground_m(world.vehicle().p_ned_m),
              config.sim.airframe.contact_height_m, 1e-9);
  // AND a landing's start height is above the ground under it
  config.sim.mission = "land";
  SimWorld landing(config, config.sim, 3);
  EXPECT_NEAR(landing.height_above_ground_m(landing.vehicle().p_ned_m), config.sim.start_height_m,
              1e-9);
  EXPECT_NEAR(landing.vehicle().p_ned_m.z(), -3.0 - config.sim.start_height_m, 1e-9);
}

TEST(TerrainRangefinder, DistanceSensorOnlyWhenEnabledReadingTheSlantRange) {
  // GIVEN the FC hovering 6 m above flat ground rolled 20°, its rangefinder off, then on
  const AirframeOptions airframe;
  VehicleState truth = hover_state(airframe, Eigen::Vector3d(0, 0, -6));
  truth.q_ned_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  const auto run = [&](const FcSimOptions& options, std::shared_ptr<const Terrain> terrain) {
    FcSim fc(options, airframe, 5, 0);
    fc.set_terrain(std::move(terrain));
    fc.start(mavlink::FlightMode::kHold, true, truth, 0);
    std::vector<std::uint8_t> out;
    for (TimeUs t = 2'000; t <= kUsPerSecond; t += 2'000) fc.step(t, 0.002, truth, out);
    return distance_sensors(out);
  };
  FcSimOptions off;
  EXPECT_TRUE(run(off, nullptr).empty());
  FcSimOptions on;
  on.rangefinder = true;
  on.rangefinder_noise_m = 0.0;
  const std::vector<mavlink::DistanceSensor> flat = run(on, nullptr);
  // THEN 20 a second, a downward laser of 5 cm … 40 m, reading 6 m / cos 20° in cm
  EXPECT_NEAR(static_cast<double>(flat.size()), 20.0, 1.0);
  ASSERT_FALSE(flat.empty());
  EXPECT_EQ(flat.back().orientation, mavlink::kMavSensorRotationPitch270);
  EXPECT_EQ(flat.back().type, mavlink::kMavDistanceSensorLaser);
  EXPECT_EQ(flat.back().min_distance_cm, 5);
  EXPECT_EQ(flat.back().max_distance_cm, 4000);
  EXPECT_NEAR(flat.back().current_distance_cm, 600.0 / std::cos(20.0 * M_PI / 180.0), 0.6);
  // AND over a 1 m step (beam foot on the high side) it reads the slant range to the step's top
  SimTerrainOptions o = kind("step");
  o.direction_rad = -M_PI / 2;  // rises westwards, where a right roll points the beam
  o.step_position_m = 1.5;
  auto step = std::make_shared<const Terrain>(o, Eigen::Vector2d(0, 10), 0.1, 1);
  // pad 10 m east: the step lies at east ≤ 8.5; the beam's foot is at east −6 tan 20° ≈ −2.2
  const std::vector<mavlink::DistanceSensor> stepped = run(on, step);
  ASSERT_FALSE(stepped.empty());
  EXPECT_NEAR(stepped.back().current_distance_cm, 500.0 / std::cos(20.0 * M_PI / 180.0), 0.6);
  // AND with noise 2 cm the readings scatter by about that
  on.rangefinder_noise_m = 0.02;
  const std::vector<mavlink::DistanceSensor> noisy = run(on, nullptr);
  double sum = 0, sum2 = 0;
  for (const auto& d : noisy) {
    sum += d.current_distance_cm;
    sum2 += static_cast<double>(d.current_distance_cm) * d.current_distance_cm;
  }
  const double mean = sum / noisy.size();
  const double sd = std::sqrt(std::max(0.0, sum2 / noisy.size() - mean * mean));
  EXPECT_GT(sd, 0.5);
  EXPECT_LT(sd, 5.0);
}

TEST(TerrainRangefinder, OnTheWorldsLinkOnlyWhenEnabled) {
  SimConfig config = quiet_config();
  const auto readings = [](SimConfig& c) {
    SimWorld world(c, c.sim, 4);
    std::vector<std::uint8_t> bytes;
    world.read_serial(world.now_us() + kUsPerSecond, bytes);
    return std::make_pair(distance_sensors(bytes),
                          world.height_above_ground_m(world.vehicle().p_ned_m));
  };
  EXPECT_TRUE(readings(config).first.empty());
  config.sim.fc.rangefinder = true;
  const auto [on, height_m] = readings(config);
  ASSERT_GE(on.size(), 15u);
  EXPECT_NEAR(on.back().current_distance_cm, height_m * 100.0, 10.0);
}

}  // namespace
}  // namespace vtol
