// Sparse optical flow for the landing camera: pyramidal Lucas–Kanade on a mesh grid topped up
// with Shi–Tomasi corners, a forward–backward check, re-seeding as points are lost, derotation
// with the body rates, and per frame the focus of expansion (both methods), divergence and
// time-to-contact (foe.hpp). Each point carries a track id from its seeding until it is lost, so
// that a consumer (vision/track_triangulation.hpp) can follow one ground feature. Pure: frames and
// timestamps in, results out; no clock, no I/O.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/vision/camera_options.hpp"
#include "vtolpilot/vision/foe.hpp"

namespace vtol {

// Angular velocity of the body, FRD, rad/s (MAVLink ATTITUDE rollspeed, pitchspeed, yawspeed).
struct BodyRates {
  double roll_rad_s = 0;
  double pitch_rad_s = 0;
  double yaw_rad_s = 0;
};

struct FlowOptions {
  int grid_step_px = 24;     // mesh spacing of the seed grid
  int max_points = 300;      // Shi–Tomasi corners top the grid up to this many
  int min_distance_px = 10;  // between seeds (grid and corners); minDistance of Shi–Tomasi
  double corner_quality = 0.01;
  double reseed_fraction = 0.7;  // look for corners only when fewer points than this × max
  int window_px = 11;            // LK window (odd)
  int pyramid_levels = 3;
  double fb_max_px = 0.5;  // forward–backward disagreement that drops a point
  double max_ray_angle_rad = 60.0 * 3.14159265358979323846 / 180.0;  // usable cone
  TimeUs max_interval_us = 500'000;  // a longer gap restarts the tracks
  FoeOptions foe;
};
void describe(config::Schema& s, FlowOptions& o);

struct FlowResult {
  TimeUs t_us = 0;
  double dt_s = 0;        // since the previous frame (0 on the first frame)
  bool has_flow = false;  // false on the first frame and after a restart
  bool derotated = false;
  std::vector<FlowVector> vectors;  // points that passed the forward–backward check
  int tracked = 0;                  // = vectors.size()
  int lost = 0;                     // failed tracking or the check, or left the usable cone
  int seeded = 0;                   // new points added on this frame for the next one
  FoeEstimate foe_design;
  FoeEstimate foe_lsq;
  DivergenceEstimate divergence;  // about the LSQ FOE, else the design FOE
};

class FlowTracker {
 public:
  FlowTracker(const FlowOptions& options, const LensOptions& lens, const CameraMountOptions& mount);

  // One frame (8-bit grey or BGR). `rates`, when given, are the body rates over the interval
  // since the previous frame (assumed constant across it).
  FlowResult track(const cv::Mat& grey_or_bgr, TimeUs t_us, const std::optional<BodyRates>& rates);
  void reset();

  // The points to track into the next frame, and parallel to them their track ids, the time of
  // the frame each was seeded on and the frames each has been tracked over (0 for a point seeded
  // on the last frame). Ids start at 1 and only grow, across reset() too.
  const std::vector<cv::Point2f>& points() const { return points_; }
  const std::vector<std::uint64_t>& ids() const { return ids_; }
  const std::vector<TimeUs>& first_seen_us() const { return first_seen_us_; }
  const std::vector<int>& ages_frames() const { return ages_frames_; }
  const FlowOptions& options() const { return options_; }
  const CameraModel& camera() const { return camera_; }

 private:
  void seed(const cv::Mat& grey, TimeUs t_us, FlowResult& result);
  void build_usable_mask(cv::Size size);

  FlowOptions options_;
  CameraModel camera_;  // sized to the frames on the first one
  Eigen::Matrix3d r_camera_body_;
  cv::Mat usable_mask_;   // 255 where a point may live: inside the cone and away from the border
  cv::Rect usable_rect_;  // its bounding box
  std::vector<cv::Mat> prev_pyramid_;
  std::vector<cv::Mat> pyramid_;  // buffers reused from frame to frame
  cv::Mat grey_;
  cv::Mat free_;
  std::vector<cv::Point2f> points_;  // in the previous frame
  // Parallel to points_: the track's identity, seeding time and age (identity only: nothing of
  // the tracking itself reads them).
  std::vector<std::uint64_t> ids_;
  std::vector<TimeUs> first_seen_us_;
  std::vector<int> ages_frames_;
  std::uint64_t next_id_ = 1;
  TimeUs prev_t_us_ = 0;
  bool has_prev_ = false;
};

}  // namespace vtol
