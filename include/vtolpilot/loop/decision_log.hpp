// The JSON forms of the stages' results, built here and nowhere else: the loop's decision line
// (one object per tick, docs/replay-format.md) from the tick's result structs, and the per-stage
// objects that `detect --json`, `flow --json` and `sonar --json` print. The stages themselves
// know nothing of JSON.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vtolpilot/core/json.hpp"
#include "vtolpilot/flight/flight_logic.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/device.hpp"
#include "vtolpilot/hal/status_light.hpp"
#include "vtolpilot/link/fc_link.hpp"
#include "vtolpilot/loop/supervisor.hpp"
#include "vtolpilot/sense/sonar.hpp"
#include "vtolpilot/sense/sonar_height.hpp"
#include "vtolpilot/state/pad_target.hpp"
#include "vtolpilot/terrain/terrain_estimator.hpp"
#include "vtolpilot/vision/optical_flow.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {

// found, u, v, r (null when not found), confidence, tracked.
void add_pad_fields(JsonObject& o, const PadDetection& pad);
// tracked, foe_design {valid,u,v}, foe_lsq {valid,u,v,inliers}, divergence, tau_s (null when
// not measurable).
void add_flow_fields(JsonObject& o, const FlowResult& flow);
// {"legs": {name: {"channel","counts","range_m","status"}}, "ground": {...}, "height": {...}}
// fields of one sonar step (null where a value is not known); `sample` gives the raw counts.
void add_sonar_height_fields(JsonObject& o, const SonarOptions& options, const AdcSample& sample,
                             const SonarHeightStep& step);

// The decision line's "pad" and "flow" objects.
JsonObject pad_json(const PadDetection& pad);
JsonObject flow_json(const FlowResult& flow);
// The decision line's "target": the pad from the body origin (FRD, m), its distance, the
// line-of-sight angles and, when the local position is known, its local NED position.
JsonObject target_json(const PadTarget& target);

// The decision line's "flight", keys in this order: "state", "engaged", "sp" ([n, e, d] or
// null) and "yaw" (rad, with sp), "cmd" (command names), "pad" {"valid", "ne" and "sigma" once
// initialised, "update"}, "h" (or null), "h_valid", "h_target" and "err" (when known), "paused",
// "retries", "hold".
JsonObject to_json(const FlightOutput& out);

// What one tick decided, as the decision line shows it. Pointers are to this tick's results
// (null: the part is absent from the line).
struct DecisionRecord {
  std::uint64_t tick = 0;
  TimeUs t_us = 0;
  std::optional<std::uint64_t> frame_seq;  // with frame_t_capture_us, when a frame came
  TimeUs frame_t_capture_us = 0;
  SupervisorState state = SupervisorState::kInitialising;
  DeviceStatus camera = DeviceStatus::kNotOpened;
  DeviceStatus adc = DeviceStatus::kNotOpened;
  DeviceStatus serial = DeviceStatus::kNotOpened;
  LightPattern light = LightPattern::kOff;
  bool link_alive = false;
  std::optional<TimeUs> heartbeat_age_us;
  std::uint64_t rx_frames = 0;
  std::uint64_t crc_errors = 0;
  const SonarOptions* sonar_options = nullptr;  // with sonar_sample and sonar: a new ADC sample
  const AdcSample* sonar_sample = nullptr;
  const SonarHeightStep* sonar = nullptr;
  const PadDetection* pad = nullptr;  // with flow: the frame was looked at
  const FlowResult* flow = nullptr;
  const PadTarget* target = nullptr;
  const FcTiming* timing = nullptr;  // a frame looked at: the FC's state and clock at its exposure
  // A frame added to the terrain map: what it added, and the map's size after.
  const TerrainFrameStats* terrain = nullptr;
  std::size_t terrain_points = 0;
  const FlightOutput* flight = nullptr;
  const std::vector<std::string>* events = nullptr;  // shown when not empty
};
std::string decision_line(const DecisionRecord& r);

}  // namespace vtol
