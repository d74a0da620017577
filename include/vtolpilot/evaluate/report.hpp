// What an evaluation writes: one JSON report, a text summary, and PNG plots drawn with OpenCV
// (no Python on the board): the trajectories from above and from the side coloured by error,
// the error over time, the error against speed and acceleration, and the per-area map.
#pragma once

#include <string>
#include <vector>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/evaluate/metrics.hpp"

namespace vtol::evaluate {

JsonObject to_json(const Evaluation& e);
std::string text_summary(const Evaluation& e);
// trajectories.png, error_time.png, error_motion.png, error_map.png in dir (which must exist);
// the paths written.
Expected<std::vector<std::string>> write_plots(const Evaluation& e, const std::string& dir);

}  // namespace vtol::evaluate
