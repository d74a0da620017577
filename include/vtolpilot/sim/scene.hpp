// Renders what the downward camera sees: a textured ground plane with the landing pad, from a
// given vehicle pose, through the configured lens. Pure (pose and options in, image out); the
// test sets, benchmarks and synthetic flights all come from here.
//
// World frame NED with the ground at z = 0 (the vehicle flies at negative z), or the height field
// of SceneOptions::terrain. Body frame FRD.
// Camera frame: x = image right, y = image down, z = optical axis; the default mount looks
// straight down with image up towards the nose (camera x = body y, camera y = -body x).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/vision/camera_options.hpp"

namespace vtol {

class Terrain;

struct VehiclePose {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();  // body origin in NED
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

// A red patch on the ground that is not the pad: a disc (size = radius) or a rectangle
// (size = half length, half_width_m its half width) rotated by angle_rad about down.
struct RedDistractor {
  enum class Shape { kDisc, kRectangle };
  Shape shape = Shape::kRectangle;
  Eigen::Vector2d ne_m = Eigen::Vector2d::Zero();
  double size_m = 0.3;
  double half_width_m = 0.1;
  double angle_rad = 0.0;
  cv::Scalar bgr{40, 40, 200};
};

struct SceneOptions {
  int width_px = 640;
  int height_px = 480;
  bool draw_pad = true;
  Eigen::Vector2d pad_ne_m = Eigen::Vector2d::Zero();  // pad centre on the ground (north, east)
  double pad_radius_m = 0.75;
  cv::Scalar pad_bgr{40, 40, 200};  // the source design's red disc
  double texture_scale_m = 0.15;    // size of the ground texture's finest blobs
  std::uint32_t texture_seed = 1;
  // Ground photograph instead of the procedural texture: texture_image when set, else the file
  // at texture_path (read on each render_view call; load_texture() reads it once), tiled.
  std::string texture_path;
  cv::Mat texture_image;
  double texture_m_per_px = 0.01;  // ground size of one photo pixel
  std::vector<RedDistractor> distractors;
  // The ground's shape and its feature-poor patches (sim/terrain.hpp); null: the plane z = 0.
  // Over uneven ground each pixel's ray is marched against the height field and the texture,
  // pad and distractors are read at the crossing's (north, east); feature-poor patches are a
  // uniform grey-green. Flat ground keeps the plane's exact one-division path.
  std::shared_ptr<const Terrain> terrain;
  // Photometry, applied in this order: out = gain·in + offset, times the vignetting factor
  // 1 − vignetting·(r/r_edge)² (r from the principal point, r_edge = half the image diagonal),
  // Gaussian blur (sigma in px, 0 = none), additive Gaussian noise (sigma in grey levels).
  double illumination_gain = 1.0;
  double illumination_offset = 0.0;
  double vignetting = 0.0;
  double blur_sigma_px = 0.0;
  double noise_sigma = 0.0;
  std::uint64_t seed = 1;  // noise generator seed: the same options give the same image
};

// Reads scene.texture_path into scene.texture_image (nothing to do when the path is empty).
Status load_texture(SceneOptions& scene);

// Adds `count` red distractors that are not the pad, placed uniformly in a square of
// half-side spread_m around (north, east) centre_ne_m, avoiding the pad (when drawn): half
// non-circular patches (rectangles of aspect ≥ 2.5), half small discs (radius ≤ pad/6).
void add_random_distractors(SceneOptions& scene, int count, const Eigen::Vector2d& centre_ne_m,
                            double spread_m, std::uint64_t seed);

// What a rendered frame shows, from the same geometry as the renderer.
struct GroundTruth {
  bool pad_drawn = false;
  bool centre_in_view = false;     // the pad centre projects onto the sensor
  bool whole_pad_in_view = false;  // every rim point projects onto the sensor
  double u_px = 0.0, v_px = 0.0;   // projection of the pad centre
  double radius_px = 0.0;          // mean distance of the projected rim from (u, v)
  double height_m = 0.0;           // camera height above the terrain under it
  double max_rim_offset_px = 0.0;  // largest distance of a rim point from the principal point
};

struct RenderedFrame {
  cv::Mat bgr;
  GroundTruth truth;
};

// Renders many frames of one scene: the lens's per-pixel rays are worked out once. With
// bake_m_per_px > 0 the procedural ground is also baked once into a tile (kBakedTilePx square,
// repeated) sampled by nearest pixel, and the sensor noise comes from a bank of kNoiseBank
// images: what the simulator needs at 30 frames a second. Without, every frame is exact
// (render_view).
class SceneRenderer {
 public:
  static constexpr int kBakedTilePx = 1024;
  static constexpr int kCoarseFactor = 4;  // texel size of the far-field level
  static constexpr std::uint64_t kNoiseBank = 16;
  SceneRenderer(const SceneOptions& scene, const LensOptions& lens, const CameraMountOptions& mount,
                double bake_m_per_px = 0.0);
  // The image seen from pose; seed picks the noise (the same seed, the same image).
  cv::Mat render(const VehiclePose& pose, bool draw_pad, std::uint64_t seed) const;
  // The same into `image`, reusing its buffer when it has the size (the caller makes sure that
  // nobody else still holds it).
  void render_into(const VehiclePose& pose, bool draw_pad, std::uint64_t seed,
                   cv::Mat& image) const;
  const SceneOptions& scene() const { return scene_; }

 private:
  SceneOptions scene_;
  LensOptions lens_;
  CameraMountOptions mount_;
  std::vector<Eigen::Vector3f> rays_;  // per pixel, camera frame; zero beyond the field of view
  cv::Mat photo_;                      // the photo texture, or the baked procedural ground
  double photo_m_per_px_ = 0.01;
  bool baked_ = false;
  // The baked tile and its kCoarseFactor-times coarser level, as 4×4 blocks of 32-bit texels, one
  // block per 64-byte cache line: an image row crosses the tile in any direction, and row-major
  // texels cost a cache miss per pixel there (half the frame's time before).
  std::vector<std::uint32_t> fine_blocks_, coarse_blocks_;
  double scale_px_ = 200.0;
  std::vector<cv::Mat> noise_bank_;
};

// The BGR image the camera sees. Pixels outside the field of view are black.
cv::Mat render_view(const SceneOptions& scene, const LensOptions& lens,
                    const CameraMountOptions& mount, const VehiclePose& pose);

// The image and its ground truth; deterministic given the options (seed included).
RenderedFrame render_with_truth(const SceneOptions& scene, const LensOptions& lens,
                                const CameraMountOptions& mount, const VehiclePose& pose);
GroundTruth scene_truth(const SceneOptions& scene, const LensOptions& lens,
                        const CameraMountOptions& mount, const VehiclePose& pose);

// Writes frames as DIR/frame_NNNNNN.png and DIR/truth.csv with the header
// frame,file,pad,whole_pad_in_view,u_px,v_px,radius_px,height_m (DIR must exist).
Status write_frame_set(const std::string& dir, const std::vector<RenderedFrame>& frames);

}  // namespace vtol
