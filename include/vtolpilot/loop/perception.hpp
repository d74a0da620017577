// The loop's vision stage: one camera frame in, the pad and the optical flow out. Pure: the
// frame, its capture time and what the vehicle knows of itself at that time (sonar height,
// attitude and body rates from the flight controller) in; results out. Its only memory is the
// detector's track and the flow tracker's points (and whether the last frame came with an
// expected pad: when one appears the track is dropped, so that the pad is looked for there).
#pragma once

#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/state/history.hpp"
#include "vtolpilot/vision/optical_flow.hpp"
#include "vtolpilot/vision/pad_detector.hpp"
#include "vtolpilot/vision/pad_geometry.hpp"

namespace vtol {

struct Config;

struct PerceptionInput {
  TimeUs t_capture_us = 0;
  std::optional<double> height_m;          // camera height above the ground, when known
  std::optional<AttitudeSample> attitude;  // at the capture time (rates derotate the flow)
  // Where the flight logic expects the pad, north/east from the vehicle at the capture time:
  // of two pad-like discs the detector takes the one nearest it (needs the attitude, the height).
  std::optional<Eigen::Vector2d> expected_pad_offset_ne_m;
};

struct PerceptionOutput {
  // false: the frame is not the configured size, so the lens calibration does not apply to it
  // and nothing was looked for (a camera delivering another mode than it was asked for).
  bool frame_size_ok = true;
  PadDetection pad;
  FlowResult flow;
  // The camera's velocity over the ground from the derotated flow, when the height and the
  // attitude were known.
  std::optional<GroundVelocity> ground;
};

class Perception {
 public:
  // Fails when the detector cannot be built (e.g. the active HSV profile is missing).
  static Expected<Perception> create(const Config& config);

  PerceptionOutput step(const cv::Mat& bgr, const PerceptionInput& in);
  const CameraModel& camera() const { return detector_.camera(); }

 private:
  Perception(PadDetector detector, FlowTracker flow);

  PadDetector detector_;
  FlowTracker flow_;
  cv::Size frame_size_;           // the configured camera size
  bool expected_before_ = false;  // the last frame came with an expected pad
};

}  // namespace vtol
