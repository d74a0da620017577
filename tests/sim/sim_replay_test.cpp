// A simulated flight is a flight directory like any other: `vtolpilot replay` runs the loop over
// it again, and its decisions show the landing's states.
#include <gtest/gtest.h>

#include "support/test_support.hpp"
#include "vtolpilot/sim/scenario.hpp"

namespace vtol {
namespace {

TEST(SimReplay, ARecordedSimulatedLandingReplaysThroughItsStates) {
  // GIVEN a simulated landing recorded to a flight directory
  test::TempDir dir;
  Expected<SimConfig> config = load_config(test::source_dir() + "/config/sim.xml");
  ASSERT_TRUE(config);
  find_scenario("landing")->apply(*config);
  config->record.frames = "jpg";  // not bit-exact, but the states are what is looked at here
  RunOutputs outputs;
  outputs.flight_dir = dir.file("flight");
  outputs.keep_trajectory = false;
  const RunResult r = run_simulation(*config, "landing", 0, 7, outputs);
  ASSERT_EQ(r.outcome, RunOutcome::kLanded) << r.reason;
  // WHEN it is replayed
  const test::CommandResult replay =
      test::run_command(test::binary_command() + " replay --config " + test::source_dir() +
                        "/config/replay.xml --flight " + dir.file("flight") + " --out " +
                        dir.file("replay") + " 2>&1");
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  // THEN the replayed decisions go through the landing, in order
  const std::string decisions = test::read_file(dir.file("replay/decisions.jsonl"));
  std::size_t at = 0;
  for (const char* state : {"\"state\":\"search\"", "\"state\":\"align\"", "\"state\":\"descend\"",
                            "\"state\":\"touchdown\"", "\"state\":\"landed\""}) {
    at = decisions.find(state, at);
    EXPECT_NE(at, std::string::npos) << state;
    if (at == std::string::npos) break;
  }
}

}  // namespace
}  // namespace vtol
