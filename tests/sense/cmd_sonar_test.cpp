// `vtolpilot sonar` over the sample flight's ADC recording and over crafted recordings.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"
#include "vtolpilot/app/cmd_sonar.hpp"
#include "vtolpilot/core/csv.hpp"

namespace vtol {
namespace {

struct SonarRun {
  int code;
  std::string out, err;
};

SonarRun run_sonar(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = cmd_sonar(args, out, err);
  return {code, out.str(), err.str()};
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The number after "key": in the object after `after` (or the line start).
double number_after(const std::string& line, const std::string& key,
                    const std::string& after = "") {
  const std::size_t from = after.empty() ? 0 : line.find("\"" + after + "\":");
  const std::size_t at = line.find("\"" + key + "\":", from == std::string::npos ? 0 : from);
  if (at == std::string::npos) return NAN;
  return std::stod(line.substr(at + key.size() + 3));
}

std::string config_path() {
  return test::source_dir() + "/config/replay.xml";
}
std::string sample_adc() {
  return test::data_dir() + "/flights/sample/adc.csv";
}

TEST(CmdSonar, JsonOverTheSampleFlightGivesTheLevelMeanHeight) {
  // GIVEN the sample flight's ADC recording (41 rows, four legs 0.25 m below the centre)
  const std::vector<std::string> rows = lines_of(test::read_file(sample_adc()));
  ASSERT_EQ(rows.size(), 42u);
  // WHEN run with --json
  const SonarRun r = run_sonar({"--config", config_path(), "--input", sample_adc(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> out = lines_of(r.out);
  // THEN one line per row; level, four legs in a square: the height is the legs' mean range plus
  // their 0.25 m below the centre
  ASSERT_EQ(out.size(), rows.size() - 1);
  double worst = 0, worst_filter = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::vector<std::string_view> f = csv::split(rows[i + 1]);
    double mean_m = 0;
    for (int c = 1; c <= 4; ++c)
      mean_m += std::stod(std::string(f[static_cast<std::size_t>(c)])) / 400.0;
    EXPECT_EQ(number_after(out[i], "t_us"), std::stod(std::string(f[0])));
    EXPECT_NE(out[i].find("\"fit\":\"plane\",\"legs_used\":4"), std::string::npos) << out[i];
    const double h = number_after(out[i], "height_m", "ground");
    worst = std::max(worst, std::abs(h - (mean_m + 0.25)));
    worst_filter = std::max(worst_filter, std::abs(number_after(out[i], "height_m", "height") - h));
    EXPECT_NE(out[i].find("\"valid\":true"), std::string::npos);
  }
  EXPECT_LT(worst, 1e-9);
  // ... and the filter stays within a few centimetres of it, descending
  EXPECT_LT(worst_filter, 0.05);
  EXPECT_LT(number_after(out.back(), "rate_m_s"), -0.8);
}

TEST(CmdSonar, TextShowsEveryLegsStatusAndASummary) {
  // GIVEN a recording where rear_left freezes at 2.50 m while the others descend, and
  // front_left glitches once
  test::TempDir tmp;
  std::string csv = "t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n";
  for (int i = 0; i < 40; ++i) {
    const int c = 300 - 2 * i;
    const int glitch = i == 10 ? 650 : c;
    csv += std::to_string(1'000'000 + i * 50'000) + "," + std::to_string(c) + "," +
           std::to_string(c) + ",250," + std::to_string(glitch) + ",,,,\n";
  }
  test::write_file(tmp.file("adc.csv"), csv);
  // WHEN run in text mode
  const SonarRun r = run_sonar({"--config", config_path(), "--input", tmp.file("adc.csv")});
  ASSERT_EQ(r.code, 0) << r.err;
  // THEN the frozen leg turns stuck, the glitch is a spike, the fit degrades to 3 legs
  EXPECT_NE(r.out.find("rear_left 2.50 stuck"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("front_left 6.50 spike"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(plane, 3 legs)"), std::string::npos);
  EXPECT_NE(r.out.find("40 samples"), std::string::npos);
  EXPECT_NE(r.out.find("rear_left (channel 2): ok 20 stuck 20"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("front_left (channel 3): ok 39 spike 1"), std::string::npos) << r.out;
}

TEST(CmdSonar, ACsvConfigIsItsOwnRecordingAndMaxSamplesStops) {
  // GIVEN config/replay.xml, whose ADC is the sample recording
  // WHEN run without --input, for 5 samples
  const SonarRun r = run_sonar({"--config", config_path(), "--json", "--max-samples", "5"});
  // THEN the first 5 rows of the recording
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> out = lines_of(r.out);
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(number_after(out[0], "t_us"), 100000000);
}

TEST(CmdSonar, BadArgumentsAndInputs) {
  // GIVEN no config, an unknown option, a missing file, a malformed recording
  test::TempDir tmp;
  test::write_file(tmp.file("bad.csv"), "t_us,ch0\n1,2\n");
  // THEN usage errors (2) for the arguments, the missing file and the malformed one (bad input,
  // named with its line)
  EXPECT_EQ(run_sonar({}).code, 2);
  EXPECT_EQ(run_sonar({"--config", config_path(), "--bogus"}).code, 2);
  const SonarRun missing = run_sonar({"--config", config_path(), "--input", tmp.file("no.csv")});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no.csv"), std::string::npos);
  const SonarRun bad = run_sonar({"--config", config_path(), "--input", tmp.file("bad.csv")});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("bad.csv:1: "), std::string::npos) << bad.err;
}

TEST(CmdSonar, TheBinaryListsItAndItsHelpSaysLevel) {
  // GIVEN the built binary WHEN asked for help THEN the command is listed and assumes level
  const test::CommandResult list = test::run_command(test::binary_command() + " --help");
  EXPECT_NE(list.output.find("sonar"), std::string::npos);
  const test::CommandResult help = test::run_command(test::binary_command() + " sonar --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("LEVEL"), std::string::npos);
  const test::CommandResult run = test::run_command(test::binary_command() + " sonar --config " +
                                                    config_path() + " --max-samples 2");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("2 samples"), std::string::npos);
}

}  // namespace
}  // namespace vtol
