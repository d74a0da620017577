// CRC, frame decoding and v2 encoding. The only message knowledge used is the table's CRC_EXTRA
// and full payload length per id (find_message()).
#include "vtolpilot/link/mavlink_frame.hpp"

#include <algorithm>

#include "vtolpilot/link/mavlink_messages.hpp"

namespace vtol::mavlink {

// ---- CRC -----------------------------------------------------------------------------------

std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) {
  // The byte-wise form of the reflected CCITT CRC used by MAVLink (as in its C library spec).
  std::uint8_t tmp = byte ^ static_cast<std::uint8_t>(crc & 0xFF);
  tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^
                                    (static_cast<std::uint16_t>(tmp) << 3) ^
                                    (static_cast<std::uint16_t>(tmp) >> 4));
}

std::uint16_t crc_accumulate(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = crc_accumulate(data[i], crc);
  return crc;
}

// ---- Frame decoding --------------------------------------------------------------------------

const char* to_string(DecodeResult result) {
  switch (result) {
    case DecodeResult::kOk:
      return "ok";
    case DecodeResult::kNeedMore:
      return "need-more";
    case DecodeResult::kNotMagic:
      return "not-magic";
    case DecodeResult::kCrcError:
      return "crc-error";
    case DecodeResult::kUnknownId:
      return "unknown-id";
    case DecodeResult::kRejectedIncompat:
      return "rejected-incompat";
    case DecodeResult::kBadLength:
      return "bad-length";
  }
  return "unknown";
}

std::optional<FrameHeader> read_frame_header(const std::uint8_t* data, std::size_t n) {
  if (n == 0 || !is_magic_byte(data[0])) return std::nullopt;
  FrameHeader h{};
  h.v2 = data[0] == kMagicV2;
  h.header_len = h.v2 ? kHeaderLenV2 : kHeaderLenV1;
  if (n < h.header_len) return std::nullopt;
  h.len = data[1];
  if (h.v2) {
    h.incompat_flags = data[2];
    h.compat_flags = data[3];
    h.seq = data[4];
    h.system_id = data[5];
    h.component_id = data[6];
    h.message_id = static_cast<std::uint32_t>(data[7]) |
                   (static_cast<std::uint32_t>(data[8]) << 8) |
                   (static_cast<std::uint32_t>(data[9]) << 16);
  } else {
    h.seq = data[2];
    h.system_id = data[3];
    h.component_id = data[4];
    h.message_id = data[5];
  }
  return h;
}

namespace {

std::size_t frame_length(const FrameHeader& h) {
  const bool is_signed = h.v2 && (h.incompat_flags & kIncompatFlagSigned) != 0;
  return h.header_len + h.len + kChecksumLen + (is_signed ? kSignatureLen : 0);
}

}  // namespace

std::optional<std::size_t> claimed_frame_length(const std::uint8_t* data, std::size_t n) {
  const std::optional<FrameHeader> h = read_frame_header(data, n);
  if (!h) return std::nullopt;
  return frame_length(*h);
}

DecodeResult decode_frame(const std::uint8_t* data, std::size_t n, Frame& out,
                          std::size_t& consumed) {
  if (n == 0) return DecodeResult::kNeedMore;
  if (!is_magic_byte(data[0])) return DecodeResult::kNotMagic;
  const std::optional<FrameHeader> h = read_frame_header(data, n);
  if (!h) return DecodeResult::kNeedMore;
  out.v2 = h->v2;
  out.incompat_flags = h->incompat_flags;
  out.compat_flags = h->compat_flags;
  out.seq = h->seq;
  out.system_id = h->system_id;
  out.component_id = h->component_id;
  out.message_id = h->message_id;
  out.payload.clear();
  out.raw.clear();
  const MessageInfo* info = find_message(h->message_id);
  // v1 cannot carry extensions, so a longer v1 payload is noise; decide now rather than wait
  // for up to 255 bytes. (v2 frames may be longer: a newer definition can add extensions.)
  if (!h->v2 && info != nullptr && h->len > info->payload_len) return DecodeResult::kBadLength;
  const std::size_t total = frame_length(*h);
  if (n < total) return DecodeResult::kNeedMore;

  if (info == nullptr) {
    out.raw.assign(data, data + total);
    consumed = total;
    return DecodeResult::kUnknownId;
  }
  const std::size_t crc_pos = h->header_len + h->len;
  std::uint16_t crc = crc_accumulate(data + 1, crc_pos - 1, kCrcInit);
  crc = crc_accumulate(info->crc_extra, crc);
  const std::uint16_t wire_crc = static_cast<std::uint16_t>(
      data[crc_pos] | (static_cast<std::uint16_t>(data[crc_pos + 1]) << 8));
  if (crc != wire_crc) return DecodeResult::kCrcError;
  consumed = total;
  out.raw.assign(data, data + total);
  // The checksum proves this is a frame. Signed frames are taken here (whether their signature
  // holds is mavlink::Signing's to judge, with the key); a flag we do not know could change the
  // layout: rejected.
  if (h->v2 && (h->incompat_flags & ~kIncompatFlagSigned) != 0)
    return DecodeResult::kRejectedIncompat;
  out.link_id = 0;
  out.signature_timestamp = 0;
  if (out.is_signed()) {
    const std::uint8_t* sig = data + crc_pos + kChecksumLen;
    out.link_id = sig[0];
    for (int i = 6; i >= 1; --i) out.signature_timestamp = (out.signature_timestamp << 8) | sig[i];
  }

  out.payload.assign(data + h->header_len, data + crc_pos);
  if (out.payload.size() < info->payload_len) out.payload.resize(info->payload_len, 0);
  return DecodeResult::kOk;
}

// ---- Encoder ---------------------------------------------------------------------------------

std::vector<std::uint8_t> Encoder::encode(std::uint32_t message_id,
                                          const std::vector<std::uint8_t>& full_payload,
                                          std::uint8_t incompat_flags) {
  const MessageInfo* info = find_message(message_id);
  if (info == nullptr || full_payload.size() > 255 || message_id > 0xFFFFFF) return {};
  std::size_t len = full_payload.size();
  while (len > 1 && full_payload[len - 1] == 0) --len;  // v2 trims trailing zeros, keeps one
  std::vector<std::uint8_t> frame;
  frame.reserve(kHeaderLenV2 + std::max<std::size_t>(len, 1) + kChecksumLen + kSignatureLen);
  frame.push_back(kMagicV2);
  frame.push_back(static_cast<std::uint8_t>(std::max<std::size_t>(len, 1)));
  frame.push_back(incompat_flags);
  frame.push_back(0);  // compat_flags
  frame.push_back(seq_++);
  frame.push_back(system_id_);
  frame.push_back(component_id_);
  frame.push_back(static_cast<std::uint8_t>(message_id & 0xFF));
  frame.push_back(static_cast<std::uint8_t>((message_id >> 8) & 0xFF));
  frame.push_back(static_cast<std::uint8_t>((message_id >> 16) & 0xFF));
  if (len == 0) {
    frame.push_back(0);
  } else {
    frame.insert(frame.end(), full_payload.begin(),
                 full_payload.begin() + static_cast<std::ptrdiff_t>(len));
  }
  std::uint16_t crc = crc_accumulate(frame.data() + 1, frame.size() - 1, kCrcInit);
  crc = crc_accumulate(info->crc_extra, crc);
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  return frame;
}

}  // namespace vtol::mavlink
