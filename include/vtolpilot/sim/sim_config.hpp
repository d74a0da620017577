// A configuration file as every command reads it: the daemon's Config and the simulator's <sim>
// element (used by `vtolpilot sim` only; the daemon ignores it). The whole file's schema lives
// here, with the one module that adds to the daemon's: load, print and the reference.
#pragma once

#include <string>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/loop/config.hpp"
#include "vtolpilot/sim/sim_options.hpp"

namespace vtol {

struct SimConfig : Config {
  SimOptions sim;
};
void describe(config::Schema& s, SimConfig& c);

Expected<SimConfig> load_config(const std::string& path);
std::string print_config(const SimConfig& config);
std::string config_reference_markdown();

}  // namespace vtol
