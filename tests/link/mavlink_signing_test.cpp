// MAVLink 2 signing: frames we sign verify with the key and with nothing else; a replayed,
// tampered or stale frame is refused by reason; our timestamps never repeat, across a clock
// stepping back and across a restart (the key file's reservation); the key file is refused
// when others may read it; FcLink in require refuses an unsigned COMMAND_LONG that off takes,
// and signs everything it sends. Clocks are injected: no sleeps, no real time.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>

#include "support/test_support.hpp"
#include "vtolpilot/link/fc_link.hpp"
#include "vtolpilot/link/mavlink_signing.hpp"

namespace vtol::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

// 2025-01-01 00:00:00 UTC, where the injected Unix clocks start.
constexpr TimeUs kUnix2025Us = 1'735'689'600LL * kUsPerSecond;

SecretKey key_of(std::uint8_t seed) {
  SecretKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(seed + 31 * i);
  return k;
}

SigningKey signing_key(std::uint8_t seed, std::uint64_t timestamp = 0) {
  return SigningKey{key_of(seed), timestamp};
}

Bytes command_payload(std::uint8_t target_system, std::uint8_t target_component) {
  return pack(command_long(target_system, target_component, kMavCmdNavLand, {}));
}

// A frame signed by hand: the encoder with the signed flag, then the signature block.
Bytes signed_frame(const SecretKey& key, std::uint8_t sys, std::uint8_t comp, std::uint8_t link,
                   std::uint64_t timestamp, std::uint32_t id, const Bytes& payload) {
  Encoder e(sys, comp);
  Bytes f = e.encode(id, payload, kIncompatFlagSigned);
  append_signature(f, key, link, timestamp);
  return f;
}

std::vector<Frame> parse(const Bytes& bytes) {
  Parser p;
  std::vector<Frame> out;
  p.push(bytes.data(), bytes.size(), out);
  return out;
}

Frame parse_one(const Bytes& bytes) {
  const std::vector<Frame> frames = parse(bytes);
  EXPECT_EQ(frames.size(), 1u);
  return frames.empty() ? Frame{} : frames[0];
}

// A fixed timestamp near kUnix2025Us.
std::uint64_t ts_2025(TimeUs plus_us = 0) {
  return signing_timestamp_of_unix_us(kUnix2025Us + plus_us);
}

TEST(MavlinkSigning, TimestampIsTenMicrosecondUnitsSince2015) {
  // GIVEN Unix times WHEN converted THEN 10 µs units since 2015-01-01, 0 before it
  EXPECT_EQ(signing_timestamp_of_unix_us(kSigningEpochUnixUs), 0u);
  EXPECT_EQ(signing_timestamp_of_unix_us(kSigningEpochUnixUs + kUsPerSecond), 100'000u);
  EXPECT_EQ(signing_timestamp_of_unix_us(0), 0u);
  // 2025-01-01 is 3653 days after 2015-01-01
  EXPECT_EQ(ts_2025(), 3653ull * 86'400 * 100'000);
}

TEST(MavlinkSigning, ASignedFrameRoundTrips) {
  // GIVEN a COMMAND_LONG signed with our key on link 3
  const Bytes bytes =
      signed_frame(key_of(1), 255, 190, 3, ts_2025(), kMsgIdCommandLong, command_payload(1, 191));
  // WHEN parsed and checked in require mode
  const Frame f = parse_one(bytes);
  Signing signing(SigningMode::kRequire, signing_key(1), 0, {});
  // THEN it is signed, with its link id and timestamp, and accepted
  EXPECT_TRUE(f.is_signed());
  EXPECT_EQ(f.link_id, 3);
  EXPECT_EQ(f.signature_timestamp, ts_2025());
  EXPECT_TRUE(signature_matches(f, key_of(1)));
  EXPECT_EQ(signing.check(f, kUnix2025Us), SignatureVerdict::kSigned);
  EXPECT_EQ(signing.counters().accepted_signed, 1u);
}

TEST(MavlinkSigning, AnotherKeysSignatureIsRefused) {
  // GIVEN a frame signed with another key
  const Frame f = parse_one(
      signed_frame(key_of(2), 255, 190, 0, ts_2025(), kMsgIdCommandLong, command_payload(1, 191)));
  // WHEN checked with ours THEN refused as a bad signature, in sign mode as in require
  for (SigningMode mode : {SigningMode::kSign, SigningMode::kRequire}) {
    Signing signing(mode, signing_key(1), 0, {});
    EXPECT_EQ(signing.check(f, kUnix2025Us), SignatureVerdict::kBadSignature);
    EXPECT_EQ(signing.counters().bad_signature, 1u);
    EXPECT_EQ(signing.counters().refused(), 1u);
  }
}

TEST(MavlinkSigning, ATamperedFrameIsRefused) {
  const Bytes good =
      signed_frame(key_of(1), 255, 190, 0, ts_2025(), kMsgIdCommandLong, command_payload(1, 191));
  const std::size_t payload_at = kHeaderLenV2;
  const std::size_t crc_at = good.size() - kSignatureLen - kChecksumLen;
  // GIVEN the frame with its payload altered and its CRC made good again (so the parser takes
  // it), or with its timestamp or link id altered
  Bytes payload_changed = good;
  payload_changed[payload_at + 28] ^= 0x01;  // the command id's low byte
  std::uint16_t crc = crc_calculate(payload_changed.data() + 1, crc_at - 1);
  crc = crc_accumulate(find_message(kMsgIdCommandLong)->crc_extra, crc);
  payload_changed[crc_at] = static_cast<std::uint8_t>(crc & 0xFF);
  payload_changed[crc_at + 1] = static_cast<std::uint8_t>(crc >> 8);
  Bytes timestamp_changed = good;
  timestamp_changed[crc_at + kChecksumLen + 1] ^= 0x10;
  Bytes link_changed = good;
  link_changed[crc_at + kChecksumLen] = 9;
  // WHEN each is checked THEN each is refused as a bad signature
  for (const Bytes* b : {&payload_changed, &timestamp_changed, &link_changed}) {
    Signing signing(SigningMode::kRequire, signing_key(1), 0, {});
    EXPECT_EQ(signing.check(parse_one(*b), kUnix2025Us), SignatureVerdict::kBadSignature);
  }
}

TEST(MavlinkSigning, AReplayedOrOlderTimestampIsRefused) {
  Signing signing(SigningMode::kRequire, signing_key(1), 0, {});
  const auto frame_at = [](std::uint64_t ts, std::uint8_t link) {
    return parse_one(signed_frame(key_of(1), 1, 1, link, ts, kMsgIdHeartbeat, pack(Heartbeat{})));
  };
  // GIVEN a frame accepted on stream (1, 1, link 0)
  ASSERT_EQ(signing.check(frame_at(ts_2025(), 0), kUnix2025Us), SignatureVerdict::kSigned);
  // WHEN the same frame comes again, or one with an older timestamp THEN replayed
  EXPECT_EQ(signing.check(frame_at(ts_2025(), 0), kUnix2025Us), SignatureVerdict::kReplayed);
  EXPECT_EQ(signing.check(frame_at(ts_2025() - 1, 0), kUnix2025Us), SignatureVerdict::kReplayed);
  // AND a newer one is taken, and another link id is a stream of its own
  EXPECT_EQ(signing.check(frame_at(ts_2025() + 1, 0), kUnix2025Us), SignatureVerdict::kSigned);
  EXPECT_EQ(signing.check(frame_at(ts_2025() - 5, 1), kUnix2025Us), SignatureVerdict::kSigned);
  EXPECT_EQ(signing.counters().replayed, 2u);
}

TEST(MavlinkSigning, ANewStreamMoreThanAMinuteBehindOursIsRefused) {
  Signing signing(SigningMode::kRequire, signing_key(1), 0, {});
  const auto frame_at = [](std::uint64_t ts, std::uint8_t sys) {
    return parse_one(signed_frame(key_of(1), sys, 1, 0, ts, kMsgIdHeartbeat, pack(Heartbeat{})));
  };
  // GIVEN our clock at 2025-01-01 WHEN new streams start 59 s, 61 s behind and 1 h ahead
  // THEN the first and the last are taken, the second is stale
  EXPECT_EQ(signing.check(frame_at(ts_2025(-59 * kUsPerSecond), 1), kUnix2025Us),
            SignatureVerdict::kSigned);
  EXPECT_EQ(signing.check(frame_at(ts_2025(-61 * kUsPerSecond), 2), kUnix2025Us),
            SignatureVerdict::kStaleStream);
  EXPECT_EQ(signing.check(frame_at(ts_2025(3600 * kUsPerSecond), 3), kUnix2025Us),
            SignatureVerdict::kSigned);
  // AND the accepted hour-ahead timestamp raised ours: a new stream at our clock is stale now
  EXPECT_EQ(signing.check(frame_at(ts_2025(), 4), kUnix2025Us), SignatureVerdict::kStaleStream);
  EXPECT_EQ(signing.counters().stale_stream, 2u);
}

TEST(MavlinkSigning, UnsignedFramesByMode) {
  const Frame command =
      parse_one(Encoder(255, 190).encode(kMsgIdCommandLong, command_payload(1, 191)));
  // GIVEN an unsigned COMMAND_LONG WHEN checked in each mode
  // THEN off takes it unchecked, sign takes it, require refuses it (counted)
  Signing off;
  EXPECT_EQ(off.check(command, kUnix2025Us), SignatureVerdict::kUnchecked);
  Signing sign(SigningMode::kSign, signing_key(1), 0, {});
  EXPECT_EQ(sign.check(command, kUnix2025Us), SignatureVerdict::kUnsigned);
  Signing require(SigningMode::kRequire, signing_key(1), 0, {});
  EXPECT_EQ(require.check(command, kUnix2025Us), SignatureVerdict::kRefusedUnsigned);
  EXPECT_EQ(require.counters().refused_unsigned, 1u);
  EXPECT_EQ(refusals_to_string(require.counters()), "refused 1 unsigned");
  // AND require excepts RADIO_STATUS only (radios inject it), not HEARTBEAT
  EXPECT_TRUE(accepted_unsigned_when_required(109));
  EXPECT_FALSE(accepted_unsigned_when_required(kMsgIdHeartbeat));
  EXPECT_FALSE(accepted_unsigned_when_required(kMsgIdCommandLong));
}

TEST(MavlinkSigning, OurTimestampsNeverRepeatEvenWhenTheClockStepsBack) {
  Signing signing(SigningMode::kSign, signing_key(1), 0, {});
  // GIVEN frames sent at one instant, then after the clock stepped back a second
  // THEN every timestamp is greater than the one before
  std::uint64_t last = 0;
  for (TimeUs t : {kUnix2025Us, kUnix2025Us, kUnix2025Us, kUnix2025Us - kUsPerSecond}) {
    const std::uint64_t ts = signing.next_timestamp(t);
    EXPECT_GT(ts, last);
    last = ts;
  }
  EXPECT_EQ(last, ts_2025() + 3);
}

TEST(MavlinkSigning, ARestartStartsPastEveryTimestampSentBefore) {
  // GIVEN a key store in memory and a run that signs for 100 s of its clock
  std::uint64_t stored = 0;
  const auto save = [&stored](std::uint64_t ts) {
    stored = ts;
    return ok_status();
  };
  std::uint64_t newest_sent = 0;
  std::uint64_t writes = 0;
  {
    Signing run(SigningMode::kSign, signing_key(1, stored), 0, save);
    for (TimeUs t = 0; t <= 100 * kUsPerSecond; t += 100'000)
      newest_sent = run.next_timestamp(kUnix2025Us + t);
    writes = run.counters().timestamp_writes;
  }
  // THEN the stored reservation is past everything sent, written every ~15 s, not each frame
  EXPECT_GT(stored, newest_sent);
  EXPECT_LE(stored - newest_sent, kReserve);
  EXPECT_GE(writes, 6u);
  EXPECT_LE(writes, 8u);
  // WHEN it restarts with a clock that went back to 2015 (a board without a real-time clock)
  Signing restarted(SigningMode::kSign, signing_key(1, stored), 0, save);
  // THEN its first timestamp is newer than any of the first run's
  EXPECT_GT(restarted.next_timestamp(0), newest_sent);
}

TEST(MavlinkSigning, EncodesSignedOnlyWithAKey) {
  Encoder encoder(1, 191);
  // GIVEN sign mode with a key WHEN a HEARTBEAT is encoded THEN it is signed and verifies
  Signing signing(SigningMode::kSign, signing_key(1), 7, {});
  const Bytes f = signing.encode(encoder, kMsgIdHeartbeat, pack(Heartbeat{}), kUnix2025Us);
  const Frame decoded = parse_one(f);
  EXPECT_TRUE(decoded.is_signed());
  EXPECT_EQ(decoded.link_id, 7);
  EXPECT_TRUE(signature_matches(decoded, key_of(1)));
  EXPECT_FALSE(signature_matches(decoded, key_of(2)));
  // AND without a key (the file was refused) nothing is encoded, rather than unsigned
  Signing keyless(SigningMode::kRequire, make_error(ErrorCode::kNotFound, "no key"), 0, {});
  EXPECT_TRUE(keyless.encode(encoder, kMsgIdHeartbeat, pack(Heartbeat{}), kUnix2025Us).empty());
  EXPECT_EQ(keyless.counters().no_key, 1u);
  EXPECT_FALSE(keyless.key_status());
  // AND off encodes unsigned
  Signing off;
  EXPECT_FALSE(parse_one(off.encode(encoder, kMsgIdHeartbeat, pack(Heartbeat{}), 0)).is_signed());
}

// ---- Key file --------------------------------------------------------------------------------

TEST(MavlinkSigningKeyFile, WrittenAndReadBackWithItsTimestamp) {
  vtol::test::TempDir dir;
  const std::string path = dir.file("key");
  // GIVEN a key file written with a timestamp
  ASSERT_TRUE(write_key_file(path, signing_key(5, 0x0102030405ull)));
  // THEN it is 40 bytes, mode 0600, PX4's layout (secret, then the timestamp little-endian)
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_size, 40);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const std::string bytes = vtol::test::read_file(path);
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[1]), key_of(5)[1]);
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[32]), 0x05);
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[36]), 0x01);
  // AND reads back; WHEN its timestamp is rewritten THEN only the timestamp changes
  Expected<SigningKey> k = read_key_file(path);
  ASSERT_TRUE(k) << k.error().message;
  EXPECT_EQ(k->secret, key_of(5));
  EXPECT_EQ(k->timestamp, 0x0102030405ull);
  ASSERT_TRUE(write_key_file_timestamp(path, 77));
  k = read_key_file(path);
  ASSERT_TRUE(k);
  EXPECT_EQ(k->secret, key_of(5));
  EXPECT_EQ(k->timestamp, 77u);
}

TEST(MavlinkSigningKeyFile, RefusedWhenOthersMayReadOrWriteIt) {
  vtol::test::TempDir dir;
  const std::string path = dir.file("key");
  ASSERT_TRUE(write_key_file(path, signing_key(5)));
  // GIVEN the key file readable or writable by group or others
  for (mode_t mode : {0644, 0640, 0620, 0602, 0604}) {
    ASSERT_EQ(::chmod(path.c_str(), mode), 0);
    // WHEN read, or its timestamp written THEN refused, saying to chmod 600 (an error value)
    const Expected<SigningKey> k = read_key_file(path);
    ASSERT_FALSE(k) << std::oct << mode;
    EXPECT_EQ(k.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(k.error().message.find("chmod 600"), std::string::npos) << k.error().message;
    EXPECT_FALSE(write_key_file_timestamp(path, 1));
  }
  // AND 0400 (read-only for its owner) is taken
  ASSERT_EQ(::chmod(path.c_str(), 0400), 0);
  EXPECT_TRUE(read_key_file(path));
}

TEST(MavlinkSigningKeyFile, RefusedWhenMissingShortOrAllZero) {
  vtol::test::TempDir dir;
  // GIVEN no file, a 32-byte file and an all-zero key THEN each is refused with its reason
  const Expected<SigningKey> missing = read_key_file(dir.file("none"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  vtol::test::write_file(dir.file("short"), std::string(32, 'k'));
  ASSERT_EQ(::chmod(dir.file("short").c_str(), 0600), 0);
  const Expected<SigningKey> short_file = read_key_file(dir.file("short"));
  ASSERT_FALSE(short_file);
  EXPECT_NE(short_file.error().message.find("not 40"), std::string::npos);
  ASSERT_TRUE(write_key_file(dir.file("zero"), SigningKey{}));
  const Expected<SigningKey> zero = read_key_file(dir.file("zero"));
  ASSERT_FALSE(zero);
  EXPECT_NE(zero.error().message.find("all zero"), std::string::npos);
}

TEST(MavlinkSigningKeyFile, TheConfigurationRefusesAModeWithoutAGoodKeyFile) {
  vtol::test::TempDir dir;
  SigningOptions o;
  // GIVEN signing off THEN no key file is needed
  EXPECT_TRUE(check_signing_options(o));
  // GIVEN require without a key file, or with one others can read THEN the config is refused
  o.mode = "require";
  EXPECT_FALSE(check_signing_options(o));
  o.key_file = dir.file("key");
  ASSERT_TRUE(write_key_file(o.key_file, signing_key(5)));
  EXPECT_TRUE(check_signing_options(o));
  ASSERT_EQ(::chmod(o.key_file.c_str(), 0644), 0);
  const Status s = check_signing_options(o);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("group or others"), std::string::npos);
  // AND FcLink built from it sends nothing and reports why (fail closed)
  MavlinkOptions options;
  options.signing = o;
  FcLink link(options);
  EXPECT_FALSE(link.signing().key_status());
  EXPECT_TRUE(link.poll(0, kMavStateStandby).empty());
}

// ---- FcLink ----------------------------------------------------------------------------------

MavlinkOptions with_mode(const std::string& mode) {
  MavlinkOptions o;
  o.signing.mode = mode;
  return o;
}

FcLink link_in(const std::string& mode, TimeUs* unix_now_us) {
  return FcLink(with_mode(mode), Signing(signing_mode_of(mode).value(), signing_key(1), 2, {}),
                [unix_now_us] { return *unix_now_us; });
}

TEST(FcLinkSigning, RequireRefusesAnUnsignedCommandThatOffTakes) {
  TimeUs unix_now_us = kUnix2025Us;
  // GIVEN a ground station's unsigned NAV_LAND addressed to us (system 1, component 191)
  const Bytes unsigned_command =
      Encoder(255, 190).encode(kMsgIdCommandLong, command_payload(1, 191));
  // WHEN received with signing off THEN it is taken as a companion command
  FcLink off = link_in("off", &unix_now_us);
  off.receive(unsigned_command, 1'000);
  EXPECT_EQ(off.take_companion_commands().size(), 1u);
  // WHEN received with signing required THEN it is refused, counted, and not recorded
  FcLink require = link_in("require", &unix_now_us);
  int recorded = 0;
  require.receive(unsigned_command, 1'000, [&recorded](TimeUs, const Bytes&) { ++recorded; });
  EXPECT_TRUE(require.take_companion_commands().empty());
  EXPECT_EQ(require.signing().counters().refused_unsigned, 1u);
  EXPECT_EQ(recorded, 0);
  // AND the same command signed with the key is taken
  require.receive(
      signed_frame(key_of(1), 255, 190, 0, ts_2025(), kMsgIdCommandLong, command_payload(1, 191)),
      2'000, [&recorded](TimeUs, const Bytes&) { ++recorded; });
  EXPECT_EQ(require.take_companion_commands().size(), 1u);
  EXPECT_EQ(recorded, 1);
  // AND an unsigned HEARTBEAT from the FC does not bring the link up under require
  require.receive(Encoder(1, 1).encode(kMsgIdHeartbeat, pack(Heartbeat{})), 3'000);
  EXPECT_FALSE(require.fc_heartbeat());
  EXPECT_EQ(require.signing().counters().refused_unsigned, 2u);
}

TEST(FcLinkSigning, EverythingSentIsSignedWithOurLinkIdAndRisingTimestamps) {
  TimeUs unix_now_us = kUnix2025Us;
  FcLink link = link_in("sign", &unix_now_us);
  // GIVEN a statustext and a command queued WHEN polled twice, the Unix clock still
  link.queue_statustext(6, "hello");
  link.arm(true);
  std::vector<Bytes> sent = link.poll(0, kMavStateStandby);
  for (const Bytes& f : link.poll(2 * kUsPerSecond, kMavStateStandby)) sent.push_back(f);
  // THEN every frame is signed with our key and link id 2, timestamps strictly rising
  ASSERT_GE(sent.size(), 4u);  // two heartbeats, the text, the command
  std::uint64_t last = 0;
  Signing receiver(SigningMode::kRequire, signing_key(1), 0, {});
  for (const Bytes& bytes : sent) {
    const Frame f = parse_one(bytes);
    EXPECT_TRUE(f.is_signed());
    EXPECT_EQ(f.link_id, 2);
    EXPECT_GT(f.signature_timestamp, last);
    last = f.signature_timestamp;
    EXPECT_EQ(receiver.check(f, unix_now_us), SignatureVerdict::kSigned);
  }
  EXPECT_EQ(link.signing().counters().sent_signed, sent.size());
  EXPECT_EQ(link.counters().frames_sent, sent.size());
}

}  // namespace
}  // namespace vtol::mavlink
