// Interoperability with an independent MAVLink implementation, the npm package node-mavlink
// (tools/interop/mavlink_interop.js drives it): frames it produces decode here to the values it
// was given, frames we produce decode there to ours, byte-identical where both trim alike, with
// no CRC error; its signed frames are taken and marked without a key; `vtolpilot mavlink dump`
// agrees with its decoding of a tlog, and a replayed flight's tlog has no CRC error for it.
// Signing both ways (tests/interop/mavlink_signing.js): frames it signs verify here (and a
// replay or another key is refused), frames we sign verify there, with a key made from a
// passphrase the way Mission Planner and node-mavlink make it (SHA-256 of the text).
//
// node-mavlink is found in $VTOL_NODE_MODULES, else in <build>/interop/node_modules, where
// tools/test.sh installs it (tools/interop/install.sh). Missing, these tests FAIL; set
// VTOL_INTEROP_SKIP=1 to skip them instead (by hand, on a machine without Node.js).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "link/mavlink_test_support.hpp"
#include "support/test_support.hpp"
#include "vtolpilot/link/fc_link.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/link/mavlink_signing.hpp"
#include "vtolpilot/link/sha256.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace vtol::mavlink {
namespace {

namespace fs = std::filesystem;
using test::Bytes;
using test::NamedValues;
using test::Sample;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Where node-mavlink is, or why it cannot be used.
struct NodeSetup {
  std::string modules;  // a node_modules directory holding node-mavlink
  std::string problem;  // empty when usable
};

NodeSetup find_node_mavlink() {
  NodeSetup s;
  const char* env = std::getenv("VTOL_NODE_MODULES");
  s.modules = env != nullptr && *env != '\0'
                  ? std::string(env)
                  : (fs::path(vtol::test::binary_path()).parent_path() / "interop" / "node_modules")
                        .string();
  if (vtol::test::run_command("node --version").exit_code != 0) {
    s.problem = "Node.js ('node') is not on PATH";
  } else if (!fs::exists(fs::path(s.modules) / "node-mavlink" / "package.json")) {
    s.problem = "node-mavlink is not installed in " + s.modules +
                " (tools/interop/install.sh DIR installs it into DIR/node_modules)";
  }
  return s;
}

// Fails the test (or skips it under VTOL_INTEROP_SKIP=1) when node-mavlink is not there.
#define REQUIRE_NODE_MAVLINK(setup)                                                     \
  do {                                                                                  \
    if (!(setup).problem.empty()) {                                                     \
      const char* skip = std::getenv("VTOL_INTEROP_SKIP");                              \
      if (skip != nullptr && std::string(skip) == "1") GTEST_SKIP() << (setup).problem; \
      FAIL() << (setup).problem << "; set VTOL_INTEROP_SKIP=1 to skip these tests";     \
    }                                                                                   \
  } while (0)

// Runs a node script of the source tree (default: the codec's) with node-mavlink on its path.
vtol::test::CommandResult run_node(const NodeSetup& setup, const std::string& args,
                                   const std::string& script = "tools/interop/mavlink_interop.js") {
  return vtol::test::run_command("NODE_PATH=" + shell_quote(setup.modules) + " node " +
                                 shell_quote(vtol::test::source_dir() + "/" + script) + " " + args);
}

void write_bytes(const std::string& path, const Bytes& bytes) {
  vtol::test::write_file(path, std::string(bytes.begin(), bytes.end()));
}

Bytes read_bytes(const std::string& path) {
  const std::string s = vtol::test::read_file(path);
  return Bytes(s.begin(), s.end());
}

// One `frame ...` line of mavlink_interop.js decode.
struct NodeFrame {
  std::map<std::string, std::string> header;  // id sys comp seq v incompat plen signed
  NamedValues fields;
};

struct NodeDecode {
  std::vector<NodeFrame> frames;
  std::map<std::string, std::string> summary;  // valid crc_errors unknown
};

std::pair<std::string, std::string> key_value(const std::string& token) {
  const std::size_t eq = token.find('=');
  if (eq == std::string::npos) return {token, ""};
  return {token.substr(0, eq), token.substr(eq + 1)};
}

NodeDecode parse_decode(const std::string& output) {
  NodeDecode d;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream tokens(line);
    std::string kind;
    tokens >> kind;
    std::string token;
    if (kind == "frame") {
      NodeFrame f;
      bool in_fields = false;
      while (tokens >> token) {
        if (token == "|") {
          in_fields = true;
        } else if (in_fields) {
          f.fields.push_back(key_value(token));
        } else {
          f.header.insert(key_value(token));
        }
      }
      d.frames.push_back(f);
    } else if (kind == "summary") {
      while (tokens >> token) d.summary.insert(key_value(token));
    }
  }
  return d;
}

std::map<std::string, std::string> as_map(const NamedValues& v) {
  return std::map<std::string, std::string>(v.begin(), v.end());
}

// The spec mavlink_interop.js encode reads.
std::string spec_json(const std::vector<Sample>& samples, int version, std::uint8_t sys,
                      std::uint8_t comp, bool sign_all) {
  std::string json = "[";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (i > 0) json += ",\n";
    json += "{\"id\":" + std::to_string(samples[i].id) + ",\"sys\":" + std::to_string(sys) +
            ",\"comp\":" + std::to_string(comp) + ",\"seq\":" + std::to_string(i % 256) +
            ",\"version\":" + std::to_string(version) +
            ",\"signed\":" + (sign_all ? "true" : "false") + ",\"fields\":{";
    for (std::size_t k = 0; k < samples[i].fields.size(); ++k) {
      if (k > 0) json += ",";
      json += "\"" + samples[i].fields[k].first + "\":\"" + samples[i].fields[k].second + "\"";
    }
    json += "}}";
  }
  return json + "]\n";
}

// The frames node-mavlink encodes for a spec, written to dir/NAME.json and dir/NAME.bin.
Bytes node_encode(const NodeSetup& node, const vtol::test::TempDir& dir, const std::string& name,
                  const std::string& spec) {
  vtol::test::write_file(dir.file(name + ".json"), spec);
  const auto r = run_node(node, "encode " + shell_quote(dir.file(name + ".json")) + " " +
                                    shell_quote(dir.file(name + ".bin")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.exit_code == 0 ? read_bytes(dir.file(name + ".bin")) : Bytes{};
}

std::string message_name(std::uint32_t id) {
  const MessageInfo* info = find_message(id);
  return info != nullptr ? info->name : std::to_string(id);
}

TEST(NodeMavlink, DecodesEveryMessageWeEncodeToIdenticalFields) {
  const NodeSetup node = find_node_mavlink();
  REQUIRE_NODE_MAVLINK(node);
  // GIVEN every sample message encoded by our encoder, as the daemon sends them
  vtol::test::TempDir dir;
  const std::vector<Sample> samples = test::sample_messages();
  Encoder encoder(42, kMavCompIdOnboardComputer);
  Bytes stream;
  std::vector<Bytes> sent;
  for (const Sample& s : samples) {
    sent.push_back(encoder.encode(s.id, s.payload));
    stream.insert(stream.end(), sent.back().begin(), sent.back().end());
  }
  write_bytes(dir.file("ours.bin"), stream);
  // WHEN node-mavlink decodes the stream
  const auto r = run_node(node, "decode " + shell_quote(dir.file("ours.bin")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const NodeDecode d = parse_decode(r.output);
  // THEN it finds every frame with no CRC error, each with our header and every field equal
  EXPECT_EQ(d.summary.at("crc_errors"), "0") << r.output;
  EXPECT_EQ(d.summary.at("unknown"), "0");
  EXPECT_EQ(d.summary.at("valid"), std::to_string(samples.size()));
  ASSERT_EQ(d.frames.size(), samples.size()) << r.output;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    SCOPED_TRACE(message_name(samples[i].id));
    const NodeFrame& f = d.frames[i];
    EXPECT_EQ(f.header.at("id"), std::to_string(samples[i].id));
    EXPECT_EQ(f.header.at("sys"), "42");
    EXPECT_EQ(f.header.at("comp"), std::to_string(kMavCompIdOnboardComputer));
    EXPECT_EQ(f.header.at("seq"), std::to_string(i));
    EXPECT_EQ(f.header.at("v"), "2");
    EXPECT_EQ(f.header.at("plen"), std::to_string(sent[i][1]));  // our trimmed length
    EXPECT_EQ(f.fields.size(), samples[i].fields.size());
    EXPECT_EQ(as_map(f.fields), as_map(samples[i].fields));
  }
}

TEST(NodeMavlink, FramesItEncodesDecodeHereToTheValuesItWasGiven) {
  const NodeSetup node = find_node_mavlink();
  REQUIRE_NODE_MAVLINK(node);
  // GIVEN node-mavlink encoding every sample message from its field values, as MAVLink 2 and
  // (those with an 8-bit id) as MAVLink 1 frames
  vtol::test::TempDir dir;
  const std::vector<Sample> samples = test::sample_messages();
  std::vector<Sample> v1_samples;
  for (const Sample& s : samples) {
    if (s.id <= 255) v1_samples.push_back(s);
  }
  Bytes stream = node_encode(node, dir, "v2", spec_json(samples, 2, 1, 1, false));
  const Bytes v1 = node_encode(node, dir, "v1", spec_json(v1_samples, 1, 1, 1, false));
  ASSERT_FALSE(stream.empty() || v1.empty());
  // WHEN our parser reads its frames, v2 then v1, in uneven chunks
  stream.insert(stream.end(), v1.begin(), v1.end());
  Parser parser;
  std::vector<Frame> frames;
  for (std::size_t at = 0; at < stream.size(); at += 7) {
    parser.push(stream.data() + at, std::min<std::size_t>(7, stream.size() - at), frames);
  }
  // THEN every frame is found with no error, with node-mavlink's header and every field equal
  // to the value it was given; its v2 frames are byte for byte what our encoder sends
  ASSERT_EQ(frames.size(), samples.size() + v1_samples.size());
  EXPECT_EQ(parser.stats().crc_errors, 0u);
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);
  Encoder ours(1, 1);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const bool v2 = i < samples.size();
    const std::size_t k = v2 ? i : i - samples.size();
    const Sample& s = v2 ? samples[k] : v1_samples[k];
    SCOPED_TRACE(message_name(s.id) + (v2 ? " v2" : " v1"));
    EXPECT_EQ(frames[i].message_id, s.id);
    EXPECT_EQ(frames[i].v2, v2);
    EXPECT_EQ(frames[i].seq, k);
    EXPECT_EQ(frames[i].system_id, 1);
    EXPECT_EQ(frames[i].component_id, 1);
    EXPECT_EQ(test::fields_of_frame(frames[i]), s.fields);
    if (v2) {
      EXPECT_EQ(frames[i].raw, ours.encode(s.id, s.payload));
    }
  }
}

TEST(NodeMavlink, ItsSignedFramesAreTakenAndMarkedWithoutAKey) {
  const NodeSetup node = find_node_mavlink();
  REQUIRE_NODE_MAVLINK(node);
  // GIVEN node-mavlink frames signed with a key we do not have, among unsigned ones
  vtol::test::TempDir dir;
  const std::vector<Sample> samples = test::sample_messages();
  const std::vector<Sample> two(samples.begin(), samples.begin() + 2);
  Bytes stream = node_encode(node, dir, "signed", spec_json(two, 2, 1, 1, true));
  const Bytes plain = node_encode(node, dir, "plain", spec_json(two, 2, 1, 1, false));
  ASSERT_FALSE(stream.empty() || plain.empty());
  stream.insert(stream.end(), plain.begin(), plain.end());
  // (node-mavlink itself sees them as signed)
  write_bytes(dir.file("all.bin"), stream);
  const NodeDecode d =
      parse_decode(run_node(node, "decode " + shell_quote(dir.file("all.bin"))).output);
  ASSERT_EQ(d.frames.size(), 4u);
  EXPECT_EQ(d.frames[0].header.at("signed"), "1");
  EXPECT_EQ(d.frames[2].header.at("signed"), "0");
  // WHEN our parser reads them
  Parser parser;
  std::vector<Frame> frames;
  parser.push(stream.data(), stream.size(), frames);
  // THEN all four are delivered, the first two marked signed (signatures are not checked)
  EXPECT_EQ(parser.stats().signed_frames, 2u);
  EXPECT_EQ(parser.stats().rejected_incompat, 0u);
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);
  EXPECT_EQ(parser.stats().crc_errors, 0u);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_TRUE(frames[0].is_signed());
  EXPECT_TRUE(frames[1].is_signed());
  EXPECT_FALSE(frames[2].is_signed());
  EXPECT_FALSE(frames[3].is_signed());
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(test::fields_of_frame(frames[i]), two[i % 2].fields) << "frame " << i;
  }
}

// `vtolpilot mavlink dump --json` of a tlog against node-mavlink's decoding of it.
vtol::test::CommandResult check_dump(const NodeSetup& node, const std::string& tlog,
                                     const std::string& dump_path) {
  // (In a subshell: run_command sends stderr, with the dump's summary, to its own output.)
  const auto dump =
      vtol::test::run_command("(" + vtol::test::binary_command() + " mavlink dump " +
                              shell_quote(tlog) + " --json > " + shell_quote(dump_path) + ")");
  EXPECT_EQ(dump.exit_code, 0) << dump.output;
  return run_node(node, "check-dump " + shell_quote(tlog) + " " + shell_quote(dump_path));
}

TEST(NodeMavlink, DumpOfATlogOfEveryMessageMatchesItsDecoding) {
  const NodeSetup node = find_node_mavlink();
  REQUIRE_NODE_MAVLINK(node);
  // GIVEN a tlog holding every sample message from two senders
  vtol::test::TempDir dir;
  Expected<TlogWriter> writer = TlogWriter::open(dir.file("all.tlog"));
  ASSERT_TRUE(writer.has_value());
  Encoder fc(1, 1);
  Encoder us(42, kMavCompIdOnboardComputer);
  TimeUs t_us = 1700000000000000;
  for (const Sample& s : test::sample_messages()) {
    ASSERT_TRUE(writer->write(t_us += 12345, fc.encode(s.id, s.payload)).has_value());
    ASSERT_TRUE(writer->write(t_us += 1001, us.encode(s.id, s.payload)).has_value());
  }
  ASSERT_TRUE(writer->close().has_value());
  // WHEN dumped by vtolpilot and compared by node-mavlink
  const auto r = check_dump(node, dir.file("all.tlog"), dir.file("dump.jsonl"));
  // THEN every record, its time and every field agree, with no CRC error
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("records=" + std::to_string(2 * test::sample_messages().size()) +
                          " mismatches=0 crc_errors=0"),
            std::string::npos)
      << r.output;
}

std::uint64_t tlog_records(const std::string& path) {
  Expected<TlogReader> reader = TlogReader::open(path);
  if (!reader) return 0;
  std::uint64_t n = 0;
  while (reader->next_entry()) ++n;
  return n;
}

TEST(NodeMavlink, AReplayedFlightsTlogHasNoCrcErrorForIt) {
  const NodeSetup node = find_node_mavlink();
  REQUIRE_NODE_MAVLINK(node);
  // GIVEN the sample flight replayed through the loop, which writes every byte in and out
  vtol::test::TempDir dir;
  const auto replay = vtol::test::run_command(
      vtol::test::binary_command() + " replay --config " +
      shell_quote(vtol::test::source_dir() + "/config/replay.xml") + " --flight " +
      shell_quote(vtol::test::data_dir() + "/flights/sample") + " --out " +
      shell_quote(dir.file("out")));
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  const std::string tlog = dir.file("out/flight.tlog");
  const std::uint64_t records = tlog_records(tlog);
  ASSERT_GT(records, 0u);
  // WHEN node-mavlink reads the tlog
  const auto r = run_node(node, "decode " + shell_quote(tlog) + " --tlog");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const NodeDecode d = parse_decode(r.output);
  // THEN it finds every record as a valid frame: not a single CRC error
  EXPECT_EQ(d.summary.at("crc_errors"), "0") << r.output;
  EXPECT_EQ(d.summary.at("valid"), std::to_string(records));
  // AND our dump of it agrees with node-mavlink's decoding, field for field
  const auto check = check_dump(node, tlog, dir.file("dump.jsonl"));
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("mismatches=0 crc_errors=0"), std::string::npos) << check.output;
}

// ---- Signing ---------------------------------------------------------------------------------

constexpr const char* kSigningScript = "tests/interop/mavlink_signing.js";
constexpr const char* kPassphrase = "vtolpilot interop";
constexpr TimeUs kUnix2025Us = 1'735'689'600LL * kUsPerSecond;  // 2025-01-01 00:00:00 UTC

// Our key from a passphrase, hashed by our SHA-256 (node-mavlink hashes it with OpenSSL's).
SecretKey passphrase_key(const std::string& text) {
  return sha256(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

std::string hex_key(const SecretKey& key) {
  std::string out = "hex:";
  char b[3];
  for (std::uint8_t v : key) {
    std::snprintf(b, sizeof b, "%02x", v);
    out += b;
  }
  return out;
}

// A companion that requires signing, keyed with the passphrase, its Unix clock at *unix_now_us.
FcLink requiring_link(const TimeUs* unix_now_us) {
  MavlinkOptions options;
  options.signing.mode = "require";
  return FcLink(options,
                Signing(SigningMode::kRequire, SigningKey{passphrase_key(kPassphrase), 0}, 0, {}),
                [unix_now_us] { return *unix_now_us; });
}

Bytes node_signed(const NodeSetup& node, const vtol::test::TempDir& dir, const std::string& key,
                  const std::string& name) {
  const std::string out = dir.file(name + ".bin");
  const auto r = run_node(node,
                          "sign " + shell_quote(key) + " 5 " + std::to_string(kUnix2025Us / 1000) +
                              " " + shell_quote(out),
                          kSigningScript);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.exit_code == 0 ? read_bytes(out) : Bytes{};
}

TEST(NodeMavlinkSigning, FramesItSignsVerifyHereAndAReplayDoesNot) {
  const NodeSetup node = find_node_mavlink();
  REQUIRE_NODE_MAVLINK(node);
  vtol::test::TempDir dir;
  // GIVEN node-mavlink's HEARTBEAT (FC 1/1) and NAV_LAND (ground station 255/190 to us),
  // signed on link 5 at 2025-01-01 with the passphrase's key
  const Bytes frames = node_signed(node, dir, std::string("pass:") + kPassphrase, "signed");
  ASSERT_FALSE(frames.empty());
  TimeUs unix_now_us = kUnix2025Us + 500'000;
  FcLink link = requiring_link(&unix_now_us);
  // WHEN our companion, requiring signing with the same passphrase's key, receives them
  link.receive(frames, 1'000);
  // THEN both verify: the FC is heard and the command is taken, with node's link id and time
  EXPECT_EQ(link.signing().counters().accepted_signed, 2u);
  EXPECT_EQ(link.signing().counters().refused(), 0u);
  EXPECT_TRUE(link.fc_heartbeat());
  EXPECT_EQ(link.take_companion_commands().size(), 1u);
  // AND the same bytes again are replays, refused
  link.receive(frames, 2'000);
  EXPECT_EQ(link.signing().counters().replayed, 2u);
  EXPECT_TRUE(link.take_companion_commands().empty());
  // AND frames it signs with another passphrase are refused as badly signed
  link.receive(node_signed(node, dir, "pass:another passphrase", "other"), 3'000);
  EXPECT_EQ(link.signing().counters().bad_signature, 2u);
  EXPECT_TRUE(link.take_companion_commands().empty());
}

struct NodeVerified {
  std::string link, timestamp, matches;
};

std::vector<NodeVerified> node_verify(const NodeSetup& node, const std::string& key,
                                      const std::string& path) {
  const auto r =
      run_node(node, "verify " + shell_quote(key) + " " + shell_quote(path), kSigningScript);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::vector<NodeVerified> out;
  for (const NodeFrame& f : parse_decode(r.output).frames) {
    EXPECT_EQ(f.header.at("signed"), "1");
    out.push_back({f.header.at("link"), f.header.at("timestamp"), f.header.at("matches")});
  }
  return out;
}

TEST(NodeMavlinkSigning, FramesWeSignVerifyThere) {
  const NodeSetup node = find_node_mavlink();
  REQUIRE_NODE_MAVLINK(node);
  vtol::test::TempDir dir;
  // GIVEN our companion signing on link 9 with a key, sending a HEARTBEAT, a STATUSTEXT, an
  // arm COMMAND_LONG and a second HEARTBEAT, in two polls a second apart
  const SecretKey key = passphrase_key("our key");
  TimeUs unix_now_us = kUnix2025Us;
  MavlinkOptions options;
  options.signing.mode = "sign";
  FcLink link(options, Signing(SigningMode::kSign, SigningKey{key, 0}, 9, {}),
              [&unix_now_us] { return unix_now_us; });
  link.queue_statustext(6, "signed text");
  link.arm(true);
  std::vector<Bytes> sent = link.poll(0, kMavStateStandby);
  unix_now_us += kUsPerSecond;
  for (const Bytes& f : link.poll(kUsPerSecond, kMavStateStandby)) sent.push_back(f);
  Bytes stream;
  for (const Bytes& f : sent) stream.insert(stream.end(), f.begin(), f.end());
  write_bytes(dir.file("ours.bin"), stream);
  // WHEN node-mavlink checks them with the key
  const std::vector<NodeVerified> good = node_verify(node, hex_key(key), dir.file("ours.bin"));
  // THEN every frame's signature matches, with our link id and timestamps
  ASSERT_EQ(good.size(), sent.size());
  ASSERT_GE(good.size(), 4u);
  std::vector<Frame> ours;
  Parser parser;
  parser.push(stream.data(), stream.size(), ours);
  ASSERT_EQ(ours.size(), sent.size());
  for (std::size_t i = 0; i < good.size(); ++i) {
    EXPECT_EQ(good[i].matches, "1") << "frame " << i;
    EXPECT_EQ(good[i].link, "9");
    EXPECT_EQ(good[i].timestamp, std::to_string(ours[i].signature_timestamp));
  }
  EXPECT_EQ(ours.front().signature_timestamp, signing_timestamp_of_unix_us(kUnix2025Us));
  // AND with another key none matches
  for (const NodeVerified& v :
       node_verify(node, hex_key(passphrase_key("not our key")), dir.file("ours.bin")))
    EXPECT_EQ(v.matches, "0");
}

}  // namespace
}  // namespace vtol::mavlink
