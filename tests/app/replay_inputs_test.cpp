// `vtolpilot replay` (and the commands that read recorded files) on flight directories written
// wrong in every way docs/replay-format.md rules out: each ends at once with exit code 2 and the
// FILE:LINE (or FILE and byte offset) of the problem, never spinning; a directory whose streams
// end at different times ends with the shortest.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace vtol {
namespace {

std::string config(const std::string& name) {
  return test::source_dir() + "/config/" + name;
}

// The sample flight copied into `dir`, to be broken there.
std::string copy_sample(const test::TempDir& dir) {
  const std::string to = dir.file("flight");
  std::filesystem::copy(test::data_dir() + "/flights/sample", to,
                        std::filesystem::copy_options::recursive);
  return to;
}

std::vector<std::string> lines_of(const std::string& path) {
  std::istringstream in(test::read_file(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void write_lines(const std::string& path, const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  test::write_file(path, text);
}

// Replaces field `field` (0-based) of line `line` (1-based) of a CSV file.
void set_field(const std::string& path, std::size_t line, std::size_t field,
               const std::string& value) {
  std::vector<std::string> lines = lines_of(path);
  std::vector<std::string> fields{""};
  for (const char c : lines.at(line - 1)) {  // empty fields kept, trailing ones too
    if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  fields.at(field) = value;
  std::string joined;
  for (std::size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
  lines.at(line - 1) = joined;
  write_lines(path, lines);
}

// The byte offset after the first `records` records of a tlog: each an 8-byte stamp and one
// MAVLink v2 frame (10-byte header, payload, 2-byte checksum, 13-byte signature when signed).
std::size_t after_records(const std::string& tlog, std::size_t records) {
  std::size_t at = 0;
  for (std::size_t i = 0; i < records && at + 11 < tlog.size(); ++i) {
    const std::size_t len = static_cast<unsigned char>(tlog[at + 9]);
    const bool signed_frame = (static_cast<unsigned char>(tlog[at + 10]) & 1) != 0;
    at += 8 + 12 + len + (signed_frame ? 13 : 0);
  }
  return at;
}

test::CommandResult replay(const std::string& flight) {
  // `timeout` only guards the test run: a replay that spins is the failure this file tests.
  return test::run_command("timeout 60 " + test::binary_command() + " replay --config " +
                           config("replay.xml") + " --flight " + flight);
}

struct BrokenFile {
  const char* name;
  std::function<void(const std::string& flight)> brake;
  const char* expected;  // in the message
};

class ReplayOfABrokenFlight : public ::testing::TestWithParam<BrokenFile> {};

TEST_P(ReplayOfABrokenFlight, ExitsTwoSayingWhere) {
  // GIVEN the sample flight with one file broken
  test::TempDir dir;
  const std::string flight = copy_sample(dir);
  GetParam().brake(flight);
  // WHEN replayed
  const test::CommandResult r = replay(flight);
  // THEN it stops at once with exit code 2, naming the file and where in it
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(GetParam().expected), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("ticks"), std::string::npos) << "the loop ran:\n" << r.output;
}

INSTANTIATE_TEST_SUITE_P(
    EveryRuleOfTheFormat, ReplayOfABrokenFlight,
    ::testing::Values(
        // frames/frames.csv
        BrokenFile{"TimeGoesBackOnce",
                   [](const std::string& f) {
                     // line 33 (frame 31) stamped before line 32, as the issue's flight was
                     set_field(f + "/frames/frames.csv", 33, 1, "102900000");
                   },
                   "frames.csv:33: t_us does not increase"},
        BrokenFile{
            "EqualTimes",
            [](const std::string& f) { set_field(f + "/frames/frames.csv", 3, 1, "100000000"); },
            "frames.csv:3: t_us does not increase"},
        BrokenFile{"IndexGoesBack",
                   [](const std::string& f) { set_field(f + "/frames/frames.csv", 5, 0, "1"); },
                   "frames.csv:5: index does not increase"},
        BrokenFile{"FramesHeader",
                   [](const std::string& f) {
                     std::vector<std::string> l = lines_of(f + "/frames/frames.csv");
                     l[0] = "index,time,file";
                     write_lines(f + "/frames/frames.csv", l);
                   },
                   "frames.csv:1: expected the header"},
        BrokenFile{"TimeNotANumber",
                   [](const std::string& f) { set_field(f + "/frames/frames.csv", 7, 1, "1e8"); },
                   "frames.csv:7: t_us is not an integer"},
        BrokenFile{"FieldMissing",
                   [](const std::string& f) {
                     std::vector<std::string> l = lines_of(f + "/frames/frames.csv");
                     l[9] = "8,100800000";
                     write_lines(f + "/frames/frames.csv", l);
                   },
                   "frames.csv:10: expected 3 fields"},
        BrokenFile{"FileNameEmpty",
                   [](const std::string& f) { set_field(f + "/frames/frames.csv", 4, 2, ""); },
                   "frames.csv:4: file is empty"},
        BrokenFile{"FramesCsvMissing",
                   [](const std::string& f) { std::filesystem::remove(f + "/frames/frames.csv"); },
                   "frames.csv"},
        // adc.csv
        BrokenFile{"AdcTimeGoesBack",
                   [](const std::string& f) { set_field(f + "/adc.csv", 6, 0, "100000000"); },
                   "adc.csv:6: t_us does not increase"},
        BrokenFile{"AdcCountOutOfRange",
                   [](const std::string& f) { set_field(f + "/adc.csv", 2, 1, "1024"); },
                   "adc.csv:2: "},
        BrokenFile{"AdcHeader",
                   [](const std::string& f) {
                     std::vector<std::string> l = lines_of(f + "/adc.csv");
                     l[0] = "t,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7";
                     write_lines(f + "/adc.csv", l);
                   },
                   "adc.csv:1: expected the header"},
        BrokenFile{"AdcMissing",
                   [](const std::string& f) { std::filesystem::remove(f + "/adc.csv"); },
                   "adc.csv"},
        // flight.tlog
        BrokenFile{"TlogNotATlog",
                   [](const std::string& f) {
                     std::string bytes = test::read_file(f + "/flight.tlog");
                     // text between records 100 and 101: no record starts there
                     bytes.insert(after_records(bytes, 100), "not a record");
                     test::write_file(f + "/flight.tlog", bytes);
                   },
                   "no MAVLink frame at offset"},
        BrokenFile{"TlogMissing",
                   [](const std::string& f) { std::filesystem::remove(f + "/flight.tlog"); },
                   "flight.tlog"},
        // flight.xml
        BrokenFile{"FormatVersion",
                   [](const std::string& f) {
                     test::write_file(f + "/flight.xml",
                                      "<flight format_version=\"2\" epoch_offset_us=\"0\" "
                                      "producer=\"x\" source=\"record\"/>\n");
                   },
                   "flight.xml: format version 2"},
        BrokenFile{"FlightXmlMissing",
                   [](const std::string& f) { std::filesystem::remove(f + "/flight.xml"); },
                   "not a flight directory"}),
    [](const ::testing::TestParamInfo<BrokenFile>& info) { return info.param.name; });

// How many ticks the replay ran, from its summary line "vtolpilot replay: N ticks, …".
int ticks_of(const std::string& output) {
  const std::size_t at = output.find("vtolpilot replay: ");
  if (at == std::string::npos) return -1;
  return std::stoi(output.substr(at + 18));
}

TEST(ReplayOfAShortStream, EndsWithTheShortestStream) {
  // GIVEN the sample flight (41 frames over 4 s) replayed whole
  test::TempDir dir;
  const std::string flight = copy_sample(dir);
  const test::CommandResult whole = replay(flight);
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  const int all_ticks = ticks_of(whole.output);
  ASSERT_GE(all_ticks, 41) << whole.output;
  EXPECT_NE(whole.output.find("stopped: end of recording"), std::string::npos) << whole.output;

  // WHEN its ADC recording stops after the first half
  std::vector<std::string> adc = lines_of(flight + "/adc.csv");
  adc.resize(1 + (adc.size() - 1) / 2);
  write_lines(flight + "/adc.csv", adc);
  const test::CommandResult short_adc = replay(flight);
  // THEN the replay ends there, as at the end of a recording, not later with a dead ADC
  ASSERT_EQ(short_adc.exit_code, 0) << short_adc.output;
  EXPECT_NE(short_adc.output.find("stopped: end of recording"), std::string::npos);
  const int ticks = ticks_of(short_adc.output);
  EXPECT_GT(ticks, all_ticks / 3) << short_adc.output;
  EXPECT_LT(ticks, 2 * all_ticks / 3) << short_adc.output;
}

TEST(ReplayOfAShortStream, EndsWithTheTlog) {
  // GIVEN the sample flight whose tlog was cut after its first tenth (a whole number of records)
  test::TempDir dir;
  const std::string flight = copy_sample(dir);
  const std::string bytes = test::read_file(flight + "/flight.tlog");
  test::write_file(flight + "/flight.tlog", bytes.substr(0, after_records(bytes, 44)));
  // WHEN replayed
  const test::CommandResult r = replay(flight);
  // THEN it ends early, at the end of the link's recording
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("stopped: end of recording"), std::string::npos) << r.output;
  EXPECT_LT(ticks_of(r.output), 20) << r.output;
  EXPECT_GT(ticks_of(r.output), 0) << r.output;
}

TEST(RecordedFileCommands, ExitTwoWithTheLineOnAMalformedFile) {
  // GIVEN a frames.csv whose time goes back at line 33 and an adc.csv whose time repeats
  test::TempDir dir;
  const std::string flight = copy_sample(dir);
  set_field(flight + "/frames/frames.csv", 33, 1, "102900000");
  set_field(flight + "/adc.csv", 6, 0, "100000000");
  // WHEN detect, flow and sonar read them THEN each exits 2 naming the file and line
  for (const char* command : {"detect", "flow"}) {
    const test::CommandResult r =
        test::run_command("timeout 60 " + test::binary_command() + " " + command + " --config " +
                          config("replay.xml") + " --input " + flight + "/frames");
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.output;
    EXPECT_NE(r.output.find("frames.csv:33: t_us does not increase"), std::string::npos)
        << command << ": " << r.output;
  }
  const test::CommandResult r =
      test::run_command("timeout 60 " + test::binary_command() + " sonar --config " +
                        config("replay.xml") + " --input " + flight + "/adc.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("adc.csv:6: t_us does not increase"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace vtol
