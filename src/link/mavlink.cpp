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

std::size_t field_type_size(FieldType type) {
  switch (type) {
    case FieldType::kU8:
    case FieldType::kI8:
    case FieldType::kChar:
      return 1;
    case FieldType::kU16:
    case FieldType::kI16:
      return 2;
    case FieldType::kU32:
    case FieldType::kI32:
    case FieldType::kF32:
      return 4;
    case FieldType::kU64:
    case FieldType::kI64:
      return 8;
  }
  return 0;
}

const char* to_string(FieldType type) {
  switch (type) {
    case FieldType::kU8:
      return "uint8_t";
    case FieldType::kI8:
      return "int8_t";
    case FieldType::kU16:
      return "uint16_t";
    case FieldType::kI16:
      return "int16_t";
    case FieldType::kU32:
      return "uint32_t";
    case FieldType::kI32:
      return "int32_t";
    case FieldType::kU64:
      return "uint64_t";
    case FieldType::kI64:
      return "int64_t";
    case FieldType::kF32:
      return "float";
    case FieldType::kChar:
      return "char";
  }
  return "?";
}

const std::vector<MessageInfo>& known_messages() {
  // From common.xml (and minimal.xml for HEARTBEAT): ids, CRC_EXTRA, and every field in wire
  // order (sorted by type size, stable; extensions last in declaration order) with its offset.
  // tests/link/mavlink_definitions_test.cpp derives the same from the XML declarations.
  using T = FieldType;
  constexpr bool kExt = true;
  constexpr bool kBase = false;
  // Messages 84 and 85 share their first 50 bytes, then differ.
  auto with_position_target = [](std::initializer_list<FieldInfo> rest) {
    std::vector<FieldInfo> f = {{"time_boot_ms", T::kU32, 0, 1, kBase},
                                {"x", T::kF32, 4, 1, kBase},
                                {"y", T::kF32, 8, 1, kBase},
                                {"z", T::kF32, 12, 1, kBase},
                                {"vx", T::kF32, 16, 1, kBase},
                                {"vy", T::kF32, 20, 1, kBase},
                                {"vz", T::kF32, 24, 1, kBase},
                                {"afx", T::kF32, 28, 1, kBase},
                                {"afy", T::kF32, 32, 1, kBase},
                                {"afz", T::kF32, 36, 1, kBase},
                                {"yaw", T::kF32, 40, 1, kBase},
                                {"yaw_rate", T::kF32, 44, 1, kBase},
                                {"type_mask", T::kU16, 48, 1, kBase}};
    f.insert(f.end(), rest);
    return f;
  };
  static const std::vector<MessageInfo> kTable = {
      {kMsgIdHeartbeat,
       "HEARTBEAT",
       50,
       9,
       9,
       {{"custom_mode", T::kU32, 0, 1, kBase},
        {"type", T::kU8, 4, 1, kBase},
        {"autopilot", T::kU8, 5, 1, kBase},
        {"base_mode", T::kU8, 6, 1, kBase},
        {"system_status", T::kU8, 7, 1, kBase},
        {"mavlink_version", T::kU8, 8, 1, kBase}}},
      {kMsgIdSysStatus,
       "SYS_STATUS",
       124,
       43,
       31,
       {{"onboard_control_sensors_present", T::kU32, 0, 1, kBase},
        {"onboard_control_sensors_enabled", T::kU32, 4, 1, kBase},
        {"onboard_control_sensors_health", T::kU32, 8, 1, kBase},
        {"load", T::kU16, 12, 1, kBase},
        {"voltage_battery", T::kU16, 14, 1, kBase},
        {"current_battery", T::kI16, 16, 1, kBase},
        {"drop_rate_comm", T::kU16, 18, 1, kBase},
        {"errors_comm", T::kU16, 20, 1, kBase},
        {"errors_count1", T::kU16, 22, 1, kBase},
        {"errors_count2", T::kU16, 24, 1, kBase},
        {"errors_count3", T::kU16, 26, 1, kBase},
        {"errors_count4", T::kU16, 28, 1, kBase},
        {"battery_remaining", T::kI8, 30, 1, kBase},
        {"onboard_control_sensors_present_extended", T::kU32, 31, 1, kExt},
        {"onboard_control_sensors_enabled_extended", T::kU32, 35, 1, kExt},
        {"onboard_control_sensors_health_extended", T::kU32, 39, 1, kExt}}},
      {kMsgIdAttitude,
       "ATTITUDE",
       39,
       28,
       28,
       {{"time_boot_ms", T::kU32, 0, 1, kBase},
        {"roll", T::kF32, 4, 1, kBase},
        {"pitch", T::kF32, 8, 1, kBase},
        {"yaw", T::kF32, 12, 1, kBase},
        {"rollspeed", T::kF32, 16, 1, kBase},
        {"pitchspeed", T::kF32, 20, 1, kBase},
        {"yawspeed", T::kF32, 24, 1, kBase}}},
      {kMsgIdLocalPositionNed,
       "LOCAL_POSITION_NED",
       185,
       28,
       28,
       {{"time_boot_ms", T::kU32, 0, 1, kBase},
        {"x", T::kF32, 4, 1, kBase},
        {"y", T::kF32, 8, 1, kBase},
        {"z", T::kF32, 12, 1, kBase},
        {"vx", T::kF32, 16, 1, kBase},
        {"vy", T::kF32, 20, 1, kBase},
        {"vz", T::kF32, 24, 1, kBase}}},
      {kMsgIdGlobalPositionInt,
       "GLOBAL_POSITION_INT",
       104,
       28,
       28,
       {{"time_boot_ms", T::kU32, 0, 1, kBase},
        {"lat", T::kI32, 4, 1, kBase},
        {"lon", T::kI32, 8, 1, kBase},
        {"alt", T::kI32, 12, 1, kBase},
        {"relative_alt", T::kI32, 16, 1, kBase},
        {"vx", T::kI16, 20, 1, kBase},
        {"vy", T::kI16, 22, 1, kBase},
        {"vz", T::kI16, 24, 1, kBase},
        {"hdg", T::kU16, 26, 1, kBase}}},
      {kMsgIdCommandLong,
       "COMMAND_LONG",
       152,
       33,
       33,
       {{"param1", T::kF32, 0, 1, kBase},
        {"param2", T::kF32, 4, 1, kBase},
        {"param3", T::kF32, 8, 1, kBase},
        {"param4", T::kF32, 12, 1, kBase},
        {"param5", T::kF32, 16, 1, kBase},
        {"param6", T::kF32, 20, 1, kBase},
        {"param7", T::kF32, 24, 1, kBase},
        {"command", T::kU16, 28, 1, kBase},
        {"target_system", T::kU8, 30, 1, kBase},
        {"target_component", T::kU8, 31, 1, kBase},
        {"confirmation", T::kU8, 32, 1, kBase}}},
      {kMsgIdCommandAck,
       "COMMAND_ACK",
       143,
       10,
       3,
       {{"command", T::kU16, 0, 1, kBase},
        {"result", T::kU8, 2, 1, kBase},
        {"progress", T::kU8, 3, 1, kExt},
        {"result_param2", T::kI32, 4, 1, kExt},
        {"target_system", T::kU8, 8, 1, kExt},
        {"target_component", T::kU8, 9, 1, kExt}}},
      {kMsgIdSetPositionTargetLocalNed, "SET_POSITION_TARGET_LOCAL_NED", 143, 53, 53,
       with_position_target({{"target_system", T::kU8, 50, 1, kBase},
                             {"target_component", T::kU8, 51, 1, kBase},
                             {"coordinate_frame", T::kU8, 52, 1, kBase}})},
      {kMsgIdPositionTargetLocalNed, "POSITION_TARGET_LOCAL_NED", 140, 51, 51,
       with_position_target({{"coordinate_frame", T::kU8, 50, 1, kBase}})},
      {kMsgIdOpticalFlowRad,
       "OPTICAL_FLOW_RAD",
       138,
       44,
       44,
       {{"time_usec", T::kU64, 0, 1, kBase},
        {"integration_time_us", T::kU32, 8, 1, kBase},
        {"integrated_x", T::kF32, 12, 1, kBase},
        {"integrated_y", T::kF32, 16, 1, kBase},
        {"integrated_xgyro", T::kF32, 20, 1, kBase},
        {"integrated_ygyro", T::kF32, 24, 1, kBase},
        {"integrated_zgyro", T::kF32, 28, 1, kBase},
        {"time_delta_distance_us", T::kU32, 32, 1, kBase},
        {"distance", T::kF32, 36, 1, kBase},
        {"temperature", T::kI16, 40, 1, kBase},
        {"sensor_id", T::kU8, 42, 1, kBase},
        {"quality", T::kU8, 43, 1, kBase}}},
      {kMsgIdTimesync,
       "TIMESYNC",
       34,
       18,
       16,
       {{"tc1", T::kI64, 0, 1, kBase},
        {"ts1", T::kI64, 8, 1, kBase},
        {"target_system", T::kU8, 16, 1, kExt},
        {"target_component", T::kU8, 17, 1, kExt}}},
      {kMsgIdDistanceSensor,
       "DISTANCE_SENSOR",
       85,
       39,
       14,
       {{"time_boot_ms", T::kU32, 0, 1, kBase},
        {"min_distance", T::kU16, 4, 1, kBase},
        {"max_distance", T::kU16, 6, 1, kBase},
        {"current_distance", T::kU16, 8, 1, kBase},
        {"type", T::kU8, 10, 1, kBase},
        {"id", T::kU8, 11, 1, kBase},
        {"orientation", T::kU8, 12, 1, kBase},
        {"covariance", T::kU8, 13, 1, kBase},
        {"horizontal_fov", T::kF32, 14, 1, kExt},
        {"vertical_fov", T::kF32, 18, 1, kExt},
        {"quaternion", T::kF32, 22, 4, kExt},
        {"signal_quality", T::kU8, 38, 1, kExt}}},
      {kMsgIdAltitude,
       "ALTITUDE",
       47,
       32,
       32,
       {{"time_usec", T::kU64, 0, 1, kBase},
        {"altitude_monotonic", T::kF32, 8, 1, kBase},
        {"altitude_amsl", T::kF32, 12, 1, kBase},
        {"altitude_local", T::kF32, 16, 1, kBase},
        {"altitude_relative", T::kF32, 20, 1, kBase},
        {"altitude_terrain", T::kF32, 24, 1, kBase},
        {"bottom_clearance", T::kF32, 28, 1, kBase}}},
      {kMsgIdLandingTarget,
       "LANDING_TARGET",
       200,
       60,
       30,
       {{"time_usec", T::kU64, 0, 1, kBase},
        {"angle_x", T::kF32, 8, 1, kBase},
        {"angle_y", T::kF32, 12, 1, kBase},
        {"distance", T::kF32, 16, 1, kBase},
        {"size_x", T::kF32, 20, 1, kBase},
        {"size_y", T::kF32, 24, 1, kBase},
        {"target_num", T::kU8, 28, 1, kBase},
        {"frame", T::kU8, 29, 1, kBase},
        {"x", T::kF32, 30, 1, kExt},
        {"y", T::kF32, 34, 1, kExt},
        {"z", T::kF32, 38, 1, kExt},
        {"q", T::kF32, 42, 4, kExt},
        {"type", T::kU8, 58, 1, kExt},
        {"position_valid", T::kU8, 59, 1, kExt}}},
      {kMsgIdExtendedSysState,
       "EXTENDED_SYS_STATE",
       130,
       2,
       2,
       {{"vtol_state", T::kU8, 0, 1, kBase}, {"landed_state", T::kU8, 1, 1, kBase}}},
      {kMsgIdStatustext,
       "STATUSTEXT",
       83,
       54,
       51,
       {{"severity", T::kU8, 0, 1, kBase},
        {"text", T::kChar, 1, 50, kBase},
        {"id", T::kU16, 51, 1, kExt},
        {"chunk_seq", T::kU8, 53, 1, kExt}}},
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
  // The checksum proves this is a frame; we cannot verify signatures or honour unknown flags.
  if (h->v2 && h->incompat_flags != 0) return DecodeResult::kRejectedIncompat;

  out.payload.assign(data + h->header_len, data + crc_pos);
  if (out.payload.size() < info->payload_len) out.payload.resize(info->payload_len, 0);
  return DecodeResult::kOk;
}

// ---- Parser ----------------------------------------------------------------------------------

void Parser::note_sequence(std::uint8_t system_id, std::uint8_t component_id, std::uint8_t seq) {
  const auto key = std::make_pair(system_id, component_id);
  auto it = senders_.find(key);
  if (it != senders_.end()) {
    const auto gap = static_cast<std::uint8_t>(seq - it->second.last_seq - 1);
    stats_.lost_frames += gap;
    it->second.lost += gap;
    it->second.last_seq = seq;
  } else {
    senders_.emplace(key, SenderSeq{seq, 0});
  }
}

std::uint64_t Parser::lost_frames(std::uint8_t system_id, std::uint8_t component_id) const {
  auto it = senders_.find(std::make_pair(system_id, component_id));
  return it == senders_.end() ? 0 : it->second.lost;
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
// Offsets are the wire offsets of known_messages() (a test checks them field by field).

namespace {
std::size_t full_len(std::uint32_t id) {
  return find_message(id)->payload_len;
}
}  // namespace

std::vector<std::uint8_t> pack(const Heartbeat& m) {
  PayloadWriter w(full_len(Heartbeat::kId));
  w.u32(0, m.custom_mode);
  w.u8(4, m.type);
  w.u8(5, m.autopilot);
  w.u8(6, m.base_mode);
  w.u8(7, m.system_status);
  w.u8(8, m.mavlink_version);
  return w.take();
}

std::optional<Heartbeat> unpack_heartbeat(const Frame& frame) {
  if (frame.message_id != Heartbeat::kId) return std::nullopt;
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

std::vector<std::uint8_t> pack(const SysStatus& m) {
  PayloadWriter w(full_len(SysStatus::kId));
  w.u32(0, m.onboard_control_sensors_present);
  w.u32(4, m.onboard_control_sensors_enabled);
  w.u32(8, m.onboard_control_sensors_health);
  w.u16(12, m.load_permille);
  w.u16(14, m.voltage_battery_mv);
  w.i16(16, m.current_battery_ca);
  w.u16(18, m.drop_rate_comm_cpct);
  w.u16(20, m.errors_comm);
  w.u16(22, m.errors_count1);
  w.u16(24, m.errors_count2);
  w.u16(26, m.errors_count3);
  w.u16(28, m.errors_count4);
  w.i8(30, m.battery_remaining_pct);
  w.u32(31, m.onboard_control_sensors_present_extended);
  w.u32(35, m.onboard_control_sensors_enabled_extended);
  w.u32(39, m.onboard_control_sensors_health_extended);
  return w.take();
}

std::optional<SysStatus> unpack_sys_status(const Frame& frame) {
  if (frame.message_id != SysStatus::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  SysStatus m;
  m.onboard_control_sensors_present = r.u32(0);
  m.onboard_control_sensors_enabled = r.u32(4);
  m.onboard_control_sensors_health = r.u32(8);
  m.load_permille = r.u16(12);
  m.voltage_battery_mv = r.u16(14);
  m.current_battery_ca = r.i16(16);
  m.drop_rate_comm_cpct = r.u16(18);
  m.errors_comm = r.u16(20);
  m.errors_count1 = r.u16(22);
  m.errors_count2 = r.u16(24);
  m.errors_count3 = r.u16(26);
  m.errors_count4 = r.u16(28);
  m.battery_remaining_pct = r.i8(30);
  m.onboard_control_sensors_present_extended = r.u32(31);
  m.onboard_control_sensors_enabled_extended = r.u32(35);
  m.onboard_control_sensors_health_extended = r.u32(39);
  return m;
}

std::vector<std::uint8_t> pack(const Attitude& m) {
  PayloadWriter w(full_len(Attitude::kId));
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
  if (frame.message_id != Attitude::kId) return std::nullopt;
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

std::vector<std::uint8_t> pack(const LocalPositionNed& m) {
  PayloadWriter w(full_len(LocalPositionNed::kId));
  w.u32(0, m.time_boot_ms);
  w.f32(4, m.x_m);
  w.f32(8, m.y_m);
  w.f32(12, m.z_m);
  w.f32(16, m.vx_m_s);
  w.f32(20, m.vy_m_s);
  w.f32(24, m.vz_m_s);
  return w.take();
}

std::optional<LocalPositionNed> unpack_local_position_ned(const Frame& frame) {
  if (frame.message_id != LocalPositionNed::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  LocalPositionNed m;
  m.time_boot_ms = r.u32(0);
  m.x_m = r.f32(4);
  m.y_m = r.f32(8);
  m.z_m = r.f32(12);
  m.vx_m_s = r.f32(16);
  m.vy_m_s = r.f32(20);
  m.vz_m_s = r.f32(24);
  return m;
}

std::vector<std::uint8_t> pack(const GlobalPositionInt& m) {
  PayloadWriter w(full_len(GlobalPositionInt::kId));
  w.u32(0, m.time_boot_ms);
  w.i32(4, m.lat_degE7);
  w.i32(8, m.lon_degE7);
  w.i32(12, m.alt_mm);
  w.i32(16, m.relative_alt_mm);
  w.i16(20, m.vx_cm_s);
  w.i16(22, m.vy_cm_s);
  w.i16(24, m.vz_cm_s);
  w.u16(26, m.hdg_cdeg);
  return w.take();
}

std::optional<GlobalPositionInt> unpack_global_position_int(const Frame& frame) {
  if (frame.message_id != GlobalPositionInt::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  GlobalPositionInt m;
  m.time_boot_ms = r.u32(0);
  m.lat_degE7 = r.i32(4);
  m.lon_degE7 = r.i32(8);
  m.alt_mm = r.i32(12);
  m.relative_alt_mm = r.i32(16);
  m.vx_cm_s = r.i16(20);
  m.vy_cm_s = r.i16(22);
  m.vz_cm_s = r.i16(24);
  m.hdg_cdeg = r.u16(26);
  return m;
}

std::vector<std::uint8_t> pack(const CommandLong& m) {
  PayloadWriter w(full_len(CommandLong::kId));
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
  if (frame.message_id != CommandLong::kId) return std::nullopt;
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
  PayloadWriter w(full_len(CommandAck::kId));
  w.u16(0, m.command);
  w.u8(2, m.result);
  w.u8(3, m.progress);
  w.i32(4, m.result_param2);
  w.u8(8, m.target_system);
  w.u8(9, m.target_component);
  return w.take();
}

std::optional<CommandAck> unpack_command_ack(const Frame& frame) {
  if (frame.message_id != CommandAck::kId) return std::nullopt;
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

namespace {
// Bytes 0..49 (time_boot_ms .. type_mask) are laid out alike in messages 84 and 85.
void write_position_target(const PositionTargetLocalNed& m, PayloadWriter& w) {
  w.u32(0, m.time_boot_ms);
  w.f32(4, m.x_m);
  w.f32(8, m.y_m);
  w.f32(12, m.z_m);
  w.f32(16, m.vx_m_s);
  w.f32(20, m.vy_m_s);
  w.f32(24, m.vz_m_s);
  w.f32(28, m.afx_m_s2);
  w.f32(32, m.afy_m_s2);
  w.f32(36, m.afz_m_s2);
  w.f32(40, m.yaw_rad);
  w.f32(44, m.yaw_rate_rad_s);
  w.u16(48, m.type_mask);
}

void read_position_target(const PayloadReader& r, PositionTargetLocalNed& m) {
  m.time_boot_ms = r.u32(0);
  m.x_m = r.f32(4);
  m.y_m = r.f32(8);
  m.z_m = r.f32(12);
  m.vx_m_s = r.f32(16);
  m.vy_m_s = r.f32(20);
  m.vz_m_s = r.f32(24);
  m.afx_m_s2 = r.f32(28);
  m.afy_m_s2 = r.f32(32);
  m.afz_m_s2 = r.f32(36);
  m.yaw_rad = r.f32(40);
  m.yaw_rate_rad_s = r.f32(44);
  m.type_mask = r.u16(48);
}
}  // namespace

std::vector<std::uint8_t> pack(const PositionTargetLocalNed& m) {
  PayloadWriter w(full_len(PositionTargetLocalNed::kId));
  write_position_target(m, w);
  w.u8(50, m.coordinate_frame);
  return w.take();
}

std::optional<PositionTargetLocalNed> unpack_position_target_local_ned(const Frame& frame) {
  if (frame.message_id != PositionTargetLocalNed::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  PositionTargetLocalNed m;
  read_position_target(r, m);
  m.coordinate_frame = r.u8(50);
  return m;
}

std::vector<std::uint8_t> pack(const SetPositionTargetLocalNed& m) {
  PayloadWriter w(full_len(SetPositionTargetLocalNed::kId));
  write_position_target(m, w);
  w.u8(50, m.target_system);
  w.u8(51, m.target_component);
  w.u8(52, m.coordinate_frame);
  return w.take();
}

std::optional<SetPositionTargetLocalNed> unpack_set_position_target_local_ned(const Frame& frame) {
  if (frame.message_id != SetPositionTargetLocalNed::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  SetPositionTargetLocalNed m;
  read_position_target(r, m);
  m.target_system = r.u8(50);
  m.target_component = r.u8(51);
  m.coordinate_frame = r.u8(52);
  return m;
}

std::vector<std::uint8_t> pack(const OpticalFlowRad& m) {
  PayloadWriter w(full_len(OpticalFlowRad::kId));
  w.u64(0, m.time_usec);
  w.u32(8, m.integration_time_us);
  w.f32(12, m.integrated_x_rad);
  w.f32(16, m.integrated_y_rad);
  w.f32(20, m.integrated_xgyro_rad);
  w.f32(24, m.integrated_ygyro_rad);
  w.f32(28, m.integrated_zgyro_rad);
  w.u32(32, m.time_delta_distance_us);
  w.f32(36, m.distance_m);
  w.i16(40, m.temperature_cdegc);
  w.u8(42, m.sensor_id);
  w.u8(43, m.quality);
  return w.take();
}

std::optional<OpticalFlowRad> unpack_optical_flow_rad(const Frame& frame) {
  if (frame.message_id != OpticalFlowRad::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  OpticalFlowRad m;
  m.time_usec = r.u64(0);
  m.integration_time_us = r.u32(8);
  m.integrated_x_rad = r.f32(12);
  m.integrated_y_rad = r.f32(16);
  m.integrated_xgyro_rad = r.f32(20);
  m.integrated_ygyro_rad = r.f32(24);
  m.integrated_zgyro_rad = r.f32(28);
  m.time_delta_distance_us = r.u32(32);
  m.distance_m = r.f32(36);
  m.temperature_cdegc = r.i16(40);
  m.sensor_id = r.u8(42);
  m.quality = r.u8(43);
  return m;
}

std::vector<std::uint8_t> pack(const Timesync& m) {
  PayloadWriter w(full_len(Timesync::kId));
  w.i64(0, m.tc1_ns);
  w.i64(8, m.ts1_ns);
  w.u8(16, m.target_system);
  w.u8(17, m.target_component);
  return w.take();
}

std::optional<Timesync> unpack_timesync(const Frame& frame) {
  if (frame.message_id != Timesync::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  Timesync m;
  m.tc1_ns = r.i64(0);
  m.ts1_ns = r.i64(8);
  m.target_system = r.u8(16);
  m.target_component = r.u8(17);
  return m;
}

std::vector<std::uint8_t> pack(const DistanceSensor& m) {
  PayloadWriter w(full_len(DistanceSensor::kId));
  w.u32(0, m.time_boot_ms);
  w.u16(4, m.min_distance_cm);
  w.u16(6, m.max_distance_cm);
  w.u16(8, m.current_distance_cm);
  w.u8(10, m.type);
  w.u8(11, m.id);
  w.u8(12, m.orientation);
  w.u8(13, m.covariance_cm2);
  w.f32(14, m.horizontal_fov_rad);
  w.f32(18, m.vertical_fov_rad);
  for (std::size_t i = 0; i < 4; ++i) w.f32(22 + 4 * i, m.quaternion[i]);
  w.u8(38, m.signal_quality_pct);
  return w.take();
}

std::optional<DistanceSensor> unpack_distance_sensor(const Frame& frame) {
  if (frame.message_id != DistanceSensor::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  DistanceSensor m;
  m.time_boot_ms = r.u32(0);
  m.min_distance_cm = r.u16(4);
  m.max_distance_cm = r.u16(6);
  m.current_distance_cm = r.u16(8);
  m.type = r.u8(10);
  m.id = r.u8(11);
  m.orientation = r.u8(12);
  m.covariance_cm2 = r.u8(13);
  m.horizontal_fov_rad = r.f32(14);
  m.vertical_fov_rad = r.f32(18);
  for (std::size_t i = 0; i < 4; ++i) m.quaternion[i] = r.f32(22 + 4 * i);
  m.signal_quality_pct = r.u8(38);
  return m;
}

std::vector<std::uint8_t> pack(const Altitude& m) {
  PayloadWriter w(full_len(Altitude::kId));
  w.u64(0, m.time_usec);
  w.f32(8, m.altitude_monotonic_m);
  w.f32(12, m.altitude_amsl_m);
  w.f32(16, m.altitude_local_m);
  w.f32(20, m.altitude_relative_m);
  w.f32(24, m.altitude_terrain_m);
  w.f32(28, m.bottom_clearance_m);
  return w.take();
}

std::optional<Altitude> unpack_altitude(const Frame& frame) {
  if (frame.message_id != Altitude::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  Altitude m;
  m.time_usec = r.u64(0);
  m.altitude_monotonic_m = r.f32(8);
  m.altitude_amsl_m = r.f32(12);
  m.altitude_local_m = r.f32(16);
  m.altitude_relative_m = r.f32(20);
  m.altitude_terrain_m = r.f32(24);
  m.bottom_clearance_m = r.f32(28);
  return m;
}

std::vector<std::uint8_t> pack(const ExtendedSysState& m) {
  PayloadWriter w(full_len(ExtendedSysState::kId));
  w.u8(0, m.vtol_state);
  w.u8(1, m.landed_state);
  return w.take();
}

std::optional<ExtendedSysState> unpack_extended_sys_state(const Frame& frame) {
  if (frame.message_id != ExtendedSysState::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  ExtendedSysState m;
  m.vtol_state = r.u8(0);
  m.landed_state = r.u8(1);
  return m;
}

std::vector<std::uint8_t> pack(const LandingTarget& m) {
  PayloadWriter w(full_len(LandingTarget::kId));
  w.u64(0, m.time_usec);
  w.f32(8, m.angle_x_rad);
  w.f32(12, m.angle_y_rad);
  w.f32(16, m.distance_m);
  w.f32(20, m.size_x_rad);
  w.f32(24, m.size_y_rad);
  w.u8(28, m.target_num);
  w.u8(29, m.frame);
  w.f32(30, m.x_m);
  w.f32(34, m.y_m);
  w.f32(38, m.z_m);
  for (std::size_t i = 0; i < 4; ++i) w.f32(42 + 4 * i, m.q[i]);
  w.u8(58, m.type);
  w.u8(59, m.position_valid);
  return w.take();
}

std::optional<LandingTarget> unpack_landing_target(const Frame& frame) {
  if (frame.message_id != LandingTarget::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  LandingTarget m;
  m.time_usec = r.u64(0);
  m.angle_x_rad = r.f32(8);
  m.angle_y_rad = r.f32(12);
  m.distance_m = r.f32(16);
  m.size_x_rad = r.f32(20);
  m.size_y_rad = r.f32(24);
  m.target_num = r.u8(28);
  m.frame = r.u8(29);
  m.x_m = r.f32(30);
  m.y_m = r.f32(34);
  m.z_m = r.f32(38);
  for (std::size_t i = 0; i < 4; ++i) m.q[i] = r.f32(42 + 4 * i);
  m.type = r.u8(58);
  m.position_valid = r.u8(59);
  return m;
}

std::vector<std::uint8_t> pack(const Statustext& m) {
  PayloadWriter w(full_len(Statustext::kId));
  w.u8(0, m.severity);
  const std::size_t n = std::min(m.text.size(), kStatustextLen);
  for (std::size_t i = 0; i < n; ++i) w.u8(1 + i, static_cast<std::uint8_t>(m.text[i]));
  w.u16(51, m.id);
  w.u8(53, m.chunk_seq);
  return w.take();
}

std::optional<Statustext> unpack_statustext(const Frame& frame) {
  if (frame.message_id != Statustext::kId) return std::nullopt;
  const PayloadReader r(frame.payload);
  Statustext m;
  m.severity = r.u8(0);
  for (std::size_t i = 0; i < kStatustextLen; ++i) {
    const std::uint8_t c = r.u8(1 + i);
    if (c == 0) break;
    m.text.push_back(static_cast<char>(c));
  }
  m.id = r.u16(51);
  m.chunk_seq = r.u8(53);
  return m;
}

}  // namespace vtol::mavlink
