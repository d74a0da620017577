#include "vtolpilot/loop/decision_log.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace vtol {

namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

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

JsonObject ground_json(const GroundEstimate& g) {
  JsonObject o;
  o.field("valid", g.valid).field("fit", to_string(g.fit)).field("legs_used", g.legs_used);
  if (g.valid) {
    o.field("height_m", g.height_m).field("height_sigma_m", g.height_sigma_m);
  } else {
    o.null_field("height_m").null_field("height_sigma_m");
  }
  if (g.plane_valid) {
    o.field("ground_roll_deg", g.ground_roll_rad * kDegPerRad)
        .field("ground_pitch_deg", g.ground_pitch_rad * kDegPerRad)
        .field("residual_rms_m", g.residual_rms_m);
  } else {
    o.null_field("ground_roll_deg").null_field("ground_pitch_deg").null_field("residual_rms_m");
  }
  if (g.axis_valid) {
    o.field("axis_heading_deg", std::atan2(g.axis_level.y(), g.axis_level.x()) * kDegPerRad)
        .field("axis_slope_deg", g.axis_slope_rad * kDegPerRad);
  } else {
    o.null_field("axis_heading_deg").null_field("axis_slope_deg");
  }
  return o;
}

JsonObject height_json(const SonarHeightStep& step) {
  const HeightEstimate& h = step.height;
  JsonObject o;
  o.field("started", h.started).field("valid", h.valid).field("fused", to_string(step.fused));
  if (h.started) {
    o.field("height_m", h.height_m)
        .field("rate_m_s", h.rate_m_s)
        .field("height_sigma_m", h.height_sigma_m())
        .field("rate_sigma_m_s", h.rate_sigma_m_s());
  } else {
    o.null_field("height_m")
        .null_field("rate_m_s")
        .null_field("height_sigma_m")
        .null_field("rate_sigma_m_s");
  }
  if (h.sonar_age_us) {
    o.field("sonar_age_us", *h.sonar_age_us);
  } else {
    o.null_field("sonar_age_us");
  }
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

void add_sonar_height_fields(JsonObject& o, const SonarOptions& options, const AdcSample& sample,
                             const SonarHeightStep& step) {
  JsonObject legs;
  for (std::size_t i = 0; i < options.legs.size() && i < step.legs.size(); ++i) {
    const SonarLegOptions& leg = options.legs[i];
    const SonarRange& r = step.legs[i];
    JsonObject l;
    l.field("channel", leg.channel);
    if (sample.valid(leg.channel)) {
      l.field("counts", static_cast<int>(sample.counts[static_cast<std::size_t>(leg.channel)]))
          .field("range_m", r.range_m);
    } else {
      l.null_field("counts").null_field("range_m");
    }
    l.field("status", to_string(r.status));
    legs.field(leg.name.c_str(), l);
  }
  o.field("legs", legs);
  o.field("ground", ground_json(step.ground));
  o.field("height", height_json(step));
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

namespace {

JsonObject reading_json(const HeightReading& r) {
  JsonObject o;
  o.field("valid", r.valid);
  if (r.valid) {
    o.field("h", r.height_m).field("sigma", r.sigma_m);
  } else {
    o.null_field("h").null_field("sigma");
  }
  return o;
}

// Terrain following's tick: each source's height, the one chosen (blended with how many), the
// mission's leg and carrot, and the height loop's terms.
JsonObject terrain_json(const FlightOutput& out) {
  JsonObject t;
  const HeightChoice& c = *out.terrain_height;
  t.field("source", to_string(c.active)).field("valid", c.valid).field("blended", c.blended_count);
  t.field("switched", c.switched);
  if (c.refused != HeightSource::kNone) t.field("refused", to_string(c.refused));
  if (c.valid) {
    t.field("h", c.height_m).field("sigma", c.sigma_m);
  } else {
    t.null_field("h").null_field("sigma");
  }
  if (out.terrain_readings) {
    t.field("vision", reading_json(out.terrain_readings->vision));
    t.field("sonar", reading_json(out.terrain_readings->sonar));
    t.field("laser", reading_json(out.terrain_readings->laser));
  }
  if (out.mission) {
    const MissionProgress& m = *out.mission;
    t.field("leg", static_cast<int>(m.leg))
        .field("carrot", std::vector<double>{m.carrot_ne_m.x(), m.carrot_ne_m.y()})
        .field("to_wp_m", m.distance_to_waypoint_m)
        .field("holding", m.holding);
  }
  if (out.terrain_pid) {
    const TerrainPidReport& p = *out.terrain_pid;
    t.field("pid", std::vector<double>{p.error_m, p.p_m_s, p.i_m_s, p.d_m_s, p.ff_m_s, p.v_up_m_s});
  }
  return t;
}

}  // namespace

JsonObject to_json(const FlightOutput& out) {
  JsonObject j;
  j.field("state", to_string(out.state));
  j.field("engaged", out.engaged);
  if (out.setpoint) {
    const Eigen::Vector3d& p = out.setpoint->p_ned_m;
    j.field("sp", std::vector<double>{p.x(), p.y(), p.z()});
    j.field("yaw", out.setpoint->yaw_rad);
  } else {
    j.null_field("sp");
  }
  std::vector<std::string> commands;
  for (FlightCommand c : out.commands) commands.emplace_back(to_string(c));
  j.field("cmd", commands);
  if (out.local) {
    const Eigen::Vector3d& p = out.local->p_ned_m;
    j.field("pos", std::vector<double>{p.x(), p.y(), p.z()});
  } else {
    j.null_field("pos");
  }
  if (out.attitude) {
    const AttitudeSample& a = *out.attitude;
    j.field("att_deg", std::vector<double>{a.roll_rad * kDegPerRad, a.pitch_rad * kDegPerRad,
                                           a.yaw_rad * kDegPerRad});
  } else {
    j.null_field("att_deg");
  }
  JsonObject pad;
  pad.field("valid", out.pad.valid);
  if (out.pad.initialised) {
    pad.field("ne", std::vector<double>{out.pad.p_ned_m.x(), out.pad.p_ned_m.y()});
    pad.field("sigma", out.pad.position_sigma_m());
  }
  pad.field("update", to_string(out.pad.last_update));
  j.field("pad", pad);
  if (out.fc_bias_m_s) {
    j.field("fc_bias", std::vector<double>{out.fc_bias_m_s->x(), out.fc_bias_m_s->y()});
  } else {
    j.null_field("fc_bias");
  }
  if (out.height_m) {
    j.field("h", *out.height_m);
  } else {
    j.null_field("h");
  }
  j.field("h_valid", out.height_valid);
  if (out.height_target_m) j.field("h_target", *out.height_target_m);
  if (out.horizontal_error_m) j.field("err", *out.horizontal_error_m);
  j.field("paused", out.descent_paused);
  j.field("retries", out.retries);
  j.field("hold", out.controller.attitude_hold);
  if (out.terrain_height) j.field("terrain", terrain_json(out));
  return j;
}

namespace {

// The decision line's "timing": the frame's age at this tick, the FC samples' age at its
// exposure (> 0 extrapolated), and the clock offset it was put on the FC's clock with.
JsonObject timing_json(const FcTiming& t, TimeUs exposure_age_us) {
  JsonObject o;
  o.field("exposure_age_us", exposure_age_us);
  auto age = [&o](const char* name, const std::optional<TimeUs>& v) {
    if (v) {
      o.field(name, *v);
    } else {
      o.null_field(name);
    }
  };
  age("att_age_us", t.attitude_age_us);
  age("pos_age_us", t.position_age_us);
  if (t.clock) {
    o.field("offset_source", to_string(t.clock->source))
        .field("offset_us", t.clock->offset_us)
        .field("offset_sigma_us", t.clock->uncertainty_us)
        .field("skew_ppm", std::round(t.clock->skew * 1e7) / 10.0);
  } else {
    o.field("offset_source", to_string(OffsetSource::kAssumed))
        .null_field("offset_us")
        .null_field("offset_sigma_us")
        .null_field("skew_ppm");
  }
  return o;
}

}  // namespace

std::string decision_line(const DecisionRecord& r) {
  JsonObject line;
  line.field("tick", r.tick).field("t_us", r.t_us);
  if (r.frame_seq) {
    line.field("frame",
               JsonObject().field("seq", *r.frame_seq).field("t_capture_us", r.frame_t_capture_us));
  } else {
    line.null_field("frame");
  }
  line.field("state", to_string(r.state));
  line.field("devices", JsonObject()
                            .field("camera", to_string(r.camera))
                            .field("adc", to_string(r.adc))
                            .field("serial", to_string(r.serial))
                            .field("light", to_string(r.light)));
  JsonObject link;
  link.field("alive", r.link_alive);
  if (r.heartbeat_age_us) {
    link.field("heartbeat_age_us", *r.heartbeat_age_us);
  } else {
    link.null_field("heartbeat_age_us");
  }
  link.field("rx_frames", r.rx_frames).field("crc_errors", r.crc_errors);
  line.field("link", link);
  if (r.sonar != nullptr) {
    JsonObject sonar;
    sonar.field("t_us", r.sonar_sample->t_us);
    add_sonar_height_fields(sonar, *r.sonar_options, *r.sonar_sample, *r.sonar);
    line.field("sonar", sonar);
  }
  if (r.pad != nullptr) {
    line.field("pad", pad_json(*r.pad));
    line.field("flow", flow_json(*r.flow));
  }
  if (r.target != nullptr) line.field("target", target_json(*r.target));
  if (r.timing != nullptr)
    line.field("timing", timing_json(*r.timing, r.t_us - r.frame_t_capture_us));
  if (r.terrain != nullptr) {
    JsonObject t;
    t.field("triangulated", static_cast<std::uint64_t>(r.terrain->triangulated))
        .field("added", static_cast<std::uint64_t>(r.terrain->added))
        .field("pruned", static_cast<std::uint64_t>(r.terrain->pruned))
        .field("points", static_cast<std::uint64_t>(r.terrain_points));
    line.field("terrain_map", t);
  }
  line.field("flight", to_json(*r.flight));
  if (r.events != nullptr && !r.events->empty()) line.field("events", *r.events);
  return line.str();
}

}  // namespace vtol
