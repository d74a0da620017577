// Test helpers shared by the codec tests (tests/link) and the interoperability tests
// (tests/interop): frames assembled by hand with an independent CRC; every message's fields as
// (common.xml name, canonical text) pairs, read from the typed structs and from a payload
// through the field table; a sample of each message.
//
// Canonical text, the same in tools/interop/mavlink_interop.js: integers in decimal, a float as
// "0x" and the 8 hex digits of its IEEE-754 bits (exact, NaN and -0 included), arrays joined by
// ',', char[] text as the hex of its bytes up to the first NUL.
#pragma once

#include <array>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "vtolpilot/link/mavlink.hpp"

namespace vtol::mavlink::test {

using Bytes = std::vector<std::uint8_t>;
using NamedValues = std::vector<std::pair<std::string, std::string>>;

// ---- Frames by hand ----------------------------------------------------------------------------

// Independent bit-wise CRC-16/MCRF4XX (reflected poly 0x8408, init 0xFFFF), not the codec's.
inline std::uint16_t reference_crc16(const std::uint8_t* data, std::size_t n,
                                     std::uint16_t crc = 0xFFFF) {
  for (std::size_t k = 0; k < n; ++k) {
    crc ^= data[k];
    for (int i = 0; i < 8; ++i)
      crc = (crc & 1) ? static_cast<std::uint16_t>((crc >> 1) ^ 0x8408)
                      : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

// The frame checksum of bytes[from, to) seeded with CRC_EXTRA.
inline std::uint16_t reference_crc(const Bytes& bytes, std::size_t from, std::size_t to,
                                   std::uint8_t extra) {
  const std::uint16_t crc = reference_crc16(bytes.data() + from, to - from);
  return reference_crc16(&extra, 1, crc);
}

// Appends payload (byte by byte: GCC 12 at -O3 warns falsely, -Warray-bounds, on a range insert
// here) and the reference checksum.
inline Bytes finish_frame(Bytes header, const Bytes& payload, std::uint8_t crc_extra) {
  for (const std::uint8_t b : payload) header.push_back(b);
  const std::uint16_t crc = reference_crc(header, 1, header.size(), crc_extra);
  header.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  header.push_back(static_cast<std::uint8_t>(crc >> 8));
  return header;
}

// A v2 frame assembled by hand: header fields, payload as given (no trimming), reference CRC; a
// signed one (incompat bit 0) gets 13 signature bytes after the checksum.
inline Bytes hand_v2(std::uint8_t seq, std::uint8_t sys, std::uint8_t comp, std::uint32_t id,
                     const Bytes& payload, std::uint8_t crc_extra, std::uint8_t incompat = 0) {
  Bytes f = finish_frame({kMagicV2, static_cast<std::uint8_t>(payload.size()), incompat, 0x00, seq,
                          sys, comp, static_cast<std::uint8_t>(id),
                          static_cast<std::uint8_t>(id >> 8), static_cast<std::uint8_t>(id >> 16)},
                         payload, crc_extra);
  if ((incompat & kIncompatFlagSigned) != 0) {
    for (int i = 0; i < 13; ++i) f.push_back(static_cast<std::uint8_t>(i % 2 ? 0xFD : 0xFE));
  }
  return f;
}

inline Bytes hand_v1(std::uint8_t seq, std::uint8_t sys, std::uint8_t comp, std::uint8_t id,
                     const Bytes& payload, std::uint8_t crc_extra) {
  return finish_frame({kMagicV1, static_cast<std::uint8_t>(payload.size()), seq, sys, comp, id},
                      payload, crc_extra);
}

// The frame the codec's encoder sends as its (seq+1)-th.
inline Bytes encode_at(std::uint8_t sys, std::uint8_t comp, std::uint8_t seq, std::uint32_t id,
                       const Bytes& payload) {
  Encoder e(sys, comp);
  for (int i = 0; i < seq; ++i) e.encode(id, payload);  // advance the sequence
  return e.encode(id, payload);
}

inline std::string canon_u(std::uint64_t v) {
  return std::to_string(v);
}
inline std::string canon_i(std::int64_t v) {
  return std::to_string(v);
}
inline std::string canon_f(float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  char text[16];
  std::snprintf(text, sizeof text, "0x%08" PRIx32, bits);
  return text;
}
inline std::string canon_text(const std::string& text) {
  std::string hex;
  char byte[4];
  for (const char c : text) {
    if (c == '\0') break;
    std::snprintf(byte, sizeof byte, "%02x", static_cast<unsigned>(static_cast<unsigned char>(c)));
    hex += byte;
  }
  return hex;
}
inline std::string canon_f4(const std::array<float, 4>& v) {
  return canon_f(v[0]) + "," + canon_f(v[1]) + "," + canon_f(v[2]) + "," + canon_f(v[3]);
}

template <std::size_t N>
std::string canon_floats(const std::array<float, N>& v) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) out += (i ? "," : "") + canon_f(v[i]);
  return out;
}

// ---- From the typed structs -------------------------------------------------------------------

inline NamedValues fields_of(const Heartbeat& m) {
  return {
      {"custom_mode", canon_u(m.custom_mode)},     {"type", canon_u(m.type)},
      {"autopilot", canon_u(m.autopilot)},         {"base_mode", canon_u(m.base_mode)},
      {"system_status", canon_u(m.system_status)}, {"mavlink_version", canon_u(m.mavlink_version)}};
}
inline NamedValues fields_of(const SysStatus& m) {
  return {{"onboard_control_sensors_present", canon_u(m.onboard_control_sensors_present)},
          {"onboard_control_sensors_enabled", canon_u(m.onboard_control_sensors_enabled)},
          {"onboard_control_sensors_health", canon_u(m.onboard_control_sensors_health)},
          {"load", canon_u(m.load_permille)},
          {"voltage_battery", canon_u(m.voltage_battery_mv)},
          {"current_battery", canon_i(m.current_battery_ca)},
          {"drop_rate_comm", canon_u(m.drop_rate_comm_cpct)},
          {"errors_comm", canon_u(m.errors_comm)},
          {"errors_count1", canon_u(m.errors_count1)},
          {"errors_count2", canon_u(m.errors_count2)},
          {"errors_count3", canon_u(m.errors_count3)},
          {"errors_count4", canon_u(m.errors_count4)},
          {"battery_remaining", canon_i(m.battery_remaining_pct)},
          {"onboard_control_sensors_present_extended",
           canon_u(m.onboard_control_sensors_present_extended)},
          {"onboard_control_sensors_enabled_extended",
           canon_u(m.onboard_control_sensors_enabled_extended)},
          {"onboard_control_sensors_health_extended",
           canon_u(m.onboard_control_sensors_health_extended)}};
}
inline NamedValues fields_of(const Attitude& m) {
  return {{"time_boot_ms", canon_u(m.time_boot_ms)}, {"roll", canon_f(m.roll_rad)},
          {"pitch", canon_f(m.pitch_rad)},           {"yaw", canon_f(m.yaw_rad)},
          {"rollspeed", canon_f(m.rollspeed_rad_s)}, {"pitchspeed", canon_f(m.pitchspeed_rad_s)},
          {"yawspeed", canon_f(m.yawspeed_rad_s)}};
}
inline NamedValues fields_of(const LocalPositionNed& m) {
  return {{"time_boot_ms", canon_u(m.time_boot_ms)},
          {"x", canon_f(m.x_m)},
          {"y", canon_f(m.y_m)},
          {"z", canon_f(m.z_m)},
          {"vx", canon_f(m.vx_m_s)},
          {"vy", canon_f(m.vy_m_s)},
          {"vz", canon_f(m.vz_m_s)}};
}
inline NamedValues fields_of(const GlobalPositionInt& m) {
  return {{"time_boot_ms", canon_u(m.time_boot_ms)},
          {"lat", canon_i(m.lat_degE7)},
          {"lon", canon_i(m.lon_degE7)},
          {"alt", canon_i(m.alt_mm)},
          {"relative_alt", canon_i(m.relative_alt_mm)},
          {"vx", canon_i(m.vx_cm_s)},
          {"vy", canon_i(m.vy_cm_s)},
          {"vz", canon_i(m.vz_cm_s)},
          {"hdg", canon_u(m.hdg_cdeg)}};
}
inline NamedValues fields_of(const CommandLong& m) {
  return {{"param1", canon_f(m.param1)},
          {"param2", canon_f(m.param2)},
          {"param3", canon_f(m.param3)},
          {"param4", canon_f(m.param4)},
          {"param5", canon_f(m.param5)},
          {"param6", canon_f(m.param6)},
          {"param7", canon_f(m.param7)},
          {"command", canon_u(m.command)},
          {"target_system", canon_u(m.target_system)},
          {"target_component", canon_u(m.target_component)},
          {"confirmation", canon_u(m.confirmation)}};
}
inline NamedValues fields_of(const CommandAck& m) {
  return {{"command", canon_u(m.command)},
          {"result", canon_u(m.result)},
          {"progress", canon_u(m.progress)},
          {"result_param2", canon_i(m.result_param2)},
          {"target_system", canon_u(m.target_system)},
          {"target_component", canon_u(m.target_component)}};
}
// time_boot_ms .. yaw_rate, then type_mask: the part messages 84 and 85 share.
inline NamedValues position_target_fields(const PositionTargetLocalNed& m) {
  return {{"time_boot_ms", canon_u(m.time_boot_ms)},
          {"x", canon_f(m.x_m)},
          {"y", canon_f(m.y_m)},
          {"z", canon_f(m.z_m)},
          {"vx", canon_f(m.vx_m_s)},
          {"vy", canon_f(m.vy_m_s)},
          {"vz", canon_f(m.vz_m_s)},
          {"afx", canon_f(m.afx_m_s2)},
          {"afy", canon_f(m.afy_m_s2)},
          {"afz", canon_f(m.afz_m_s2)},
          {"yaw", canon_f(m.yaw_rad)},
          {"yaw_rate", canon_f(m.yaw_rate_rad_s)},
          {"type_mask", canon_u(m.type_mask)}};
}
inline NamedValues fields_of(const PositionTargetLocalNed& m) {
  NamedValues v = position_target_fields(m);
  v.emplace_back("coordinate_frame", canon_u(m.coordinate_frame));
  return v;
}
inline NamedValues fields_of(const SetPositionTargetLocalNed& m) {
  NamedValues v = position_target_fields(m);
  v.emplace_back("target_system", canon_u(m.target_system));
  v.emplace_back("target_component", canon_u(m.target_component));
  v.emplace_back("coordinate_frame", canon_u(m.coordinate_frame));
  return v;
}
inline NamedValues fields_of(const OpticalFlowRad& m) {
  return {{"time_usec", canon_u(m.time_usec)},
          {"integration_time_us", canon_u(m.integration_time_us)},
          {"integrated_x", canon_f(m.integrated_x_rad)},
          {"integrated_y", canon_f(m.integrated_y_rad)},
          {"integrated_xgyro", canon_f(m.integrated_xgyro_rad)},
          {"integrated_ygyro", canon_f(m.integrated_ygyro_rad)},
          {"integrated_zgyro", canon_f(m.integrated_zgyro_rad)},
          {"time_delta_distance_us", canon_u(m.time_delta_distance_us)},
          {"distance", canon_f(m.distance_m)},
          {"temperature", canon_i(m.temperature_cdegc)},
          {"sensor_id", canon_u(m.sensor_id)},
          {"quality", canon_u(m.quality)}};
}
inline NamedValues fields_of(const Timesync& m) {
  return {{"tc1", canon_i(m.tc1_ns)},
          {"ts1", canon_i(m.ts1_ns)},
          {"target_system", canon_u(m.target_system)},
          {"target_component", canon_u(m.target_component)}};
}
inline NamedValues fields_of(const DistanceSensor& m) {
  return {{"time_boot_ms", canon_u(m.time_boot_ms)},
          {"min_distance", canon_u(m.min_distance_cm)},
          {"max_distance", canon_u(m.max_distance_cm)},
          {"current_distance", canon_u(m.current_distance_cm)},
          {"type", canon_u(m.type)},
          {"id", canon_u(m.id)},
          {"orientation", canon_u(m.orientation)},
          {"covariance", canon_u(m.covariance_cm2)},
          {"horizontal_fov", canon_f(m.horizontal_fov_rad)},
          {"vertical_fov", canon_f(m.vertical_fov_rad)},
          {"quaternion", canon_f4(m.quaternion)},
          {"signal_quality", canon_u(m.signal_quality_pct)}};
}
inline NamedValues fields_of(const Altitude& m) {
  return {{"time_usec", canon_u(m.time_usec)},
          {"altitude_monotonic", canon_f(m.altitude_monotonic_m)},
          {"altitude_amsl", canon_f(m.altitude_amsl_m)},
          {"altitude_local", canon_f(m.altitude_local_m)},
          {"altitude_relative", canon_f(m.altitude_relative_m)},
          {"altitude_terrain", canon_f(m.altitude_terrain_m)},
          {"bottom_clearance", canon_f(m.bottom_clearance_m)}};
}
inline NamedValues fields_of(const HilStateQuaternion& m) {
  return {{"time_usec", canon_u(m.time_usec)},
          {"attitude_quaternion", canon_f4(m.attitude_quaternion)},
          {"rollspeed", canon_f(m.rollspeed_rad_s)},
          {"pitchspeed", canon_f(m.pitchspeed_rad_s)},
          {"yawspeed", canon_f(m.yawspeed_rad_s)},
          {"lat", canon_i(m.lat_1e7deg)},
          {"lon", canon_i(m.lon_1e7deg)},
          {"alt", canon_i(m.alt_mm)},
          {"vx", canon_i(m.vx_cm_s)},
          {"vy", canon_i(m.vy_cm_s)},
          {"vz", canon_i(m.vz_cm_s)},
          {"ind_airspeed", canon_u(m.ind_airspeed_cm_s)},
          {"true_airspeed", canon_u(m.true_airspeed_cm_s)},
          {"xacc", canon_i(m.xacc_mg)},
          {"yacc", canon_i(m.yacc_mg)},
          {"zacc", canon_i(m.zacc_mg)}};
}
inline NamedValues fields_of(const ExtendedSysState& m) {
  return {{"vtol_state", canon_u(m.vtol_state)}, {"landed_state", canon_u(m.landed_state)}};
}
inline NamedValues fields_of(const LandingTarget& m) {
  return {{"time_usec", canon_u(m.time_usec)},
          {"angle_x", canon_f(m.angle_x_rad)},
          {"angle_y", canon_f(m.angle_y_rad)},
          {"distance", canon_f(m.distance_m)},
          {"size_x", canon_f(m.size_x_rad)},
          {"size_y", canon_f(m.size_y_rad)},
          {"target_num", canon_u(m.target_num)},
          {"frame", canon_u(m.frame)},
          {"x", canon_f(m.x_m)},
          {"y", canon_f(m.y_m)},
          {"z", canon_f(m.z_m)},
          {"q", canon_f4(m.q)},
          {"type", canon_u(m.type)},
          {"position_valid", canon_u(m.position_valid)}};
}
inline NamedValues fields_of(const VisionPositionEstimate& m) {
  return {{"usec", canon_u(m.usec)},
          {"x", canon_f(m.x_m)},
          {"y", canon_f(m.y_m)},
          {"z", canon_f(m.z_m)},
          {"roll", canon_f(m.roll_rad)},
          {"pitch", canon_f(m.pitch_rad)},
          {"yaw", canon_f(m.yaw_rad)},
          {"covariance", canon_floats(m.covariance)},
          {"reset_counter", canon_u(m.reset_counter)}};
}
inline NamedValues fields_of(const AttPosMocap& m) {
  return {{"time_usec", canon_u(m.time_usec)},
          {"q", canon_f4(m.q)},
          {"x", canon_f(m.x_m)},
          {"y", canon_f(m.y_m)},
          {"z", canon_f(m.z_m)},
          {"covariance", canon_floats(m.covariance)}};
}
inline NamedValues fields_of(const Odometry& m) {
  return {{"time_usec", canon_u(m.time_usec)},
          {"x", canon_f(m.x_m)},
          {"y", canon_f(m.y_m)},
          {"z", canon_f(m.z_m)},
          {"q", canon_f4(m.q)},
          {"vx", canon_f(m.vx_m_s)},
          {"vy", canon_f(m.vy_m_s)},
          {"vz", canon_f(m.vz_m_s)},
          {"rollspeed", canon_f(m.rollspeed_rad_s)},
          {"pitchspeed", canon_f(m.pitchspeed_rad_s)},
          {"yawspeed", canon_f(m.yawspeed_rad_s)},
          {"pose_covariance", canon_floats(m.pose_covariance)},
          {"velocity_covariance", canon_floats(m.velocity_covariance)},
          {"frame_id", canon_u(m.frame_id)},
          {"child_frame_id", canon_u(m.child_frame_id)},
          {"reset_counter", canon_u(m.reset_counter)},
          {"estimator_type", canon_u(m.estimator_type)},
          {"quality", canon_i(m.quality_pct)}};
}
inline NamedValues fields_of(const Statustext& m) {
  return {{"severity", canon_u(m.severity)},
          {"text", canon_text(m.text.substr(0, kStatustextLen))},
          {"id", canon_u(m.id)},
          {"chunk_seq", canon_u(m.chunk_seq)}};
}

// The fields of a frame through the typed unpacker of its id; empty for an unknown id.
inline NamedValues fields_of_frame(const Frame& f) {
  if (auto m = unpack_heartbeat(f)) return fields_of(*m);
  if (auto m = unpack_sys_status(f)) return fields_of(*m);
  if (auto m = unpack_attitude(f)) return fields_of(*m);
  if (auto m = unpack_local_position_ned(f)) return fields_of(*m);
  if (auto m = unpack_global_position_int(f)) return fields_of(*m);
  if (auto m = unpack_command_long(f)) return fields_of(*m);
  if (auto m = unpack_command_ack(f)) return fields_of(*m);
  if (auto m = unpack_set_position_target_local_ned(f)) return fields_of(*m);
  if (auto m = unpack_position_target_local_ned(f)) return fields_of(*m);
  if (auto m = unpack_optical_flow_rad(f)) return fields_of(*m);
  if (auto m = unpack_timesync(f)) return fields_of(*m);
  if (auto m = unpack_distance_sensor(f)) return fields_of(*m);
  if (auto m = unpack_altitude(f)) return fields_of(*m);
  if (auto m = unpack_extended_sys_state(f)) return fields_of(*m);
  if (auto m = unpack<HilStateQuaternion>(f)) return fields_of(*m);
  if (auto m = unpack_landing_target(f)) return fields_of(*m);
  if (auto m = unpack_statustext(f)) return fields_of(*m);
  if (auto m = unpack<VisionPositionEstimate>(f)) return fields_of(*m);
  if (auto m = unpack<AttPosMocap>(f)) return fields_of(*m);
  if (auto m = unpack<Odometry>(f)) return fields_of(*m);
  return {};
}

// ---- From a payload, through the field table (known_messages()) -------------------------------

inline std::string canon_element(FieldType type, const PayloadReader& r, std::size_t offset) {
  switch (type) {
    case FieldType::kU8:
      return canon_u(r.u8(offset));
    case FieldType::kI8:
      return canon_i(r.i8(offset));
    case FieldType::kU16:
      return canon_u(r.u16(offset));
    case FieldType::kI16:
      return canon_i(r.i16(offset));
    case FieldType::kU32:
      return canon_u(r.u32(offset));
    case FieldType::kI32:
      return canon_i(r.i32(offset));
    case FieldType::kU64:
      return canon_u(r.u64(offset));
    case FieldType::kI64:
      return canon_i(r.i64(offset));
    case FieldType::kF32:
      return canon_f(r.f32(offset));
    case FieldType::kChar:
      break;
  }
  return "?";
}

inline NamedValues fields_by_table(std::uint32_t message_id,
                                   const std::vector<std::uint8_t>& payload) {
  NamedValues out;
  const MessageInfo* info = find_message(message_id);
  if (info == nullptr) return out;
  const PayloadReader r(payload);
  for (const FieldInfo& f : info->fields) {
    std::string value;
    if (f.type == FieldType::kChar) {
      std::string text;
      for (std::size_t i = 0; i < f.count; ++i)
        text.push_back(static_cast<char>(r.u8(f.offset + i)));
      value = canon_text(text);
    } else {
      for (std::size_t i = 0; i < f.count; ++i) {
        if (i > 0) value += ",";
        value += canon_element(f.type, r, f.offset + i * field_type_size(f.type));
      }
    }
    out.emplace_back(f.name, value);
  }
  return out;
}

// ---- One sample of every message, with distinctive values ------------------------------------

struct Sample {
  std::uint32_t id;
  std::vector<std::uint8_t> payload;  // pack() of the struct
  NamedValues fields;                 // fields_of() of the struct
};

template <typename Message>
Sample make_sample(const Message& m) {
  return Sample{Message::kId, pack(m), fields_of(m)};
}

// Values that exercise each type's range: extremes, negatives, NaN, -0, infinities, 64-bit
// values above 2^53, extension fields set (and, for DISTANCE_SENSOR, left zero to be trimmed).
inline std::vector<Sample> sample_messages() {
  std::vector<Sample> s;
  Heartbeat hb;
  hb.custom_mode = 0xC0FFEE42;
  hb.type = kMavTypeOnboardController;
  hb.autopilot = kMavAutopilotInvalid;
  hb.base_mode = 0xD9;
  hb.system_status = kMavStateStandby;
  s.push_back(make_sample(hb));

  SysStatus ss;
  ss.onboard_control_sensors_present = 0xFFFFFFFF;
  ss.onboard_control_sensors_enabled = 0x00FF00FF;
  ss.onboard_control_sensors_health = 0x80000001;
  ss.load_permille = 523;
  ss.voltage_battery_mv = 15800;
  ss.current_battery_ca = -32768;
  ss.drop_rate_comm_cpct = 10000;
  ss.errors_comm = 7;
  ss.errors_count1 = 1;
  ss.errors_count2 = 2;
  ss.errors_count3 = 3;
  ss.errors_count4 = 65535;
  ss.battery_remaining_pct = -128;
  ss.onboard_control_sensors_present_extended = 1;
  ss.onboard_control_sensors_enabled_extended = 0xFFFFFFFE;
  ss.onboard_control_sensors_health_extended = 0x00000100;
  s.push_back(make_sample(ss));

  Attitude at;
  at.time_boot_ms = 4000000000u;
  at.roll_rad = 0.1f;
  at.pitch_rad = -0.0f;
  at.yaw_rad = 3.14159274f;
  at.rollspeed_rad_s = std::numeric_limits<float>::denorm_min();
  at.pitchspeed_rad_s = std::numeric_limits<float>::max();
  at.yawspeed_rad_s = -std::numeric_limits<float>::infinity();
  s.push_back(make_sample(at));

  LocalPositionNed lp;
  lp.time_boot_ms = 123456;
  lp.x_m = 1.5f;
  lp.y_m = -2.25f;
  lp.z_m = -10.0f;
  lp.vx_m_s = 0.3f;
  lp.vy_m_s = -0.7f;
  lp.vz_m_s = 1e-7f;
  s.push_back(make_sample(lp));

  GlobalPositionInt gp;
  gp.time_boot_ms = 123456789;
  gp.lat_degE7 = -900000000;
  gp.lon_degE7 = 1800000000;
  gp.alt_mm = std::numeric_limits<std::int32_t>::min();
  gp.relative_alt_mm = std::numeric_limits<std::int32_t>::max();
  gp.vx_cm_s = -32768;
  gp.vy_cm_s = 32767;
  gp.vz_cm_s = -1;
  gp.hdg_cdeg = 35999;
  s.push_back(make_sample(gp));

  CommandLong cl;
  cl.param1 = 1.0f;
  cl.param2 = 21196.0f;
  cl.param3 = std::numeric_limits<float>::quiet_NaN();
  cl.param4 = -1.0f;
  cl.param5 = 47.3977394f;
  cl.param6 = 8.5455938f;
  cl.param7 = std::numeric_limits<float>::infinity();
  cl.command = kMavCmdComponentArmDisarm;
  cl.target_system = 1;
  cl.target_component = 1;
  cl.confirmation = 255;
  s.push_back(make_sample(cl));

  CommandAck ca;
  ca.command = 65535;
  ca.result = kMavResultInProgress;
  ca.progress = 42;
  ca.result_param2 = std::numeric_limits<std::int32_t>::min();
  ca.target_system = 255;
  ca.target_component = kMavCompIdOnboardComputer;
  s.push_back(make_sample(ca));

  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 5000;
  sp.x_m = 1.0f;
  sp.y_m = 2.0f;
  sp.z_m = -3.5f;
  sp.vx_m_s = 0.1f;
  sp.vy_m_s = -0.2f;
  sp.vz_m_s = 0.25f;
  sp.afx_m_s2 = -0.5f;
  sp.afy_m_s2 = 0.75f;
  sp.afz_m_s2 = 9.80665f;
  sp.yaw_rad = 1.5f;
  sp.yaw_rate_rad_s = -0.125f;
  sp.type_mask = kTypeMaskVxIgnore | kTypeMaskVyIgnore | kTypeMaskVzIgnore | kTypeMaskAxIgnore |
                 kTypeMaskAyIgnore | kTypeMaskAzIgnore | kTypeMaskYawRateIgnore;
  sp.target_system = 1;
  sp.target_component = 1;
  sp.coordinate_frame = kMavFrameLocalNed;
  s.push_back(make_sample(sp));

  PositionTargetLocalNed pt;
  pt.time_boot_ms = 5020;
  pt.x_m = -1.0f;
  pt.y_m = -2.0f;
  pt.z_m = 3.5f;
  pt.vx_m_s = 0.5f;
  pt.vy_m_s = -0.5f;
  pt.vz_m_s = -0.25f;
  pt.afx_m_s2 = 0.0625f;
  pt.afy_m_s2 = -0.0625f;
  pt.afz_m_s2 = -9.75f;
  pt.yaw_rad = -1.5f;
  pt.yaw_rate_rad_s = 0.375f;
  pt.type_mask = 0x0FFF;
  pt.coordinate_frame = kMavFrameBodyOffsetNed;
  s.push_back(make_sample(pt));

  OpticalFlowRad of;
  of.time_usec = 18446744073709551615ull;  // UINT64_MAX: past 2^53, exact only as a BigInt
  of.integration_time_us = 33333;
  of.integrated_x_rad = 0.015625f;
  of.integrated_y_rad = -0.03125f;
  of.integrated_xgyro_rad = 0.001953125f;
  of.integrated_ygyro_rad = -0.0009765625f;
  of.integrated_zgyro_rad = 0.25f;
  of.time_delta_distance_us = 4294967295u;
  of.distance_m = -1.0f;
  of.temperature_cdegc = -450;
  of.sensor_id = 3;
  of.quality = 200;
  s.push_back(make_sample(of));

  Timesync ts;
  ts.tc1_ns = std::numeric_limits<std::int64_t>::min();
  ts.ts1_ns = 1700000000123456789;
  ts.target_system = 1;
  ts.target_component = 1;
  s.push_back(make_sample(ts));

  DistanceSensor ds;
  ds.time_boot_ms = 42000;
  ds.min_distance_cm = 20;
  ds.max_distance_cm = 700;
  ds.current_distance_cm = 153;
  ds.type = kMavDistanceSensorUltrasound;
  ds.id = 2;
  ds.orientation = kMavSensorRotationPitch270;
  ds.covariance_cm2 = 4;
  ds.horizontal_fov_rad = 0.5f;  // the rest of the extensions stay zero and are trimmed
  s.push_back(make_sample(ds));

  DistanceSensor ds_full = ds;
  ds_full.id = 3;
  ds_full.vertical_fov_rad = 0.25f;
  ds_full.quaternion = {0.70710677f, 0.0f, -0.70710677f, 0.0f};
  ds_full.signal_quality_pct = 100;
  s.push_back(make_sample(ds_full));

  Altitude al;
  al.time_usec = 987654321012;
  al.altitude_monotonic_m = 101.5f;
  al.altitude_amsl_m = 488.25f;
  al.altitude_local_m = 3.5f;
  al.altitude_relative_m = 3.25f;
  al.altitude_terrain_m = -1001.0f;
  al.bottom_clearance_m = -1.0f;
  s.push_back(make_sample(al));

  ExtendedSysState es;
  es.vtol_state = 4;
  es.landed_state = kMavLandedStateLanding;
  s.push_back(make_sample(es));

  HilStateQuaternion hs;                 // extremes of each integer, a negative zero, 64-bit time
  hs.time_usec = 0x0123456789ABCDEFULL;  // (no magic byte in a sample: see the CRC test)
  hs.attitude_quaternion = {-0.0f, 1.0f, -1.0f, 0.70710677f};
  hs.rollspeed_rad_s = -3.5f;
  hs.pitchspeed_rad_s = 1e-7f;
  hs.yawspeed_rad_s = 6.25f;
  hs.lat_1e7deg = -900000000;
  hs.lon_1e7deg = 1800000000;
  hs.alt_mm = -2147483647 - 1;
  hs.vx_cm_s = -32768;
  hs.vy_cm_s = 32767;
  hs.vz_cm_s = -1;
  hs.ind_airspeed_cm_s = 65535;
  hs.true_airspeed_cm_s = 1;
  hs.xacc_mg = -32768;
  hs.yacc_mg = 32767;
  hs.zacc_mg = -981;
  s.push_back(make_sample(hs));

  LandingTarget lt;  // PX4's form: local NED position
  lt.time_usec = 1700000000000001;
  lt.target_num = 1;
  lt.frame = kMavFrameLocalNed;
  lt.x_m = 12.5f;
  lt.y_m = -3.25f;
  lt.z_m = 0.1f;
  lt.q = {1.0f, 0.0f, 0.0f, 0.0f};
  lt.type = kLandingTargetTypeVisionFiducial;
  lt.position_valid = 1;
  s.push_back(make_sample(lt));

  LandingTarget lt_body;  // ArduPilot's form: body FRD angles and distance
  lt_body.time_usec = 1700000000050000;
  lt_body.frame = kMavFrameBodyFrd;
  lt_body.angle_x_rad = 0.0625f;
  lt_body.angle_y_rad = -0.125f;
  lt_body.distance_m = 4.5f;
  lt_body.size_x_rad = 0.375f;
  lt_body.size_y_rad = 0.25f;
  lt_body.x_m = 0.5f;
  lt_body.y_m = -0.25f;
  lt_body.z_m = 4.5f;
  lt_body.type = kLandingTargetTypeVisionOther;
  lt_body.position_valid = 1;
  s.push_back(make_sample(lt_body));

  Statustext st;
  st.severity = kMavSeverityNotice;
  st.text = "vtolpilot: state engaged (pad at 3.2 m, 4 sonars)!";  // 50 characters, no NUL
  s.push_back(make_sample(st));

  Statustext chunk;
  chunk.severity = kMavSeverityCritical;
  chunk.text = "part two";
  chunk.id = 0xBEEF;
  chunk.chunk_seq = 1;
  s.push_back(make_sample(chunk));

  VisionPositionEstimate vpe;  // covariance unknown (NaN first), as PX4's docs describe
  vpe.usec = 1700000000123456;
  vpe.x_m = 1.25f;
  vpe.y_m = -0.5f;
  vpe.z_m = -3.0f;
  vpe.roll_rad = 0.015625f;
  vpe.pitch_rad = -0.03125f;
  vpe.yaw_rad = 1.5f;
  vpe.covariance[0] = std::numeric_limits<float>::quiet_NaN();
  vpe.covariance[20] = 0.25f;
  vpe.reset_counter = 3;
  s.push_back(make_sample(vpe));

  AttPosMocap mocap;
  mocap.time_usec = 0xFEDCBA9876543210ULL;
  mocap.q = {0.70710677f, 0.0f, 0.0f, -0.70710677f};
  mocap.x_m = -4.5f;
  mocap.y_m = 2.75f;
  mocap.z_m = -1.125f;
  mocap.covariance[6] = 1e-6f;
  s.push_back(make_sample(mocap));

  Odometry odo;  // PX4's EKF form: pose in LOCAL_NED, velocity in LOCAL_NED
  odo.time_usec = 26385610932;
  odo.x_m = 0.34375f;
  odo.y_m = 0.28125f;
  odo.z_m = -5.0f;
  odo.q = {0.99f, 0.01f, -0.02f, 0.14f};
  odo.vx_m_s = -0.05f;
  odo.vy_m_s = -0.1875f;
  odo.vz_m_s = 0.0625f;
  odo.rollspeed_rad_s = -0.0f;
  odo.pitchspeed_rad_s = std::numeric_limits<float>::infinity();
  odo.yawspeed_rad_s = 0.001f;
  odo.pose_covariance[0] = 0.01f;
  odo.pose_covariance[20] = std::numeric_limits<float>::quiet_NaN();
  odo.velocity_covariance[11] = 0.5f;
  odo.frame_id = 1;
  odo.child_frame_id = 1;
  odo.reset_counter = 255;
  odo.estimator_type = 6;
  odo.quality_pct = -1;
  s.push_back(make_sample(odo));
  return s;
}

}  // namespace vtol::mavlink::test
