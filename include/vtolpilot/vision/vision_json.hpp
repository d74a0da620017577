// The JSON fields of the vision results, one definition for `detect --json`, `flow --json` and
// the loop's decision lines (docs/replay-format.md).
#pragma once

#include "vtolpilot/core/json.hpp"
#include "vtolpilot/vision/optical_flow.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {

// found, u, v, r (null when not found), confidence, tracked.
void add_pad_fields(JsonObject& o, const PadDetection& pad);
// tracked, foe_design {valid,u,v}, foe_lsq {valid,u,v,inliers}, divergence, tau_s (null when
// not measurable).
void add_flow_fields(JsonObject& o, const FlowResult& flow);

}  // namespace vtol
