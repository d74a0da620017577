// `vtolpilot sim`: the closed-loop simulator and its Monte-Carlo evaluation (sim/scenario.hpp).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsageSim;

int cmd_sim(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vtol
