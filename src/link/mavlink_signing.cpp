// MAVLink 2 signing: signatures, the key file and the per-stream checks (see the header).
#include "vtolpilot/link/mavlink_signing.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "vtolpilot/link/sha256.hpp"

namespace vtol::mavlink {

namespace {

constexpr std::uint32_t kMsgIdRadioStatus = 109;
constexpr std::size_t kTimestampLen = 6;  // on the wire; 8 in the key file

std::uint64_t read_le(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = n; i-- > 0;) v = (v << 8) | p[i];
  return v;
}

void write_le(std::uint8_t* p, std::size_t n, std::uint64_t v) {
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

Error io_error(const std::string& path, const std::string& what) {
  return make_error(ErrorCode::kIo,
                    "signing key file " + path + ": " + what + ": " + std::strerror(errno));
}

Error invalid(const std::string& path, const std::string& what) {
  return make_error(ErrorCode::kInvalidArgument, "signing key file " + path + ": " + what);
}

// Closes a descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// Like ssh with a private key: only its owner (us, or root) may read or write it.
Status check_private(const std::string& path, int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return io_error(path, "cannot stat");
  if (!S_ISREG(st.st_mode)) return invalid(path, "not a regular file");
  if (st.st_uid != ::geteuid() && st.st_uid != 0)
    return invalid(path, "owned by uid " + std::to_string(st.st_uid) + ", not by us or root");
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return invalid(
        path, std::string("mode ") + mode + " lets group or others read or write it; chmod 600 it");
  }
  if (st.st_size != static_cast<off_t>(kKeyFileLen))
    return invalid(path, std::to_string(st.st_size) + " bytes, not " + std::to_string(kKeyFileLen) +
                             " (32-byte secret, 8-byte little-endian timestamp)");
  return ok_status();
}

Status write_all(const std::string& path, int fd, const std::uint8_t* data, std::size_t n,
                 off_t offset) {
  while (n > 0) {
    const ssize_t w = ::pwrite(fd, data, n, offset);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return io_error(path, "cannot write");
    data += w;
    n -= static_cast<std::size_t>(w);
    offset += w;
  }
  // The reservation is only a promise once it is on the disk.
  if (::fdatasync(fd) != 0) return io_error(path, "cannot sync");
  return ok_status();
}

}  // namespace

std::uint64_t signing_timestamp_of_unix_us(TimeUs unix_us) {
  if (unix_us <= kSigningEpochUnixUs) return 0;
  const auto ticks = static_cast<std::uint64_t>(unix_us - kSigningEpochUnixUs) / 10;
  return std::min(ticks, kMaxSigningTimestamp);
}

// ---- Signatures ------------------------------------------------------------------------------

SignatureValue signature_of(const SecretKey& key, const std::uint8_t* frame, std::size_t n) {
  Sha256 h;
  h.update(key.data(), key.size());
  h.update(frame, n);
  const Sha256Digest digest = h.finish();
  SignatureValue out{};
  std::copy(digest.begin(), digest.begin() + kSignatureValueLen, out.begin());
  return out;
}

void append_signature(std::vector<std::uint8_t>& frame, const SecretKey& key, std::uint8_t link_id,
                      std::uint64_t timestamp) {
  frame.push_back(link_id);
  std::uint8_t stamp[kTimestampLen];
  write_le(stamp, kTimestampLen, timestamp);
  frame.insert(frame.end(), stamp, stamp + kTimestampLen);
  const SignatureValue sig = signature_of(key, frame.data(), frame.size());
  frame.insert(frame.end(), sig.begin(), sig.end());
}

bool signature_matches(const Frame& frame, const SecretKey& key) {
  if (!frame.is_signed() || frame.raw.size() < kSignatureLen) return false;
  const std::size_t n = frame.raw.size() - kSignatureValueLen;
  const SignatureValue expected = signature_of(key, frame.raw.data(), n);
  std::uint8_t diff = 0;  // no early exit: the time taken says nothing of where they differ
  for (std::size_t i = 0; i < kSignatureValueLen; ++i) diff |= expected[i] ^ frame.raw[n + i];
  return diff == 0;
}

// ---- Key file --------------------------------------------------------------------------------

Expected<SigningKey> read_key_file(const std::string& path) {
  if (path.empty()) return invalid(path, "no path given (key_file)");
  Fd f{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (f.fd < 0) {
    return errno == ENOENT
               ? make_error(ErrorCode::kNotFound, "signing key file " + path + " does not exist")
               : io_error(path, "cannot open");
  }
  if (Status s = check_private(path, f.fd); !s) return s.error();
  std::uint8_t bytes[kKeyFileLen];
  std::size_t got = 0;
  while (got < kKeyFileLen) {
    const ssize_t r = ::read(f.fd, bytes + got, kKeyFileLen - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return io_error(path, "cannot read");
    got += static_cast<std::size_t>(r);
  }
  SigningKey key;
  std::copy(bytes, bytes + kSecretKeyLen, key.secret.begin());
  key.timestamp = read_le(bytes + kSecretKeyLen, 8);
  // PX4 and ArduPilot take an all-zero key for "signing not set up".
  if (std::all_of(key.secret.begin(), key.secret.end(), [](std::uint8_t b) { return b == 0; }))
    return invalid(path, "the secret is all zero (signing not set up)");
  return key;
}

Status write_key_file(const std::string& path, const SigningKey& key) {
  Fd f{::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600)};
  if (f.fd < 0) return io_error(path, "cannot create");
  if (::fchmod(f.fd, 0600) != 0) return io_error(path, "cannot chmod");  // an older file's mode
  std::uint8_t bytes[kKeyFileLen];
  std::copy(key.secret.begin(), key.secret.end(), bytes);
  write_le(bytes + kSecretKeyLen, 8, key.timestamp);
  return write_all(path, f.fd, bytes, kKeyFileLen, 0);
}

Status write_key_file_timestamp(const std::string& path, std::uint64_t timestamp) {
  Fd f{::open(path.c_str(), O_WRONLY | O_CLOEXEC)};
  if (f.fd < 0) return io_error(path, "cannot open for writing");
  if (Status s = check_private(path, f.fd); !s) return s;
  std::uint8_t bytes[8];
  write_le(bytes, 8, timestamp);
  return write_all(path, f.fd, bytes, 8, static_cast<off_t>(kSecretKeyLen));
}

// ---- Modes and verdicts ----------------------------------------------------------------------

const char* to_string(SigningMode mode) {
  switch (mode) {
    case SigningMode::kOff:
      return "off";
    case SigningMode::kSign:
      return "sign";
    case SigningMode::kRequire:
      return "require";
  }
  return "?";
}

std::optional<SigningMode> signing_mode_of(const std::string& name) {
  for (SigningMode m : {SigningMode::kOff, SigningMode::kSign, SigningMode::kRequire})
    if (name == to_string(m)) return m;
  return std::nullopt;
}

const char* to_string(SignatureVerdict verdict) {
  switch (verdict) {
    case SignatureVerdict::kUnchecked:
      return "unchecked";
    case SignatureVerdict::kSigned:
      return "signed";
    case SignatureVerdict::kUnsigned:
      return "unsigned";
    case SignatureVerdict::kRefusedUnsigned:
      return "refused-unsigned";
    case SignatureVerdict::kBadSignature:
      return "bad-signature";
    case SignatureVerdict::kReplayed:
      return "replayed";
    case SignatureVerdict::kStaleStream:
      return "stale-stream";
    case SignatureVerdict::kTooManyStreams:
      return "too-many-streams";
    case SignatureVerdict::kNoKey:
      return "no-key";
  }
  return "?";
}

bool accepted_unsigned_when_required(std::uint32_t message_id) {
  return message_id == kMsgIdRadioStatus;
}

std::string refusals_to_string(const SigningCounters& c) {
  std::string out;
  const auto add = [&out](std::uint64_t n, const char* what) {
    if (n == 0) return;
    out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  add(c.refused_unsigned, "unsigned");
  add(c.bad_signature, "bad signature");
  add(c.replayed, "replayed");
  add(c.stale_stream, "stale stream");
  add(c.too_many_streams, "too many streams");
  add(c.no_key, "without a key");
  return out.empty() ? "none refused" : "refused " + out;
}

// ---- Signing ---------------------------------------------------------------------------------

Signing::Signing(SigningMode mode, Expected<SigningKey> key, std::uint8_t link_id,
                 SaveTimestamp save)
    : mode_(mode), link_id_(link_id), save_(std::move(save)) {
  if (key) {
    key_ = key->secret;
    timestamp_ = key->timestamp;
    reserved_ = key->timestamp;
  } else {
    key_status_ = key.error();
  }
}

void Signing::reserve(std::uint64_t timestamp) {
  reserved_ = timestamp;
  if (!save_) return;
  ++counters_.timestamp_writes;
  // A failed write leaves signing working; only a restart's monotonicity is weaker (counted).
  if (!save_(timestamp)) ++counters_.timestamp_write_failures;
}

std::uint64_t Signing::next_timestamp(TimeUs unix_us) {
  timestamp_ = std::min(kMaxSigningTimestamp,
                        std::max(timestamp_ + 1, signing_timestamp_of_unix_us(unix_us)));
  if (timestamp_ + kReserveMargin >= reserved_)
    reserve(std::min(kMaxSigningTimestamp, timestamp_ + kReserve));
  return timestamp_;
}

std::vector<std::uint8_t> Signing::encode(Encoder& encoder, std::uint32_t message_id,
                                          const std::vector<std::uint8_t>& payload,
                                          TimeUs unix_us) {
  if (!signs_outgoing()) return encoder.encode(message_id, payload);
  if (!key_) {
    ++counters_.no_key;  // an unsigned frame would be a silent downgrade: nothing goes
    return {};
  }
  std::vector<std::uint8_t> frame = encoder.encode(message_id, payload, kIncompatFlagSigned);
  if (frame.empty()) return frame;
  append_signature(frame, *key_, link_id_, next_timestamp(unix_us));
  ++counters_.sent_signed;
  return frame;
}

SignatureVerdict Signing::judge(const Frame& frame, TimeUs unix_us) {
  if (mode_ == SigningMode::kOff) return SignatureVerdict::kUnchecked;
  if (!frame.is_signed()) {
    return mode_ == SigningMode::kSign || accepted_unsigned_when_required(frame.message_id)
               ? SignatureVerdict::kUnsigned
               : SignatureVerdict::kRefusedUnsigned;
  }
  if (!key_) return SignatureVerdict::kNoKey;
  if (!signature_matches(frame, *key_)) return SignatureVerdict::kBadSignature;
  // Only an authentic frame reaches the streams: nothing without the key can change them.
  const auto stream = std::make_tuple(frame.system_id, frame.component_id, frame.link_id);
  const std::uint64_t t = frame.signature_timestamp;
  const auto it = streams_.find(stream);
  if (it != streams_.end()) {
    if (t <= it->second) return SignatureVerdict::kReplayed;
    it->second = t;
  } else {
    const std::uint64_t ours = std::max(timestamp_, signing_timestamp_of_unix_us(unix_us));
    if (t + kNewStreamWindow < ours) return SignatureVerdict::kStaleStream;
    if (streams_.size() >= kMaxStreams) return SignatureVerdict::kTooManyStreams;
    streams_.emplace(stream, t);
  }
  timestamp_ = std::max(timestamp_, t);
  return SignatureVerdict::kSigned;
}

SignatureVerdict Signing::check(const Frame& frame, TimeUs unix_us) {
  const SignatureVerdict v = judge(frame, unix_us);
  // Indexed by the verdict, in its declaration order (kUnchecked: nothing to count).
  std::uint64_t* const counter[] = {
      nullptr,
      &counters_.accepted_signed,
      &counters_.accepted_unsigned,
      &counters_.refused_unsigned,
      &counters_.bad_signature,
      &counters_.replayed,
      &counters_.stale_stream,
      &counters_.too_many_streams,
      &counters_.no_key,
  };
  static_assert(sizeof counter / sizeof counter[0] ==
                static_cast<std::size_t>(SignatureVerdict::kNoKey) + 1);
  if (std::uint64_t* c = counter[static_cast<std::size_t>(v)]) ++*c;
  return v;
}

}  // namespace vtol::mavlink
