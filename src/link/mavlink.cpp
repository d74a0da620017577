#include "vtolpilot/link/mavlink.hpp"

#include <algorithm>
#include <cstring>

namespace vtol::mavlink {

// ---- CRC and message table -----------------------------------------------------------------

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

const std::vector<MessageInfo>& known_messages() {
  // CRC_EXTRA and full payload lengths from common.xml (see FIELD-NOTES.md).
  static const std::vector<MessageInfo> kTable = {
      {kMsgIdHeartbeat, "HEARTBEAT", 50, 9},
      {kMsgIdSysStatus, "SYS_STATUS", 124, 43},
      {kMsgIdAttitude, "ATTITUDE", 39, 28},
      {kMsgIdLocalPositionNed, "LOCAL_POSITION_NED", 185, 28},
      {kMsgIdGlobalPositionInt, "GLOBAL_POSITION_INT", 104, 28},
      {kMsgIdCommandLong, "COMMAND_LONG", 152, 33},
      {kMsgIdCommandAck, "COMMAND_ACK", 143, 10},
      {kMsgIdSetPositionTargetLocalNed, "SET_POSITION_TARGET_LOCAL_NED", 143, 53},
      {kMsgIdPositionTargetLocalNed, "POSITION_TARGET_LOCAL_NED", 140, 51},
      {kMsgIdOpticalFlowRad, "OPTICAL_FLOW_RAD", 138, 44},
      {kMsgIdTimesync, "TIMESYNC", 34, 18},
      {kMsgIdDistanceSensor, "DISTANCE_SENSOR", 85, 39},
      {kMsgIdAltitude, "ALTITUDE", 47, 32},
      {kMsgIdLandingTarget, "LANDING_TARGET", 200, 60},
      {kMsgIdStatustext, "STATUSTEXT", 83, 54},
  };
  return kTable;
}

const MessageInfo* find_message(std::uint32_t message_id) {
  for (const MessageInfo& info : known_messages()) {
    if (info.id == message_id) return &info;
  }
  return nullptr;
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

namespace {

bool is_magic(std::uint8_t b) {
  return b == kMagicV2 || b == kMagicV1;
}

// The header fields that identify the sender, valid once the header is present.
struct HeaderFields {
  bool v2;
  std::size_t header_len;
  std::uint8_t len, incompat_flags, compat_flags, seq, system_id, component_id;
  std::uint32_t message_id;
};

std::optional<HeaderFields> read_header(const std::uint8_t* data, std::size_t n) {
  if (n == 0 || !is_magic(data[0])) return std::nullopt;
  HeaderFields h{};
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

std::size_t frame_length(const HeaderFields& h) {
  const bool is_signed = h.v2 && (h.incompat_flags & kIncompatFlagSigned) != 0;
  return h.header_len + h.len + kChecksumLen + (is_signed ? kSignatureLen : 0);
}

}  // namespace

std::optional<std::size_t> claimed_frame_length(const std::uint8_t* data, std::size_t n) {
  const std::optional<HeaderFields> h = read_header(data, n);
  if (!h) return std::nullopt;
  return frame_length(*h);
}

DecodeResult decode_frame(const std::uint8_t* data, std::size_t n, Frame& out,
                          std::size_t& consumed) {
  if (n == 0) return DecodeResult::kNeedMore;
  if (!is_magic(data[0])) return DecodeResult::kNotMagic;
  const std::optional<HeaderFields> h = read_header(data, n);
  if (!h) return DecodeResult::kNeedMore;
  const MessageInfo* info = find_message(h->message_id);
  // v1 cannot carry extensions, so a longer v1 payload is noise; decide now rather than wait
  // for up to 255 bytes. (v2 frames may be longer: a newer definition can add extensions.)
  if (!h->v2 && info != nullptr && h->len > info->payload_len) return DecodeResult::kBadLength;
  const std::size_t total = frame_length(*h);
  if (n < total) return DecodeResult::kNeedMore;

  if (info == nullptr) {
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
  // The checksum proves this is a frame; we cannot verify signatures or honour unknown flags.
  if (h->v2 && h->incompat_flags != 0) return DecodeResult::kRejectedIncompat;

  out.v2 = h->v2;
  out.incompat_flags = h->incompat_flags;
  out.compat_flags = h->compat_flags;
  out.seq = h->seq;
  out.system_id = h->system_id;
  out.component_id = h->component_id;
  out.message_id = h->message_id;
  out.payload.assign(data + h->header_len, data + crc_pos);
  if (out.payload.size() < info->payload_len) out.payload.resize(info->payload_len, 0);
  out.raw.assign(data, data + total);
  return DecodeResult::kOk;
}

// ---- Parser ----------------------------------------------------------------------------------

void Parser::note_sequence(std::uint8_t system_id, std::uint8_t component_id, std::uint8_t seq) {
  const auto key = std::make_pair(system_id, component_id);
  auto it = last_seq_.find(key);
  if (it != last_seq_.end()) {
    stats_.lost_frames += static_cast<std::uint8_t>(seq - it->second - 1);
    it->second = seq;
  } else {
    last_seq_.emplace(key, seq);
  }
}

namespace {

enum class UnknownVerdict { kSkipWhole, kNotAFrame, kWait };

// An unknown id's CRC cannot be checked, so its header may be noise. Trust its length only if
// a frame starts right after it and no frame we can verify starts inside it: then noise never
// costs a real frame, and real unknown frames (most of an autopilot's stream) are skipped
// whole, with their sequence numbers.
UnknownVerdict judge_unknown(const std::uint8_t* p, std::size_t len, std::size_t avail) {
  bool inner_incomplete = false;
  for (std::size_t q = 1; q < len; ++q) {
    if (!is_magic(p[q])) continue;
    const std::optional<HeaderFields> h = read_header(p + q, avail - q);
    if (!h) {
      inner_incomplete = true;
      continue;
    }
    if (find_message(h->message_id) == nullptr) continue;  // nothing verifiable starts here
    Frame inner;
    std::size_t inner_len = 0;
    switch (decode_frame(p + q, avail - q, inner, inner_len)) {
      case DecodeResult::kOk:
      case DecodeResult::kRejectedIncompat:
        return UnknownVerdict::kNotAFrame;  // a real frame hides in it: resync now
      case DecodeResult::kNeedMore:
        inner_incomplete = true;
        break;
      default:
        break;
    }
  }
  if (avail > len && !is_magic(p[len])) return UnknownVerdict::kNotAFrame;
  // Wait for the next frame's header: then every candidate inside can be judged too.
  if (avail < len + kHeaderLenV2 || inner_incomplete) return UnknownVerdict::kWait;
  return UnknownVerdict::kSkipWhole;
}

}  // namespace

void Parser::push(const std::uint8_t* data, std::size_t n, std::vector<Frame>& out) {
  stats_.bytes_received += n;
  buffer_.insert(buffer_.end(), data, data + n);

  bool waiting = false;
  while (!waiting && start_ < buffer_.size()) {
    const std::uint8_t* p = buffer_.data() + start_;
    const std::size_t avail = buffer_.size() - start_;
    if (!is_magic(p[0])) {
      ++stats_.garbage_bytes;
      ++start_;
      continue;
    }
    Frame frame;
    std::size_t consumed = 0;
    switch (decode_frame(p, avail, frame, consumed)) {
      case DecodeResult::kOk:
        ++stats_.frames_ok;
        note_sequence(frame.system_id, frame.component_id, frame.seq);
        out.push_back(std::move(frame));
        start_ += consumed;
        break;
      case DecodeResult::kRejectedIncompat: {
        ++stats_.rejected_incompat;
        const std::optional<HeaderFields> h = read_header(p, avail);
        note_sequence(h->system_id, h->component_id, h->seq);
        start_ += consumed;
        break;
      }
      case DecodeResult::kUnknownId:
        switch (judge_unknown(p, consumed, avail)) {
          case UnknownVerdict::kSkipWhole: {
            ++stats_.unknown_ids;
            const std::optional<HeaderFields> h = read_header(p, avail);
            note_sequence(h->system_id, h->component_id, h->seq);
            start_ += consumed;
            break;
          }
          case UnknownVerdict::kNotAFrame:
            ++stats_.garbage_bytes;
            ++start_;
            break;
          case UnknownVerdict::kWait:
            waiting = true;
            break;
        }
        break;
      case DecodeResult::kCrcError:
        ++stats_.crc_errors;
        ++stats_.garbage_bytes;
        ++start_;  // restart the search inside the false frame
        break;
      case DecodeResult::kBadLength:
        ++stats_.garbage_bytes;
        ++start_;
        break;
      case DecodeResult::kNeedMore:
        waiting = true;
        break;
      case DecodeResult::kNotMagic:
        break;  // excluded above
    }
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
  start_ = 0;
}

// ---- Encoder ---------------------------------------------------------------------------------

std::vector<std::uint8_t> Encoder::encode(std::uint32_t message_id,
                                          const std::vector<std::uint8_t>& full_payload) {
  const MessageInfo* info = find_message(message_id);
  if (info == nullptr || full_payload.size() > 255 || message_id > 0xFFFFFF) return {};
  std::size_t len = full_payload.size();
  while (len > 1 && full_payload[len - 1] == 0) --len;  // v2 trims trailing zeros, keeps one
  std::vector<std::uint8_t> frame;
  frame.reserve(kHeaderLenV2 + std::max<std::size_t>(len, 1) + kChecksumLen);
  frame.push_back(kMagicV2);
  frame.push_back(static_cast<std::uint8_t>(std::max<std::size_t>(len, 1)));
  frame.push_back(0);  // incompat_flags: unsigned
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

// ---- Field helpers ---------------------------------------------------------------------------

void PayloadWriter::u8(std::size_t offset, std::uint8_t v) {
  if (offset < bytes_.size()) bytes_[offset] = v;
}
void PayloadWriter::u16(std::size_t offset, std::uint16_t v) {
  for (std::size_t i = 0; i < 2; ++i) u8(offset + i, static_cast<std::uint8_t>(v >> (8 * i)));
}
void PayloadWriter::u32(std::size_t offset, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) u8(offset + i, static_cast<std::uint8_t>(v >> (8 * i)));
}
void PayloadWriter::u64(std::size_t offset, std::uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) u8(offset + i, static_cast<std::uint8_t>(v >> (8 * i)));
}
void PayloadWriter::f32(std::size_t offset, float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  u32(offset, bits);
}

std::uint8_t PayloadReader::u8(std::size_t offset) const {
  return offset < bytes_.size() ? bytes_[offset] : 0;
}
std::uint16_t PayloadReader::u16(std::size_t offset) const {
  return static_cast<std::uint16_t>(u8(offset) | (static_cast<std::uint16_t>(u8(offset + 1)) << 8));
}
std::uint32_t PayloadReader::u32(std::size_t offset) const {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(u8(offset + i)) << (8 * i);
  return v;
}
std::uint64_t PayloadReader::u64(std::size_t offset) const {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8(offset + i)) << (8 * i);
  return v;
}
float PayloadReader::f32(std::size_t offset) const {
  const std::uint32_t bits = u32(offset);
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// ---- Messages --------------------------------------------------------------------------------

namespace {
std::size_t full_len(std::uint32_t id) {
  return find_message(id)->payload_len;
}
}  // namespace

std::vector<std::uint8_t> pack(const Heartbeat& m) {
  PayloadWriter w(full_len(kMsgIdHeartbeat));
  w.u32(0, m.custom_mode);
  w.u8(4, m.type);
  w.u8(5, m.autopilot);
  w.u8(6, m.base_mode);
  w.u8(7, m.system_status);
  w.u8(8, m.mavlink_version);
  return w.take();
}

std::optional<Heartbeat> unpack_heartbeat(const Frame& frame) {
  if (frame.message_id != kMsgIdHeartbeat) return std::nullopt;
  const PayloadReader r(frame.payload);
  Heartbeat m;
  m.custom_mode = r.u32(0);
  m.type = r.u8(4);
  m.autopilot = r.u8(5);
  m.base_mode = r.u8(6);
  m.system_status = r.u8(7);
  m.mavlink_version = r.u8(8);
  return m;
}

std::vector<std::uint8_t> pack(const Statustext& m) {
  PayloadWriter w(full_len(kMsgIdStatustext));
  w.u8(0, m.severity);
  const std::size_t n = std::min(m.text.size(), kStatustextLen);
  for (std::size_t i = 0; i < n; ++i) w.u8(1 + i, static_cast<std::uint8_t>(m.text[i]));
  w.u16(51, 0);  // id: single-chunk message
  w.u8(53, 0);   // chunk_seq
  return w.take();
}

std::optional<Statustext> unpack_statustext(const Frame& frame) {
  if (frame.message_id != kMsgIdStatustext) return std::nullopt;
  const PayloadReader r(frame.payload);
  Statustext m;
  m.severity = r.u8(0);
  for (std::size_t i = 0; i < kStatustextLen; ++i) {
    const std::uint8_t c = r.u8(1 + i);
    if (c == 0) break;
    m.text.push_back(static_cast<char>(c));
  }
  return m;
}

std::vector<std::uint8_t> pack(const Attitude& m) {
  PayloadWriter w(full_len(kMsgIdAttitude));
  w.u32(0, m.time_boot_ms);
  w.f32(4, m.roll_rad);
  w.f32(8, m.pitch_rad);
  w.f32(12, m.yaw_rad);
  w.f32(16, m.rollspeed_rad_s);
  w.f32(20, m.pitchspeed_rad_s);
  w.f32(24, m.yawspeed_rad_s);
  return w.take();
}

std::optional<Attitude> unpack_attitude(const Frame& frame) {
  if (frame.message_id != kMsgIdAttitude) return std::nullopt;
  const PayloadReader r(frame.payload);
  Attitude m;
  m.time_boot_ms = r.u32(0);
  m.roll_rad = r.f32(4);
  m.pitch_rad = r.f32(8);
  m.yaw_rad = r.f32(12);
  m.rollspeed_rad_s = r.f32(16);
  m.pitchspeed_rad_s = r.f32(20);
  m.yawspeed_rad_s = r.f32(24);
  return m;
}

std::vector<std::uint8_t> pack(const CommandLong& m) {
  PayloadWriter w(full_len(kMsgIdCommandLong));
  w.f32(0, m.param1);
  w.f32(4, m.param2);
  w.f32(8, m.param3);
  w.f32(12, m.param4);
  w.f32(16, m.param5);
  w.f32(20, m.param6);
  w.f32(24, m.param7);
  w.u16(28, m.command);
  w.u8(30, m.target_system);
  w.u8(31, m.target_component);
  w.u8(32, m.confirmation);
  return w.take();
}

std::optional<CommandLong> unpack_command_long(const Frame& frame) {
  if (frame.message_id != kMsgIdCommandLong) return std::nullopt;
  const PayloadReader r(frame.payload);
  CommandLong m;
  m.param1 = r.f32(0);
  m.param2 = r.f32(4);
  m.param3 = r.f32(8);
  m.param4 = r.f32(12);
  m.param5 = r.f32(16);
  m.param6 = r.f32(20);
  m.param7 = r.f32(24);
  m.command = r.u16(28);
  m.target_system = r.u8(30);
  m.target_component = r.u8(31);
  m.confirmation = r.u8(32);
  return m;
}

std::vector<std::uint8_t> pack(const CommandAck& m) {
  PayloadWriter w(full_len(kMsgIdCommandAck));
  w.u16(0, m.command);
  w.u8(2, m.result);
  w.u8(3, m.progress);
  w.i32(4, m.result_param2);
  w.u8(8, m.target_system);
  w.u8(9, m.target_component);
  return w.take();
}

std::optional<CommandAck> unpack_command_ack(const Frame& frame) {
  if (frame.message_id != kMsgIdCommandAck) return std::nullopt;
  const PayloadReader r(frame.payload);
  CommandAck m;
  m.command = r.u16(0);
  m.result = r.u8(2);
  m.progress = r.u8(3);
  m.result_param2 = r.i32(4);
  m.target_system = r.u8(8);
  m.target_component = r.u8(9);
  return m;
}

}  // namespace vtol::mavlink
