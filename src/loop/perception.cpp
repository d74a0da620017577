#include "vtolpilot/loop/perception.hpp"

#include "vtolpilot/loop/config.hpp"
#include "vtolpilot/vision/camera_model.hpp"

namespace vtol {

Expected<Perception> Perception::create(const Config& config) {
  Expected<PadDetector> detector = PadDetector::create(
      config.detector, config.lens, config.mount, config.camera.width_px, config.camera.height_px);
  if (!detector) return detector.error();
  return Perception(std::move(detector).value(),
                    FlowTracker(config.flow, config.lens, config.mount));
}

Perception::Perception(PadDetector detector, FlowTracker flow)
    : detector_(std::move(detector)),
      flow_(std::move(flow)),
      frame_size_(detector_.camera().width_px(), detector_.camera().height_px()) {}

PerceptionOutput Perception::step(const cv::Mat& bgr, const PerceptionInput& in) {
  PerceptionOutput out;
  out.pad.t_us = out.flow.t_us = in.t_capture_us;
  if (bgr.size() != frame_size_ || bgr.type() != CV_8UC3) {
    out.frame_size_ok = false;
    flow_.reset();
    detector_.reset_tracking();
    return out;
  }
  std::optional<Eigen::Vector3d> down_camera;
  std::optional<Eigen::Vector3d> expected_ray_camera;
  std::optional<BodyRates> rates;
  if (in.attitude) {
    // Gravity in the camera frame: NED down taken into the body, then into the camera.
    const Eigen::Matrix3d R_ned_body =
        CameraModel::rotation_ned_body(in.attitude->roll_rad, in.attitude->pitch_rad, 0.0);
    down_camera =
        (R_ned_body * detector_.camera().R_body_camera()).transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d& w = in.attitude->rates_rad_s;
    rates = BodyRates{w.x(), w.y(), w.z()};
    if (in.expected_pad_offset_ne_m && in.height_m && *in.height_m > 0) {
      // The expected pad on the ground below the camera, seen with the heading as well.
      const Eigen::Matrix3d R_ned_camera =
          CameraModel::rotation_ned_body(in.attitude->roll_rad, in.attitude->pitch_rad,
                                         in.attitude->yaw_rad) *
          detector_.camera().R_body_camera();
      const Eigen::Vector3d ray_ned(in.expected_pad_offset_ne_m->x(),
                                    in.expected_pad_offset_ne_m->y(), *in.height_m);
      expected_ray_camera = (R_ned_camera.transpose() * ray_ned).normalized();
    }
  }
  // A disc tracked before the flight logic knew where the pad should be may be a decoy.
  if (in.expected_pad_offset_ne_m && !expected_before_) detector_.reset_tracking();
  expected_before_ = in.expected_pad_offset_ne_m.has_value();
  out.pad = detector_.detect(bgr, in.t_capture_us, in.height_m, down_camera, expected_ray_camera);
  out.flow = flow_.track(bgr, in.t_capture_us, rates);
  if (out.flow.has_flow && out.flow.derotated && in.height_m) {
    out.ground =
        estimate_ground_velocity(out.flow.vectors, out.flow.dt_s, *in.height_m,
                                 in.attitude->roll_rad, in.attitude->pitch_rad, detector_.camera());
  }
  return out;
}

}  // namespace vtol
