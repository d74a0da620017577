#include "vtolpilot/loop/perception.hpp"

#include "vtolpilot/app/config.hpp"
#include "vtolpilot/vision/camera_model.hpp"
#include "vtolpilot/vision/vision_json.hpp"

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
  std::optional<BodyRates> rates;
  if (in.attitude) {
    // Gravity in the camera frame: NED down taken into the body, then into the camera.
    const Eigen::Matrix3d R_ned_body =
        CameraModel::rotation_ned_body(in.attitude->roll_rad, in.attitude->pitch_rad, 0.0);
    down_camera =
        (R_ned_body * detector_.camera().R_body_camera()).transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d& w = in.attitude->rates_rad_s;
    rates = BodyRates{w.x(), w.y(), w.z()};
  }
  out.pad = detector_.detect(bgr, in.t_capture_us, in.height_m, down_camera);
  out.flow = flow_.track(bgr, in.t_capture_us, rates);
  if (out.flow.has_flow && out.flow.derotated && in.height_m) {
    out.ground =
        estimate_ground_velocity(out.flow.vectors, out.flow.dt_s, *in.height_m,
                                 in.attitude->roll_rad, in.attitude->pitch_rad, detector_.camera());
  }
  return out;
}

JsonObject pad_json(const PadDetection& pad) {
  JsonObject o;
  add_pad_fields(o, pad);
  return o;
}

JsonObject flow_json(const FlowResult& flow) {
  JsonObject o;
  o.field("has_flow", flow.has_flow).field("derotated", flow.derotated);
  add_flow_fields(o, flow);
  return o;
}

JsonObject target_json(const PadTarget& target) {
  JsonObject o;
  o.field("p_body_m",
          std::vector<double>{target.p_body_m.x(), target.p_body_m.y(), target.p_body_m.z()});
  o.field("distance_m", target.distance_m)
      .field("angle_x_rad", target.angle_x_rad)
      .field("angle_y_rad", target.angle_y_rad);
  if (target.p_ned_m) {
    o.field("p_ned_m",
            std::vector<double>{target.p_ned_m->x(), target.p_ned_m->y(), target.p_ned_m->z()});
  } else {
    o.null_field("p_ned_m");
  }
  return o;
}

}  // namespace vtol
