#include "vtolpilot/link/link_options.hpp"

#include "vtolpilot/link/mavlink_signing.hpp"

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, SigningOptions& o) {
  s.choice("mode", o.mode, {"off", "sign", "require"},
           "MAVLink 2 signing: off (nothing signed; signed frames taken unchecked), sign (every "
           "frame we send signed; signed frames checked, a bad or replayed one dropped; unsigned "
           "ones taken), require (as sign, and every frame must be signed and pass, "
           "RADIO_STATUS excepted: unsigned commands, heartbeats and telemetry are refused and "
           "counted)");
  s.path("key_file", o.key_file,
         "sign/require: the key file, PX4's layout: the 32-byte secret then the timestamp (8 "
         "bytes, little-endian, 10 us units since 2015), 40 bytes; owned by us or root, mode "
         "0600 (refused otherwise); the timestamp is rewritten in place as signing goes on");
  s.integer("link_id", o.link_id, 0, 255,
            "sign/require: our link id in every signature (with our system and component id it "
            "names our stream to the receiver)");
  const Status rules = check_signing_options(o);
  s.require(bool(rules), rules ? std::string() : rules.error().message);
}

Status check_signing_options(const SigningOptions& o) {
  if (o.mode == "off") return ok_status();
  if (o.key_file.empty())
    return make_error(ErrorCode::kInvalidArgument, "signing mode " + o.mode + " needs key_file");
  // Read now, so that a daemon with a missing or open key file stops at its configuration.
  Expected<mavlink::SigningKey> key = mavlink::read_key_file(o.key_file);
  if (!key) return key.error();
  return ok_status();
}

void describe(config::Schema& s, MavlinkOptions& o) {
  s.integer("system_id", o.system_id, 1, 255, "Our MAVLink system id (usually the vehicle's)");
  s.integer("component_id", o.component_id, 1, 255, "Our component id (191 = onboard computer)");
  s.integer("fc_system_id", o.fc_system_id, 1, 255,
            "Flight controller system id; others are ignored");
  s.integer("fc_component_id", o.fc_component_id, 1, 255, "Flight controller component id");
  s.number("heartbeat_rate", o.heartbeat_rate_hz, Dimension::kFrequency, 0.2, 10,
           "Our HEARTBEAT rate");
  s.duration("link_timeout", o.link_timeout_us, 500'000, 60 * kUsPerSecond,
             "No frame from the flight controller for this long means the link is lost");
  s.duration("heartbeat_timeout", o.heartbeat_timeout_us, 500'000, 60 * kUsPerSecond,
             "No flight-controller HEARTBEAT for this long means the link is lost, whatever else "
             "comes (its mode and arming are known only from it; MAVLink counts a link lost "
             "after 4–5 missed 1 Hz heartbeats)");
  s.duration("history_span", o.history_span_us, 100'000, 60 * kUsPerSecond,
             "Attitude and local position are kept this long, read at each frame's exposure time");
  s.duration("history_max_hold", o.history_max_hold_us, 0, 2 * kUsPerSecond,
             "A query this far past the newest sample is extrapolated (position with velocity, "
             "attitude with rates); beyond it there is no answer");
  s.duration("assumed_latency", o.assumed_latency_us, 0, kUsPerSecond,
             "Age on arrival of a message without an FC timestamp (HEARTBEAT, "
             "EXTENDED_SYS_STATE) and of everything before the FC clock is known");
  s.number("local_jump", o.local_jump_m, Dimension::kLength, 0, 100,
           "A LOCAL_POSITION_NED this far (plus ½·g·dt² over a gap of dt) from where the previous "
           "one and the two velocities put it is a reset of the FC's local frame (a GPS glitch, "
           "an EKF reset; LOCAL_POSITION_NED has no reset counter): the kept local positions "
           "are re-expressed in the new frame and the flight logic moves its setpoints, pad and "
           "ground by the jump; 0: never");
  s.choice("landing_target", o.landing_target, {"auto", "none", "px4", "ardupilot"},
           "LANDING_TARGET form: auto (by the FC heartbeat's autopilot: PX4 gets px4, ArduPilot "
           "gets ardupilot), px4 (MAV_FRAME_LOCAL_NED x, y, z), ardupilot (MAV_FRAME_BODY_FRD "
           "x, y, z with angle_x/angle_y and distance), or none");
  s.flag("distance_sensor", o.distance_sensor, "Send DISTANCE_SENSOR with the fused height");
  s.flag("setpoints", o.setpoints,
         "Send SET_POSITION_TARGET_LOCAL_NED when the flight logic gives a desired position");
  s.choice("setpoint_feedforward", o.setpoint_feedforward, {"none", "velocity", "acceleration"},
           "What a setpoint carries besides position and yaw, for the flight controller's "
           "position loop to feed forward: none, velocity (the desired position's rate of "
           "change), or acceleration (velocity and the horizontal acceleration); PX4 OFFBOARD "
           "and ArduPilot GUIDED take both");
  s.flag("commands", o.commands,
         "Send COMMAND_LONG arm/disarm, mode and (ArduPilot) take-off requests");
  s.child("clock_sync",
          "The flight controller's clock on ours: minimum-delay offset and skew from its "
          "timestamps, bounded by TIMESYNC when it answers",
          [&o](config::Schema& t) { describe(t, o.clock_sync); });
  s.child("signing",
          "MAVLink 2 message signing of what we send and checking of what we accept; off by "
          "default",
          [&o](config::Schema& t) { describe(t, o.signing); });
}

}  // namespace vtol
