// A scripted world for the flight logic's tests: the vehicle, the pad, the flight controller's
// flags and the sensors' validity, turned into one FlightInput per tick. The pad fix is the exact
// geometry (PadTarget built from the truth), so that transitions are tested apart from the
// vision; geometry_test.cpp covers pixels.
#pragma once

#include <cmath>
#include <functional>
#include <optional>
#include <ostream>
#include <random>
#include <string>

#include <Eigen/Core>

#include "support/random.hpp"
#include "vtolpilot/flight/flight_logic.hpp"
#include "vtolpilot/vision/camera_model.hpp"

namespace vtol {
inline void PrintTo(FlightState state, std::ostream* os) {
  *os << to_string(state);
}
}  // namespace vtol

namespace vtol::test {

// The pad as seen from a vehicle at p_ned with the attitude: the target pad_target() would give
// for a perfect pixel and height.
inline PadTarget exact_target(const Eigen::Vector3d& p_ned, const AttitudeSample& att,
                              const Eigen::Vector3d& pad_ned) {
  const Eigen::Matrix3d R =
      CameraModel::rotation_ned_body(att.roll_rad, att.pitch_rad, att.yaw_rad);
  PadTarget t;
  t.p_body_m = R.transpose() * (pad_ned - p_ned);
  t.distance_m = t.p_body_m.norm();
  t.los_body = t.p_body_m.normalized();
  t.p_ned_m = pad_ned;
  return t;
}

struct World {
  TimeUs t_us = 1'000'000;
  TimeUs dt_us = 100'000;  // a 10 Hz loop, the source design's bandwidth
  Eigen::Vector3d p_ned = Eigen::Vector3d(0, 0, -5);
  Eigen::Vector3d v_ned = Eigen::Vector3d::Zero();
  AttitudeSample attitude;
  Eigen::Vector2d pad_ne = Eigen::Vector2d::Zero();
  double ground_z = 0.0;        // the ground's z in local NED
  double contact_height = 0.3;  // body origin above the ground standing on it
  bool pad_visible = true;
  bool frames = true;        // the camera delivers
  bool height_valid = true;  // the sonar height
  std::optional<double> height_override;
  bool have_local = true;
  bool have_attitude = true;
  bool may_engage = true;
  FcState fc{true, true, LandedState::kInAir, true, false, false};
  FlightRequest request = FlightRequest::kNone;
  FlightStart start;
  double sonar_min_height_m = 0.0;  // the sonar height is valid only above this
  // The vehicle goes exactly where the setpoint says (stopping at the ground).
  bool follow = true;
  // The flight controller does what it is told: control, arm, disarm, hand-back.
  bool obey_commands = false;

  double height() const { return ground_z - p_ned.z(); }

  FlightInput input() const {
    FlightInput in;
    in.t_us = t_us;
    in.may_engage = may_engage;
    in.engage_blocker = may_engage ? "" : "supervisor degraded";
    in.fc = fc;
    if (have_local) in.local = LocalPositionSample{p_ned, v_ned};
    if (have_attitude) in.attitude = attitude;
    if (frames) {
      in.last_frame_us = t_us - 20'000;
      if (pad_visible) {
        PadMeasurement m;
        m.t_capture_us = t_us - 20'000;
        m.attitude = attitude;
        m.target = exact_target(p_ned, attitude, Eigen::Vector3d(pad_ne.x(), pad_ne.y(), ground_z));
        m.height_sigma_m = 0.05;
        in.pad = m;
      }
    }
    in.height.started = true;
    in.height.valid = height_valid && height() > sonar_min_height_m;
    in.height.t_us = t_us;
    in.height.height_m = height_override.value_or(height());
    in.height.rate_m_s = -v_ned.z();
    in.height.covariance(0, 0) = 0.02 * 0.02;
    in.request = request;
    in.start = start;
    return in;
  }

  // Applies the output: the vehicle follows the setpoint (velocity from the move), time moves on,
  // the request is consumed.
  void apply(const FlightOutput& out) {
    if (follow && out.setpoint) {
      Eigen::Vector3d next = out.setpoint->p_ned_m;
      next.z() = std::min(next.z(), ground_z - contact_height);
      v_ned = (next - p_ned) / us_to_s(dt_us);
      p_ned = next;
    } else if (follow) {
      v_ned.setZero();
    }
    if (obey_commands) {
      for (FlightCommand c : out.commands) {
        if (c == FlightCommand::kRequestControl) fc.guided = true;
        if (c == FlightCommand::kArm) fc.armed = true;
        if (c == FlightCommand::kDisarm) fc.armed = false;
        if (c == FlightCommand::kHandBack) fc.guided = false;
      }
      const bool on_ground = height() <= contact_height + 1e-9;
      fc.landed = !fc.armed || on_ground ? LandedState::kOnGround : LandedState::kInAir;
    }
    t_us += dt_us;
    request = FlightRequest::kNone;
  }
};

// Steps until pred(output) or max_ticks; returns the last output.
inline FlightOutput run_until(FlightLogic& logic, World& w,
                              const std::function<bool(const FlightOutput&)>& pred, int max_ticks,
                              int* ticks = nullptr) {
  FlightOutput out;
  for (int i = 0; i < max_ticks; ++i) {
    out = logic.step(w.input());
    w.apply(out);
    if (ticks) *ticks = i + 1;
    if (pred(out)) return out;
  }
  return out;
}

inline FlightOutput run_to_state(FlightLogic& logic, World& w, FlightState state, int max_ticks,
                                 int* ticks = nullptr) {
  return run_until(
      logic, w, [state](const FlightOutput& o) { return o.state == state; }, max_ticks, ticks);
}

// Steps until `state` or max_ticks with the sonar height valid only above 0.6 m, as the sonars
// are (their minimum range): a touchdown's final centimetres.
inline FlightOutput run_blind_to_state(FlightLogic& logic, World& w, FlightState state,
                                       int max_ticks) {
  FlightOutput out;
  for (int i = 0; i < max_ticks && out.state != state; ++i) {
    w.height_valid = w.height() > 0.6;
    out = logic.step(w.input());
    w.apply(out);
  }
  return out;
}

inline FlightOutput run_ticks(FlightLogic& logic, World& w, int n) {
  return run_until(
      logic, w, [](const FlightOutput&) { return false; }, n);
}

inline bool has_command(const FlightOutput& out, FlightCommand c) {
  for (FlightCommand x : out.commands) {
    if (x == c) return true;
  }
  return false;
}

inline bool has_event(const FlightOutput& out, const std::string& text) {
  for (const FlightEvent& e : out.events) {
    if (e.text.find(text) != std::string::npos) return true;
  }
  return false;
}

// The defaults with a shorter align dwell (1 s): the transitions, quicker.
inline FlightOptions quick_options() {
  FlightOptions o;
  o.landing.align_dwell_us = 1 * kUsPerSecond;
  return o;
}

// A landing engaged over the pad at h1 (the pad straight below): the state after the request.
inline FlightOutput engage_landing(FlightLogic& logic, World& w) {
  w.start = default_start(logic.options().landing, Eigen::Vector3d(w.pad_ne.x(), w.pad_ne.y(), 0));
  w.request = FlightRequest::kLand;
  const FlightOutput out = logic.step(w.input());
  w.apply(out);
  return out;
}

}  // namespace vtol::test
