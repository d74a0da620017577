// Ground points from the flow tracker's tracks, for the terrain map: each track (one ground
// feature followed by FlowTracker under one id) is turned into rays in NED with the vehicle's
// pose at each frame's exposure, and once the rays open up enough it is triangulated.
//
// Per frame and per tracked vector:
//   observation   the unit ray of p1_px through the lens (CameraModel::pixel_to_ray: no pinhole
//                 anywhere, so the whole fisheye up to max_ray_angle counts), turned into NED by
//                 R_ned_camera = R_ned_body·R_body_camera, from the camera centre
//                 c = p_ned_body + R_ned_body·p_body_camera. On a track's first vector its p0_px
//                 is also kept, with the pose of the previous add_frame call (the frame it was
//                 seen on, when every tracker frame is given to add_frame in order). Rays more
//                 than max_ray_angle off the optical axis are not kept (the fisheye's edge is
//                 coarse: a pixel there spans more angle and the calibration is weakest).
//   window        the last max_track_frames observations of each track; a track absent from a
//                 frame's vectors is lost and forgotten, and a frame without flow (the tracker's
//                 first frame or a restart) forgets all.
//   parallax      the angle between the oldest kept ray and the newest one. Nothing is computed
//                 for a track before it reaches min_parallax with min_views views and a baseline
//                 (distance between those two camera centres) of min_baseline.
//   triangulate   linear least squares over all the views: the point p minimising
//                 Σ wᵢ·|(I − dᵢdᵢᵀ)(p − cᵢ)|² (squared distance to each ray), solved as
//                 [Σ wᵢ(I − dᵢdᵢᵀ)] p = Σ wᵢ(I − dᵢdᵢᵀ) cᵢ; first with wᵢ = 1, then twice with
//                 wᵢ = 1/(rᵢ·sᵢ)² (rᵢ the range from view i, sᵢ its angle per pixel), which makes
//                 each term a squared reprojection error in pixels to first order.
//   checks        the point is in front of every view (along its ray) and below every camera
//                 centre, within max_range of the newest, and reprojects (CameraModel::
//                 ray_to_pixel) within max_reprojection_px of the observed pixel in every view.
//                 A track that fails the reprojection check is dropped for good (until lost):
//                 LK that jumped to another feature makes its later pixels another point.
//   uncertainty   from the two views that give the parallax α (oldest o, newest n):
//                 σ_depth = σ_px·√((r_o·s_o)² + (r_n·s_n)²) / sin α  (≈ range²·σ_angle/baseline),
//                 σ_lateral = σ_px·r_n·s_n, sigma_m = √(σ_depth² + σ_lateral²): the standard
//                 deviation along the worst direction, with the across-ray error added. The views
//                 between are not credited (LK errors along a track are correlated: drift).
//                 Points above max_sigma are not given out.
//   emission      a track's point is returned on the first frame it passes, then again (refined,
//                 same track_id: the newer replaces the older) at most every refine_every_frames
//                 frames while it keeps passing. Tracks not due are not triangulated, so the cost
//                 per frame is O(tracks) plus O(window) per due track.
// Pure: flow and poses in, points out; no clock, no I/O.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/vision/camera_model.hpp"
#include "vtolpilot/vision/optical_flow.hpp"

namespace vtol {

struct TriangulationOptions {
  double min_parallax_rad = 2.0 * 3.14159265358979323846 / 180.0;
  double max_reprojection_px = 1.5;  // in every view
  int max_track_frames = 60;         // observations kept per track (the window)
  int min_views = 4;                 // observations needed before a track is triangulated
  double min_baseline_m = 0.05;      // between the oldest and newest camera centres
  double max_range_m = 30.0;         // from the newest camera centre
  double max_ray_angle_rad = 70.0 * 3.14159265358979323846 / 180.0;  // off the optical axis
  double pixel_sigma_px = 0.5;   // tracking error of one observation, for sigma_m
  double max_sigma_m = 0.5;      // points less certain are not given out
  int refine_every_frames = 10;  // a track's point is given out again at most this often
};
void describe(config::Schema& s, TriangulationOptions& o);

struct TriangulatedPoint {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();
  double sigma_m = 0.0;          // 1σ, worst direction (see the header comment)
  TimeUs t_us = 0;               // exposure time of the newest view
  std::uint64_t track_id = 0;    // FlowVector::id: a later point of the same id replaces it
  double parallax_rad = 0.0;     // between the oldest and newest views
  double reprojection_px = 0.0;  // largest over the views
  int views = 0;                 // observations used
};

class TrackTriangulator {
 public:
  // The camera's lens and mount (only the unprojection and projection are used: the image
  // size does not matter, so FlowTracker::camera() or CameraModel(lens, mount, 0, 0) both do).
  TrackTriangulator(const TriangulationOptions& options, const CameraModel& camera);

  // One tracker frame, with the vehicle's attitude (body FRD to NED) and position at its
  // exposure time. Returns the points that became good or are due for refinement.
  std::vector<TriangulatedPoint> add_frame(const FlowResult& flow, TimeUs t_exposure_us,
                                           const Eigen::Matrix3d& R_ned_body,
                                           const Eigen::Vector3d& p_ned_body_m);
  void reset();

  std::size_t tracks() const { return tracks_.size(); }  // tracks being followed
  std::uint64_t rejected() const { return rejected_; }   // tracks dropped by reprojection
  const TriangulationOptions& options() const { return options_; }
  const CameraModel& camera() const { return camera_; }

 private:
  struct Observation {
    Eigen::Vector2d pixel_px;
    Eigen::Vector3d d_ned;  // unit ray
    Eigen::Vector3d c_ned_m;
    Eigen::Matrix3d R_ned_camera;
    double rad_per_px;  // angle one pixel spans here
  };
  struct Track {
    std::deque<Observation> views;
    int frames_since_emitted = 0;
    bool emitted = false;
    bool rejected = false;
    std::uint64_t seen_frame = 0;  // frame_ of the last vector
  };
  struct Pose {
    Eigen::Matrix3d R_ned_camera;
    Eigen::Vector3d c_ned_m;
  };

  std::optional<Observation> observe(const Eigen::Vector2d& pixel_px, const Pose& pose) const;
  // Triangulates a due track; false when a check fails (reprojection sets `reprojection_failed`).
  bool triangulate(const Track& track, TriangulatedPoint& out, bool& reprojection_failed) const;

  TriangulationOptions options_;
  CameraModel camera_;
  double min_cos_ray_;  // cos(max_ray_angle)
  std::unordered_map<std::uint64_t, Track> tracks_;
  std::optional<Pose> prev_pose_;
  std::uint64_t frame_ = 0;
  std::uint64_t rejected_ = 0;
};

}  // namespace vtol
