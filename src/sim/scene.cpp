#include "vtolpilot/sim/scene.hpp"

#include "vtolpilot/sim/terrain.hpp"
#include "vtolpilot/vision/camera_model.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vtol {

namespace {

constexpr double kMaxRayRange_m = 1e4;
// The renderer's march step over uneven ground: coarser than the sonars' (a ridge narrower than
// this can be missed by a grazing ray), for the frame rate.
constexpr double kRenderMarchStep_m = 0.25;
// … growing with the range as a pixel's footprint does (1/200 rad at 203 px/rad): 2 pixels.
constexpr double kRenderMarchStepPerRange = 0.01;
// Over uneven ground, every kSeedStride-th pixel's ray is marched from the camera; the others
// start a little short (kSeedMargin of the range plus kSeedMargin_m) of the range interpolated
// between their cell's four corners, when the ray is still in the air there, and march from
// the camera otherwise. A crossing before the start would be ground poking up between the
// corners' rays by more than the margin within a cell (8 px ≈ 2.3°).
constexpr int kSeedStride = 8;
constexpr double kSeedMargin = 0.02;
constexpr double kSeedMargin_m = 0.02;
// A feature-poor patch: the texture's mean grey-green, uniform (only the sensor noise on it).
constexpr unsigned char kFeaturePoorBgr[3] = {81, 113, 92};

// Texel (row, col) of a square tile `side` texels wide stored as 4×4 blocks, row-major blocks.
std::size_t blocked_index(int row, int col, int side) {
  const auto block = static_cast<std::size_t>(row >> 2) * static_cast<std::size_t>(side >> 2) +
                     static_cast<std::size_t>(col >> 2);
  return block * 16 + static_cast<std::size_t>((row & 3) * 4 + (col & 3));
}

std::vector<std::uint32_t> to_blocks(const cv::Mat& bgr) {
  std::vector<std::uint32_t> blocks(static_cast<std::size_t>(bgr.rows) * bgr.cols);
  for (int r = 0; r < bgr.rows; ++r) {
    const auto* p = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < bgr.cols; ++c)
      blocks[blocked_index(r, c, bgr.cols)] = p[c][0] | (p[c][1] << 8) | (p[c][2] << 16);
  }
  return blocks;
}

cv::Vec3b from_texel(std::uint32_t t) {
  return cv::Vec3b(static_cast<uchar>(t), static_cast<uchar>(t >> 8), static_cast<uchar>(t >> 16));
}

// Integer hash → [0, 1): deterministic value noise without any global generator.
double hash01(std::int64_t x, std::int64_t y, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL ^
                    (static_cast<std::uint64_t>(seed) << 32);
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDULL;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ULL;
  h ^= h >> 33;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double value_noise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  const double a = hash01(ix, iy, seed), b = hash01(ix + 1, iy, seed);
  const double c = hash01(ix, iy + 1, seed), d = hash01(ix + 1, iy + 1, seed);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

// Grass-and-soil ground: three octaves of value noise, greenish grey.
cv::Vec3b ground_colour(double north_m, double east_m, const SceneOptions& scene) {
  double n = 0, amplitude = 0.5, scale = 1.0 / scene.texture_scale_m;
  for (int octave = 0; octave < 3; ++octave) {
    n += amplitude * value_noise(north_m * scale, east_m * scale,
                                 scene.texture_seed + static_cast<std::uint32_t>(octave));
    amplitude *= 0.5;
    scale *= 2.3;
  }
  const double level = 60 + 110 * n;  // 60..~156
  return cv::Vec3b(cv::saturate_cast<uchar>(level * 0.75), cv::saturate_cast<uchar>(level * 1.05),
                   cv::saturate_cast<uchar>(level * 0.85));
}

// Photo texture, tiled, nearest pixel (the photo is the ground, not a picture of it).
cv::Vec3b photo_colour(double north_m, double east_m, const cv::Mat& photo, double m_per_px) {
  auto wrap = [](double x, int n) {
    const auto i = static_cast<long long>(std::floor(x));
    const long long m = i % n;
    return static_cast<int>(m < 0 ? m + n : m);
  };
  // North is image up on the photo: row decreases with north.
  const int col = wrap(east_m / m_per_px, photo.cols);
  const int row = wrap(-north_m / m_per_px, photo.rows);
  return photo.at<cv::Vec3b>(row, col);
}

// A distractor with its trigonometry and bounding radius worked out once per frame.
struct PreparedDistractor {
  const RedDistractor* d;
  double c, s, reach2_m2;
};

bool on_distractor(const PreparedDistractor& p, double north_m, double east_m) {
  const RedDistractor& d = *p.d;
  const double dn = north_m - d.ne_m.x(), de = east_m - d.ne_m.y();
  const double r2 = dn * dn + de * de;
  if (r2 > p.reach2_m2) return false;
  if (d.shape == RedDistractor::Shape::kDisc) return true;
  const double along = p.c * dn + p.s * de, across = -p.s * dn + p.c * de;
  return std::abs(along) <= d.size_m && std::abs(across) <= d.half_width_m;
}

cv::Vec3b to_vec3b(const cv::Scalar& c) {
  return cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                   cv::saturate_cast<uchar>(c[2]));
}

struct CameraPose {
  Eigen::Matrix3d R_ned_camera;
  Eigen::Vector3d p_ned_m;
};

CameraPose camera_pose(const CameraMountOptions& mount, const VehiclePose& pose) {
  const Eigen::Matrix3d R_ned_body =
      CameraModel::rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad);
  return CameraPose{R_ned_body * CameraModel::rotation_body_camera(mount),
                    pose.p_ned_m + R_ned_body * Eigen::Vector3d(mount.x_m, mount.y_m, mount.z_m)};
}

// Gain, offset or vignetting to apply.
bool linear_photometry(const SceneOptions& scene) {
  return scene.illumination_gain != 1.0 || scene.illumination_offset != 0.0 ||
         scene.vignetting != 0.0;
}

void apply_photometry(const SceneOptions& scene, const LensOptions& lens, cv::Mat& image) {
  if (linear_photometry(scene)) {
    // Gain, offset and vignetting in one pass; 8 bits out (saturated), as a sensor would.
    const double r_edge2 = 0.25 * (static_cast<double>(image.cols) * image.cols +
                                   static_cast<double>(image.rows) * image.rows);
    const auto gain = static_cast<float>(scene.illumination_gain);
    const auto offset = static_cast<float>(scene.illumination_offset);
    for (int v = 0; v < image.rows; ++v) {
      auto* row = image.ptr<cv::Vec3b>(v);
      const double dv = v - lens.cy_px;
      for (int u = 0; u < image.cols; ++u) {
        const double du = u - lens.cx_px;
        const auto vig = static_cast<float>(1.0 - scene.vignetting * (du * du + dv * dv) / r_edge2);
        for (int c = 0; c < 3; ++c)
          row[u][c] = cv::saturate_cast<uchar>((gain * row[u][c] + offset) * vig);
      }
    }
  }
  if (scene.blur_sigma_px > 0.0)
    cv::GaussianBlur(image, image, cv::Size(0, 0), scene.blur_sigma_px);
  if (scene.noise_sigma > 0.0) {
    cv::Mat noise(image.size(), CV_16SC3), wide;
    cv::RNG rng(scene.seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, scene.noise_sigma);
    image.convertTo(wide, CV_16SC3);
    wide += noise;
    wide.convertTo(image, CV_8UC3);  // saturates to 0..255
  }
}

}  // namespace

Status load_texture(SceneOptions& scene) {
  if (scene.texture_path.empty()) return {};
  cv::Mat photo = cv::imread(scene.texture_path, cv::IMREAD_COLOR);
  if (photo.empty()) {
    return make_error(ErrorCode::kNotFound, "cannot read texture image " + scene.texture_path);
  }
  scene.texture_image = photo;
  return {};
}

void add_random_distractors(SceneOptions& scene, int count, const Eigen::Vector2d& centre_ne_m,
                            double spread_m, std::uint64_t seed) {
  cv::RNG rng(seed);
  for (int i = 0; i < count; ++i) {
    RedDistractor d;
    const bool disc = i % 2 == 1;
    d.shape = disc ? RedDistractor::Shape::kDisc : RedDistractor::Shape::kRectangle;
    if (disc) {
      d.size_m = scene.pad_radius_m * rng.uniform(0.05, 1.0 / 6.0);
    } else {
      d.half_width_m = scene.pad_radius_m * rng.uniform(0.08, 0.3);
      d.size_m = d.half_width_m * rng.uniform(2.5, 5.0);
      d.angle_rad = rng.uniform(0.0, CV_PI);
    }
    // Slightly different reds, as real tape, bags and roofs are.
    d.bgr = cv::Scalar(rng.uniform(20, 70), rng.uniform(20, 70), rng.uniform(170, 230));
    for (int attempt = 0; attempt < 20; ++attempt) {
      d.ne_m = centre_ne_m +
               Eigen::Vector2d(rng.uniform(-spread_m, spread_m), rng.uniform(-spread_m, spread_m));
      const double clearance = scene.pad_radius_m + d.size_m + 0.1;
      if (!scene.draw_pad || (d.ne_m - scene.pad_ne_m).norm() > clearance) break;
    }
    scene.distractors.push_back(d);
  }
}

SceneRenderer::SceneRenderer(const SceneOptions& scene, const LensOptions& lens,
                             const CameraMountOptions& mount, double bake_m_per_px)
    : scene_(scene), lens_(lens), mount_(mount) {
  const CameraModel camera(lens, mount, scene.width_px, scene.height_px);
  scale_px_ = camera.scale_px();
  rays_.resize(static_cast<std::size_t>(scene.width_px) * scene.height_px);
  for (int v = 0; v < scene.height_px; ++v) {
    for (int u = 0; u < scene.width_px; ++u) {
      const std::optional<Eigen::Vector3d> ray = camera.pixel_to_ray(u, v);
      // A zero ray: beyond the field of view, left black.
      rays_[static_cast<std::size_t>(v) * scene.width_px + u] =
          ray ? Eigen::Vector3f(ray->cast<float>()) : Eigen::Vector3f::Zero();
    }
  }
  photo_ = scene.texture_image;
  if (photo_.empty() && !scene.texture_path.empty()) {
    photo_ = cv::imread(scene.texture_path, cv::IMREAD_COLOR);  // unreadable: procedural
  }
  if (photo_.empty() && bake_m_per_px > 0.0) {
    // The procedural ground, once, as a photo that repeats every kBakedTilePx pixels.
    photo_.create(kBakedTilePx, kBakedTilePx, CV_8UC3);
    cv::parallel_for_(cv::Range(0, kBakedTilePx), [&](const cv::Range& rows) {
      for (int row = rows.start; row < rows.end; ++row) {
        auto* p = photo_.ptr<cv::Vec3b>(row);
        for (int col = 0; col < kBakedTilePx; ++col)
          p[col] = ground_colour(-row * bake_m_per_px, col * bake_m_per_px, scene);
      }
    });
    photo_m_per_px_ = bake_m_per_px;
    baked_ = true;
    cv::Mat coarse;  // the baked tile, kCoarseFactor times coarser: the far field's level
    cv::resize(photo_, coarse, cv::Size(kBakedTilePx / kCoarseFactor, kBakedTilePx / kCoarseFactor),
               0, 0, cv::INTER_AREA);
    fine_blocks_ = to_blocks(photo_);
    coarse_blocks_ = to_blocks(coarse);
    // A bank of sensor-noise images, reused in turn: generating a fresh one costs more than
    // the rest of the frame.
    if (scene.noise_sigma > 0.0) {
      // Each image from its own generator: filled in parallel, the same whatever the threads.
      noise_bank_.resize(kNoiseBank);
      cv::parallel_for_(cv::Range(0, static_cast<int>(kNoiseBank)), [&](const cv::Range& r) {
        for (int i = r.start; i < r.end; ++i) {
          cv::Mat noise(scene.height_px, scene.width_px, CV_16SC3);
          cv::RNG rng(scene.seed + static_cast<std::uint64_t>(i));
          rng.fill(noise, cv::RNG::NORMAL, 0.0, scene.noise_sigma);
          noise_bank_[static_cast<std::size_t>(i)] = noise;
        }
      });
    }
  } else {
    photo_m_per_px_ = scene.texture_m_per_px;
  }
}

cv::Mat SceneRenderer::render(const VehiclePose& pose, bool draw_pad, std::uint64_t seed) const {
  cv::Mat image;
  render_into(pose, draw_pad, seed, image);
  return image;
}

void SceneRenderer::render_into(const VehiclePose& pose, bool draw_pad, std::uint64_t seed,
                                cv::Mat& image) const {
  const SceneOptions& scene = scene_;
  image.create(scene.height_px, scene.width_px, CV_8UC3);  // every pixel is written below
  const CameraPose cam = camera_pose(mount_, pose);
  const Eigen::Matrix3f R = cam.R_ned_camera.cast<float>();
  const auto pz = static_cast<float>(-cam.p_ned_m.z());
  const double px = cam.p_ned_m.x(), py = cam.p_ned_m.y();
  const double r2_pad = scene.pad_radius_m * scene.pad_radius_m;
  const cv::Vec3b pad = to_vec3b(scene.pad_bgr);
  std::vector<PreparedDistractor> distractors;
  for (const RedDistractor& d : scene.distractors) {
    const double reach =
        d.shape == RedDistractor::Shape::kDisc ? d.size_m : std::hypot(d.size_m, d.half_width_m);
    distractors.push_back({&d, std::cos(d.angle_rad), std::sin(d.angle_rad), reach * reach});
  }
  const double inv_m_per_px = 1.0 / photo_m_per_px_;
  constexpr double kTileOffset = double{kBakedTilePx} * 65536.0;
  // The ray length past which one pixel (1/scale_px rad) spans two fine texels.
  const float far_t = static_cast<float>(2.0 * photo_m_per_px_ * scale_px_);
  // The colour of the ground at (north, east), reached at ray length t: the pad, a distractor,
  // a feature-poor patch (uniform) or the texture.
  const Terrain* terrain = scene.terrain.get();
  const bool uneven = terrain != nullptr && !terrain->flat();
  const bool poor_patches = terrain != nullptr && terrain->has_feature_poor();
  const cv::Vec3b poor(kFeaturePoorBgr[0], kFeaturePoorBgr[1], kFeaturePoorBgr[2]);
  const auto shade = [&](double north, double east, float t) -> cv::Vec3b {
    const double dn = north - scene.pad_ne_m.x(), de = east - scene.pad_ne_m.y();
    if (draw_pad && dn * dn + de * de <= r2_pad) return pad;
    for (const PreparedDistractor& d : distractors) {
      if (on_distractor(d, north, east)) return to_vec3b(d.d->bgr);
    }
    if (poor_patches && terrain->feature_poor(north, east)) return poor;
    if (baked_) {
      // The tile repeats: a mask instead of floor and modulo (the offset keeps it positive).
      // Far ground, where a pixel covers several texels, reads the coarse level: as a lens
      // averages it, and the reads stay in the cache.
      const bool far = t > far_t;
      const std::vector<std::uint32_t>& tile = far ? coarse_blocks_ : fine_blocks_;
      const double inv = far ? inv_m_per_px / kCoarseFactor : inv_m_per_px;
      const int side = far ? kBakedTilePx / kCoarseFactor : kBakedTilePx;
      const int col = static_cast<int>(east * inv + kTileOffset) & (side - 1);
      const int r = static_cast<int>(-north * inv + kTileOffset) & (side - 1);
      return from_texel(tile[blocked_index(r, col, side)]);
    }
    return photo_.empty() ? ground_colour(north, east, scene)
                          : photo_colour(north, east, photo_, photo_m_per_px_);
  };
  // The unit ray of camera-frame ray c against the height field, from hint_m on.
  const auto march = [&](const Eigen::Vector3f& c, double hint_m, Eigen::Vector3d* unit_ned) {
    *unit_ned = (cam.R_ned_camera * c.cast<double>()).normalized();
    return terrain->ray_range_m(cam.p_ned_m, *unit_ned, kMaxRayRange_m, kRenderMarchStep_m,
                                kRenderMarchStepPerRange, hint_m);
  };
  const int seed_cols = (image.cols - 1) / kSeedStride + 2;
  const int seed_rows = (image.rows - 1) / kSeedStride + 2;
  std::vector<double> seed_range_m;  // NaN: no ground (or beyond the field of view)
  if (uneven) {
    seed_range_m.assign(static_cast<std::size_t>(seed_cols) * seed_rows,
                        std::numeric_limits<double>::quiet_NaN());
    cv::parallel_for_(cv::Range(0, seed_rows), [&](const cv::Range& rows) {
      for (int j = rows.start; j < rows.end; ++j) {
        const int v = std::min(j * kSeedStride, image.rows - 1);
        for (int i = 0; i < seed_cols; ++i) {
          const int u = std::min(i * kSeedStride, image.cols - 1);
          const Eigen::Vector3f& c = rays_[static_cast<std::size_t>(v) * scene.width_px + u];
          if (R(2, 0) * c.x() + R(2, 1) * c.y() + R(2, 2) * c.z() <= 1e-6f) continue;
          Eigen::Vector3d unit_ned;
          const std::optional<double> range = march(c, 0.0, &unit_ned);
          if (range) seed_range_m[static_cast<std::size_t>(j) * seed_cols + i] = *range;
        }
      }
    });
  }
  const auto start_hint_m = [&](int u, int v) {
    const int i = u / kSeedStride, j = v / kSeedStride;
    const std::size_t cols = static_cast<std::size_t>(seed_cols);
    const std::size_t k = static_cast<std::size_t>(j) * cols + static_cast<std::size_t>(i);
    const double r00 = seed_range_m[k], r01 = seed_range_m[k + 1];
    const double r10 = seed_range_m[k + cols], r11 = seed_range_m[k + cols + 1];
    // Any corner without ground (the horizon, the edge of the field of view): no hint.
    if (!std::isfinite(r00 + r01 + r10 + r11)) return 0.0;
    // Bilinear between the corners (the last ones clamped to the image's edge), a little short.
    const int u0 = i * kSeedStride, v0 = j * kSeedStride;
    const int u1 = std::min(u0 + kSeedStride, image.cols - 1);
    const int v1 = std::min(v0 + kSeedStride, image.rows - 1);
    const double a = u1 > u0 ? double(u - u0) / (u1 - u0) : 0.0;
    const double b = v1 > v0 ? double(v - v0) / (v1 - v0) : 0.0;
    const double interpolated = (1 - b) * ((1 - a) * r00 + a * r01) + b * ((1 - a) * r10 + a * r11);
    return interpolated * (1.0 - kSeedMargin) - kSeedMargin_m;
  };
  // Bands of kBandRows rows in parallel (OpenCV's pool: one thread when the caller runs
  // simulations in parallel), each band in kBandCols-wide columns: neighbouring rows read the
  // same texels, which then stay in the cache (row by row, each row evicted the last's).
  constexpr int kBandRows = 8, kBandCols = 32;
  const int bands = (image.rows + kBandRows - 1) / kBandRows;
  // Without photometry before it, the bank's noise is added to each band as it is finished,
  // while its pixels are in the cache (the same saturated sum as one cv::add over the frame).
  const cv::Mat* band_noise =
      !noise_bank_.empty() && !linear_photometry(scene) && scene.blur_sigma_px <= 0.0
          ? &noise_bank_[seed % noise_bank_.size()]
          : nullptr;
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& band_range) {
    for (int band = band_range.start; band < band_range.end; ++band) {
      const int v_end = std::min(image.rows, (band + 1) * kBandRows);
      for (int u0 = 0; u0 < image.cols; u0 += kBandCols) {
        const int u_end = std::min(image.cols, u0 + kBandCols);
        for (int v = band * kBandRows; v < v_end; ++v) {
          auto* row = image.ptr<cv::Vec3b>(v);
          const Eigen::Vector3f* rays = &rays_[static_cast<std::size_t>(v) * scene.width_px];
          for (int u = u0; u < u_end; ++u) {
            const Eigen::Vector3f& c = rays[u];
            // Float arithmetic: at 640×480 and 30 frames a second the sums here are the cost.
            const float rz = R(2, 0) * c.x() + R(2, 1) * c.y() + R(2, 2) * c.z();
            if (rz <= 1e-6f) {  // beyond the field of view (zero ray), or sky: black
              row[u] = cv::Vec3b(0, 0, 0);
              continue;
            }
            if (uneven) {
              // The ray against the height field (unit direction for the march, then back to this
              // ray's length units for the texture level).
              Eigen::Vector3d unit_ned;
              const std::optional<double> range = march(c, start_hint_m(u, v), &unit_ned);
              if (!range) {
                row[u] = cv::Vec3b(0, 0, 0);
                continue;
              }
              const Eigen::Vector3d hit = cam.p_ned_m + *range * unit_ned;
              row[u] = shade(hit.x(), hit.y(), static_cast<float>(*range / c.norm()));
              continue;
            }
            const float t = pz / rz;
            const double north = px + t * (R(0, 0) * c.x() + R(0, 1) * c.y() + R(0, 2) * c.z());
            const double east = py + t * (R(1, 0) * c.x() + R(1, 1) * c.y() + R(1, 2) * c.z());
            row[u] = shade(north, east, t);
          }
        }
      }
      if (band_noise != nullptr) {
        const cv::Range band_rows(band * kBandRows, v_end);
        cv::Mat pixels = image.rowRange(band_rows);
        cv::add(pixels, band_noise->rowRange(band_rows), pixels, cv::noArray(), CV_8U);
      }
    }
  });
  if (band_noise != nullptr) return;
  if (noise_bank_.empty()) {
    SceneOptions photometry = scene;
    photometry.seed = seed;
    apply_photometry(photometry, lens_, image);
  } else {
    SceneOptions photometry = scene;
    photometry.noise_sigma = 0.0;  // from the bank below
    apply_photometry(photometry, lens_, image);
    // 8 bits + signed noise, saturated back to 8 bits, in one pass.
    cv::add(image, noise_bank_[seed % noise_bank_.size()], image, cv::noArray(), CV_8U);
  }
}

cv::Mat render_view(const SceneOptions& scene, const LensOptions& lens,
                    const CameraMountOptions& mount, const VehiclePose& pose) {
  return SceneRenderer(scene, lens, mount).render(pose, scene.draw_pad, scene.seed);
}

GroundTruth scene_truth(const SceneOptions& scene, const LensOptions& lens,
                        const CameraMountOptions& mount, const VehiclePose& pose) {
  GroundTruth truth;
  const CameraModel camera(lens, mount, scene.width_px, scene.height_px);
  const CameraPose cam = camera_pose(mount, pose);
  const Terrain* terrain = scene.terrain.get();
  // Above the ground under the camera; the pad lies level at the terrain's height there.
  truth.height_m = -cam.p_ned_m.z();
  if (terrain) truth.height_m -= terrain->height_m(cam.p_ned_m.head<2>());
  const double pad_z_ned_m = terrain ? terrain->ground_z_ned_m(scene.pad_ne_m) : 0.0;
  truth.pad_drawn = scene.draw_pad;
  if (!scene.draw_pad) return truth;
  const Eigen::Matrix3d R_camera_ned = cam.R_ned_camera.transpose();
  auto project = [&](double north, double east) -> std::optional<Eigen::Vector2d> {
    const Eigen::Vector3d ray =
        R_camera_ned * (Eigen::Vector3d(north, east, pad_z_ned_m) - cam.p_ned_m);
    return camera.ray_to_pixel(ray);
  };
  auto on_sensor = [&camera](const Eigen::Vector2d& p) { return camera.in_image(p); };
  const std::optional<Eigen::Vector2d> centre = project(scene.pad_ne_m.x(), scene.pad_ne_m.y());
  if (!centre) return truth;
  truth.u_px = centre->x();
  truth.v_px = centre->y();
  truth.centre_in_view = on_sensor(*centre);
  constexpr int kRimSamples = 360;
  bool whole = truth.centre_in_view;
  double sum_r = 0.0;
  int n = 0;
  for (int i = 0; i < kRimSamples; ++i) {
    const double a = 2.0 * CV_PI * i / kRimSamples;
    const std::optional<Eigen::Vector2d> rim =
        project(scene.pad_ne_m.x() + scene.pad_radius_m * std::cos(a),
                scene.pad_ne_m.y() + scene.pad_radius_m * std::sin(a));
    if (!rim) {
      whole = false;
      continue;
    }
    whole = whole && on_sensor(*rim);
    sum_r += (*rim - *centre).norm();
    truth.max_rim_offset_px =
        std::max(truth.max_rim_offset_px, (*rim - Eigen::Vector2d(lens.cx_px, lens.cy_px)).norm());
    ++n;
  }
  truth.radius_px = n > 0 ? sum_r / n : 0.0;
  truth.whole_pad_in_view = whole && n == kRimSamples;
  return truth;
}

RenderedFrame render_with_truth(const SceneOptions& scene, const LensOptions& lens,
                                const CameraMountOptions& mount, const VehiclePose& pose) {
  return RenderedFrame{render_view(scene, lens, mount, pose),
                       scene_truth(scene, lens, mount, pose)};
}

Status write_frame_set(const std::string& dir, const std::vector<RenderedFrame>& frames) {
  std::ofstream csv(dir + "/truth.csv");
  if (!csv) return make_error(ErrorCode::kIo, "cannot write " + dir + "/truth.csv");
  csv << "frame,file,pad,whole_pad_in_view,u_px,v_px,radius_px,height_m\n";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06zu.png", i);
    if (!cv::imwrite(dir + "/" + name, frames[i].bgr)) {
      return make_error(ErrorCode::kIo, "cannot write " + dir + "/" + name);
    }
    const GroundTruth& t = frames[i].truth;
    char line[256];
    std::snprintf(line, sizeof line, "%zu,%s,%d,%d,%.4f,%.4f,%.4f,%.4f\n", i, name,
                  t.pad_drawn ? 1 : 0, t.whole_pad_in_view ? 1 : 0, t.u_px, t.v_px, t.radius_px,
                  t.height_m);
    csv << line;
  }
  csv.close();
  if (!csv) return make_error(ErrorCode::kIo, "cannot write " + dir + "/truth.csv");
  return {};
}

}  // namespace vtol
