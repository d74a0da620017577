// MAVLink v2 codec core: CRC, the message table, frame parsing/encoding and the message structs
// this autopilot uses. Written from the protocol description (mavlink.io, common.xml); no
// generated headers. Byte order is little-endian, payload fields are ordered by size with
// extension fields last, exactly as on the wire.
#pragma once

#include <array>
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
constexpr std::uint32_t kMsgIdExtendedSysState = 245;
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
constexpr std::uint16_t kMavCmdNavLand = 21;
constexpr std::uint16_t kMavCmdNavTakeoff = 22;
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
// MAV_FRAME
constexpr std::uint8_t kMavFrameLocalNed = 1;
constexpr std::uint8_t kMavFrameLocalOffsetNed = 7;
constexpr std::uint8_t kMavFrameBodyNed = 8;
constexpr std::uint8_t kMavFrameBodyOffsetNed = 9;
constexpr std::uint8_t kMavFrameBodyFrd = 12;
// POSITION_TARGET_TYPEMASK (SET_POSITION_TARGET_LOCAL_NED.type_mask: a set bit ignores the value)
constexpr std::uint16_t kTypeMaskXIgnore = 1;
constexpr std::uint16_t kTypeMaskYIgnore = 2;
constexpr std::uint16_t kTypeMaskZIgnore = 4;
constexpr std::uint16_t kTypeMaskVxIgnore = 8;
constexpr std::uint16_t kTypeMaskVyIgnore = 16;
constexpr std::uint16_t kTypeMaskVzIgnore = 32;
constexpr std::uint16_t kTypeMaskAxIgnore = 64;
constexpr std::uint16_t kTypeMaskAyIgnore = 128;
constexpr std::uint16_t kTypeMaskAzIgnore = 256;
constexpr std::uint16_t kTypeMaskForceSet = 512;
constexpr std::uint16_t kTypeMaskYawIgnore = 1024;
constexpr std::uint16_t kTypeMaskYawRateIgnore = 2048;
// MAV_DISTANCE_SENSOR
constexpr std::uint8_t kMavDistanceSensorLaser = 0;
constexpr std::uint8_t kMavDistanceSensorUltrasound = 1;
constexpr std::uint8_t kMavDistanceSensorInfrared = 2;
constexpr std::uint8_t kMavDistanceSensorRadar = 3;
constexpr std::uint8_t kMavDistanceSensorUnknown = 4;
// MAV_SENSOR_ORIENTATION
constexpr std::uint8_t kMavSensorRotationNone = 0;
constexpr std::uint8_t kMavSensorRotationPitch270 = 25;  // facing down
// LANDING_TARGET_TYPE
constexpr std::uint8_t kLandingTargetTypeLightBeacon = 0;
constexpr std::uint8_t kLandingTargetTypeRadioBeacon = 1;
constexpr std::uint8_t kLandingTargetTypeVisionFiducial = 2;
constexpr std::uint8_t kLandingTargetTypeVisionOther = 3;

// ---- CRC and message table -----------------------------------------------------------------

constexpr std::uint16_t kCrcInit = 0xFFFF;
// CRC-16/MCRF4XX (X.25 polynomial 0x1021 reflected, init 0xFFFF, no final xor), one byte.
std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc);
std::uint16_t crc_accumulate(const std::uint8_t* data, std::size_t n, std::uint16_t crc);
inline std::uint16_t crc_calculate(const std::uint8_t* data, std::size_t n) {
  return crc_accumulate(data, n, kCrcInit);
}

// Field types of common.xml. kChar is char[N] (text); uint8_t_mavlink_version is kU8.
enum class FieldType { kU8, kI8, kU16, kI16, kU32, kI32, kU64, kI64, kF32, kChar };
std::size_t field_type_size(FieldType type);
const char* to_string(FieldType type);  // the common.xml type name: "uint8_t", "float", "char"

// One payload field as on the wire, named as in common.xml.
struct FieldInfo {
  const char* name;
  FieldType type;
  std::uint8_t offset;  // byte offset in the payload
  std::uint8_t count;   // array length; 1 for a scalar
  bool extension;       // declared after <extensions/>: absent from v1 and from CRC_EXTRA
};

struct MessageInfo {
  std::uint32_t id;
  const char* name;
  std::uint8_t crc_extra;         // seeds the checksum: detects a differing message definition
  std::uint8_t payload_len;       // full length, extensions included
  std::uint8_t base_len;          // length without the extension fields (a MAVLink 1 payload)
  std::vector<FieldInfo> fields;  // wire order: by type size, extensions last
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
// kOk fills out. Otherwise, once the header is there, out has the header fields (version, flags,
// seq, ids) and an empty payload; raw is set on kUnknownId and kRejectedIncompat too. For kOk,
// kUnknownId and kRejectedIncompat sets consumed to the claimed frame length. Shared by Parser
// (streams) and TlogReader (records).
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
  // Frames lost from one sender (sequence gaps of its frames, including unknown and rejected
  // ones, which still carry its sequence numbers); 0 for a sender never heard.
  std::uint64_t lost_frames(std::uint8_t system_id, std::uint8_t component_id) const;
  std::size_t buffered() const { return buffer_.size() - start_; }

 private:
  struct SenderSeq {
    std::uint8_t last_seq;
    std::uint64_t lost;
  };
  void note_sequence(std::uint8_t system_id, std::uint8_t component_id, std::uint8_t seq);

  std::vector<std::uint8_t> buffer_;
  std::size_t start_ = 0;  // first unparsed byte in buffer_
  ParserStats stats_;
  std::map<std::pair<std::uint8_t, std::uint8_t>, SenderSeq> senders_;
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
  // One of the message structs below: encode(M::kId, pack(m)).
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

// ---- Messages ---------------------------------------------------------------------------------
// One struct per message, fields as in common.xml (units in the member names); pack() returns
// the full (untrimmed) payload, unpack_x() is nullopt when the frame carries another message id
// and reads missing (trimmed or pre-extension) bytes as zero.

struct Heartbeat {
  static constexpr std::uint32_t kId = kMsgIdHeartbeat;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = kMavTypeGeneric;
  std::uint8_t autopilot = kMavAutopilotGeneric;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = kMavStateUninit;
  std::uint8_t mavlink_version = 3;
};
std::vector<std::uint8_t> pack(const Heartbeat& m);
std::optional<Heartbeat> unpack_heartbeat(const Frame& frame);

struct SysStatus {
  static constexpr std::uint32_t kId = kMsgIdSysStatus;
  std::uint32_t onboard_control_sensors_present = 0;  // MAV_SYS_STATUS_SENSOR bits
  std::uint32_t onboard_control_sensors_enabled = 0;
  std::uint32_t onboard_control_sensors_health = 0;
  std::uint16_t load_permille = 0;  // main loop load, 0..1000 (d%)
  std::uint16_t voltage_battery_mv = 0xFFFF;
  std::int16_t current_battery_ca = -1;   // centiamperes, -1 unknown
  std::uint16_t drop_rate_comm_cpct = 0;  // c% (0..10000)
  std::uint16_t errors_comm = 0;
  std::uint16_t errors_count1 = 0;
  std::uint16_t errors_count2 = 0;
  std::uint16_t errors_count3 = 0;
  std::uint16_t errors_count4 = 0;
  std::int8_t battery_remaining_pct = -1;
  // Extensions.
  std::uint32_t onboard_control_sensors_present_extended = 0;
  std::uint32_t onboard_control_sensors_enabled_extended = 0;
  std::uint32_t onboard_control_sensors_health_extended = 0;
};
std::vector<std::uint8_t> pack(const SysStatus& m);
std::optional<SysStatus> unpack_sys_status(const Frame& frame);

struct Attitude {
  static constexpr std::uint32_t kId = kMsgIdAttitude;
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

struct LocalPositionNed {
  static constexpr std::uint32_t kId = kMsgIdLocalPositionNed;
  std::uint32_t time_boot_ms = 0;
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float vx_m_s = 0.0f;
  float vy_m_s = 0.0f;
  float vz_m_s = 0.0f;
};
std::vector<std::uint8_t> pack(const LocalPositionNed& m);
std::optional<LocalPositionNed> unpack_local_position_ned(const Frame& frame);

struct GlobalPositionInt {
  static constexpr std::uint32_t kId = kMsgIdGlobalPositionInt;
  std::uint32_t time_boot_ms = 0;
  std::int32_t lat_degE7 = 0;
  std::int32_t lon_degE7 = 0;
  std::int32_t alt_mm = 0;           // MSL
  std::int32_t relative_alt_mm = 0;  // above home
  std::int16_t vx_cm_s = 0;          // north
  std::int16_t vy_cm_s = 0;          // east
  std::int16_t vz_cm_s = 0;          // down
  std::uint16_t hdg_cdeg = 0xFFFF;   // UINT16_MAX: unknown
};
std::vector<std::uint8_t> pack(const GlobalPositionInt& m);
std::optional<GlobalPositionInt> unpack_global_position_int(const Frame& frame);

struct CommandLong {
  static constexpr std::uint32_t kId = kMsgIdCommandLong;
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
  static constexpr std::uint32_t kId = kMsgIdCommandAck;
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

// SET_POSITION_TARGET_LOCAL_NED (84) and POSITION_TARGET_LOCAL_NED (85) share these values; the
// setpoint adds its target ids.
struct PositionTargetLocalNed {
  static constexpr std::uint32_t kId = kMsgIdPositionTargetLocalNed;
  std::uint32_t time_boot_ms = 0;
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float vx_m_s = 0.0f;
  float vy_m_s = 0.0f;
  float vz_m_s = 0.0f;
  float afx_m_s2 = 0.0f;
  float afy_m_s2 = 0.0f;
  float afz_m_s2 = 0.0f;
  float yaw_rad = 0.0f;
  float yaw_rate_rad_s = 0.0f;
  std::uint16_t type_mask = 0;  // kTypeMask* bits: a set bit means "ignore this value"
  std::uint8_t coordinate_frame = kMavFrameLocalNed;
};
std::vector<std::uint8_t> pack(const PositionTargetLocalNed& m);
std::optional<PositionTargetLocalNed> unpack_position_target_local_ned(const Frame& frame);

struct SetPositionTargetLocalNed : PositionTargetLocalNed {
  static constexpr std::uint32_t kId = kMsgIdSetPositionTargetLocalNed;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
};
std::vector<std::uint8_t> pack(const SetPositionTargetLocalNed& m);
std::optional<SetPositionTargetLocalNed> unpack_set_position_target_local_ned(const Frame& frame);

struct OpticalFlowRad {
  static constexpr std::uint32_t kId = kMsgIdOpticalFlowRad;
  std::uint64_t time_usec = 0;
  std::uint32_t integration_time_us = 0;
  float integrated_x_rad = 0.0f;
  float integrated_y_rad = 0.0f;
  float integrated_xgyro_rad = 0.0f;
  float integrated_ygyro_rad = 0.0f;
  float integrated_zgyro_rad = 0.0f;
  std::uint32_t time_delta_distance_us = 0;
  float distance_m = -1.0f;  // negative: unknown
  std::int16_t temperature_cdegc = 0;
  std::uint8_t sensor_id = 0;
  std::uint8_t quality = 0;  // 0 no valid flow .. 255 best
};
std::vector<std::uint8_t> pack(const OpticalFlowRad& m);
std::optional<OpticalFlowRad> unpack_optical_flow_rad(const Frame& frame);

struct Timesync {
  static constexpr std::uint32_t kId = kMsgIdTimesync;
  std::int64_t tc1_ns = 0;  // 0 in a request; the responder's time in a response
  std::int64_t ts1_ns = 0;  // the requester's time (mirrored in the response)
  // Extensions.
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
};
std::vector<std::uint8_t> pack(const Timesync& m);
std::optional<Timesync> unpack_timesync(const Frame& frame);

struct DistanceSensor {
  static constexpr std::uint32_t kId = kMsgIdDistanceSensor;
  std::uint32_t time_boot_ms = 0;
  std::uint16_t min_distance_cm = 0;
  std::uint16_t max_distance_cm = 0;
  std::uint16_t current_distance_cm = 0;
  std::uint8_t type = kMavDistanceSensorUltrasound;
  std::uint8_t id = 0;
  std::uint8_t orientation = kMavSensorRotationPitch270;
  std::uint8_t covariance_cm2 = 0xFF;  // UINT8_MAX: unknown
  // Extensions.
  float horizontal_fov_rad = 0.0f;
  float vertical_fov_rad = 0.0f;
  std::array<float, 4> quaternion = {0.0f, 0.0f, 0.0f, 0.0f};  // w x y z; zero: not given
  std::uint8_t signal_quality_pct = 0;  // 0 unknown, 1 invalid .. 100 perfect
};
std::vector<std::uint8_t> pack(const DistanceSensor& m);
std::optional<DistanceSensor> unpack_distance_sensor(const Frame& frame);

struct Altitude {
  static constexpr std::uint32_t kId = kMsgIdAltitude;
  std::uint64_t time_usec = 0;
  float altitude_monotonic_m = 0.0f;
  float altitude_amsl_m = 0.0f;
  float altitude_local_m = 0.0f;  // up-positive
  float altitude_relative_m = 0.0f;
  float altitude_terrain_m = 0.0f;
  float bottom_clearance_m = 0.0f;
};
std::vector<std::uint8_t> pack(const Altitude& m);
std::optional<Altitude> unpack_altitude(const Frame& frame);

// MAV_LANDED_STATE in EXTENDED_SYS_STATE.landed_state.
constexpr std::uint8_t kMavLandedStateUndefined = 0;
constexpr std::uint8_t kMavLandedStateOnGround = 1;
constexpr std::uint8_t kMavLandedStateInAir = 2;
constexpr std::uint8_t kMavLandedStateTakeoff = 3;
constexpr std::uint8_t kMavLandedStateLanding = 4;

struct ExtendedSysState {
  static constexpr std::uint32_t kId = kMsgIdExtendedSysState;
  std::uint8_t vtol_state = 0;  // MAV_VTOL_STATE_UNDEFINED for a multicopter
  std::uint8_t landed_state = kMavLandedStateUndefined;
};
std::vector<std::uint8_t> pack(const ExtendedSysState& m);
std::optional<ExtendedSysState> unpack_extended_sys_state(const Frame& frame);

struct LandingTarget {
  static constexpr std::uint32_t kId = kMsgIdLandingTarget;
  std::uint64_t time_usec = 0;
  float angle_x_rad = 0.0f;
  float angle_y_rad = 0.0f;
  float distance_m = 0.0f;
  float size_x_rad = 0.0f;
  float size_y_rad = 0.0f;
  std::uint8_t target_num = 0;
  std::uint8_t frame = kMavFrameLocalNed;
  // Extensions.
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  std::array<float, 4> q = {0.0f, 0.0f, 0.0f, 0.0f};  // target orientation, w x y z
  std::uint8_t type = kLandingTargetTypeVisionOther;
  std::uint8_t position_valid = 0;  // 1: x, y, z, q, type are valid
};
std::vector<std::uint8_t> pack(const LandingTarget& m);
std::optional<LandingTarget> unpack_landing_target(const Frame& frame);

constexpr std::size_t kStatustextLen = 50;
struct Statustext {
  static constexpr std::uint32_t kId = kMsgIdStatustext;
  std::uint8_t severity = kMavSeverityInfo;
  std::string text;  // at most 50 characters are sent; longer text is cut
  // Extensions: a text longer than 50 characters goes out as several messages with one
  // non-zero id and chunk_seq 0, 1, ...; id 0 is a single-chunk message.
  std::uint16_t id = 0;
  std::uint8_t chunk_seq = 0;
};
std::vector<std::uint8_t> pack(const Statustext& m);
// Text ends at the first NUL or after 50 characters.
std::optional<Statustext> unpack_statustext(const Frame& frame);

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
