// MAVLink 2 message signing (mavlink.io, guide/message_signing): signing what we send, checking
// what we accept, and the key file that holds the secret and the timestamp across restarts.
//
// Signature: the first 6 bytes of SHA-256(secret_key[32] ‖ header ‖ payload ‖ CRC[2] ‖
// link_id[1] ‖ timestamp[6]) — every byte of the frame from its magic up to the signature
// itself — appended after the link id and timestamp (13 bytes); the header's incompat flag 0x01
// marks it and is covered by the CRC. Timestamp: 48 bits in 10 µs units since 2015-01-01 00:00:00
// UTC, little-endian on the wire.
//
// Checking a signed frame (in this order, so that a frame without the key changes nothing): the
// signature must match our key; then its stream, (system id, component id, link id), must move
// forward: a timestamp not greater than the stream's last is a replay; a stream not heard yet
// is taken only if its timestamp is no more than one minute behind ours. An accepted timestamp
// newer than ours raises ours (the C library's rule, so that a device without a clock follows
// the link).
//
// Our timestamp: the greater of the Unix clock (injected) and the last one used plus 1, so it
// never repeats even when the clock steps back or frames go out faster than 10 µs apart. It
// starts at the key file's, which is a reservation: before a timestamp within kReserveMargin of
// the reserved one goes out, kReserve more is written to the file, so that after a restart (even
// a kill -9 or a board without a real-time clock) every timestamp is newer than all sent before.
// That costs one small write every ~15 s of signing and puts us up to 30 s ahead after a restart.
//
// Modes: off — nothing signed out, signed frames taken unchecked (as before signing existed);
// sign — everything we send signed, signed frames checked (a bad or replayed one is dropped),
// unsigned ones taken; require — everything we send signed, and every frame must be signed and
// pass, except RADIO_STATUS (radios inject it unsigned; PX4 and ArduPilot take it unsigned too).
// HEARTBEAT is not excepted: its mode and arming drive the flight logic as much as a command.
//
// Key file (PX4's layout): the 32-byte secret, then the timestamp as 8 bytes little-endian, 40
// bytes in all. Refused (as ssh refuses a private key) when it is not a regular file, not owned
// by us or root, readable or writable by group or others, not 40 bytes, or the key is all zero.
// The key is never installed from the link: SETUP_SIGNING is not decoded (see README, Signing).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/link/mavlink_frame.hpp"

namespace vtol::mavlink {

constexpr std::size_t kSecretKeyLen = 32;
constexpr std::size_t kSignatureValueLen = 6;  // of the 13-byte block: link id, timestamp, this
constexpr std::size_t kKeyFileLen = kSecretKeyLen + 8;
using SecretKey = std::array<std::uint8_t, kSecretKeyLen>;
using SignatureValue = std::array<std::uint8_t, kSignatureValueLen>;

// ---- Timestamps ------------------------------------------------------------------------------

constexpr TimeUs kSigningEpochUnixUs = 1'420'070'400LL * kUsPerSecond;  // 2015-01-01 00:00 UTC
constexpr std::uint64_t kSigningTicksPerSecond = 100'000;               // 10 µs units
constexpr std::uint64_t kMaxSigningTimestamp = (std::uint64_t{1} << 48) - 1;
// A new stream may be this far behind our timestamp (the spec's one minute).
constexpr std::uint64_t kNewStreamWindow = 60 * kSigningTicksPerSecond;
// The key file's timestamp is kept this far ahead of the newest sent, renewed within the margin.
constexpr std::uint64_t kReserve = 30 * kSigningTicksPerSecond;
constexpr std::uint64_t kReserveMargin = 15 * kSigningTicksPerSecond;

// A Unix time (µs) as a signing timestamp; 0 before 2015 (a board whose clock is not set).
std::uint64_t signing_timestamp_of_unix_us(TimeUs unix_us);

// ---- Signatures ------------------------------------------------------------------------------

// The signature of a frame's first n bytes (magic .. timestamp, i.e. all but the last 6).
SignatureValue signature_of(const SecretKey& key, const std::uint8_t* frame, std::size_t n);
// Appends link id, timestamp and signature to an encoded frame whose header has the signed flag.
void append_signature(std::vector<std::uint8_t>& frame, const SecretKey& key, std::uint8_t link_id,
                      std::uint64_t timestamp);
// A decoded frame's signature holds for the key (false for an unsigned frame). The comparison
// takes the same time wherever the bytes differ.
bool signature_matches(const Frame& frame, const SecretKey& key);

// ---- Key file --------------------------------------------------------------------------------

struct SigningKey {
  SecretKey secret{};
  std::uint64_t timestamp = 0;  // signing units: every timestamp sent before is older
};
Expected<SigningKey> read_key_file(const std::string& path);
// Creates (mode 0600) or replaces the whole file.
Status write_key_file(const std::string& path, const SigningKey& key);
// Rewrites only the timestamp, in place, and syncs it to the disk.
Status write_key_file_timestamp(const std::string& path, std::uint64_t timestamp);

// ---- Checking and signing --------------------------------------------------------------------

enum class SigningMode { kOff, kSign, kRequire };
const char* to_string(SigningMode mode);
std::optional<SigningMode> signing_mode_of(const std::string& name);

enum class SignatureVerdict {
  kUnchecked,        // mode off: taken as is
  kSigned,           // signed, signature and timestamp good
  kUnsigned,         // unsigned and the mode lets it in
  kRefusedUnsigned,  // require: unsigned
  kBadSignature,     // signed, but not with our key (or altered)
  kReplayed,         // the stream's timestamp did not move forward
  kStaleStream,      // a new stream more than a minute behind our timestamp
  kTooManyStreams,   // a new stream when kMaxStreams are known
  kNoKey,            // signed (or require) but no usable key: nothing can be checked
};
const char* to_string(SignatureVerdict verdict);
inline bool accepted(SignatureVerdict v) {
  return v == SignatureVerdict::kUnchecked || v == SignatureVerdict::kSigned ||
         v == SignatureVerdict::kUnsigned;
}
// require lets these in unsigned.
bool accepted_unsigned_when_required(std::uint32_t message_id);

// What signing did: frames by verdict, what went out, the key file's writes.
struct SigningCounters {
  std::uint64_t accepted_signed = 0;
  std::uint64_t accepted_unsigned = 0;  // sign mode, or require's exception
  std::uint64_t refused_unsigned = 0;
  std::uint64_t bad_signature = 0;
  std::uint64_t replayed = 0;
  std::uint64_t stale_stream = 0;
  std::uint64_t too_many_streams = 0;
  std::uint64_t no_key = 0;  // frames refused, in or out, for want of a key
  std::uint64_t sent_signed = 0;
  std::uint64_t timestamp_writes = 0;
  std::uint64_t timestamp_write_failures = 0;
  std::uint64_t refused() const {
    return refused_unsigned + bad_signature + replayed + stale_stream + too_many_streams;
  }
};
// "refused: N unsigned, N bad signature, ..." listing the non-zero reasons, for selftest.
std::string refusals_to_string(const SigningCounters& c);

class Signing {
 public:
  // Writes the key file's reservation; empty: not persisted (tests).
  using SaveTimestamp = std::function<Status(std::uint64_t timestamp)>;
  static constexpr std::size_t kMaxStreams = 64;

  // Off: no key needed. Otherwise the key, or why there is none (then nothing is sent and only
  // what the mode takes unsigned is accepted: fail closed).
  Signing() = default;
  Signing(SigningMode mode, Expected<SigningKey> key, std::uint8_t link_id, SaveTimestamp save);

  SigningMode mode() const { return mode_; }
  bool signs_outgoing() const { return mode_ != SigningMode::kOff; }
  // ok, or why the key could not be had.
  const Status& key_status() const { return key_status_; }
  // Judges one frame at Unix time unix_us (µs), updating the streams and counters.
  SignatureVerdict check(const Frame& frame, TimeUs unix_us);
  // Encodes a message, signed when the mode says so; empty when it cannot be (no key, or the
  // encoder refused it).
  std::vector<std::uint8_t> encode(Encoder& encoder, std::uint32_t message_id,
                                   const std::vector<std::uint8_t>& payload, TimeUs unix_us);
  // The timestamp the next frame sent at unix_us gets (and reserves ahead of it).
  std::uint64_t next_timestamp(TimeUs unix_us);
  const SigningCounters& counters() const { return counters_; }

 private:
  SignatureVerdict judge(const Frame& frame, TimeUs unix_us);
  void reserve(std::uint64_t timestamp);

  SigningMode mode_ = SigningMode::kOff;
  std::optional<SecretKey> key_;
  Status key_status_;
  std::uint8_t link_id_ = 0;
  SaveTimestamp save_;
  std::uint64_t timestamp_ = 0;  // the newest used or accepted
  std::uint64_t reserved_ = 0;   // the key file's: no timestamp at or past it has been used
  std::map<std::tuple<std::uint8_t, std::uint8_t, std::uint8_t>, std::uint64_t> streams_;
  SigningCounters counters_;
};

}  // namespace vtol::mavlink
