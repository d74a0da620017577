// The vtolpilot binary end to end: exit codes and messages, self-test, replay determinism, the
// record → replay round trip and the golden decisions of the sample flight.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "support/test_support.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace vtol {
namespace {

std::string vtolpilot(const std::string& args) {
  return test::binary_command() + " " + args;
}
std::string config(const std::string& name) {
  return test::source_dir() + "/config/" + name;
}
std::string sample_flight() {
  return test::data_dir() + "/flights/sample";
}

TEST(Cli, NoArgumentsIsAUsageError) {
  const auto r = test::run_command(vtolpilot(""));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("usage: vtolpilot <command>"), std::string::npos);
}

TEST(Cli, BadArgumentsGiveOneLineAndExit2) {
  for (const char* args :
       {"fly", "run --bogus", "replay --config", "run --config x.xml --max-ticks -3"}) {
    const auto r = test::run_command(vtolpilot(args));
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << ": " << r.output;
  }
}

TEST(Cli, EveryCommandHasHelp) {
  for (const char* command : {"run", "record", "replay", "selftest", "config", "detect", "flow",
                              "calibrate", "padsize", "version"}) {
    const auto r = test::run_command(vtolpilot(std::string(command) + " --help"));
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_NE(r.output.find(std::string("usage: vtolpilot ") + command), std::string::npos)
        << r.output;
  }
}

TEST(Cli, CalibrateSubjectsHaveTheirOwnHelp) {
  for (const char* subject : {"camera", "hsv"}) {
    const auto r = test::run_command(vtolpilot(std::string("calibrate ") + subject + " --help"));
    EXPECT_EQ(r.exit_code, 0) << subject;
    EXPECT_NE(r.output.find(std::string("calibrate ") + subject), std::string::npos) << r.output;
  }
  const auto bad = test::run_command(vtolpilot("calibrate lens"));
  EXPECT_EQ(bad.exit_code, 2);
}

TEST(Cli, VersionNamesRevisionBuildAndArchitecture) {
  const auto r = test::run_command(vtolpilot("version"));
  EXPECT_EQ(r.exit_code, 0);
  for (const char* key :
       {"vtolpilot ", "git revision: ", "build type: ", "target architecture: "}) {
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
  }
}

TEST(Cli, MalformedConfigExits2NamingTheLine) {
  // GIVEN a config with an out-of-range value on line 3
  test::TempDir dir;
  test::write_file(
      dir.file("bad.xml"),
      "<vtolpilot>\n  <camera type=\"images\"/>\n  <adc rate=\"-5Hz\"/>\n</vtolpilot>\n");
  // WHEN the daemon is started on it THEN exit 2 and the error names file, line and attribute
  const auto r = test::run_command(vtolpilot("run --config " + dir.file("bad.xml")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(dir.file("bad.xml") + ":3: <adc> attribute 'rate'"), std::string::npos)
      << r.output;
}

TEST(Cli, ConfigPrintFillsEveryDefault) {
  const auto r =
      test::run_command(vtolpilot("config --config " + config("replay.xml") + " --print"));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("<mavlink system_id=\"1\" component_id=\"191\""), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("<supervisor init_timeout=\"5s\""), std::string::npos) << r.output;
}

TEST(Cli, SelftestPassesOnTheReplayConfig) {
  // GIVEN the fakes over the sample flight WHEN self-tested THEN every device passes
  const auto r = test::run_command(vtolpilot("selftest --config " + config("replay.xml")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("flight controller heartbeat"), std::string::npos);
  EXPECT_NE(r.output.find("read channel 3"), std::string::npos);
  EXPECT_NE(r.output.find("selftest passed"), std::string::npos);
  EXPECT_EQ(r.output.find("FAIL"), std::string::npos) << r.output;
}

TEST(Cli, SelftestFailsWhenADeviceIsMissing) {
  // GIVEN a camera directory that does not exist
  test::TempDir dir;
  test::write_file(
      dir.file("missing.xml"),
      "<vtolpilot><camera type=\"images\" path=\"nowhere\"/><adc type=\"csv\" path=\"none.csv\"/>"
      "<serial type=\"tlog\" path=\"none.tlog\"/><loop clock=\"replay\"/></vtolpilot>");
  const auto r = test::run_command(
      vtolpilot("selftest --config " + dir.file("missing.xml") + " --timeout 0.1"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("FAIL"), std::string::npos);
  EXPECT_NE(r.output.find("selftest FAILED"), std::string::npos);
}

TEST(Replay, IsDeterministic) {
  // GIVEN the sample flight WHEN replayed twice
  test::TempDir a, b;
  const std::string args =
      "replay --config " + config("replay.xml") + " --flight " + sample_flight() + " --out ";
  const auto ra = test::run_command(vtolpilot(args + a.path()));
  const auto rb = test::run_command(vtolpilot(args + b.path()));
  ASSERT_EQ(ra.exit_code, 0) << ra.output;
  ASSERT_EQ(rb.exit_code, 0) << rb.output;
  // THEN the decisions and the tlog are byte-identical
  const std::string da = test::read_file(a.file("decisions.jsonl"));
  EXPECT_FALSE(da.empty());
  EXPECT_EQ(da, test::read_file(b.file("decisions.jsonl")));
  const std::string ta = test::read_file(a.file("flight.tlog"));
  EXPECT_FALSE(ta.empty());
  EXPECT_EQ(ta, test::read_file(b.file("flight.tlog")));
}

TEST(Replay, ReproducesTheGoldenDecisions) {
  // GIVEN the sample flight, recorded by `vtolpilot record` (tools/make-sample-flight.sh)
  // WHEN replayed THEN the loop decides exactly what the golden file says (tools/update-golden.sh)
  test::TempDir out;
  const auto r =
      test::run_command(vtolpilot("replay --config " + config("replay.xml") + " --flight " +
                                  sample_flight() + " --out " + out.path()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(
      test::read_file(out.file("decisions.jsonl")),
      test::read_file(test::source_dir() + "/tests/data/golden/sample-replay.decisions.jsonl"))
      << "the loop's decisions changed: if intended, regenerate with tools/update-golden.sh";
  EXPECT_NE(r.output.find("final state: standby"), std::string::npos) << r.output;
}

TEST(Replay, RecordThenReplayRoundTrip) {
  // GIVEN a run of the loop on the fake devices, recorded
  test::TempDir rec, out;
  const auto recorded = test::run_command(
      vtolpilot("run --config " + config("replay.xml") + " --record " + rec.path()));
  ASSERT_EQ(recorded.exit_code, 0) << recorded.output;
  // WHEN that recording is replayed
  const auto replayed =
      test::run_command(vtolpilot("replay --config " + config("replay.xml") + " --flight " +
                                  rec.path() + " --out " + out.path()));
  ASSERT_EQ(replayed.exit_code, 0) << replayed.output;
  // THEN the replay decides and sends exactly what the recorded run did (replay.xml records
  // frames losslessly: a JPEG recording would give the replay re-encoded pixels)
  const std::string decisions = test::read_file(rec.file("decisions.jsonl"));
  EXPECT_FALSE(decisions.empty());
  EXPECT_EQ(test::read_file(out.file("decisions.jsonl")), decisions);
  EXPECT_EQ(test::read_file(out.file("flight.tlog")), test::read_file(rec.file("flight.tlog")));
}

TEST(Replay, SendsThePadToTheFlightControllerWhereTheRendererPutIt) {
  // GIVEN the sample flight: a descent from 5 m over a pad at the local origin, the flight
  // controller streaming ATTITUDE, LOCAL_POSITION_NED and ALTITUDE
  test::TempDir out;
  const auto r =
      test::run_command(vtolpilot("replay --config " + config("replay.xml") + " --flight " +
                                  sample_flight() + " --out " + out.path()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // WHEN the replay's own frames are read back from its tlog
  Expected<mavlink::TlogReader> tlog = mavlink::TlogReader::open(out.file("flight.tlog"));
  ASSERT_TRUE(tlog.has_value());
  int targets = 0, distances = 0;
  double worst_m = 0;
  while (std::optional<mavlink::TlogRecord> rec = tlog->next()) {
    if (rec->frame.system_id != 1 || rec->frame.component_id != 191) continue;  // ours only
    if (auto lt = mavlink::unpack_landing_target(rec->frame)) {
      ++targets;
      EXPECT_EQ(lt->frame, mavlink::kMavFrameLocalNed);  // config/replay.xml: the PX4 form
      EXPECT_EQ(lt->position_valid, 1);
      worst_m = std::max(worst_m, std::hypot(double{lt->x_m}, double{lt->y_m}));
    }
    distances += mavlink::unpack_distance_sensor(rec->frame).has_value();
  }
  // THEN every frame's LANDING_TARGET is within 10 cm of the pad, and the fused height went out
  std::printf(
      "[ figures  ] %d LANDING_TARGETs, worst horizontal error %.3f m; %d DISTANCE_SENSORs\n",
      targets, worst_m, distances);
  EXPECT_EQ(targets, 41);
  EXPECT_LT(worst_m, 0.10);
  EXPECT_GE(distances, 40);
}

TEST(Replay, MissingFlightDirectoryIsAnError) {
  const auto r = test::run_command(
      vtolpilot("replay --config " + config("replay.xml") + " --flight /nonexistent"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("not a flight directory"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace vtol
