// What a sparse flow field says about the motion: the focus of expansion (two methods), the
// divergence and time-to-contact, and the velocity over the ground. Pure functions of the flow
// vectors; the tracker (optical_flow.hpp) calls the first three on every frame.
//
// Flow vectors live in normalised camera coordinates (x = X/Z, y = Y/Z), where the flow of a
// translating camera over a static scene is radial from the FOE: x1 − x0 = (x0·Tz − Txy)·dt/Z.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/vision/camera_model.hpp"

namespace vtol {

// One tracked point between two frames.
struct FlowVector {
  Eigen::Vector2d p0_px = Eigen::Vector2d::Zero();  // previous frame, pixels
  Eigen::Vector2d p1_px = Eigen::Vector2d::Zero();  // current frame, pixels
  // Normalised coordinates. x0 is the previous position rotated into the current frame's
  // orientation when body rates were given (derotated), so x1 − x0 is translational flow.
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();
  Eigen::Vector2d x1 = Eigen::Vector2d::Zero();
  // Track identity (FlowTracker): the same id on every frame the point is tracked, unique over
  // the tracker's life (never reused, not reset by a restart); 0 = no identity (vectors made by
  // hand). age_frames: frames the point has been tracked over, this one included (1 on the first
  // vector after its seeding); first_seen_us: the time of the frame it was seeded on.
  std::uint64_t id = 0;
  int age_frames = 0;
  TimeUs first_seen_us = 0;
  Eigen::Vector2d flow() const { return x1 - x0; }
};

struct FoeOptions {
  // (a) the source design's method
  int design_cell_px = 24;              // down-sampling: one magnitude per cell of this size
  double design_threshold_ratio = 0.4;  // "low" = below this fraction of the 90th percentile
  double design_min_flow_px = 0.5;      // no FOE when the 90th percentile flow is below this
  int design_min_area_cells = 3;        // smaller components are noise
  double design_min_solidity = 0.6;     // area / convex-hull area
  double design_min_circularity = 0.3;  // 4π·area / perimeter²
  // (b) robust least squares
  double lsq_min_flow_px = 0.15;  // shorter vectors have no usable direction
  double lsq_inlier_px = 0.5;     // largest flow across the ray from the FOE of an inlier
  double lsq_min_radius_px = 20;  // nearer the FOE, the ray's direction is noise
  int lsq_iterations = 60;        // RANSAC draws
  int lsq_min_inliers = 15;
  double lsq_min_inlier_ratio = 0.5;
  // divergence / time-to-contact
  int divergence_min_vectors = 15;
  double divergence_min_radius_px = 10;  // vectors this close to the FOE carry no divergence
};
void describe(config::Schema& s, FoeOptions& o);

struct FoeEstimate {
  bool valid = false;
  double u_px = 0, v_px = 0;                     // FOE in the image
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // FOE in normalised coordinates
  int inliers = 0;         // lsq: vectors consistent with the FOE; design: cells of the component
  int candidates = 0;      // lsq: vectors used; design: components that passed the filters
  double residual_px = 0;  // lsq: RMS line-to-FOE distance of the inliers (≈ px at the centre)
  double solidity = 0;     // design: of the chosen component
  double circularity = 0;  // design: of the chosen component
};

struct DivergenceEstimate {
  bool valid = false;
  double divergence_per_s = 0;  // ∇·(flow) in normalised coordinates; 2·Tz/Z for a frontal plane
  double tau_s = 0;             // time to contact 2/divergence (negative: moving away)
  int inliers = 0;
};

struct GroundVelocity {
  bool valid = false;
  Eigen::Vector3d v_body_m_s = Eigen::Vector3d::Zero();  // camera velocity over ground, body FRD
  int inliers = 0;
  double residual_px = 0;  // RMS flow residual of the inliers
};

// (a) Down-sample |flow| to cells, threshold it, invert, label the low-flow components, drop the
// unreliable ones (area, solidity, circularity) and return the centroid of the largest.
FoeEstimate foe_design(const std::vector<FlowVector>& vectors, const CameraModel& camera,
                       const FoeOptions& options);

// (b) Each vector gives the line v·x_f − u·y_f = v·x − u·y through the FOE; 2-point RANSAC with a
// fixed seed (deterministic), then least squares on the inliers, rows reweighted so that each
// residual is the vector's flow across the ray from the FOE (what tracking noise moves).
FoeEstimate foe_least_squares(const std::vector<FlowVector>& vectors, const CameraModel& camera,
                              const FoeOptions& options);

// Divergence from the radial flow about the FOE: flow ≈ a·(x0 − foe), divergence = 2a/dt.
DivergenceEstimate estimate_divergence(const std::vector<FlowVector>& vectors,
                                       const Eigen::Vector2d& foe_xy, double dt_s,
                                       const CameraModel& camera, const FoeOptions& options);

// Velocity over a flat ground from derotated flow: (x1 − x0)·Z1 = (x0·Tz − Txy)·dt with the depth
// Z1 of each point from the camera height above the ground and the attitude (roll, pitch; level
// if unknown). Robust linear least squares (two passes with residual rejection).
GroundVelocity estimate_ground_velocity(const std::vector<FlowVector>& vectors, double dt_s,
                                        double height_m, double roll_rad, double pitch_rad,
                                        const CameraModel& camera);

}  // namespace vtol
