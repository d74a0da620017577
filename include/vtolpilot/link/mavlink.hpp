// MAVLink v2 codec core: CRC, the message table, frame parsing/encoding and the message structs
// this autopilot uses. Written from the protocol description (mavlink.io, common.xml); no
// generated headers. Byte order is little-endian, payload fields are ordered by size with
// extension fields last, exactly as on the wire.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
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

// Message ids (common.xml).
constexpr std::uint32_t kMsgIdHeartbeat = 0;
constexpr std::uint32_t kMsgIdSysStatus = 1;
constexpr std::uint32_t kMsgIdAttitude = 30;
constexpr std::uint32_t kMsgIdLocalPositionNed = 32;
constexpr std::uint32_t kMsgIdGlobalPositionInt = 33;
constexpr std::uint32_t kMsgIdCommandLong = 76;
constexpr std::uint32_t kMsgIdCommandAck = 77;
constexpr std::uint32_t kMsgIdSetPositionTargetLocalNed = 84;
constexpr std::uint32_t kMsgIdPositionTargetLocalNed = 85;
constexpr std::uint32_t kMsgIdOpticalFlowRad = 106;
constexpr std::uint32_t kMsgIdTimesync = 111;
constexpr std::uint32_t kMsgIdDistanceSensor = 132;
constexpr std::uint32_t kMsgIdAltitude = 141;
constexpr std::uint32_t kMsgIdLandingTarget = 149;
constexpr std::uint32_t kMsgIdStatustext = 253;

// MAV_TYPE
constexpr std::uint8_t kMavTypeGeneric = 0;
constexpr std::uint8_t kMavTypeQuadrotor = 2;
constexpr std::uint8_t kMavTypeGcs = 6;
constexpr std::uint8_t kMavTypeHexarotor = 13;
constexpr std::uint8_t kMavTypeOctorotor = 14;
constexpr std::uint8_t kMavTypeOnboardController = 18;
// MAV_AUTOPILOT
constexpr std::uint8_t kMavAutopilotGeneric = 0;
constexpr std::uint8_t kMavAutopilotArdupilotmega = 3;
constexpr std::uint8_t kMavAutopilotInvalid = 8;  // not a flight controller (companion, GCS)
constexpr std::uint8_t kMavAutopilotPx4 = 12;
// MAV_MODE_FLAG (HEARTBEAT.base_mode bits)
constexpr std::uint8_t kMavModeFlagCustomModeEnabled = 1;
constexpr std::uint8_t kMavModeFlagGuidedEnabled = 8;
constexpr std::uint8_t kMavModeFlagSafetyArmed = 128;
// MAV_STATE
constexpr std::uint8_t kMavStateUninit = 0;
constexpr std::uint8_t kMavStateBoot = 1;
constexpr std::uint8_t kMavStateCalibrating = 2;
constexpr std::uint8_t kMavStateStandby = 3;
constexpr std::uint8_t kMavStateActive = 4;
constexpr std::uint8_t kMavStateCritical = 5;
constexpr std::uint8_t kMavStateEmergency = 6;
constexpr std::uint8_t kMavStatePoweroff = 7;
constexpr std::uint8_t kMavStateFlightTermination = 8;
// MAV_SEVERITY (RFC 5424)
constexpr std::uint8_t kMavSeverityEmergency = 0;
constexpr std::uint8_t kMavSeverityAlert = 1;
constexpr std::uint8_t kMavSeverityCritical = 2;
constexpr std::uint8_t kMavSeverityError = 3;
constexpr std::uint8_t kMavSeverityWarning = 4;
constexpr std::uint8_t kMavSeverityNotice = 5;
constexpr std::uint8_t kMavSeverityInfo = 6;
constexpr std::uint8_t kMavSeverityDebug = 7;
// MAV_COMPONENT
constexpr std::uint8_t kMavCompIdAutopilot1 = 1;
constexpr std::uint8_t kMavCompIdOnboardComputer = 191;
// MAV_CMD
constexpr std::uint16_t kMavCmdDoSetMode = 176;
constexpr std::uint16_t kMavCmdComponentArmDisarm = 400;
// MAV_RESULT
constexpr std::uint8_t kMavResultAccepted = 0;
constexpr std::uint8_t kMavResultTemporarilyRejected = 1;
constexpr std::uint8_t kMavResultDenied = 2;
constexpr std::uint8_t kMavResultUnsupported = 3;
constexpr std::uint8_t kMavResultFailed = 4;
constexpr std::uint8_t kMavResultInProgress = 5;
constexpr std::uint8_t kMavResultCancelled = 6;

// ---- CRC and message table -----------------------------------------------------------------

constexpr std::uint16_t kCrcInit = 0xFFFF;
// CRC-16/MCRF4XX (X.25 polynomial 0x1021 reflected, init 0xFFFF, no final xor), one byte.
std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc);
std::uint16_t crc_accumulate(const std::uint8_t* data, std::size_t n, std::uint16_t crc);
inline std::uint16_t crc_calculate(const std::uint8_t* data, std::size_t n) {
  return crc_accumulate(data, n, kCrcInit);
}

struct MessageInfo {
  std::uint32_t id;
  const char* name;
  std::uint8_t crc_extra;    // seeds the checksum: detects a differing message definition
  std::uint8_t payload_len;  // full length, extensions included
};
// nullptr when the id is not one this codec knows (its CRC cannot be checked).
const MessageInfo* find_message(std::uint32_t message_id);
const std::vector<MessageInfo>& known_messages();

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
};

// Outcome of decoding the bytes at the start of a buffer that begins with a magic byte.
enum class DecodeResult {
  kOk,                // a valid frame; `consumed` = its length
  kNeedMore,          // not enough bytes yet to decide
  kNotMagic,          // data[0] is not 0xFD/0xFE
  kCrcError,          // known id, checksum mismatch (not a frame, or a damaged one)
  kUnknownId,         // id not in the table: framing taken from the header, CRC unchecked
  kRejectedIncompat,  // valid checksum but incompat flags we do not support (e.g. signed)
  kBadLength,         // v1 frame longer than its (known) message: not a frame
};
const char* to_string(DecodeResult result);

// Length a frame starting at data[0] claims (header, payload, checksum, signature), or nullopt
// when fewer than the header bytes are present or data[0] is not a magic byte.
std::optional<std::size_t> claimed_frame_length(const std::uint8_t* data, std::size_t n);

// Decodes one frame from the start of data (n bytes available). Never reads past data + n. On
// kOk fills out; for kOk, kUnknownId and kRejectedIncompat sets consumed to the claimed frame
// length. Shared by Parser (streams) and TlogReader (records).
DecodeResult decode_frame(const std::uint8_t* data, std::size_t n, Frame& out,
                          std::size_t& consumed);

struct ParserStats {
  std::uint64_t bytes_received = 0;
  std::uint64_t frames_ok = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t unknown_ids = 0;        // dropped: id not in the table
  std::uint64_t rejected_incompat = 0;  // dropped: signed or unknown incompat flags
  std::uint64_t garbage_bytes = 0;      // bytes skipped while searching for a frame
  std::uint64_t lost_frames = 0;        // sequence gaps summed over every (sysid, compid)
};

// Stream parser. Accepts v2 and v1 frames in any chunking; after garbage or a bad checksum it
// restarts the search at the byte after the bad magic, so a real frame hidden behind a false
// start is still found. Frames with unknown ids are skipped only when the byte after them is a
// magic byte (otherwise their header may be noise and the search restarts after the magic).
class Parser {
 public:
  void push(const std::uint8_t* data, std::size_t n, std::vector<Frame>& out);
  const ParserStats& stats() const { return stats_; }
  std::size_t buffered() const { return buffer_.size() - start_; }

 private:
  void note_sequence(std::uint8_t system_id, std::uint8_t component_id, std::uint8_t seq);

  std::vector<std::uint8_t> buffer_;
  std::size_t start_ = 0;  // first unparsed byte in buffer_
  ParserStats stats_;
  std::map<std::pair<std::uint8_t, std::uint8_t>, std::uint8_t> last_seq_;
};

// v2 frame encoder for one (system, component) with its own sequence counter.
class Encoder {
 public:
  Encoder(std::uint8_t system_id, std::uint8_t component_id)
      : system_id_(system_id), component_id_(component_id) {}
  // The whole frame; trailing zero payload bytes are trimmed (at least 1 byte kept). Empty when
  // the id is unknown (no CRC_EXTRA) or the payload exceeds 255 bytes.
  std::vector<std::uint8_t> encode(std::uint32_t message_id,
                                   const std::vector<std::uint8_t>& full_payload);
  std::uint8_t next_seq() const { return seq_; }
  std::uint8_t system_id() const { return system_id_; }
  std::uint8_t component_id() const { return component_id_; }

 private:
  std::uint8_t system_id_;
  std::uint8_t component_id_;
  std::uint8_t seq_ = 0;
};

// ---- Messages ---------------------------------------------------------------------------------
// pack() returns the full (untrimmed) payload; unpack_x() is nullopt when the frame carries
// another message id.

struct Heartbeat {
  std::uint32_t custom_mode = 0;
  std::uint8_t type = kMavTypeGeneric;
  std::uint8_t autopilot = kMavAutopilotGeneric;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = kMavStateUninit;
  std::uint8_t mavlink_version = 3;
};
std::vector<std::uint8_t> pack(const Heartbeat& m);
std::optional<Heartbeat> unpack_heartbeat(const Frame& frame);

constexpr std::size_t kStatustextLen = 50;
struct Statustext {
  std::uint8_t severity = kMavSeverityInfo;
  std::string text;  // at most 50 characters are sent; longer text is cut
};
// The id/chunk_seq extension fields are encoded as zero (single-chunk message).
std::vector<std::uint8_t> pack(const Statustext& m);
// Text ends at the first NUL or after 50 characters; the extension fields are ignored.
std::optional<Statustext> unpack_statustext(const Frame& frame);

struct Attitude {
  std::uint32_t time_boot_ms = 0;
  float roll_rad = 0.0f;
  float pitch_rad = 0.0f;
  float yaw_rad = 0.0f;
  float rollspeed_rad_s = 0.0f;
  float pitchspeed_rad_s = 0.0f;
  float yawspeed_rad_s = 0.0f;
};
std::vector<std::uint8_t> pack(const Attitude& m);
std::optional<Attitude> unpack_attitude(const Frame& frame);

struct CommandLong {
  float param1 = 0.0f;
  float param2 = 0.0f;
  float param3 = 0.0f;
  float param4 = 0.0f;
  float param5 = 0.0f;
  float param6 = 0.0f;
  float param7 = 0.0f;
  std::uint16_t command = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t confirmation = 0;
};
std::vector<std::uint8_t> pack(const CommandLong& m);
std::optional<CommandLong> unpack_command_long(const Frame& frame);

struct CommandAck {
  std::uint16_t command = 0;
  std::uint8_t result = kMavResultAccepted;
  // Extensions.
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
};
std::vector<std::uint8_t> pack(const CommandAck& m);
std::optional<CommandAck> unpack_command_ack(const Frame& frame);

// ---- Little-endian field helpers (for the message pack/unpack code, here and elsewhere) ------

class PayloadWriter {
 public:
  explicit PayloadWriter(std::size_t full_len) : bytes_(full_len, 0) {}
  void u8(std::size_t offset, std::uint8_t v);
  void u16(std::size_t offset, std::uint16_t v);
  void u32(std::size_t offset, std::uint32_t v);
  void u64(std::size_t offset, std::uint64_t v);
  void i8(std::size_t offset, std::int8_t v) { u8(offset, static_cast<std::uint8_t>(v)); }
  void i16(std::size_t offset, std::int16_t v) { u16(offset, static_cast<std::uint16_t>(v)); }
  void i32(std::size_t offset, std::int32_t v) { u32(offset, static_cast<std::uint32_t>(v)); }
  void i64(std::size_t offset, std::int64_t v) { u64(offset, static_cast<std::uint64_t>(v)); }
  void f32(std::size_t offset, float v);
  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Reads fields of a payload; bytes past its end read as zero (v2 trimming).
class PayloadReader {
 public:
  explicit PayloadReader(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}
  std::uint8_t u8(std::size_t offset) const;
  std::uint16_t u16(std::size_t offset) const;
  std::uint32_t u32(std::size_t offset) const;
  std::uint64_t u64(std::size_t offset) const;
  std::int8_t i8(std::size_t offset) const { return static_cast<std::int8_t>(u8(offset)); }
  std::int16_t i16(std::size_t offset) const { return static_cast<std::int16_t>(u16(offset)); }
  std::int32_t i32(std::size_t offset) const { return static_cast<std::int32_t>(u32(offset)); }
  std::int64_t i64(std::size_t offset) const { return static_cast<std::int64_t>(u64(offset)); }
  float f32(std::size_t offset) const;

 private:
  const std::vector<std::uint8_t>& bytes_;
};

}  // namespace vtol::mavlink
