#include "vtolpilot/flight/flight_json.hpp"

#include <string>
#include <vector>

namespace vtol {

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
  JsonObject pad;
  pad.field("valid", out.pad.valid);
  if (out.pad.initialised) {
    pad.field("ne", std::vector<double>{out.pad.p_ned_m.x(), out.pad.p_ned_m.y()});
    pad.field("sigma", out.pad.position_sigma_m());
  }
  pad.field("update", to_string(out.pad.last_update));
  j.field("pad", pad);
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
  return j;
}

}  // namespace vtol
