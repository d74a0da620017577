#include "vtolpilot/flight/options.hpp"

#include <cmath>

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, LandingOptions& o) {
  s.number("h1", o.h1_m, Dimension::kLength, 0.5, 100,
           "Search and align height above the ground (default of a landing request)");
  s.number("h2", o.h2_m, Dimension::kLength, 0.3, 50,
           "End of the vision descent; below it the touchdown is driven by the sonars and needs "
           "a valid height");
  s.integer("min_fixes", o.min_fixes, 1, 100,
            "Pad fixes, without a rejected one or a coast timeout between, that end a search, "
            "resume after a loss and allow a take-off");
  s.number("align_tolerance", o.align_tolerance_m, Dimension::kLength, 0.01, 10,
           "Horizontal distance to the pad that counts as centred");
  s.duration("align_dwell", o.align_dwell_us, 0, 60 * kUsPerSecond,
             "Centred for this long before the descent starts");
  s.number("descent_rate", o.descent_rate_m_s, Dimension::kSpeed, 0.01, 5,
           "Descent rate from h1 to h2");
  s.number("pause_error", o.pause_error_m, Dimension::kLength, 0.01, 20,
           "The descent pauses while the horizontal error exceeds this, and resumes when centred "
           "again (align_tolerance)");
  s.number("height_tolerance", o.height_tolerance_m, Dimension::kLength, 0.01, 5,
           "A height within this is reached");
  s.number("touchdown_rate", o.touchdown_rate_m_s, Dimension::kSpeed, 0.01, 5,
           "Descent rate below h2");
  s.number("blind_height", o.blind_height_m, Dimension::kLength, 0, 5,
           "Below this height the sonars cannot see the ground (minimum range plus mounting): "
           "losing the sonar height there (up to height_tolerance above it) does not stop the "
           "touchdown, which goes on on the flight controller's altitude");
  s.number("landed_height", o.landed_height_m, Dimension::kLength, 0, 5,
           "Height of the body origin standing on the ground, plus a margin: touchdown below it");
  s.number("landed_speed", o.landed_speed_m_s, Dimension::kSpeed, 0.001, 2,
           "Vertical speed below which the vehicle counts as stopped");
  s.number("touchdown_push", o.touchdown_push_m, Dimension::kLength, 0, 2,
           "The final height target lies this far below landed_height, pressing the vehicle on "
           "the ground");
  s.duration("landed_dwell", o.landed_dwell_us, 0, 10 * kUsPerSecond,
             "Touchdown conditions held this long mean landed");
  s.duration("disarm_delay", o.disarm_delay_us, 0, 10 * kUsPerSecond,
             "Wait after touchdown before disarming");
  s.duration("land_mode_delay", o.land_mode_delay_us, 0, 60 * kUsPerSecond,
             "Still armed this long into the disarm: switch the flight controller to its land "
             "mode (ArduPilot: at once)");
  s.number("land_mode_height", o.land_mode_height_m, Dimension::kLength, 0, 5,
           "In the touchdown, at or below this height the flight controller's own land mode "
           "takes the last centimetres (PX4 decides it is landed only in a commanded descent, "
           "and then stops its horizontal loop). 0: never, the setpoints push to the ground");
  s.number("land_mode_error", o.land_mode_error_m, Dimension::kLength, 0.01, 5,
           "At land_mode_height the descent waits until the horizontal error, on a pad fix of "
           "that tick, is within this before the land mode takes over (a hold wandering around "
           "its setpoint is handed over as it passes over the pad; an unseen pad is waited for)");
  s.duration("land_mode_wait", o.land_mode_wait_us, 0, 120 * kUsPerSecond,
             "Waiting longer than this for land_mode_error (the pad off-centre or unseen) hands "
             "over anyway");
  s.duration("disarm_timeout", o.disarm_timeout_us, 100'000, 120 * kUsPerSecond,
             "Still armed this long into the disarm: stop, leaving the flight controller in its "
             "land mode, with a critical warning (never a hand-back armed on the ground)");
  s.child("search", "Box search for the pad around the landing coordinates",
          [&o](config::Schema& c) { describe(c, o.search); });
  s.require(o.h2_m < o.h1_m, "h2 must be below h1");
  s.require(o.landed_height_m < o.h2_m, "landed_height must be below h2");
  s.require(o.land_mode_delay_us < o.disarm_timeout_us,
            "land_mode_delay must be shorter than disarm_timeout");
  s.require(o.blind_height_m < o.h2_m, "blind_height must be below h2");
  s.require(o.land_mode_height_m < o.h2_m, "land_mode_height must be below h2");
}

void describe(config::Schema& s, TakeoffOptions& o) {
  s.number("ascent_rate", o.ascent_rate_m_s, Dimension::kSpeed, 0.01, 5, "Climb rate to h1");
  s.number("track_height", o.track_height_m, Dimension::kLength, 0, 20,
           "Below this height the pad may fill the view and its loss is expected (the climb "
           "goes on over its last estimate); above it the target-lost failsafe applies");
  s.duration("hover_dwell", o.hover_dwell_us, 0, 60 * kUsPerSecond,
             "Hold over the pad at h1 this long before handing control back");
  s.duration("arm_timeout", o.arm_timeout_us, 100'000, 60 * kUsPerSecond,
             "The flight controller must report armed this soon, or the take-off aborts");
  s.number("climb_min", o.climb_min_m, Dimension::kLength, 0.05, 10,
           "The vehicle must rise this much (local position) within climb_timeout, or the "
           "take-off aborts");
  s.duration("climb_timeout", o.climb_timeout_us, 100'000, 60 * kUsPerSecond,
             "Time from the start of the ascent to rise climb_min");
}

void describe(config::Schema& s, FailsafeOptions& o) {
  s.duration("lost_timeout", o.lost_timeout_us, 0, 120 * kUsPerSecond,
             "Target lost: hold the position and wait this long for the pad to come back");
  s.integer("max_retries", o.max_retries, 0, 100,
            "Returns to the start point (searching again) before the autopilot aborts");
  s.number("return_tolerance", o.return_tolerance_m, Dimension::kLength, 0.05, 20,
           "The start point at h1 counts as reached within this");
  s.duration("camera_timeout", o.camera_timeout_us, 10'000, 60 * kUsPerSecond,
             "No camera frame for this long means the camera stalled");
  s.duration("height_timeout", o.height_timeout_us, 0, 120 * kUsPerSecond,
             "Waiting at h2 for a valid height longer than this aborts");
  s.duration("position_timeout", o.position_timeout_us, 0, 10 * kUsPerSecond,
             "No local position from the flight controller for this long aborts; a shorter gap "
             "holds (the setpoint brakes, no state changes): a lossy link's gap does not end the "
             "flight (PX4's offboard loss timeout, COM_OF_LOSS_T, defaults to 1 s)");
  s.duration("control_request_delay", o.control_request_delay_us, 0, 10 * kUsPerSecond,
             "Stream setpoints this long before asking the flight controller for control (PX4 "
             "accepts OFFBOARD only after a setpoint stream)");
  s.duration("control_timeout", o.control_timeout_us, 100'000, 60 * kUsPerSecond,
             "The flight controller must be in our mode this soon after the request");
  s.duration("command_retry", o.command_retry_us, 100'000, 60 * kUsPerSecond,
             "Arm, disarm and hand-back requests are repeated this often until they take");
  s.duration("hand_back_timeout", o.hand_back_timeout_us, 100'000, 60 * kUsPerSecond,
             "Stop waiting for the flight controller to leave our mode this long after the first "
             "hand-back request");
  s.number("hand_back_max_speed", o.hand_back_max_speed_m_s, Dimension::kSpeed, 0.01, 10,
           "Abort and the take-off's end keep sending braking setpoints and hand control back "
           "only below this horizontal speed: the flight controller's own hold stops a moving "
           "vehicle as hard as its tilt limit allows");
  s.duration("hand_back_brake_time", o.hand_back_brake_time_us, 0, 60 * kUsPerSecond,
             "Hand back after braking this long even if the speed is still above "
             "hand_back_max_speed (gusts); 0: hand back at once");
}

void describe(config::Schema& s, FlightOptions& o) {
  s.child("pad_filter", "Kalman filter of the pad's position in local NED",
          [&o](config::Schema& c) { describe(c, o.pad_filter); });
  s.child("fc_bias", "The flight controller's velocity bias against optical flow",
          [&o](config::Schema& c) { describe(c, o.fc_bias); });
  s.child("controller", "Proportional controller and the bounds of the desired position",
          [&o](config::Schema& c) { describe(c, o.controller); });
  s.child("landing", "The landing state machine",
          [&o](config::Schema& c) { describe(c, o.landing); });
  s.child("takeoff", "The take-off state machine",
          [&o](config::Schema& c) { describe(c, o.takeoff); });
  s.child("failsafe", "Target loss, retries, stalled devices, hand-back",
          [&o](config::Schema& c) { describe(c, o.failsafe); });
  s.child("terrain_following",
          "Terrain following: a mission flown at a height above the terrain (request follow)",
          [&o](config::Schema& c) { describe(c, o.terrain); });
  // The phases' rates are what the controller's bounds let through; a faster phase would
  // silently run at the bound.
  const ControllerOptions& c = o.controller;
  s.require(o.landing.descent_rate_m_s <= c.max_descent_rate_m_s &&
                o.landing.touchdown_rate_m_s <= c.max_descent_rate_m_s,
            "landing descent_rate and touchdown_rate must not exceed controller max_descent_rate");
  s.require(o.takeoff.ascent_rate_m_s <= c.max_climb_rate_m_s,
            "takeoff ascent_rate must not exceed controller max_climb_rate");
  s.require(o.landing.search.speed_m_s <= c.max_speed_m_s,
            "landing search speed must not exceed controller max_speed");
  // The climb command rides on the position setpoint, whose vertical rate the controller bounds.
  s.require(o.terrain.pid.max_climb_rate_m_s <= c.max_climb_rate_m_s &&
                o.terrain.pid.max_descent_rate_m_s <= c.max_descent_rate_m_s,
            "terrain_following pid max_climb_rate and max_descent_rate must not exceed the "
            "controller's");
  s.require(o.terrain.mission.speed_m_s <= 2.0 * std::sqrt(c.max_step_m * c.max_accel_m_s2()),
            "terrain_following mission speed must not exceed 2*sqrt(controller "
            "max_step*(g*tan(max_tilt) - disturbance_reserve)) (the controller's bound on any "
            "speed): raise max_step for faster legs");
}

}  // namespace vtol
