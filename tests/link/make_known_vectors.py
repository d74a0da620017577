#!/usr/bin/python3
"""Known MAVLink 2 frames for tests/link/mavlink_messages_test.cpp, computed independently of the
C++ codec: the messages are transcribed from common.xml in *declaration* order, and this script
does the rest itself -- CRC_EXTRA from the definition, wire order (stable sort by type size,
extensions last), little-endian packing with struct, trailing-zero trimming, the v2 header and
the CRC-16/MCRF4XX checksum (bit-wise).

    /usr/bin/python3 tests/link/make_known_vectors.py > /tmp/vectors.inc

prints one `const Bytes kName = {...};` per message; the test holds a copy of that output.
"""
import struct

SIZES = {"uint8_t": 1, "int8_t": 1, "char": 1, "uint16_t": 2, "int16_t": 2, "uint32_t": 4,
         "int32_t": 4, "float": 4, "uint64_t": 8, "int64_t": 8}
FORMATS = {"uint8_t": "B", "int8_t": "b", "char": "c", "uint16_t": "H", "int16_t": "h",
           "uint32_t": "I", "int32_t": "i", "float": "f", "uint64_t": "Q", "int64_t": "q"}


def crc16(data, crc=0xFFFF):
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0x8408 if crc & 1 else crc >> 1
    return crc


def split_type(t):
    if "[" in t:
        base, n = t[:-1].split("[")
        return base, int(n)
    return t, 0


def crc_extra(name, fields):
    """The MAVLink generator's seed: name, then each base field's type and name (+ length)."""
    crc = crc16((name + " ").encode())
    for t, fname, _, ext in wire_order(fields):
        if ext:
            continue
        base, n = split_type(t)
        crc = crc16((base + " ").encode(), crc)
        crc = crc16((fname + " ").encode(), crc)
        if n:
            crc = crc16(bytes([n]), crc)
    return (crc & 0xFF) ^ (crc >> 8)


def wire_order(fields):
    base = [f for f in fields if not f[3]]
    ext = [f for f in fields if f[3]]
    return sorted(base, key=lambda f: -SIZES[split_type(f[0])[0]]) + ext


def payload(fields):
    out = b""
    for t, _, value, _ in wire_order(fields):
        base, n = split_type(t)
        if base == "char":
            out += value.encode().ljust(n, b"\0")[:n]
        elif n:
            out += struct.pack("<%d%s" % (n, FORMATS[base]), *value)
        else:
            out += struct.pack("<" + FORMATS[base], value)
    return out


def frame_v2(seq, sysid, compid, msgid, name, fields):
    p = payload(fields)
    n = len(p)
    while n > 1 and p[n - 1] == 0:
        n -= 1
    p = p[:n]
    header = bytes([0xFD, len(p), 0, 0, seq, sysid, compid, msgid & 0xFF, (msgid >> 8) & 0xFF,
                    msgid >> 16])
    crc = crc16(header[1:] + p)
    crc = crc16(bytes([crc_extra(name, fields)]), crc)
    return header + p + struct.pack("<H", crc)


E = True  # an extension field
B = False

# (C++ constant name, seq, sysid, compid, msgid, message name, fields in common.xml order:
#  (type, name, value, extension))
MESSAGES = [
    ("kSysStatusRef", 1, 1, 1, 1, "SYS_STATUS", [
        ("uint32_t", "onboard_control_sensors_present", 0x1234ABCD, B),
        ("uint32_t", "onboard_control_sensors_enabled", 0x00FF00FF, B),
        ("uint32_t", "onboard_control_sensors_health", 0x80000001, B),
        ("uint16_t", "load", 523, B),
        ("uint16_t", "voltage_battery", 15800, B),
        ("int16_t", "current_battery", -1234, B),
        ("int8_t", "battery_remaining", -1, B),
        ("uint16_t", "drop_rate_comm", 250, B),
        ("uint16_t", "errors_comm", 7, B),
        ("uint16_t", "errors_count1", 1, B),
        ("uint16_t", "errors_count2", 2, B),
        ("uint16_t", "errors_count3", 3, B),
        ("uint16_t", "errors_count4", 65535, B),
        ("uint32_t", "onboard_control_sensors_present_extended", 1, E),
        ("uint32_t", "onboard_control_sensors_enabled_extended", 0, E),
        ("uint32_t", "onboard_control_sensors_health_extended", 0, E)]),
    ("kLocalPositionNedRef", 2, 1, 1, 32, "LOCAL_POSITION_NED", [
        ("uint32_t", "time_boot_ms", 4294967295, B),
        ("float", "x", 1.5, B),
        ("float", "y", -2.25, B),
        ("float", "z", -10.0, B),
        ("float", "vx", 0.125, B),
        ("float", "vy", -0.0625, B),
        ("float", "vz", 0.5, B)]),
    ("kGlobalPositionIntRef", 3, 1, 1, 33, "GLOBAL_POSITION_INT", [
        ("uint32_t", "time_boot_ms", 123456789, B),
        ("int32_t", "lat", 473977418, B),
        ("int32_t", "lon", 85455939, B),
        ("int32_t", "alt", 488000, B),
        ("int32_t", "relative_alt", -1500, B),
        ("int16_t", "vx", -32768, B),
        ("int16_t", "vy", 32767, B),
        ("int16_t", "vz", -1, B),
        ("uint16_t", "hdg", 35999, B)]),
    ("kSetPositionTargetLocalNedRef", 4, 42, 191, 84, "SET_POSITION_TARGET_LOCAL_NED", [
        ("uint32_t", "time_boot_ms", 5000, B),
        ("uint8_t", "target_system", 1, B),
        ("uint8_t", "target_component", 1, B),
        ("uint8_t", "coordinate_frame", 1, B),
        ("uint16_t", "type_mask", 3576, B),
        ("float", "x", 1.0, B),
        ("float", "y", 2.0, B),
        ("float", "z", -3.5, B),
        ("float", "vx", 0.0, B),
        ("float", "vy", 0.0, B),
        ("float", "vz", 0.25, B),
        ("float", "afx", -0.5, B),
        ("float", "afy", 0.75, B),
        ("float", "afz", 9.75, B),
        ("float", "yaw", 1.5, B),
        ("float", "yaw_rate", -0.125, B)]),
    ("kPositionTargetLocalNedRef", 5, 1, 1, 85, "POSITION_TARGET_LOCAL_NED", [
        ("uint32_t", "time_boot_ms", 5020, B),
        ("uint8_t", "coordinate_frame", 1, B),
        ("uint16_t", "type_mask", 4095, B),
        ("float", "x", -1.0, B),
        ("float", "y", -2.0, B),
        ("float", "z", 3.5, B),
        ("float", "vx", 0.5, B),
        ("float", "vy", -0.5, B),
        ("float", "vz", -0.25, B),
        ("float", "afx", 0.0625, B),
        ("float", "afy", -0.0625, B),
        ("float", "afz", -9.75, B),
        ("float", "yaw", -1.5, B),
        ("float", "yaw_rate", 0.375, B)]),
    ("kOpticalFlowRadRef", 6, 42, 191, 106, "OPTICAL_FLOW_RAD", [
        ("uint64_t", "time_usec", 1700000000123456, B),
        ("uint8_t", "sensor_id", 3, B),
        ("uint32_t", "integration_time_us", 33333, B),
        ("float", "integrated_x", 0.015625, B),
        ("float", "integrated_y", -0.03125, B),
        ("float", "integrated_xgyro", 0.001953125, B),
        ("float", "integrated_ygyro", -0.0009765625, B),
        ("float", "integrated_zgyro", 0.25, B),
        ("int16_t", "temperature", -450, B),
        ("uint8_t", "quality", 200, B),
        ("uint32_t", "time_delta_distance_us", 2000, B),
        ("float", "distance", 1.75, B)]),
    ("kTimesyncRef", 7, 42, 191, 111, "TIMESYNC", [
        ("int64_t", "tc1", -1, B),
        ("int64_t", "ts1", 1700000000123456789, B),
        ("uint8_t", "target_system", 1, E),
        ("uint8_t", "target_component", 1, E)]),
    ("kDistanceSensorRef", 8, 42, 191, 132, "DISTANCE_SENSOR", [
        ("uint32_t", "time_boot_ms", 42000, B),
        ("uint16_t", "min_distance", 20, B),
        ("uint16_t", "max_distance", 700, B),
        ("uint16_t", "current_distance", 153, B),
        ("uint8_t", "type", 1, B),
        ("uint8_t", "id", 2, B),
        ("uint8_t", "orientation", 25, B),
        ("uint8_t", "covariance", 4, B),
        ("float", "horizontal_fov", 0.5, E),
        ("float", "vertical_fov", 0.0, E),
        ("float[4]", "quaternion", [0.0, 0.0, 0.0, 0.0], E),
        ("uint8_t", "signal_quality", 0, E)]),
    ("kAltitudeRef", 9, 1, 1, 141, "ALTITUDE", [
        ("uint64_t", "time_usec", 987654321012, B),
        ("float", "altitude_monotonic", 101.5, B),
        ("float", "altitude_amsl", 488.25, B),
        ("float", "altitude_local", 3.5, B),
        ("float", "altitude_relative", 3.25, B),
        ("float", "altitude_terrain", -1001.0, B),
        ("float", "bottom_clearance", -1.0, B)]),
    ("kLandingTargetRef", 10, 42, 191, 149, "LANDING_TARGET", [
        ("uint64_t", "time_usec", 1700000000000001, B),
        ("uint8_t", "target_num", 1, B),
        ("uint8_t", "frame", 12, B),
        ("float", "angle_x", 0.0625, B),
        ("float", "angle_y", -0.125, B),
        ("float", "distance", 4.5, B),
        ("float", "size_x", 0.375, B),
        ("float", "size_y", 0.25, B),
        ("float", "x", 0.5, E),
        ("float", "y", -0.25, E),
        ("float", "z", 4.5, E),
        ("float[4]", "q", [1.0, 0.0, 0.0, 0.0], E),
        ("uint8_t", "type", 2, E),
        ("uint8_t", "position_valid", 1, E)]),
    ("kHilStateQuaternionRef", 13, 1, 1, 115, "HIL_STATE_QUATERNION", [
        ("uint64_t", "time_usec", 123456789012, B),
        ("float[4]", "attitude_quaternion", [0.5, -0.5, 0.25, 0.625], B),
        ("float", "rollspeed", 0.125, B),
        ("float", "pitchspeed", -0.0625, B),
        ("float", "yawspeed", 0.5, B),
        ("int32_t", "lat", 473977420, B),
        ("int32_t", "lon", 85455940, B),
        ("int32_t", "alt", 489400, B),
        ("int16_t", "vx", -120, B),
        ("int16_t", "vy", 45, B),
        ("int16_t", "vz", -7, B),
        ("uint16_t", "ind_airspeed", 300, B),
        ("uint16_t", "true_airspeed", 310, B),
        ("int16_t", "xacc", 12, B),
        ("int16_t", "yacc", -34, B),
        ("int16_t", "zacc", -1000, B)]),
    ("kExtendedSysStateRef", 12, 1, 1, 245, "EXTENDED_SYS_STATE", [
        ("uint8_t", "vtol_state", 0, B),
        ("uint8_t", "landed_state", 2, B)]),
    ("kStatustextChunkRef", 11, 42, 191, 253, "STATUSTEXT", [
        ("uint8_t", "severity", 4, B),
        ("char[50]", "text", "chunk two of a long message", B),
        ("uint16_t", "id", 0x1234, E),
        ("uint8_t", "chunk_seq", 1, E)]),
]


def main():
    print("// Generated by tests/link/make_known_vectors.py (CRC_EXTRA computed there:")
    print("// " + ", ".join("%s %d" % (m[5], crc_extra(m[5], m[6])) for m in MESSAGES) + ").")
    for const, seq, sysid, compid, msgid, name, fields in MESSAGES:
        f = frame_v2(seq, sysid, compid, msgid, name, fields)
        hexes = ["0x%02x" % b for b in f]
        lines = [", ".join(hexes[i:i + 12]) for i in range(0, len(hexes), 12)]
        print("const Bytes %s = {%s};" % (const, ",\n    ".join(lines)))


if __name__ == "__main__":
    main()
