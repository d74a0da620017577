// The simulator's scenarios and one closed-loop run: the real Loop (the same stages and state
// machines as `run`) over the type="sim" devices of a SimWorld, until the mission ends or the
// time limit, judged from the world's truth.
//
// Judge (landing): touched down at ≤ landing_speed_limit within the pad's radius, disarmed, the
// autopilot back in standby → landed (touchdown error = horizontal distance of the body origin
// from the pad centre at the first ground contact). Not touched down, the autopilot disengaged
// and the FC out of the mode that takes our setpoints, airborne and still → aborted safely.
// Anything else is unsafe: touching down off the pad or hard, a roll or pitch above the limit
// while engaged, still engaged at the time limit. Take-off: handed back at h1 (within 0.5 m)
// over the pad → reached (drift = horizontal distance from the pad then).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vtolpilot/sim/report.hpp"
#include "vtolpilot/sim/sim_config.hpp"
#include "vtolpilot/sim/world.hpp"

namespace vtol {

struct Scenario {
  const char* name;
  const char* summary;
  ExpectedOutcome expected;          // what the judge wants it to end in
  void (*apply)(SimConfig& config);  // the world's options, and the autopilot's where it must
};
const std::vector<Scenario>& scenarios();
const Scenario* find_scenario(const std::string& name);

struct JudgeOptions {
  double max_tilt_deg = 10.0;            // roll/pitch limit while engaged (source design)
  double max_touchdown_speed_m_s = 1.0;  // harder is a crash
  double reached_tolerance_m = 0.5;      // take-off: h1 reached within
};

// What a run may leave behind (all optional).
struct RunOutputs {
  std::string flight_dir;  // the flight directory (frames, ADC, tlog, decisions): replayable
  std::string video_path;  // an annotated video of the run
  bool keep_trajectory = true;
};

// One run of `config` (its <sim>, scenario already applied) with this seed.
RunResult run_simulation(const SimConfig& config, const std::string& scenario, int index,
                         std::uint64_t seed, const RunOutputs& outputs,
                         const JudgeOptions& judge = {},
                         const std::function<void(const std::string&)>& log = {});

}  // namespace vtol
