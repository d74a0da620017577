// The simulator's example configuration: as shipped with a scenario's preset applied
// (scenario_config), or with the sonars' noise and spikes off and the vehicle starting straight
// over the pad, for tests that check geometry to the count (quiet_config).
#pragma once

#include <gtest/gtest.h>

#include "support/test_support.hpp"
#include "vtolpilot/sim/scenario.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace vtol::test {

inline SimConfig scenario_config(const std::string& scenario) {
  Expected<SimConfig> c = load_config(source_dir() + "/config/sim.xml");
  EXPECT_TRUE(c) << (c ? "" : c.error().message);
  SimConfig config = c ? *c : SimConfig{};
  find_scenario(scenario)->apply(config);
  return config;
}

inline SimConfig quiet_config() {
  Expected<SimConfig> c = load_config(source_dir() + "/config/sim.xml");
  EXPECT_TRUE(c);
  SimConfig config = c ? *c : SimConfig{};
  config.sim.sonar.noise_sigma_m = 0.0;
  config.sim.sonar.spike_probability = 0.0;
  config.sim.max_start_offset_m = 0.0;
  return config;
}

}  // namespace vtol::test
