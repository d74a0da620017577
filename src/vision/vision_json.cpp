#include "vtolpilot/vision/vision_json.hpp"

namespace vtol {

namespace {

JsonObject foe_json(const FoeEstimate& foe, bool with_inliers) {
  JsonObject o;
  o.field("valid", foe.valid);
  if (foe.valid) {
    o.field("u", foe.u_px).field("v", foe.v_px);
  } else {
    o.null_field("u").null_field("v");
  }
  if (with_inliers) o.field("inliers", foe.inliers);
  return o;
}

}  // namespace

void add_pad_fields(JsonObject& o, const PadDetection& pad) {
  o.field("found", pad.found);
  if (pad.found) {
    o.field("u", pad.u_px).field("v", pad.v_px).field("r", pad.r_px);
  } else {
    o.null_field("u").null_field("v").null_field("r");
  }
  o.field("confidence", pad.confidence).field("tracked", pad.tracked);
}

void add_flow_fields(JsonObject& o, const FlowResult& flow) {
  o.field("tracked", flow.tracked);
  o.field("foe_design", foe_json(flow.foe_design, false));
  o.field("foe_lsq", foe_json(flow.foe_lsq, true));
  if (flow.divergence.valid) {
    o.field("divergence", flow.divergence.divergence_per_s).field("tau_s", flow.divergence.tau_s);
  } else {
    o.null_field("divergence").null_field("tau_s");
  }
}

}  // namespace vtol
