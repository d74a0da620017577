// MAVLink framing: the CRC, the header layout, decoding one frame from the start of a buffer and
// encoding a v2 frame. Written from the protocol description (mavlink.io); no generated headers.
//
// A frame is magic, header, payload, checksum and (v2, signed) a 13-byte signature. The checksum
// is CRC-16/MCRF4XX over everything after the magic up to the checksum, then the message's
// CRC_EXTRA byte (mavlink_messages.hpp), so a frame is only verifiable for an id this codec
// knows. v2 senders trim trailing zero payload bytes; decoding zero-extends them again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace vtol::mavlink {

// ---- Protocol constants --------------------------------------------------------------------

constexpr std::uint8_t kMagicV2 = 0xFD;
constexpr std::uint8_t kMagicV1 = 0xFE;
constexpr std::size_t kHeaderLenV2 = 10;  // magic .. msgid[2]
constexpr std::size_t kHeaderLenV1 = 6;   // magic .. msgid
constexpr std::size_t kChecksumLen = 2;
constexpr std::size_t kSignatureLen = 13;
constexpr std::size_t kMaxFrameLen = kHeaderLenV2 + 255 + kChecksumLen + kSignatureLen;  // 280
constexpr std::uint8_t kIncompatFlagSigned = 0x01;

// ---- CRC -----------------------------------------------------------------------------------

constexpr std::uint16_t kCrcInit = 0xFFFF;
// CRC-16/MCRF4XX (X.25 polynomial 0x1021 reflected, init 0xFFFF, no final xor), one byte.
std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc);
std::uint16_t crc_accumulate(const std::uint8_t* data, std::size_t n, std::uint16_t crc);
inline std::uint16_t crc_calculate(const std::uint8_t* data, std::size_t n) {
  return crc_accumulate(data, n, kCrcInit);
}

// ---- Frames ----------------------------------------------------------------------------------

struct Frame {
  bool v2 = true;
  std::uint8_t incompat_flags = 0;  // v2 only
  std::uint8_t compat_flags = 0;    // v2 only
  std::uint8_t seq = 0;
  std::uint8_t system_id = 0;
  std::uint8_t component_id = 0;
  std::uint32_t message_id = 0;
  // Zero-extended to the message's full length when the id is known (v2 senders trim zeros).
  std::vector<std::uint8_t> payload;
  std::vector<std::uint8_t> raw;  // the exact bytes of the frame on the wire
  // Signed frames (incompat flag 0x01): the signature block after the checksum. The signature
  // itself is checked by mavlink::Signing (mavlink_signing.hpp), which has the key; decoding
  // keeps the link id and timestamp.
  bool is_signed() const { return v2 && (incompat_flags & kIncompatFlagSigned) != 0; }
  std::uint8_t link_id = 0;
  std::uint64_t signature_timestamp = 0;  // 10 µs units since 2015-01-01 00:00 UTC (48 bits)
};

inline bool is_magic_byte(std::uint8_t b) {
  return b == kMagicV2 || b == kMagicV1;
}

// The header of a frame as on the wire (v1 has no flags: they read as 0).
struct FrameHeader {
  bool v2;
  std::size_t header_len;
  std::uint8_t len, incompat_flags, compat_flags, seq, system_id, component_id;
  std::uint32_t message_id;
};
// nullopt when data[0] is not a magic byte or fewer than the header's bytes are present.
std::optional<FrameHeader> read_frame_header(const std::uint8_t* data, std::size_t n);

// Outcome of decoding the bytes at the start of a buffer that begins with a magic byte.
enum class DecodeResult {
  kOk,                // a valid frame; `consumed` = its length
  kNeedMore,          // not enough bytes yet to decide
  kNotMagic,          // data[0] is not 0xFD/0xFE
  kCrcError,          // known id, checksum mismatch (not a frame, or a damaged one)
  kUnknownId,         // id not in the table: framing taken from the header, CRC unchecked
  kRejectedIncompat,  // valid checksum but incompat flags we do not support (not signing)
  kBadLength,         // v1 frame longer than its (known) message: not a frame
};
const char* to_string(DecodeResult result);

// Length a frame starting at data[0] claims (header, payload, checksum, signature), or nullopt
// when fewer than the header bytes are present or data[0] is not a magic byte.
std::optional<std::size_t> claimed_frame_length(const std::uint8_t* data, std::size_t n);

// Decodes one frame from the start of data (n bytes available). Never reads past data + n. On
// kOk fills out. Otherwise, once the header is there, out has the header fields (version, flags,
// seq, ids) and an empty payload; raw is set on kUnknownId and kRejectedIncompat too. For kOk,
// kUnknownId and kRejectedIncompat sets consumed to the claimed frame length. Shared by Parser
// (streams) and TlogReader (records).
DecodeResult decode_frame(const std::uint8_t* data, std::size_t n, Frame& out,
                          std::size_t& consumed);

// v2 frame encoder for one (system, component) with its own sequence counter.
class Encoder {
 public:
  Encoder(std::uint8_t system_id, std::uint8_t component_id)
      : system_id_(system_id), component_id_(component_id) {}
  // The whole frame; trailing zero payload bytes are trimmed (at least 1 byte kept). Empty when
  // the id is unknown (no CRC_EXTRA) or the payload exceeds 255 bytes. incompat_flags go into
  // the header (and so the checksum): kIncompatFlagSigned for a frame mavlink::Signing then
  // appends its signature to.
  std::vector<std::uint8_t> encode(std::uint32_t message_id,
                                   const std::vector<std::uint8_t>& full_payload,
                                   std::uint8_t incompat_flags = 0);
  // One of the message structs (mavlink_messages.hpp): encode(M::kId, pack(m)).
  template <typename Message>
  std::vector<std::uint8_t> encode(const Message& m) {
    return encode(Message::kId, pack(m));
  }
  std::uint8_t next_seq() const { return seq_; }
  std::uint8_t system_id() const { return system_id_; }
  std::uint8_t component_id() const { return component_id_; }

 private:
  std::uint8_t system_id_;
  std::uint8_t component_id_;
  std::uint8_t seq_ = 0;
};

}  // namespace vtol::mavlink
