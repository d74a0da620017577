// The MAVLink messages this autopilot uses (common.xml; minimal.xml for HEARTBEAT), each defined
// once: a struct with its id, name and CRC_EXTRA and a field visitor. Everything else is derived
// from the visitor: pack() and unpack<M>(), the message table of known_messages() (names, types,
// offsets, lengths) that frame decoding, the tlog dump and the tests use.
//
// The visitor, `template <class M, class V> static void visit_fields(M& m, V& v)` (M is the
// struct or the const struct), names every field in wire order: base fields sorted by type
// size, largest first, stable; then `v.extensions()` and the extension fields in declaration
// order. A field is `v("common_xml_name", m.member)` for a fixed-size integer, a float or a
// std::array of them, `v("name", m.text, N)` for a char[N] held as std::string. Byte order is
// little-endian, offsets are the sums of the sizes before. Building the table recomputes each
// message's CRC_EXTRA from its visited fields, as the MAVLink generator does, and stops the
// program (std::abort, on first use of the table) when it differs from the declared value: a
// field name, type or order that differs from common.xml would otherwise make every frame of
// that message undecodable by its peers, silently.
//
// Adding a message: its struct below (kId, kName, kCrcExtra, members, visit_fields) and its name
// in KnownMessages at the end of this file.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "vtolpilot/link/mavlink_frame.hpp"

namespace vtol::mavlink {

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
constexpr std::uint32_t kMsgIdVisionPositionEstimate = 102;
constexpr std::uint32_t kMsgIdOpticalFlowRad = 106;
constexpr std::uint32_t kMsgIdTimesync = 111;
constexpr std::uint32_t kMsgIdHilStateQuaternion = 115;
constexpr std::uint32_t kMsgIdDistanceSensor = 132;
constexpr std::uint32_t kMsgIdAttPosMocap = 138;
constexpr std::uint32_t kMsgIdAltitude = 141;
constexpr std::uint32_t kMsgIdLandingTarget = 149;
constexpr std::uint32_t kMsgIdExtendedSysState = 245;
constexpr std::uint32_t kMsgIdStatustext = 253;
constexpr std::uint32_t kMsgIdOdometry = 331;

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
constexpr std::uint16_t kMavCmdMissionStart = 300;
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
// The groups a setpoint sends or ignores together.
constexpr std::uint16_t kTypeMaskVelocityIgnore =
    kTypeMaskVxIgnore | kTypeMaskVyIgnore | kTypeMaskVzIgnore;
constexpr std::uint16_t kTypeMaskAccelerationIgnore =
    kTypeMaskAxIgnore | kTypeMaskAyIgnore | kTypeMaskAzIgnore;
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

// ---- The message table -------------------------------------------------------------------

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
// Every message of KnownMessages, in its order; built from the visitors on first use.
const std::vector<MessageInfo>& known_messages();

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

// ---- The visitors that pack and unpack -------------------------------------------------------

namespace detail {

// The wire type of a member type: fixed-size integers and float only (no bool, char, double).
template <typename T>
constexpr FieldType field_type_of() {
  static_assert(std::is_same_v<T, float> || (std::is_integral_v<T> && !std::is_same_v<T, bool> &&
                                             !std::is_same_v<T, char> && sizeof(T) <= 8),
                "a MAVLink field is a fixed-size integer or a float");
  if constexpr (std::is_same_v<T, float>) {
    return FieldType::kF32;
  } else if constexpr (sizeof(T) == 1) {
    return std::is_signed_v<T> ? FieldType::kI8 : FieldType::kU8;
  } else if constexpr (sizeof(T) == 2) {
    return std::is_signed_v<T> ? FieldType::kI16 : FieldType::kU16;
  } else if constexpr (sizeof(T) == 4) {
    return std::is_signed_v<T> ? FieldType::kI32 : FieldType::kU32;
  } else {
    return std::is_signed_v<T> ? FieldType::kI64 : FieldType::kU64;
  }
}

// The unsigned integer with the bytes of T: values go through it as their bit pattern.
template <typename T>
using BitsOf = std::conditional_t<
    sizeof(T) == 1, std::uint8_t,
    std::conditional_t<sizeof(T) == 2, std::uint16_t,
                       std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;

// Appends each field's little-endian bytes: the full (untrimmed) payload.
class Packer {
 public:
  template <typename T>
  void operator()(const char*, const T& value) {
    static_cast<void>(field_type_of<T>());  // rejects a type MAVLink cannot carry
    BitsOf<T> bits = 0;
    std::memcpy(&bits, &value, sizeof value);
    for (std::size_t i = 0; i < sizeof value; ++i) {
      bytes_.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    }
  }
  template <typename T, std::size_t N>
  void operator()(const char* name, const std::array<T, N>& values) {
    for (const T& v : values) (*this)(name, v);
  }
  // Text longer than the field is cut; shorter text is NUL-padded.
  void operator()(const char*, const std::string& text, std::size_t length) {
    const std::size_t n = std::min(text.size(), length);
    bytes_.insert(bytes_.end(), text.begin(), text.begin() + static_cast<std::ptrdiff_t>(n));
    bytes_.resize(bytes_.size() + (length - n), 0);
  }
  void extensions() {}
  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Reads each field at its offset; bytes past the payload's end read as zero.
class Unpacker {
 public:
  explicit Unpacker(const std::vector<std::uint8_t>& payload) : reader_(payload) {}
  template <typename T>
  void operator()(const char*, T& value) {
    static_cast<void>(field_type_of<T>());  // rejects a type MAVLink cannot carry
    BitsOf<T> bits = 0;
    for (std::size_t i = 0; i < sizeof value; ++i) {
      bits =
          static_cast<BitsOf<T>>(bits | (static_cast<BitsOf<T>>(reader_.u8(offset_++)) << (8 * i)));
    }
    std::memcpy(&value, &bits, sizeof value);
  }
  template <typename T, std::size_t N>
  void operator()(const char* name, std::array<T, N>& values) {
    for (T& v : values) (*this)(name, v);
  }
  // Text ends at the first NUL or after `length` characters.
  void operator()(const char*, std::string& text, std::size_t length) {
    text.clear();
    for (std::size_t i = 0; i < length; ++i) {
      const std::uint8_t c = reader_.u8(offset_ + i);
      if (c == 0) break;
      text.push_back(static_cast<char>(c));
    }
    offset_ += length;
  }
  void extensions() {}

 private:
  PayloadReader reader_;
  std::size_t offset_ = 0;
};

// Whether T is a message struct (has the id, name and CRC_EXTRA a message declares).
template <typename T, typename = void>
struct IsMessage : std::false_type {};
template <typename T>
struct IsMessage<T, std::void_t<decltype(T::kId), decltype(T::kName), decltype(T::kCrcExtra)>>
    : std::true_type {};

}  // namespace detail

template <typename M>
constexpr bool kIsMessage = detail::IsMessage<M>::value;

// ---- Messages ---------------------------------------------------------------------------------
// One struct per message, fields as in common.xml (units in the member names; the visitor gives
// the common.xml names). pack() returns the full (untrimmed) payload, unpack<M>() is nullopt when
// the frame carries another message id and reads missing (trimmed or pre-extension) bytes as
// zero. The unpack_x() functions are unpack<X>() by their older names.

template <typename M, typename = std::enable_if_t<kIsMessage<M>>>
std::vector<std::uint8_t> pack(const M& m) {
  detail::Packer packer;
  M::visit_fields(m, packer);
  return packer.take();
}

template <typename M, typename = std::enable_if_t<kIsMessage<M>>>
std::optional<M> unpack(const Frame& frame) {
  if (frame.message_id != M::kId) return std::nullopt;
  detail::Unpacker unpacker(frame.payload);
  M m;
  M::visit_fields(m, unpacker);
  return m;
}

struct Heartbeat {
  static constexpr std::uint32_t kId = kMsgIdHeartbeat;
  static constexpr const char* kName = "HEARTBEAT";
  static constexpr std::uint8_t kCrcExtra = 50;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = kMavTypeGeneric;
  std::uint8_t autopilot = kMavAutopilotGeneric;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = kMavStateUninit;
  std::uint8_t mavlink_version = 3;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("custom_mode", m.custom_mode);
    v("type", m.type);
    v("autopilot", m.autopilot);
    v("base_mode", m.base_mode);
    v("system_status", m.system_status);
    v("mavlink_version", m.mavlink_version);
  }
};
inline std::optional<Heartbeat> unpack_heartbeat(const Frame& f) {
  return unpack<Heartbeat>(f);
}

struct SysStatus {
  static constexpr std::uint32_t kId = kMsgIdSysStatus;
  static constexpr const char* kName = "SYS_STATUS";
  static constexpr std::uint8_t kCrcExtra = 124;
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

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("onboard_control_sensors_present", m.onboard_control_sensors_present);
    v("onboard_control_sensors_enabled", m.onboard_control_sensors_enabled);
    v("onboard_control_sensors_health", m.onboard_control_sensors_health);
    v("load", m.load_permille);
    v("voltage_battery", m.voltage_battery_mv);
    v("current_battery", m.current_battery_ca);
    v("drop_rate_comm", m.drop_rate_comm_cpct);
    v("errors_comm", m.errors_comm);
    v("errors_count1", m.errors_count1);
    v("errors_count2", m.errors_count2);
    v("errors_count3", m.errors_count3);
    v("errors_count4", m.errors_count4);
    v("battery_remaining", m.battery_remaining_pct);
    v.extensions();
    v("onboard_control_sensors_present_extended", m.onboard_control_sensors_present_extended);
    v("onboard_control_sensors_enabled_extended", m.onboard_control_sensors_enabled_extended);
    v("onboard_control_sensors_health_extended", m.onboard_control_sensors_health_extended);
  }
};
inline std::optional<SysStatus> unpack_sys_status(const Frame& f) {
  return unpack<SysStatus>(f);
}

struct Attitude {
  static constexpr std::uint32_t kId = kMsgIdAttitude;
  static constexpr const char* kName = "ATTITUDE";
  static constexpr std::uint8_t kCrcExtra = 39;
  std::uint32_t time_boot_ms = 0;
  float roll_rad = 0.0f;
  float pitch_rad = 0.0f;
  float yaw_rad = 0.0f;
  float rollspeed_rad_s = 0.0f;
  float pitchspeed_rad_s = 0.0f;
  float yawspeed_rad_s = 0.0f;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_boot_ms", m.time_boot_ms);
    v("roll", m.roll_rad);
    v("pitch", m.pitch_rad);
    v("yaw", m.yaw_rad);
    v("rollspeed", m.rollspeed_rad_s);
    v("pitchspeed", m.pitchspeed_rad_s);
    v("yawspeed", m.yawspeed_rad_s);
  }
};
inline std::optional<Attitude> unpack_attitude(const Frame& f) {
  return unpack<Attitude>(f);
}

struct LocalPositionNed {
  static constexpr std::uint32_t kId = kMsgIdLocalPositionNed;
  static constexpr const char* kName = "LOCAL_POSITION_NED";
  static constexpr std::uint8_t kCrcExtra = 185;
  std::uint32_t time_boot_ms = 0;
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float vx_m_s = 0.0f;
  float vy_m_s = 0.0f;
  float vz_m_s = 0.0f;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_boot_ms", m.time_boot_ms);
    v("x", m.x_m);
    v("y", m.y_m);
    v("z", m.z_m);
    v("vx", m.vx_m_s);
    v("vy", m.vy_m_s);
    v("vz", m.vz_m_s);
  }
};
inline std::optional<LocalPositionNed> unpack_local_position_ned(const Frame& f) {
  return unpack<LocalPositionNed>(f);
}

struct GlobalPositionInt {
  static constexpr std::uint32_t kId = kMsgIdGlobalPositionInt;
  static constexpr const char* kName = "GLOBAL_POSITION_INT";
  static constexpr std::uint8_t kCrcExtra = 104;
  std::uint32_t time_boot_ms = 0;
  std::int32_t lat_degE7 = 0;
  std::int32_t lon_degE7 = 0;
  std::int32_t alt_mm = 0;           // MSL
  std::int32_t relative_alt_mm = 0;  // above home
  std::int16_t vx_cm_s = 0;          // north
  std::int16_t vy_cm_s = 0;          // east
  std::int16_t vz_cm_s = 0;          // down
  std::uint16_t hdg_cdeg = 0xFFFF;   // UINT16_MAX: unknown

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_boot_ms", m.time_boot_ms);
    v("lat", m.lat_degE7);
    v("lon", m.lon_degE7);
    v("alt", m.alt_mm);
    v("relative_alt", m.relative_alt_mm);
    v("vx", m.vx_cm_s);
    v("vy", m.vy_cm_s);
    v("vz", m.vz_cm_s);
    v("hdg", m.hdg_cdeg);
  }
};
inline std::optional<GlobalPositionInt> unpack_global_position_int(const Frame& f) {
  return unpack<GlobalPositionInt>(f);
}

struct CommandLong {
  static constexpr std::uint32_t kId = kMsgIdCommandLong;
  static constexpr const char* kName = "COMMAND_LONG";
  static constexpr std::uint8_t kCrcExtra = 152;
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

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("param1", m.param1);
    v("param2", m.param2);
    v("param3", m.param3);
    v("param4", m.param4);
    v("param5", m.param5);
    v("param6", m.param6);
    v("param7", m.param7);
    v("command", m.command);
    v("target_system", m.target_system);
    v("target_component", m.target_component);
    v("confirmation", m.confirmation);
  }
};
inline std::optional<CommandLong> unpack_command_long(const Frame& f) {
  return unpack<CommandLong>(f);
}

// A COMMAND_LONG to target_system/target_component with params 1-7 in order.
inline CommandLong command_long(std::uint8_t target_system, std::uint8_t target_component,
                                std::uint16_t command, const std::array<float, 7>& params) {
  CommandLong c;
  c.command = command;
  c.target_system = target_system;
  c.target_component = target_component;
  c.param1 = params[0];
  c.param2 = params[1];
  c.param3 = params[2];
  c.param4 = params[3];
  c.param5 = params[4];
  c.param6 = params[5];
  c.param7 = params[6];
  return c;
}

struct CommandAck {
  static constexpr std::uint32_t kId = kMsgIdCommandAck;
  static constexpr const char* kName = "COMMAND_ACK";
  static constexpr std::uint8_t kCrcExtra = 143;
  std::uint16_t command = 0;
  std::uint8_t result = kMavResultAccepted;
  // Extensions.
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("command", m.command);
    v("result", m.result);
    v.extensions();
    v("progress", m.progress);
    v("result_param2", m.result_param2);
    v("target_system", m.target_system);
    v("target_component", m.target_component);
  }
};
inline std::optional<CommandAck> unpack_command_ack(const Frame& f) {
  return unpack<CommandAck>(f);
}

// SET_POSITION_TARGET_LOCAL_NED (84) and POSITION_TARGET_LOCAL_NED (85) share these values; the
// setpoint adds its target ids.
struct PositionTargetLocalNed {
  static constexpr std::uint32_t kId = kMsgIdPositionTargetLocalNed;
  static constexpr const char* kName = "POSITION_TARGET_LOCAL_NED";
  static constexpr std::uint8_t kCrcExtra = 140;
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

  // Bytes 0..49 (time_boot_ms .. type_mask), laid out alike in messages 84 and 85.
  template <typename M, typename V>
  static void visit_shared_fields(M& m, V& v) {
    v("time_boot_ms", m.time_boot_ms);
    v("x", m.x_m);
    v("y", m.y_m);
    v("z", m.z_m);
    v("vx", m.vx_m_s);
    v("vy", m.vy_m_s);
    v("vz", m.vz_m_s);
    v("afx", m.afx_m_s2);
    v("afy", m.afy_m_s2);
    v("afz", m.afz_m_s2);
    v("yaw", m.yaw_rad);
    v("yaw_rate", m.yaw_rate_rad_s);
    v("type_mask", m.type_mask);
  }
  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    visit_shared_fields(m, v);
    v("coordinate_frame", m.coordinate_frame);
  }
};
inline std::optional<PositionTargetLocalNed> unpack_position_target_local_ned(const Frame& f) {
  return unpack<PositionTargetLocalNed>(f);
}

// Every static member is redeclared: the base's would otherwise describe message 85.
struct SetPositionTargetLocalNed : PositionTargetLocalNed {
  static constexpr std::uint32_t kId = kMsgIdSetPositionTargetLocalNed;
  static constexpr const char* kName = "SET_POSITION_TARGET_LOCAL_NED";
  static constexpr std::uint8_t kCrcExtra = 143;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    visit_shared_fields(m, v);
    v("target_system", m.target_system);
    v("target_component", m.target_component);
    v("coordinate_frame", m.coordinate_frame);
  }
};
inline std::optional<SetPositionTargetLocalNed> unpack_set_position_target_local_ned(
    const Frame& f) {
  return unpack<SetPositionTargetLocalNed>(f);
}

struct OpticalFlowRad {
  static constexpr std::uint32_t kId = kMsgIdOpticalFlowRad;
  static constexpr const char* kName = "OPTICAL_FLOW_RAD";
  static constexpr std::uint8_t kCrcExtra = 138;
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

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_usec", m.time_usec);
    v("integration_time_us", m.integration_time_us);
    v("integrated_x", m.integrated_x_rad);
    v("integrated_y", m.integrated_y_rad);
    v("integrated_xgyro", m.integrated_xgyro_rad);
    v("integrated_ygyro", m.integrated_ygyro_rad);
    v("integrated_zgyro", m.integrated_zgyro_rad);
    v("time_delta_distance_us", m.time_delta_distance_us);
    v("distance", m.distance_m);
    v("temperature", m.temperature_cdegc);
    v("sensor_id", m.sensor_id);
    v("quality", m.quality);
  }
};
inline std::optional<OpticalFlowRad> unpack_optical_flow_rad(const Frame& f) {
  return unpack<OpticalFlowRad>(f);
}

struct Timesync {
  static constexpr std::uint32_t kId = kMsgIdTimesync;
  static constexpr const char* kName = "TIMESYNC";
  static constexpr std::uint8_t kCrcExtra = 34;
  std::int64_t tc1_ns = 0;  // 0 in a request; the responder's time in a response
  std::int64_t ts1_ns = 0;  // the requester's time (mirrored in the response)
  // Extensions.
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("tc1", m.tc1_ns);
    v("ts1", m.ts1_ns);
    v.extensions();
    v("target_system", m.target_system);
    v("target_component", m.target_component);
  }
};
inline std::optional<Timesync> unpack_timesync(const Frame& f) {
  return unpack<Timesync>(f);
}

// The simulator's ground truth (PX4 SIH streams it from its vehicle_*_groundtruth topics).
struct HilStateQuaternion {
  static constexpr std::uint32_t kId = kMsgIdHilStateQuaternion;
  static constexpr const char* kName = "HIL_STATE_QUATERNION";
  static constexpr std::uint8_t kCrcExtra = 4;
  std::uint64_t time_usec = 0;
  std::array<float, 4> attitude_quaternion = {1.0f, 0.0f, 0.0f, 0.0f};  // w x y z, NED ← body
  float rollspeed_rad_s = 0.0f;
  float pitchspeed_rad_s = 0.0f;
  float yawspeed_rad_s = 0.0f;
  std::int32_t lat_1e7deg = 0;
  std::int32_t lon_1e7deg = 0;
  std::int32_t alt_mm = 0;  // AMSL
  std::int16_t vx_cm_s = 0;
  std::int16_t vy_cm_s = 0;
  std::int16_t vz_cm_s = 0;
  std::uint16_t ind_airspeed_cm_s = 0;
  std::uint16_t true_airspeed_cm_s = 0;
  std::int16_t xacc_mg = 0;
  std::int16_t yacc_mg = 0;
  std::int16_t zacc_mg = 0;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_usec", m.time_usec);
    v("attitude_quaternion", m.attitude_quaternion);
    v("rollspeed", m.rollspeed_rad_s);
    v("pitchspeed", m.pitchspeed_rad_s);
    v("yawspeed", m.yawspeed_rad_s);
    v("lat", m.lat_1e7deg);
    v("lon", m.lon_1e7deg);
    v("alt", m.alt_mm);
    v("vx", m.vx_cm_s);
    v("vy", m.vy_cm_s);
    v("vz", m.vz_cm_s);
    v("ind_airspeed", m.ind_airspeed_cm_s);
    v("true_airspeed", m.true_airspeed_cm_s);
    v("xacc", m.xacc_mg);
    v("yacc", m.yacc_mg);
    v("zacc", m.zacc_mg);
  }
};

struct DistanceSensor {
  static constexpr std::uint32_t kId = kMsgIdDistanceSensor;
  static constexpr const char* kName = "DISTANCE_SENSOR";
  static constexpr std::uint8_t kCrcExtra = 85;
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

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_boot_ms", m.time_boot_ms);
    v("min_distance", m.min_distance_cm);
    v("max_distance", m.max_distance_cm);
    v("current_distance", m.current_distance_cm);
    v("type", m.type);
    v("id", m.id);
    v("orientation", m.orientation);
    v("covariance", m.covariance_cm2);
    v.extensions();
    v("horizontal_fov", m.horizontal_fov_rad);
    v("vertical_fov", m.vertical_fov_rad);
    v("quaternion", m.quaternion);
    v("signal_quality", m.signal_quality_pct);
  }
};
inline std::optional<DistanceSensor> unpack_distance_sensor(const Frame& f) {
  return unpack<DistanceSensor>(f);
}

struct Altitude {
  static constexpr std::uint32_t kId = kMsgIdAltitude;
  static constexpr const char* kName = "ALTITUDE";
  static constexpr std::uint8_t kCrcExtra = 47;
  std::uint64_t time_usec = 0;
  float altitude_monotonic_m = 0.0f;
  float altitude_amsl_m = 0.0f;
  float altitude_local_m = 0.0f;  // up-positive
  float altitude_relative_m = 0.0f;
  float altitude_terrain_m = 0.0f;
  float bottom_clearance_m = 0.0f;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_usec", m.time_usec);
    v("altitude_monotonic", m.altitude_monotonic_m);
    v("altitude_amsl", m.altitude_amsl_m);
    v("altitude_local", m.altitude_local_m);
    v("altitude_relative", m.altitude_relative_m);
    v("altitude_terrain", m.altitude_terrain_m);
    v("bottom_clearance", m.bottom_clearance_m);
  }
};
inline std::optional<Altitude> unpack_altitude(const Frame& f) {
  return unpack<Altitude>(f);
}

// MAV_LANDED_STATE in EXTENDED_SYS_STATE.landed_state.
constexpr std::uint8_t kMavLandedStateUndefined = 0;
constexpr std::uint8_t kMavLandedStateOnGround = 1;
constexpr std::uint8_t kMavLandedStateInAir = 2;
constexpr std::uint8_t kMavLandedStateTakeoff = 3;
constexpr std::uint8_t kMavLandedStateLanding = 4;

struct ExtendedSysState {
  static constexpr std::uint32_t kId = kMsgIdExtendedSysState;
  static constexpr const char* kName = "EXTENDED_SYS_STATE";
  static constexpr std::uint8_t kCrcExtra = 130;
  std::uint8_t vtol_state = 0;  // MAV_VTOL_STATE_UNDEFINED for a multicopter
  std::uint8_t landed_state = kMavLandedStateUndefined;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("vtol_state", m.vtol_state);
    v("landed_state", m.landed_state);
  }
};
inline std::optional<ExtendedSysState> unpack_extended_sys_state(const Frame& f) {
  return unpack<ExtendedSysState>(f);
}

struct LandingTarget {
  static constexpr std::uint32_t kId = kMsgIdLandingTarget;
  static constexpr const char* kName = "LANDING_TARGET";
  static constexpr std::uint8_t kCrcExtra = 200;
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

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_usec", m.time_usec);
    v("angle_x", m.angle_x_rad);
    v("angle_y", m.angle_y_rad);
    v("distance", m.distance_m);
    v("size_x", m.size_x_rad);
    v("size_y", m.size_y_rad);
    v("target_num", m.target_num);
    v("frame", m.frame);
    v.extensions();
    v("x", m.x_m);
    v("y", m.y_m);
    v("z", m.z_m);
    v("q", m.q);
    v("type", m.type);
    v("position_valid", m.position_valid);
  }
};
inline std::optional<LandingTarget> unpack_landing_target(const Frame& f) {
  return unpack<LandingTarget>(f);
}

constexpr std::size_t kStatustextLen = 50;
struct Statustext {
  static constexpr std::uint32_t kId = kMsgIdStatustext;
  static constexpr const char* kName = "STATUSTEXT";
  static constexpr std::uint8_t kCrcExtra = 83;
  std::uint8_t severity = kMavSeverityInfo;
  std::string text;  // at most 50 characters are sent; longer text is cut
  // Extensions: a text longer than 50 characters goes out as several messages with one
  // non-zero id and chunk_seq 0, 1, ...; id 0 is a single-chunk message.
  std::uint16_t id = 0;
  std::uint8_t chunk_seq = 0;

  // On unpacking, the text ends at the first NUL or after 50 characters.
  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("severity", m.severity);
    v("text", m.text, kStatustextLen);
    v.extensions();
    v("id", m.id);
    v("chunk_seq", m.chunk_seq);
  }
};
inline std::optional<Statustext> unpack_statustext(const Frame& f) {
  return unpack<Statustext>(f);
}

// ---- Estimates and ground truth from other sources (read by `vtolpilot evaluate`) ---------------

// A vision estimator's pose (the FC's external-vision input), in its own local frame.
struct VisionPositionEstimate {
  static constexpr std::uint32_t kId = kMsgIdVisionPositionEstimate;
  static constexpr const char* kName = "VISION_POSITION_ESTIMATE";
  static constexpr std::uint8_t kCrcExtra = 158;
  std::uint64_t usec = 0;  // UNIX or since boot
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float roll_rad = 0.0f;
  float pitch_rad = 0.0f;
  float yaw_rad = 0.0f;
  // Extensions.
  std::array<float, 21> covariance = {};  // upper right triangle of the 6×6; NaN first: unknown
  std::uint8_t reset_counter = 0;

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("usec", m.usec);
    v("x", m.x_m);
    v("y", m.y_m);
    v("z", m.z_m);
    v("roll", m.roll_rad);
    v("pitch", m.pitch_rad);
    v("yaw", m.yaw_rad);
    v.extensions();
    v("covariance", m.covariance);
    v("reset_counter", m.reset_counter);
  }
};

// A motion-capture system's pose of the vehicle (the source design's ground truth).
struct AttPosMocap {
  static constexpr std::uint32_t kId = kMsgIdAttPosMocap;
  static constexpr const char* kName = "ATT_POS_MOCAP";
  static constexpr std::uint8_t kCrcExtra = 109;
  std::uint64_t time_usec = 0;
  std::array<float, 4> q = {1.0f, 0.0f, 0.0f, 0.0f};  // w x y z
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  // Extensions.
  std::array<float, 21> covariance = {};

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_usec", m.time_usec);
    v("q", m.q);
    v("x", m.x_m);
    v("y", m.y_m);
    v("z", m.z_m);
    v.extensions();
    v("covariance", m.covariance);
  }
};

// An estimator's odometry (PX4 streams its EKF's as ODOMETRY): pose in frame_id, velocity in
// child_frame_id.
struct Odometry {
  static constexpr std::uint32_t kId = kMsgIdOdometry;
  static constexpr const char* kName = "ODOMETRY";
  static constexpr std::uint8_t kCrcExtra = 91;
  std::uint64_t time_usec = 0;
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  std::array<float, 4> q = {1.0f, 0.0f, 0.0f, 0.0f};  // w x y z, frame_id ← body
  float vx_m_s = 0.0f;
  float vy_m_s = 0.0f;
  float vz_m_s = 0.0f;
  float rollspeed_rad_s = 0.0f;
  float pitchspeed_rad_s = 0.0f;
  float yawspeed_rad_s = 0.0f;
  std::array<float, 21> pose_covariance = {};
  std::array<float, 21> velocity_covariance = {};
  std::uint8_t frame_id = 0;        // MAV_FRAME (1 LOCAL_NED, 20 LOCAL_FRD, ...)
  std::uint8_t child_frame_id = 0;  // MAV_FRAME of the velocity
  // Extensions.
  std::uint8_t reset_counter = 0;
  std::uint8_t estimator_type = 0;  // MAV_ESTIMATOR_TYPE
  std::int8_t quality_pct = 0;      // -1 failed, 0 unknown, 1..100

  template <typename M, typename V>
  static void visit_fields(M& m, V& v) {
    v("time_usec", m.time_usec);
    v("x", m.x_m);
    v("y", m.y_m);
    v("z", m.z_m);
    v("q", m.q);
    v("vx", m.vx_m_s);
    v("vy", m.vy_m_s);
    v("vz", m.vz_m_s);
    v("rollspeed", m.rollspeed_rad_s);
    v("pitchspeed", m.pitchspeed_rad_s);
    v("yawspeed", m.yawspeed_rad_s);
    v("pose_covariance", m.pose_covariance);
    v("velocity_covariance", m.velocity_covariance);
    v("frame_id", m.frame_id);
    v("child_frame_id", m.child_frame_id);
    v.extensions();
    v("reset_counter", m.reset_counter);
    v("estimator_type", m.estimator_type);
    v("quality", m.quality_pct);
  }
};

// ---- The messages this codec knows -----------------------------------------------------------

template <typename... Messages>
struct MessageList {};
// The order of known_messages().
using KnownMessages =
    MessageList<Heartbeat, SysStatus, Attitude, LocalPositionNed, GlobalPositionInt, CommandLong,
                CommandAck, SetPositionTargetLocalNed, PositionTargetLocalNed, OpticalFlowRad,
                Timesync, HilStateQuaternion, DistanceSensor, Altitude, LandingTarget,
                ExtendedSysState, Statustext, VisionPositionEstimate, AttPosMocap, Odometry>;

}  // namespace vtol::mavlink
