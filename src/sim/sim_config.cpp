#include "vtolpilot/sim/sim_config.hpp"

#include "vtolpilot/config/xml.hpp"

namespace vtol {

void describe(config::Schema& s, SimConfig& c) {
  describe(s, static_cast<Config&>(c));
  s.child("sim", "The closed-loop simulator (vtolpilot sim): vehicle, FC, wind, faults",
          [&c](config::Schema& m) { describe(m, c.sim); });
}

Expected<SimConfig> load_config(const std::string& path) {
  SimConfig config;
  Status status = config::load_xml_file(path, kConfigRoot,
                                        [&config](config::Schema& s) { describe(s, config); });
  if (!status) return status.error();
  return config;
}

std::string print_config(const SimConfig& config) {
  SimConfig copy = config;  // the schema visits mutable members; printing must not touch it
  return config::print_xml(kConfigRoot, [&copy](config::Schema& s) { describe(s, copy); });
}

std::string config_reference_markdown() {
  SimConfig defaults;
  return config::reference_markdown(kConfigRoot,
                                    [&defaults](config::Schema& s) { describe(s, defaults); });
}

}  // namespace vtol
