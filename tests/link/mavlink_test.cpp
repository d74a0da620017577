// MAVLink codec: known vectors, round trips, trimming, v1, and hostile streams.
#include "vtolpilot/link/mavlink.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "link/mavlink_test_support.hpp"

namespace vtol::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

using test::encode_at;
using test::hand_v2;

std::vector<Frame> parse_all(Parser& parser, const Bytes& bytes) {
  std::vector<Frame> out;
  parser.push(bytes.data(), bytes.size(), out);
  return out;
}

Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes all;
  for (const Bytes& p : parts) all.insert(all.end(), p.begin(), p.end());
  return all;
}

Heartbeat sample_heartbeat() {
  Heartbeat hb;
  hb.custom_mode = 0x01020304;
  hb.type = kMavTypeQuadrotor;
  hb.autopilot = kMavAutopilotPx4;
  hb.base_mode = 0x51;
  hb.system_status = kMavStateActive;
  return hb;
}

TEST(MavlinkCrc, MatchesTheCatalogueCheckValue) {
  // GIVEN the standard check input "123456789"
  const std::string check = "123456789";
  // WHEN the codec's CRC is computed
  const std::uint16_t crc =
      crc_calculate(reinterpret_cast<const std::uint8_t*>(check.data()), check.size());
  // THEN it is the catalogued CRC-16/MCRF4XX check value
  EXPECT_EQ(crc, 0x6F91);
}

TEST(MavlinkTable, HoldsTheFieldNotesValues) {
  // GIVEN the table; THEN the values used by the autopilot match common.xml
  ASSERT_NE(find_message(kMsgIdHeartbeat), nullptr);
  EXPECT_EQ(find_message(kMsgIdHeartbeat)->crc_extra, 50);
  EXPECT_EQ(find_message(kMsgIdHeartbeat)->payload_len, 9);
  EXPECT_EQ(find_message(kMsgIdStatustext)->crc_extra, 83);
  EXPECT_EQ(find_message(kMsgIdStatustext)->payload_len, 54);
  EXPECT_EQ(find_message(kMsgIdAttitude)->crc_extra, 39);
  EXPECT_EQ(find_message(kMsgIdAttitude)->payload_len, 28);
  EXPECT_EQ(find_message(kMsgIdLandingTarget)->crc_extra, 200);
  EXPECT_EQ(find_message(kMsgIdLandingTarget)->payload_len, 60);
  EXPECT_EQ(find_message(kMsgIdHilStateQuaternion)->payload_len, 64);
  EXPECT_EQ(find_message(kMsgIdOdometry)->payload_len, 233);
  EXPECT_EQ(find_message(kMsgIdVisionPositionEstimate)->base_len, 32);
  EXPECT_EQ(known_messages().size(), 20u);
  EXPECT_EQ(find_message(24), nullptr);  // GPS_RAW_INT: not used, not known
}

TEST(MavlinkEncoder, HeartbeatMatchesAFrameBuiltFromTheSpec) {
  // GIVEN a heartbeat and the frame assembled by hand from the protocol description
  const Bytes payload = {0x04, 0x03, 0x02, 0x01,  // custom_mode, little-endian uint32
                         0x02, 0x0C, 0x51, 0x04, 0x03};
  Bytes expected = hand_v2(/*seq=*/0, /*sys=*/1, /*comp=*/1, /*id=*/0, payload, 50);
  // WHEN the encoder encodes it as the first frame of system 1, component 1
  Encoder encoder(1, 1);
  const Bytes frame = encoder.encode(kMsgIdHeartbeat, pack(sample_heartbeat()));
  // THEN the bytes are identical
  EXPECT_EQ(frame, expected);
}

TEST(MavlinkEncoder, MatchesFramesFromAnIndependentImplementation) {
  // GIVEN frames produced by node-mavlink 2.3.0 (npm) for the same field values
  const Bytes hb_ref = {0xfd, 0x09, 0x00, 0x00, 0x07, 0x01, 0x01, 0x00, 0x00, 0x00, 0x04,
                        0x03, 0x02, 0x01, 0x02, 0x0c, 0x51, 0x04, 0x03, 0x79, 0x34};
  const Bytes st_ref = {0xfd, 0x11, 0x00, 0x00, 0xc8, 0x2a, 0xbf, 0xfd, 0x00, 0x00,
                        0x04, 0x76, 0x74, 0x6f, 0x6c, 0x70, 0x69, 0x6c, 0x6f, 0x74,
                        0x3a, 0x20, 0x68, 0x65, 0x6c, 0x6c, 0x6f, 0x32, 0x9f};
  const Bytes at_ref = {0xfd, 0x1c, 0x00, 0x00, 0x01, 0x2a, 0xbf, 0x1e, 0x00, 0x00,
                        0x40, 0xe2, 0x01, 0x00, 0xcd, 0xcc, 0xcc, 0x3d, 0x00, 0x00,
                        0x80, 0xbe, 0x00, 0x00, 0x40, 0x40, 0x00, 0x00, 0x00, 0x00,
                        0x00, 0x00, 0x00, 0x3f, 0x00, 0x00, 0xc0, 0xbf, 0xa2, 0x07};
  const Bytes cl_ref = {0xfd, 0x20, 0x00, 0x00, 0x02, 0x2a, 0xbf, 0x4c, 0x00, 0x00, 0x00,
                        0x00, 0x80, 0x3f, 0x00, 0x98, 0xa5, 0x46, 0x00, 0x00, 0x00, 0x00,
                        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
                        0x00, 0x00, 0x00, 0x00, 0x00, 0x90, 0x01, 0x01, 0x01, 0x74, 0x41};
  const Bytes ca_ref = {0xfd, 0x0a, 0x00, 0x00, 0x09, 0x01, 0x01, 0x4d, 0x00, 0x00, 0xb0,
                        0x00, 0x04, 0x00, 0xf9, 0xff, 0xff, 0xff, 0x2a, 0xbf, 0xf5, 0x86};

  // WHEN our encoder produces the same messages with the same sequence numbers
  Statustext st;
  st.severity = kMavSeverityWarning;
  st.text = "vtolpilot: hello";
  Attitude at;
  at.time_boot_ms = 123456;
  at.roll_rad = 0.1f;
  at.pitch_rad = -0.25f;
  at.yaw_rad = 3.0f;
  at.pitchspeed_rad_s = 0.5f;
  at.yawspeed_rad_s = -1.5f;
  CommandLong cl;
  cl.target_system = 1;
  cl.target_component = 1;
  cl.command = kMavCmdComponentArmDisarm;
  cl.param1 = 1.0f;
  cl.param2 = 21196.0f;
  CommandAck ca;
  ca.command = kMavCmdDoSetMode;
  ca.result = kMavResultFailed;
  ca.result_param2 = -7;
  ca.target_system = 42;
  ca.target_component = kMavCompIdOnboardComputer;

  // THEN every byte agrees
  EXPECT_EQ(encode_at(1, 1, 7, kMsgIdHeartbeat, pack(sample_heartbeat())), hb_ref);
  EXPECT_EQ(encode_at(42, 191, 200, kMsgIdStatustext, pack(st)), st_ref);
  EXPECT_EQ(encode_at(42, 191, 1, kMsgIdAttitude, pack(at)), at_ref);
  EXPECT_EQ(encode_at(42, 191, 2, kMsgIdCommandLong, pack(cl)), cl_ref);
  EXPECT_EQ(encode_at(1, 1, 9, kMsgIdCommandAck, pack(ca)), ca_ref);
}

TEST(MavlinkEncoder, SequenceIncrementsAndWraps) {
  // GIVEN an encoder
  Encoder encoder(3, 4);
  // WHEN 257 frames are encoded
  std::vector<std::uint8_t> seqs;
  for (int i = 0; i < 257; ++i)
    seqs.push_back(encoder.encode(kMsgIdHeartbeat, pack(Heartbeat{}))[4]);
  // THEN the sequence byte counts 0..255 and wraps to 0
  EXPECT_EQ(seqs[0], 0);
  EXPECT_EQ(seqs[1], 1);
  EXPECT_EQ(seqs[255], 255);
  EXPECT_EQ(seqs[256], 0);
}

TEST(MavlinkEncoder, UnknownIdOrOversizedPayloadGivesNothing) {
  Encoder encoder(1, 1);
  EXPECT_TRUE(encoder.encode(24, Bytes(30, 1)).empty());
  EXPECT_TRUE(encoder.encode(kMsgIdHeartbeat, Bytes(256, 1)).empty());
  EXPECT_EQ(encoder.next_seq(), 0);  // failures consume no sequence number
}

TEST(MavlinkEncoder, TrimsTrailingZerosAndTheParserZeroExtends) {
  // GIVEN an ATTITUDE whose only non-zero field is time_boot_ms = 1
  Attitude at;
  at.time_boot_ms = 1;
  Encoder encoder(1, 1);
  // WHEN it is encoded
  const Bytes frame = encoder.encode(kMsgIdAttitude, pack(at));
  // THEN one payload byte is sent
  ASSERT_EQ(frame[1], 1);
  EXPECT_EQ(frame.size(), 10u + 1u + 2u);
  // AND the parser restores the full 28-byte payload
  Parser parser;
  const auto frames = parse_all(parser, frame);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].payload.size(), 28u);
  EXPECT_EQ(frames[0].raw, frame);
  EXPECT_EQ(unpack_attitude(frames[0])->time_boot_ms, 1u);
}

TEST(MavlinkEncoder, AllZeroPayloadKeepsOneByte) {
  Encoder encoder(1, 1);
  Heartbeat hb;
  hb.mavlink_version = 0;
  const Bytes frame = encoder.encode(kMsgIdHeartbeat, pack(hb));
  EXPECT_EQ(frame[1], 1);
  EXPECT_EQ(frame[10], 0);
  Parser parser;
  EXPECT_EQ(parse_all(parser, frame).size(), 1u);
}

TEST(MavlinkMessages, RoundTripThroughEncoderAndParser) {
  // GIVEN one of each message with distinctive values
  Encoder encoder(7, kMavCompIdOnboardComputer);
  Statustext st{kMavSeverityCritical, "sonar 2 failed"};
  Attitude at{99, 0.5f, -0.5f, 1.25f, 0.125f, -2.0f, 4.0f};
  CommandLong cl;
  cl.param1 = 1.5f;
  cl.param7 = -3.0f;
  cl.command = kMavCmdDoSetMode;
  cl.target_system = 1;
  cl.target_component = 1;
  cl.confirmation = 2;
  CommandAck ca{kMavCmdComponentArmDisarm, kMavResultDenied, 50, 123456, 7, 191};
  const Bytes stream = concat(
      {encoder.encode(kMsgIdHeartbeat, pack(sample_heartbeat())),
       encoder.encode(kMsgIdStatustext, pack(st)), encoder.encode(kMsgIdAttitude, pack(at)),
       encoder.encode(kMsgIdCommandLong, pack(cl)), encoder.encode(kMsgIdCommandAck, pack(ca))});
  // WHEN the stream is parsed
  Parser parser;
  const auto frames = parse_all(parser, stream);
  // THEN each message comes back field for field
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_EQ(frames[0].system_id, 7);
  EXPECT_EQ(frames[0].component_id, kMavCompIdOnboardComputer);
  const Heartbeat hb = *unpack_heartbeat(frames[0]);
  EXPECT_EQ(hb.custom_mode, 0x01020304u);
  EXPECT_EQ(hb.type, kMavTypeQuadrotor);
  EXPECT_EQ(hb.autopilot, kMavAutopilotPx4);
  EXPECT_EQ(hb.base_mode, 0x51);
  EXPECT_EQ(hb.system_status, kMavStateActive);
  EXPECT_EQ(hb.mavlink_version, 3);
  const Statustext st2 = *unpack_statustext(frames[1]);
  EXPECT_EQ(st2.severity, kMavSeverityCritical);
  EXPECT_EQ(st2.text, "sonar 2 failed");
  const Attitude at2 = *unpack_attitude(frames[2]);
  EXPECT_EQ(at2.time_boot_ms, 99u);
  EXPECT_EQ(at2.roll_rad, 0.5f);
  EXPECT_EQ(at2.pitch_rad, -0.5f);
  EXPECT_EQ(at2.yaw_rad, 1.25f);
  EXPECT_EQ(at2.rollspeed_rad_s, 0.125f);
  EXPECT_EQ(at2.pitchspeed_rad_s, -2.0f);
  EXPECT_EQ(at2.yawspeed_rad_s, 4.0f);
  const CommandLong cl2 = *unpack_command_long(frames[3]);
  EXPECT_EQ(cl2.param1, 1.5f);
  EXPECT_EQ(cl2.param7, -3.0f);
  EXPECT_EQ(cl2.command, kMavCmdDoSetMode);
  EXPECT_EQ(cl2.target_system, 1);
  EXPECT_EQ(cl2.target_component, 1);
  EXPECT_EQ(cl2.confirmation, 2);
  const CommandAck ca2 = *unpack_command_ack(frames[4]);
  EXPECT_EQ(ca2.command, kMavCmdComponentArmDisarm);
  EXPECT_EQ(ca2.result, kMavResultDenied);
  EXPECT_EQ(ca2.progress, 50);
  EXPECT_EQ(ca2.result_param2, 123456);
  EXPECT_EQ(ca2.target_system, 7);
  EXPECT_EQ(ca2.target_component, 191);
  // AND an unpacker refuses another message's frame
  EXPECT_FALSE(unpack_attitude(frames[0]).has_value());
  EXPECT_FALSE(unpack_heartbeat(frames[1]).has_value());
  EXPECT_EQ(parser.stats().frames_ok, 5u);
  EXPECT_EQ(parser.stats().lost_frames, 0u);
}

TEST(MavlinkMessages, StatustextCutsAt50AndEncodesZeroExtensions) {
  // GIVEN a 60-character text
  const std::string long_text(60, 'x');
  const Bytes payload = pack(Statustext{kMavSeverityInfo, long_text});
  // THEN 50 characters are packed and the id/chunk_seq extensions are zero
  ASSERT_EQ(payload.size(), 54u);
  EXPECT_EQ(payload[50], 'x');
  EXPECT_EQ(payload[51], 0);
  EXPECT_EQ(payload[52], 0);
  EXPECT_EQ(payload[53], 0);
  // AND a decoded full-length text has no terminator but is 50 characters long
  Encoder encoder(1, 1);
  Parser parser;
  const auto frames = parse_all(parser, encoder.encode(kMsgIdStatustext, payload));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(unpack_statustext(frames[0])->text, std::string(50, 'x'));
}

TEST(MavlinkMessages, StatustextDecodesTheChunkExtensions) {
  // GIVEN a STATUSTEXT from a sender that uses chunking (id = 0x1234, chunk_seq = 3)
  Bytes payload(54, 0);
  payload[0] = kMavSeverityError;
  payload[1] = 'o';
  payload[2] = 'k';
  payload[51] = 0x34;
  payload[52] = 0x12;
  payload[53] = 3;
  Parser parser;
  const auto frames = parse_all(parser, hand_v2(0, 1, 1, kMsgIdStatustext, payload, 83));
  // THEN text, severity and the extension fields decode, and the extension bytes do not leak
  // into the text
  ASSERT_EQ(frames.size(), 1u);
  const Statustext st = *unpack_statustext(frames[0]);
  EXPECT_EQ(st.severity, kMavSeverityError);
  EXPECT_EQ(st.text, "ok");
  EXPECT_EQ(st.id, 0x1234);
  EXPECT_EQ(st.chunk_seq, 3);
}

TEST(MavlinkParser, AcceptsV1Frames) {
  // GIVEN a MAVLink 1 heartbeat built by hand (magic 0xFE, 1-byte id, no flags)
  const Bytes payload = {0x04, 0x03, 0x02, 0x01, 0x02, 0x0C, 0x51, 0x04, 0x03};
  const Bytes f = test::hand_v1(/*seq=*/5, /*sys=*/1, /*comp=*/1, /*id=*/0, payload, 50);
  // (node-mavlink produces the same bytes)
  const Bytes v1_ref = {0xfe, 0x09, 0x05, 0x01, 0x01, 0x00, 0x04, 0x03, 0x02,
                        0x01, 0x02, 0x0c, 0x51, 0x04, 0x03, 0xf3, 0xc8};
  EXPECT_EQ(f, v1_ref);
  // WHEN parsed
  Parser parser;
  const auto frames = parse_all(parser, f);
  // THEN it is a v1 frame with the heartbeat's fields
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_FALSE(frames[0].v2);
  EXPECT_EQ(frames[0].seq, 5);
  EXPECT_EQ(frames[0].raw, f);
  EXPECT_EQ(unpack_heartbeat(frames[0])->custom_mode, 0x01020304u);
}

TEST(MavlinkParser, ByteAtATimeEqualsOneChunk) {
  // GIVEN a stream of several frames with garbage between them
  Encoder encoder(1, 1);
  const Bytes stream = concat({{0x00, 0xFD, 0x13},
                               encoder.encode(kMsgIdHeartbeat, pack(sample_heartbeat())),
                               {0xFE},
                               encoder.encode(kMsgIdStatustext, pack(Statustext{3, "abc"})),
                               encoder.encode(kMsgIdAttitude, pack(Attitude{}))});
  // WHEN it is pushed whole and byte by byte
  Parser whole;
  const auto a = parse_all(whole, stream);
  Parser bytewise;
  std::vector<Frame> b;
  for (std::uint8_t byte : stream) bytewise.push(&byte, 1, b);
  // THEN the same frames come out
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].raw, b[i].raw);
  EXPECT_EQ(whole.stats().frames_ok, bytewise.stats().frames_ok);
  EXPECT_EQ(whole.stats().garbage_bytes, bytewise.stats().garbage_bytes);
}

// Filler that cannot start a frame, so that a corrupted length cannot make the parser wait for
// bytes that never come.
const Bytes kFlush(kMaxFrameLen, 0x55);

TEST(MavlinkParser, SingleBitFlipsNeverYieldFalseFrames) {
  // GIVEN a good COMMAND_LONG frame followed by a good HEARTBEAT
  Encoder encoder(1, 1);
  CommandLong cl;
  cl.command = kMavCmdComponentArmDisarm;
  cl.param1 = 1.0f;
  cl.target_system = 1;
  const Bytes victim = encoder.encode(kMsgIdCommandLong, pack(cl));
  const Bytes good = encoder.encode(kMsgIdHeartbeat, pack(sample_heartbeat()));
  for (std::size_t pos = 0; pos < victim.size(); ++pos) {
    for (int bit = 0; bit < 8; ++bit) {
      // WHEN one bit of the first frame is flipped
      Bytes bad = victim;
      bad[pos] ^= static_cast<std::uint8_t>(1u << bit);
      Parser parser;
      const auto frames = parse_all(parser, concat({bad, good, kFlush}));
      // THEN only the good frame comes out, and the damage is counted somewhere
      SCOPED_TRACE("byte " + std::to_string(pos) + " bit " + std::to_string(bit));
      ASSERT_EQ(frames.size(), 1u);
      EXPECT_EQ(frames[0].raw, good);
      const ParserStats& s = parser.stats();
      EXPECT_EQ(s.frames_ok, 1u);
      EXPECT_GT(s.crc_errors + s.unknown_ids + s.rejected_incompat + s.garbage_bytes, 0u);
      EXPECT_EQ(parser.buffered(), 0u);
    }
  }
}

TEST(MavlinkParser, TruncatedFramesAreDroppedAndTheNextFrameFound) {
  // GIVEN a STATUSTEXT frame cut after every possible length, followed by a good frame
  Encoder encoder(1, 1);
  const Bytes victim = encoder.encode(kMsgIdStatustext, pack(Statustext{2, "truncate me"}));
  const Bytes good = encoder.encode(kMsgIdHeartbeat, pack(sample_heartbeat()));
  for (std::size_t len = 1; len < victim.size(); ++len) {
    Bytes cut(victim.begin(), victim.begin() + static_cast<std::ptrdiff_t>(len));
    // WHEN the stream is parsed
    Parser parser;
    const auto frames = parse_all(parser, concat({cut, good, kFlush}));
    // THEN exactly the good frame is delivered
    SCOPED_TRACE("cut at " + std::to_string(len));
    ASSERT_EQ(frames.size(), 1u);
    EXPECT_EQ(frames[0].raw, good);
  }
}

TEST(MavlinkParser, IncompleteFrameWaitsForMoreBytes) {
  Encoder encoder(1, 1);
  const Bytes frame = encoder.encode(kMsgIdAttitude, pack(Attitude{5, 1, 2, 3, 4, 5, 6}));
  Parser parser;
  std::vector<Frame> out;
  parser.push(frame.data(), frame.size() - 1, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(parser.buffered(), frame.size() - 1);
  parser.push(frame.data() + frame.size() - 1, 1, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);
}

TEST(MavlinkParser, FindsEveryFrameInRandomGarbage) {
  // GIVEN 300 good frames separated by random garbage, magic bytes included on purpose
  std::mt19937 rng(20240501);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> gap(0, 40);
  Encoder encoder(1, 1);
  Bytes stream;
  std::vector<Bytes> sent;
  for (int i = 0; i < 300; ++i) {
    const int n = gap(rng);
    for (int k = 0; k < n; ++k) {
      const int r = byte(rng);
      stream.push_back(static_cast<std::uint8_t>(r < 16 ? 0xFD : r < 32 ? 0xFE : byte(rng)));
    }
    Attitude at;
    at.time_boot_ms = static_cast<std::uint32_t>(i);
    at.roll_rad = static_cast<float>(i) * 0.01f;
    sent.push_back(encoder.encode(kMsgIdAttitude, pack(at)));
    stream.insert(stream.end(), sent.back().begin(), sent.back().end());
  }
  stream.insert(stream.end(), kFlush.begin(), kFlush.end());
  // WHEN it is parsed in uneven chunks
  Parser parser;
  std::vector<Frame> frames;
  std::size_t at = 0;
  std::uniform_int_distribution<int> chunk(1, 64);
  while (at < stream.size()) {
    const std::size_t n =
        std::min<std::size_t>(static_cast<std::size_t>(chunk(rng)), stream.size() - at);
    parser.push(stream.data() + at, n, frames);
    at += n;
  }
  // THEN every frame is found, in order, and nothing else
  ASSERT_EQ(frames.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(frames[i].raw, sent[i]) << i;
  EXPECT_EQ(parser.stats().frames_ok, sent.size());
  EXPECT_EQ(parser.stats().lost_frames, 0u);
  EXPECT_GT(parser.stats().garbage_bytes, 0u);
}

TEST(MavlinkParser, WrongCrcExtraIsACrcError) {
  // GIVEN a heartbeat whose checksum was seeded with another CRC_EXTRA (a differing definition)
  const Bytes payload = {0x04, 0x03, 0x02, 0x01, 0x02, 0x0C, 0x51, 0x04, 0x03};
  const Bytes bad = hand_v2(0, 1, 1, kMsgIdHeartbeat, payload, 51);
  // WHEN parsed
  Parser parser;
  const auto frames = parse_all(parser, concat({bad, kFlush}));
  // THEN no frame, one CRC error
  EXPECT_TRUE(frames.empty());
  EXPECT_EQ(parser.stats().crc_errors, 1u);
  EXPECT_EQ(parser.stats().frames_ok, 0u);
}

TEST(MavlinkParser, UnknownIdIsDroppedCountedAndSkippedWhole) {
  // GIVEN a frame with an id we do not know (GPS_RAW_INT, 24) whose payload contains what looks
  // like a frame start, followed by a good heartbeat
  Bytes payload(30, 0x11);
  payload[3] = 0xFD;
  const Bytes unknown = hand_v2(9, 1, 1, 24, payload, 24);
  Encoder encoder(1, 1);
  for (int i = 0; i < 10; ++i) encoder.encode(kMsgIdHeartbeat, pack(Heartbeat{}));  // seq = 10
  const Bytes good = encoder.encode(kMsgIdHeartbeat, pack(sample_heartbeat()));
  // WHEN parsed
  Parser parser;
  const auto frames = parse_all(parser, concat({unknown, good}));
  // THEN the heartbeat is delivered, the unknown frame counted, and its sequence number used
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].raw, good);
  EXPECT_EQ(parser.stats().unknown_ids, 1u);
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);
  EXPECT_EQ(parser.stats().lost_frames, 0u);
}

TEST(MavlinkParser, SignedFramesAreTakenWithTheirLinkIdAndTimestamp) {
  // GIVEN a signed heartbeat (incompat bit 0, 13 signature bytes full of magic bytes: link id
  // 0xFE, timestamp bytes FD FE FD FE FD FE little-endian) and an unsigned one after it
  const Bytes payload = {0x04, 0x03, 0x02, 0x01, 0x02, 0x0C, 0x51, 0x04, 0x03};
  const Bytes signed_frame = hand_v2(0, 1, 1, kMsgIdHeartbeat, payload, 50, kIncompatFlagSigned);
  Encoder encoder(1, 1);
  encoder.encode(kMsgIdHeartbeat, pack(Heartbeat{}));  // seq 0 used by the signed frame
  const Bytes good = encoder.encode(kMsgIdHeartbeat, pack(sample_heartbeat()));
  // WHEN parsed
  Parser parser;
  const auto frames = parse_all(parser, concat({signed_frame, good}));
  // THEN both arrive, the first marked signed with its link id and timestamp, whole (signature
  // included) in raw; the magic bytes inside the signature start no false frame
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(frames[0].is_signed());
  EXPECT_EQ(frames[0].raw, signed_frame);
  EXPECT_EQ(frames[0].link_id, 0xFE);
  EXPECT_EQ(frames[0].signature_timestamp, 0xFEFDFEFDFEFDull);
  ASSERT_TRUE(unpack_heartbeat(frames[0]).has_value());
  EXPECT_EQ(unpack_heartbeat(frames[0])->custom_mode, 0x01020304u);
  EXPECT_FALSE(frames[1].is_signed());
  EXPECT_EQ(frames[1].raw, good);
  EXPECT_EQ(parser.stats().frames_ok, 2u);
  EXPECT_EQ(parser.stats().signed_frames, 1u);
  EXPECT_EQ(parser.stats().rejected_incompat, 0u);
  EXPECT_EQ(parser.stats().garbage_bytes, 0u);
  EXPECT_EQ(parser.stats().lost_frames, 0u);
}

TEST(MavlinkParser, UnknownIncompatFlagsAreRejected) {
  const Bytes payload = {0x04, 0x03, 0x02, 0x01, 0x02, 0x0C, 0x51, 0x04, 0x03};
  const Bytes odd = hand_v2(0, 1, 1, kMsgIdHeartbeat, payload, 50, 0x02);
  Parser parser;
  const auto frames = parse_all(parser, odd);
  EXPECT_TRUE(frames.empty());
  EXPECT_EQ(parser.stats().rejected_incompat, 1u);
}

TEST(MavlinkParser, CountsSequenceGapsPerSender) {
  // GIVEN two senders; frames 3, 4 and 5 of sender A are lost, B wraps 255 -> 0 cleanly
  Encoder a(1, 1);
  Encoder b(2, 1);
  for (int i = 0; i < 254; ++i) b.encode(kMsgIdHeartbeat, pack(Heartbeat{}));
  Bytes stream;
  for (int i = 0; i < 10; ++i) {
    const Bytes fa = a.encode(kMsgIdHeartbeat, pack(Heartbeat{}));
    if (i < 3 || i > 5) stream.insert(stream.end(), fa.begin(), fa.end());
    if (i < 4) {
      const Bytes fb = b.encode(kMsgIdHeartbeat, pack(Heartbeat{}));  // seq 254, 255, 0, 1
      stream.insert(stream.end(), fb.begin(), fb.end());
    }
  }
  // WHEN parsed
  Parser parser;
  const auto frames = parse_all(parser, stream);
  // THEN three frames are estimated lost, all of them from sender A
  EXPECT_EQ(frames.size(), 7u + 4u);
  EXPECT_EQ(parser.stats().lost_frames, 3u);
  EXPECT_EQ(parser.lost_frames(1, 1), 3u);
  EXPECT_EQ(parser.lost_frames(2, 1), 0u);
  EXPECT_EQ(parser.lost_frames(9, 9), 0u);  // never heard
}

TEST(MavlinkDecode, NeverReadsPastTheGivenBytes) {
  // GIVEN a frame and every prefix of it in a buffer of exactly that size (ASan-checked build)
  Encoder encoder(1, 1);
  const Bytes frame = encoder.encode(kMsgIdStatustext, pack(Statustext{1, "edge"}));
  for (std::size_t n = 0; n < frame.size(); ++n) {
    Bytes prefix(frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
    Frame out;
    std::size_t consumed = 0;
    // THEN every prefix needs more bytes
    EXPECT_EQ(decode_frame(prefix.data(), prefix.size(), out, consumed), DecodeResult::kNeedMore)
        << n;
  }
  Frame out;
  std::size_t consumed = 0;
  EXPECT_EQ(decode_frame(frame.data(), frame.size(), out, consumed), DecodeResult::kOk);
  EXPECT_EQ(consumed, frame.size());
  EXPECT_EQ(*claimed_frame_length(frame.data(), frame.size()), frame.size());
}

TEST(MavlinkPayload, ReaderZeroFillsPastTheEnd) {
  const Bytes bytes = {0x01, 0x02};
  const PayloadReader r(bytes);
  EXPECT_EQ(r.u16(0), 0x0201);
  EXPECT_EQ(r.u32(0), 0x0201u);
  EXPECT_EQ(r.u8(5), 0);
  EXPECT_EQ(r.f32(10), 0.0f);
}

}  // namespace
}  // namespace vtol::mavlink
