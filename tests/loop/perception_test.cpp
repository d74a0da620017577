// The loop's vision stage on rendered frames: it finds the pad where the renderer put it, using
// the attitude to see "down" and the sonar height for the radius bounds, derotates the flow
// with the body rates, and refuses frames that are not the configured camera's.
#include "vtolpilot/loop/perception.hpp"
#include "vtolpilot/loop/decision_log.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace vtol {
namespace {

constexpr double kDeg = M_PI / 180.0;

AttitudeSample attitude_of(const VehiclePose& pose) {
  return AttitudeSample{pose.roll_rad, pose.pitch_rad, pose.yaw_rad, Eigen::Vector3d::Zero()};
}

TEST(Perception, FindsThePadAndTracksFlowOnADescent) {
  // GIVEN the default configuration and a tilted vehicle descending at 0.5 m/s from 3 m, the pad
  // offset from below it
  const Config config;
  Perception perception = Perception::create(config).value();
  SceneOptions scene;
  scene.pad_ne_m = Eigen::Vector2d(0.5, -0.4);
  PerceptionOutput last;
  double worst_error_px = 0;
  for (int i = 0; i < 6; ++i) {
    VehiclePose pose;
    pose.p_ned_m = Eigen::Vector3d(0, 0, -3.0 + 0.05 * i);
    pose.roll_rad = 6 * kDeg;
    pose.pitch_rad = -4 * kDeg;
    const RenderedFrame f = render_with_truth(scene, config.lens, config.mount, pose);
    PerceptionInput in;
    in.t_capture_us = i * 100'000;
    in.height_m = f.truth.height_m;
    in.attitude = attitude_of(pose);
    // WHEN each frame goes through the stage
    last = perception.step(f.bgr, in);
    // THEN the pad is found at the truth
    ASSERT_TRUE(last.frame_size_ok);
    ASSERT_TRUE(last.pad.found) << "frame " << i;
    worst_error_px = std::max(
        worst_error_px, std::hypot(last.pad.u_px - f.truth.u_px, last.pad.v_px - f.truth.v_px));
  }
  EXPECT_LT(worst_error_px, 1.0);
  // AND the flow is derotated (rates given), with a valid FOE and a time-to-contact near h / v
  EXPECT_TRUE(last.flow.has_flow);
  EXPECT_TRUE(last.flow.derotated);
  ASSERT_TRUE(last.flow.foe_lsq.valid);
  ASSERT_TRUE(last.flow.divergence.valid);
  EXPECT_NEAR(last.flow.divergence.tau_s, 2.75 / 0.5, 0.5);
}

TEST(Perception, WhenAPadIsExpectedTheDiscNearestItIsTakenEvenIfAnotherWasTracked) {
  // GIVEN two identical red discs 3.2 m apart seen from 4 m with a 30° heading, and frames
  // without an expectation first (as in standby): one of them is tracked, whichever
  const Config config;
  Perception perception = Perception::create(config).value();
  SceneOptions scene;
  scene.pad_ne_m = Eigen::Vector2d(1.6, 0.0);
  RedDistractor decoy;
  decoy.shape = RedDistractor::Shape::kDisc;
  decoy.size_m = scene.pad_radius_m;
  decoy.bgr = scene.pad_bgr;
  decoy.ne_m = Eigen::Vector2d(-1.6, 0.0);
  scene.distractors.push_back(decoy);
  VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(0, 0, -4.0);
  pose.yaw_rad = 30 * kDeg;
  const RenderedFrame f = render_with_truth(scene, config.lens, config.mount, pose);
  SceneOptions decoy_only = scene;
  decoy_only.distractors.clear();
  decoy_only.pad_ne_m = decoy.ne_m;
  const RenderedFrame d = render_with_truth(decoy_only, config.lens, config.mount, pose);
  PerceptionInput in;
  in.height_m = f.truth.height_m;
  in.attitude = attitude_of(pose);
  PerceptionOutput out;
  for (int i = 0; i < 3; ++i) {
    in.t_capture_us = i * 33'000;
    out = perception.step(f.bgr, in);
    ASSERT_TRUE(out.pad.found);
  }
  // WHEN the flight logic then expects the pad 1 m from each disc in turn (the request's point)
  for (const bool expect_pad : {true, false}) {
    const Eigen::Vector2d expected_ne =
        expect_pad ? Eigen::Vector2d(1.0, 0.8) : Eigen::Vector2d(-1.0, 0.8);
    for (int i = 0; i < 2; ++i) {
      in.t_capture_us += 33'000;
      in.expected_pad_offset_ne_m = expected_ne;  // the vehicle is at 0, 0
      out = perception.step(f.bgr, in);
    }
    // THEN the disc nearest the expectation is found, wherever the track was
    const Eigen::Vector2d want = expect_pad ? Eigen::Vector2d(f.truth.u_px, f.truth.v_px)
                                            : Eigen::Vector2d(d.truth.u_px, d.truth.v_px);
    ASSERT_TRUE(out.pad.found) << expect_pad;
    EXPECT_NEAR(out.pad.u_px, want.x(), 2.0) << expect_pad;
    EXPECT_NEAR(out.pad.v_px, want.y(), 2.0) << expect_pad;
    in.expected_pad_offset_ne_m.reset();  // a new engagement: the expectation appears anew
    in.t_capture_us += 33'000;
    perception.step(f.bgr, in);
  }
}

TEST(Perception, FrameOfAnotherSizeIsRefusedNotMisread) {
  // GIVEN the stage for a 640×480 camera
  Perception perception = Perception::create(Config{}).value();
  // WHEN a 320×240 frame arrives
  const PerceptionOutput out =
      perception.step(cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 0, 200)), PerceptionInput{});
  // THEN nothing is looked for: the lens calibration does not apply to it
  EXPECT_FALSE(out.frame_size_ok);
  EXPECT_FALSE(out.pad.found);
  EXPECT_FALSE(out.flow.has_flow);
}

TEST(Perception, MissingHsvProfileIsAnErrorAtCreation) {
  Config config;
  config.detector.hsv_profile = "sunset";
  const Expected<Perception> p = Perception::create(config);
  ASSERT_FALSE(p.has_value());
  EXPECT_NE(p.error().message.find("sunset"), std::string::npos) << p.error().message;
}

TEST(PerceptionJson, PadAndFlowFieldsAreNullWhenNotMeasured) {
  const std::string pad = pad_json(PadDetection{}).str();
  EXPECT_EQ(pad, R"({"found":false,"u":null,"v":null,"r":null,"confidence":0,"tracked":false})");
  const std::string flow = flow_json(FlowResult{}).str();
  EXPECT_NE(flow.find(R"("has_flow":false)"), std::string::npos) << flow;
  EXPECT_NE(flow.find(R"("foe_lsq":{"valid":false,"u":null,"v":null,"inliers":0})"),
            std::string::npos)
      << flow;
  EXPECT_NE(flow.find(R"("divergence":null,"tau_s":null)"), std::string::npos) << flow;
}

}  // namespace
}  // namespace vtol
