// The codec's message table against the official definitions: each message transcribed here
// from common.xml (minimal.xml for HEARTBEAT) in *declaration* order, with its published id and
// CRC_EXTRA (FIELD-NOTES.md, the generated C headers); this test lays the fields out by the
// MAVLink rules (stable sort by type size, extensions last) and computes CRC_EXTRA from the
// definition, then compares both with known_messages().
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "link/mavlink_test_support.hpp"
#include "vtolpilot/link/mavlink.hpp"

namespace vtol::mavlink {
namespace {

struct XmlField {
  const char* type;  // as in the XML: "uint8_t", "float[4]", "char[50]", "uint8_t_mavlink_version"
  const char* name;
  bool extension;
};

struct XmlMessage {
  std::uint32_t id;
  const char* name;
  std::uint8_t published_crc_extra;
  std::vector<XmlField> fields;  // declaration order
};

constexpr bool E = true;   // after <extensions/>
constexpr bool B = false;  // base field

const std::vector<XmlMessage>& definitions() {
  static const std::vector<XmlMessage> kDefs = {
      {0,
       "HEARTBEAT",
       50,
       {{"uint8_t", "type", B},
        {"uint8_t", "autopilot", B},
        {"uint8_t", "base_mode", B},
        {"uint32_t", "custom_mode", B},
        {"uint8_t", "system_status", B},
        {"uint8_t_mavlink_version", "mavlink_version", B}}},
      {1,
       "SYS_STATUS",
       124,
       {{"uint32_t", "onboard_control_sensors_present", B},
        {"uint32_t", "onboard_control_sensors_enabled", B},
        {"uint32_t", "onboard_control_sensors_health", B},
        {"uint16_t", "load", B},
        {"uint16_t", "voltage_battery", B},
        {"int16_t", "current_battery", B},
        {"int8_t", "battery_remaining", B},
        {"uint16_t", "drop_rate_comm", B},
        {"uint16_t", "errors_comm", B},
        {"uint16_t", "errors_count1", B},
        {"uint16_t", "errors_count2", B},
        {"uint16_t", "errors_count3", B},
        {"uint16_t", "errors_count4", B},
        {"uint32_t", "onboard_control_sensors_present_extended", E},
        {"uint32_t", "onboard_control_sensors_enabled_extended", E},
        {"uint32_t", "onboard_control_sensors_health_extended", E}}},
      {30,
       "ATTITUDE",
       39,
       {{"uint32_t", "time_boot_ms", B},
        {"float", "roll", B},
        {"float", "pitch", B},
        {"float", "yaw", B},
        {"float", "rollspeed", B},
        {"float", "pitchspeed", B},
        {"float", "yawspeed", B}}},
      {32,
       "LOCAL_POSITION_NED",
       185,
       {{"uint32_t", "time_boot_ms", B},
        {"float", "x", B},
        {"float", "y", B},
        {"float", "z", B},
        {"float", "vx", B},
        {"float", "vy", B},
        {"float", "vz", B}}},
      {33,
       "GLOBAL_POSITION_INT",
       104,
       {{"uint32_t", "time_boot_ms", B},
        {"int32_t", "lat", B},
        {"int32_t", "lon", B},
        {"int32_t", "alt", B},
        {"int32_t", "relative_alt", B},
        {"int16_t", "vx", B},
        {"int16_t", "vy", B},
        {"int16_t", "vz", B},
        {"uint16_t", "hdg", B}}},
      {76,
       "COMMAND_LONG",
       152,
       {{"uint8_t", "target_system", B},
        {"uint8_t", "target_component", B},
        {"uint16_t", "command", B},
        {"uint8_t", "confirmation", B},
        {"float", "param1", B},
        {"float", "param2", B},
        {"float", "param3", B},
        {"float", "param4", B},
        {"float", "param5", B},
        {"float", "param6", B},
        {"float", "param7", B}}},
      {77,
       "COMMAND_ACK",
       143,
       {{"uint16_t", "command", B},
        {"uint8_t", "result", B},
        {"uint8_t", "progress", E},
        {"int32_t", "result_param2", E},
        {"uint8_t", "target_system", E},
        {"uint8_t", "target_component", E}}},
      {84,
       "SET_POSITION_TARGET_LOCAL_NED",
       143,
       {{"uint32_t", "time_boot_ms", B},
        {"uint8_t", "target_system", B},
        {"uint8_t", "target_component", B},
        {"uint8_t", "coordinate_frame", B},
        {"uint16_t", "type_mask", B},
        {"float", "x", B},
        {"float", "y", B},
        {"float", "z", B},
        {"float", "vx", B},
        {"float", "vy", B},
        {"float", "vz", B},
        {"float", "afx", B},
        {"float", "afy", B},
        {"float", "afz", B},
        {"float", "yaw", B},
        {"float", "yaw_rate", B}}},
      {85,
       "POSITION_TARGET_LOCAL_NED",
       140,
       {{"uint32_t", "time_boot_ms", B},
        {"uint8_t", "coordinate_frame", B},
        {"uint16_t", "type_mask", B},
        {"float", "x", B},
        {"float", "y", B},
        {"float", "z", B},
        {"float", "vx", B},
        {"float", "vy", B},
        {"float", "vz", B},
        {"float", "afx", B},
        {"float", "afy", B},
        {"float", "afz", B},
        {"float", "yaw", B},
        {"float", "yaw_rate", B}}},
      {106,
       "OPTICAL_FLOW_RAD",
       138,
       {{"uint64_t", "time_usec", B},
        {"uint8_t", "sensor_id", B},
        {"uint32_t", "integration_time_us", B},
        {"float", "integrated_x", B},
        {"float", "integrated_y", B},
        {"float", "integrated_xgyro", B},
        {"float", "integrated_ygyro", B},
        {"float", "integrated_zgyro", B},
        {"int16_t", "temperature", B},
        {"uint8_t", "quality", B},
        {"uint32_t", "time_delta_distance_us", B},
        {"float", "distance", B}}},
      {111,
       "TIMESYNC",
       34,
       {{"int64_t", "tc1", B},
        {"int64_t", "ts1", B},
        {"uint8_t", "target_system", E},
        {"uint8_t", "target_component", E}}},
      {115,
       "HIL_STATE_QUATERNION",
       4,
       {{"uint64_t", "time_usec", B},
        {"float[4]", "attitude_quaternion", B},
        {"float", "rollspeed", B},
        {"float", "pitchspeed", B},
        {"float", "yawspeed", B},
        {"int32_t", "lat", B},
        {"int32_t", "lon", B},
        {"int32_t", "alt", B},
        {"int16_t", "vx", B},
        {"int16_t", "vy", B},
        {"int16_t", "vz", B},
        {"uint16_t", "ind_airspeed", B},
        {"uint16_t", "true_airspeed", B},
        {"int16_t", "xacc", B},
        {"int16_t", "yacc", B},
        {"int16_t", "zacc", B}}},
      {132,
       "DISTANCE_SENSOR",
       85,
       {{"uint32_t", "time_boot_ms", B},
        {"uint16_t", "min_distance", B},
        {"uint16_t", "max_distance", B},
        {"uint16_t", "current_distance", B},
        {"uint8_t", "type", B},
        {"uint8_t", "id", B},
        {"uint8_t", "orientation", B},
        {"uint8_t", "covariance", B},
        {"float", "horizontal_fov", E},
        {"float", "vertical_fov", E},
        {"float[4]", "quaternion", E},
        {"uint8_t", "signal_quality", E}}},
      {141,
       "ALTITUDE",
       47,
       {{"uint64_t", "time_usec", B},
        {"float", "altitude_monotonic", B},
        {"float", "altitude_amsl", B},
        {"float", "altitude_local", B},
        {"float", "altitude_relative", B},
        {"float", "altitude_terrain", B},
        {"float", "bottom_clearance", B}}},
      {149,
       "LANDING_TARGET",
       200,
       {{"uint64_t", "time_usec", B},
        {"uint8_t", "target_num", B},
        {"uint8_t", "frame", B},
        {"float", "angle_x", B},
        {"float", "angle_y", B},
        {"float", "distance", B},
        {"float", "size_x", B},
        {"float", "size_y", B},
        {"float", "x", E},
        {"float", "y", E},
        {"float", "z", E},
        {"float[4]", "q", E},
        {"uint8_t", "type", E},
        {"uint8_t", "position_valid", E}}},
      {245,
       "EXTENDED_SYS_STATE",
       130,
       {{"uint8_t", "vtol_state", B}, {"uint8_t", "landed_state", B}}},
      {253,
       "STATUSTEXT",
       83,
       {{"uint8_t", "severity", B},
        {"char[50]", "text", B},
        {"uint16_t", "id", E},
        {"uint8_t", "chunk_seq", E}}},
      {102,
       "VISION_POSITION_ESTIMATE",
       158,
       {{"uint64_t", "usec", B},
        {"float", "x", B},
        {"float", "y", B},
        {"float", "z", B},
        {"float", "roll", B},
        {"float", "pitch", B},
        {"float", "yaw", B},
        {"float[21]", "covariance", E},
        {"uint8_t", "reset_counter", E}}},
      {138,
       "ATT_POS_MOCAP",
       109,
       {{"uint64_t", "time_usec", B},
        {"float[4]", "q", B},
        {"float", "x", B},
        {"float", "y", B},
        {"float", "z", B},
        {"float[21]", "covariance", E}}},
      {331,
       "ODOMETRY",
       91,
       {{"uint64_t", "time_usec", B},
        {"uint8_t", "frame_id", B},
        {"uint8_t", "child_frame_id", B},
        {"float", "x", B},
        {"float", "y", B},
        {"float", "z", B},
        {"float[4]", "q", B},
        {"float", "vx", B},
        {"float", "vy", B},
        {"float", "vz", B},
        {"float", "rollspeed", B},
        {"float", "pitchspeed", B},
        {"float", "yawspeed", B},
        {"float[21]", "pose_covariance", B},
        {"float[21]", "velocity_covariance", B},
        {"uint8_t", "reset_counter", E},
        {"uint8_t", "estimator_type", E},
        {"int8_t", "quality", E}}},
  };
  return kDefs;
}

// "float[4]" -> ("float", 4); "uint8_t_mavlink_version" -> ("uint8_t", 0).
std::pair<std::string, unsigned> base_type(const std::string& xml_type) {
  std::string t = xml_type;
  unsigned count = 0;
  const std::size_t bracket = t.find('[');
  if (bracket != std::string::npos) {
    count = static_cast<unsigned>(std::stoul(t.substr(bracket + 1)));
    t = t.substr(0, bracket);
  }
  if (t == "uint8_t_mavlink_version") t = "uint8_t";
  return {t, count};
}

unsigned type_size(const std::string& t) {
  if (t == "uint64_t" || t == "int64_t" || t == "double") return 8;
  if (t == "uint32_t" || t == "int32_t" || t == "float") return 4;
  if (t == "uint16_t" || t == "int16_t") return 2;
  return 1;
}

std::vector<XmlField> wire_order(const std::vector<XmlField>& fields) {
  std::vector<XmlField> base, ext;
  for (const XmlField& f : fields) (f.extension ? ext : base).push_back(f);
  std::stable_sort(base.begin(), base.end(), [](const XmlField& a, const XmlField& b) {
    return type_size(base_type(a.type).first) > type_size(base_type(b.type).first);
  });
  base.insert(base.end(), ext.begin(), ext.end());
  return base;
}

// The generator's CRC_EXTRA: over "NAME ", then per base field in wire order "type " "name "
// (and the array length byte); the two CRC bytes xor-ed. The bit-wise reference CRC, not the
// codec's.
std::uint8_t computed_crc_extra(const XmlMessage& m) {
  std::uint16_t crc = 0xFFFF;
  auto feed_text = [&crc](const std::string& s) {
    crc = test::reference_crc16(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(), crc);
  };
  feed_text(std::string(m.name) + " ");
  for (const XmlField& f : wire_order(m.fields)) {
    if (f.extension) continue;
    const auto [type, count] = base_type(f.type);
    feed_text(type + " ");
    feed_text(std::string(f.name) + " ");
    if (count > 0) {
      const auto length = static_cast<std::uint8_t>(count);
      crc = test::reference_crc16(&length, 1, crc);
    }
  }
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

TEST(MavlinkDefinitions, CrcExtraFollowsFromEachDefinitionAndMatchesThePublishedValue) {
  for (const XmlMessage& m : definitions()) {
    SCOPED_TRACE(m.name);
    // GIVEN a message as declared in the XML; WHEN its CRC_EXTRA is computed
    // THEN it is the published one, and the codec's table holds it
    EXPECT_EQ(computed_crc_extra(m), m.published_crc_extra);
    const MessageInfo* info = find_message(m.id);
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->crc_extra, m.published_crc_extra);
    EXPECT_STREQ(info->name, m.name);
  }
}

TEST(MavlinkDefinitions, TableLayoutIsTheWireOrderOfTheDeclarations) {
  ASSERT_EQ(known_messages().size(), definitions().size());
  for (const XmlMessage& m : definitions()) {
    SCOPED_TRACE(m.name);
    const MessageInfo* info = find_message(m.id);
    ASSERT_NE(info, nullptr);
    // GIVEN the declarations laid out by the MAVLink rules
    const std::vector<XmlField> wire = wire_order(m.fields);
    ASSERT_EQ(info->fields.size(), wire.size());
    unsigned offset = 0;
    unsigned base_len = 0;
    for (std::size_t i = 0; i < wire.size(); ++i) {
      const auto [type, count] = base_type(wire[i].type);
      const FieldInfo& got = info->fields[i];
      SCOPED_TRACE(wire[i].name);
      // THEN the table has each field in the same place, with the same type and length
      EXPECT_STREQ(got.name, wire[i].name);
      EXPECT_EQ(std::string(to_string(got.type)), type);
      EXPECT_EQ(got.count, count == 0 ? 1u : count);
      EXPECT_EQ(got.offset, offset);
      EXPECT_EQ(got.extension, wire[i].extension);
      offset += type_size(type) * (count == 0 ? 1 : count);
      if (!wire[i].extension) base_len = offset;
    }
    // AND the full and base (MAVLink 1) lengths add up
    EXPECT_EQ(info->payload_len, offset);
    EXPECT_EQ(info->base_len, base_len);
  }
}

TEST(MavlinkDefinitions, FieldTypeSizes) {
  EXPECT_EQ(field_type_size(FieldType::kU64), 8u);
  EXPECT_EQ(field_type_size(FieldType::kI64), 8u);
  EXPECT_EQ(field_type_size(FieldType::kF32), 4u);
  EXPECT_EQ(field_type_size(FieldType::kI16), 2u);
  EXPECT_EQ(field_type_size(FieldType::kChar), 1u);
  EXPECT_STREQ(to_string(FieldType::kI8), "int8_t");
}

}  // namespace
}  // namespace vtol::mavlink
