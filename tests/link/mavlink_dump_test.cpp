// `vtolpilot mavlink dump`: the sample flight's tlog, a tlog of every message with unknown,
// damaged, signed, v1 and cut-off records, a file that is not a tlog, and bad arguments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "link/mavlink_test_support.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace vtol::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// stdout only (the summary goes to stderr).
vtol::test::CommandResult dump(const std::string& args) {
  return vtol::test::run_command("(" + vtol::test::binary_command() + " mavlink dump " + args +
                                 " 2>/dev/null)");
}

vtol::test::CommandResult dump_stderr(const std::string& args) {
  return vtol::test::run_command("(" + vtol::test::binary_command() + " mavlink dump " + args +
                                 " >/dev/null)");
}

// The number after "key": in a JSON line (our own output: flat, no spaces).
std::string json_value(const std::string& line, const std::string& key) {
  const std::string tag = "\"" + key + "\":";
  const std::size_t at = line.find(tag);
  if (at == std::string::npos) return "";
  const std::size_t from = at + tag.size();
  const std::size_t to = line.find_first_of(",}", from);
  return line.substr(from, to - from);
}

TEST(MavlinkDump, SampleFlightOneLinePerRecordWithItsFields) {
  // GIVEN the sample flight's tlog, read record by record
  const std::string tlog = vtol::test::data_dir() + "/flights/sample/flight.tlog";
  Expected<TlogReader> reader = TlogReader::open(tlog);
  ASSERT_TRUE(reader.has_value());
  std::vector<TlogEntry> entries;
  while (auto e = reader->next_entry()) entries.push_back(*e);
  ASSERT_FALSE(entries.empty());
  // WHEN dumped as JSON and as text
  const auto json = dump(tlog + " --json");
  const auto text = dump(tlog);
  // THEN both succeed with one line per record, in order
  ASSERT_EQ(json.exit_code, 0) << json.output;
  ASSERT_EQ(text.exit_code, 0) << text.output;
  const std::vector<std::string> jl = lines_of(json.output);
  const std::vector<std::string> tl = lines_of(text.output);
  ASSERT_EQ(jl.size(), entries.size());
  ASSERT_EQ(tl.size(), entries.size());
  std::size_t attitudes = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Frame& f = entries[i].frame;
    const std::string name = find_message(f.message_id)->name;
    SCOPED_TRACE("record " + std::to_string(i) + " " + name);
    // each with the record's time, sender, sequence and message
    EXPECT_EQ(json_value(jl[i], "t_us"), std::to_string(entries[i].t_epoch_us));
    EXPECT_EQ(json_value(jl[i], "sys"), std::to_string(f.system_id));
    EXPECT_EQ(json_value(jl[i], "comp"), std::to_string(f.component_id));
    EXPECT_EQ(json_value(jl[i], "seq"), std::to_string(f.seq));
    EXPECT_EQ(json_value(jl[i], "name"), "\"" + name + "\"");
    EXPECT_EQ(json_value(jl[i], "status"), "\"ok\"");
    EXPECT_NE(
        tl[i].find(" " + std::to_string(f.system_id) + "/" + std::to_string(f.component_id) + " "),
        std::string::npos);
    EXPECT_NE(tl[i].find(" " + name + " "), std::string::npos) << tl[i];
    // and its field values: the shortest text that reads back as the same float
    if (auto at = unpack_attitude(f)) {
      ++attitudes;
      EXPECT_EQ(std::strtof(json_value(jl[i], "pitch").c_str(), nullptr), at->pitch_rad);
      EXPECT_EQ(std::strtof(json_value(jl[i], "yawspeed").c_str(), nullptr), at->yawspeed_rad_s);
      EXPECT_EQ(json_value(jl[i], "time_boot_ms"), std::to_string(at->time_boot_ms));
    }
  }
  EXPECT_GT(attitudes, 0u);
  // AND the summary on stderr counts them
  const auto summary = dump_stderr(tlog);
  EXPECT_NE(summary.output.find(std::to_string(entries.size()) + " records, " +
                                std::to_string(entries.size()) + " decoded"),
            std::string::npos)
      << summary.output;
}

// A tlog of every sample message, then the odd records a dump must still show.
std::string odd_tlog(const vtol::test::TempDir& dir, std::size_t& samples) {
  const std::string path = dir.file("odd.tlog");
  Expected<TlogWriter> w = TlogWriter::open(path);
  EXPECT_TRUE(w.has_value());
  Encoder fc(1, 1);
  TimeUs t = 1700000000000000;
  const std::vector<test::Sample> all = test::sample_messages();
  samples = all.size();
  for (const test::Sample& s : all)
    EXPECT_TRUE(w->write(t += 100000, fc.encode(s.id, s.payload)).has_value());
  // unknown id 24 (GPS_RAW_INT) from 3/4
  Bytes unknown = {kMagicV2, 3, 0, 0, 9, 3, 4, 24, 0, 0, 1, 2, 3, 0xAA, 0xBB};
  EXPECT_TRUE(w->write(t += 1, unknown).has_value());
  // a heartbeat with a damaged checksum
  Bytes damaged = fc.encode(kMsgIdHeartbeat, pack(Heartbeat{}));
  damaged.back() ^= 0xFF;
  EXPECT_TRUE(w->write(t += 1, damaged).has_value());
  // a signed heartbeat
  const Bytes signed_hb =
      test::hand_v2(0, 1, 1, kMsgIdHeartbeat, pack(Heartbeat{}), 50, kIncompatFlagSigned);
  EXPECT_TRUE(w->write(t += 1, signed_hb).has_value());
  // a v1 ATTITUDE with NaN and infinity
  Attitude at;
  at.roll_rad = std::numeric_limits<float>::quiet_NaN();
  at.pitch_rad = -std::numeric_limits<float>::infinity();
  at.yaw_rad = 0.25f;
  const Bytes v1 = test::hand_v1(5, 1, 1, kMsgIdAttitude, pack(at), 39);
  EXPECT_TRUE(w->write(t += 1, v1).has_value());
  EXPECT_TRUE(w->close().has_value());
  // a record cut off by a killed writer
  std::string bytes = vtol::test::read_file(path);
  const Bytes last = fc.encode(kMsgIdHeartbeat, pack(Heartbeat{}));
  bytes += std::string(8, '\0') + std::string(last.begin(), last.begin() + 5);
  vtol::test::write_file(path, bytes);
  return path;
}

TEST(MavlinkDump, ShowsUnknownDamagedSignedAndV1RecordsAndToleratesACutOffEnd) {
  // GIVEN a tlog of every message followed by unknown, damaged, signed and v1 records and a
  // cut-off last record
  vtol::test::TempDir dir;
  std::size_t samples = 0;
  const std::string tlog = odd_tlog(dir, samples);
  // WHEN dumped
  const auto json = dump(tlog + " --json");
  const auto text = dump(tlog);
  const auto summary = dump_stderr(tlog);
  // THEN it succeeds with a line for every whole record
  ASSERT_EQ(json.exit_code, 0) << json.output;
  const std::vector<std::string> jl = lines_of(json.output);
  const std::vector<std::string> tl = lines_of(text.output);
  ASSERT_EQ(jl.size(), samples + 4);
  ASSERT_EQ(tl.size(), samples + 4);
  // every known message with its name and every field of the table
  for (std::size_t i = 0; i < samples; ++i) {
    const std::string id = json_value(jl[i], "id");
    const MessageInfo* info = find_message(static_cast<std::uint32_t>(std::stoul(id)));
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(json_value(jl[i], "status"), "\"ok\"");
    for (const FieldInfo& f : info->fields) {
      EXPECT_NE(jl[i].find("\"" + std::string(f.name) + "\":"), std::string::npos)
          << info->name << "." << f.name;
      EXPECT_NE(tl[i].find(" " + std::string(f.name) + "="), std::string::npos)
          << info->name << "." << f.name;
    }
  }
  // the unknown id by its number, the damaged frame by what is wrong, the signed one marked
  EXPECT_EQ(json_value(jl[samples], "id"), "24");
  EXPECT_EQ(json_value(jl[samples], "name"), "null");
  EXPECT_EQ(json_value(jl[samples], "status"), "\"unknown-id\"");
  EXPECT_EQ(json_value(jl[samples], "sys"), "3");
  EXPECT_NE(tl[samples].find("3/4 seq 9 #24 (unknown-id, 15 bytes)"), std::string::npos)
      << tl[samples];
  EXPECT_EQ(json_value(jl[samples + 1], "status"), "\"crc-error\"");
  EXPECT_NE(tl[samples + 1].find("HEARTBEAT (crc-error"), std::string::npos) << tl[samples + 1];
  EXPECT_EQ(json_value(jl[samples + 2], "status"), "\"ok\"");
  EXPECT_EQ(json_value(jl[samples + 2], "signed"), "true");
  EXPECT_EQ(json_value(jl[samples + 1], "signed"), "false");
  EXPECT_NE(tl[samples + 2].find("seq 0 signed HEARTBEAT"), std::string::npos) << tl[samples + 2];
  // the v1 frame marked, NaN and infinity as null in JSON and spelled out in text
  EXPECT_EQ(json_value(jl[samples + 3], "v"), "1");
  EXPECT_EQ(json_value(jl[samples + 3], "roll"), "null");
  EXPECT_EQ(json_value(jl[samples + 3], "pitch"), "null");
  EXPECT_EQ(json_value(jl[samples + 3], "yaw"), "0.25");
  EXPECT_NE(tl[samples + 3].find(" v1 ATTITUDE"), std::string::npos) << tl[samples + 3];
  EXPECT_NE(tl[samples + 3].find("roll=nan pitch=-inf yaw=0.25"), std::string::npos);
  // text fields quoted, arrays bracketed
  const std::string st = *std::find_if(tl.begin(), tl.end(), [](const std::string& l) {
    return l.find("STATUSTEXT") != std::string::npos;
  });
  EXPECT_NE(st.find("text=\"vtolpilot: state engaged"), std::string::npos) << st;
  const std::string ds = *std::find_if(jl.begin(), jl.end(), [](const std::string& l) {
    return l.find("\"signal_quality\":100") != std::string::npos;
  });
  EXPECT_NE(ds.find("\"quaternion\":[0.70710677,0,-0.70710677,0]"), std::string::npos) << ds;
  // AND the summary counts each kind and notes the cut-off record
  EXPECT_NE(
      summary.output.find(std::to_string(samples + 4) + " records, " + std::to_string(samples + 2) +
                          " decoded (1 signed), 1 unknown id, 1 damaged "
                          "or rejected; the last record is "
                          "cut off"),
      std::string::npos)
      << summary.output;
}

TEST(MavlinkDump, AFileThatIsNotATlogFailsAfterWhatItCouldRead) {
  // GIVEN a tlog with one good record and then bytes that are not a record
  vtol::test::TempDir dir;
  const std::string path = dir.file("bad.tlog");
  {
    Expected<TlogWriter> w = TlogWriter::open(path);
    ASSERT_TRUE(w.has_value());
    Encoder e(1, 1);
    ASSERT_TRUE(w->write(1000, e.encode(kMsgIdHeartbeat, pack(Heartbeat{}))).has_value());
  }
  vtol::test::write_file(path, vtol::test::read_file(path) + "this is no tlog record at all");
  // WHEN dumped; THEN the good record is shown and the exit status is 1, naming the offset
  const auto r = dump(path);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines_of(r.output).size(), 1u) << r.output;
  const auto err = dump_stderr(path);
  EXPECT_NE(err.output.find("no MAVLink frame at offset"), std::string::npos) << err.output;
}

TEST(MavlinkDump, BadArgumentsExitTwoWithOneLine) {
  const std::string bin = vtol::test::binary_command();
  for (const char* args : {"", "dump", "frobnicate x.tlog", "dump --json", "dump x.tlog --yaml",
                           "dump /nonexistent/flight.tlog"}) {
    const auto r = vtol::test::run_command(bin + " mavlink " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << ": " << r.output;
  }
  const auto help = vtol::test::run_command(bin + " mavlink --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("usage: vtolpilot mavlink dump FILE.tlog [--json]"),
            std::string::npos);
}

}  // namespace
}  // namespace vtol::mavlink
