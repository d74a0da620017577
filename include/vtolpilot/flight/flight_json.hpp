// The flight logic's output as one JSON object of the decisions log, keys in this order:
// "state", "engaged", "sp" ([n, e, d] or null) and "yaw" (rad, with sp), "cmd" (command names),
// "pad" {"valid", "ne" and "sigma" once initialised, "update"}, "h" (or null), "h_valid",
// "h_target" and "err" (when known), "paused", "retries", "hold".
#pragma once

#include "vtolpilot/core/json.hpp"
#include "vtolpilot/flight/flight_logic.hpp"

namespace vtol {

JsonObject to_json(const FlightOutput& out);

}  // namespace vtol
