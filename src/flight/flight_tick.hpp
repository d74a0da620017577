// The context of one FlightLogic::step(), shared by the pieces of the state machine:
// flight_logic.cpp (requests, entering a state, the setpoint demand, step itself), landing.cpp,
// takeoff.cpp and failsafes.cpp. Private to src/flight.
#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

#include "vtolpilot/flight/flight_logic.hpp"

namespace vtol {

struct FlightLogic::Tick {
  Tick(const FlightInput& input, FlightOutput& output) : in(input), out(output) {}
  const FlightInput& in;
  FlightOutput& out;
  double dt_s = 0.0;
  PadEstimate pad;
  std::optional<Eigen::Vector2d> fc_bias;  // the FC's velocity bias, when known
  bool h_valid = false;
  std::optional<double> h;
  std::optional<double> error_m;
  // Taken when the transitions start, before any of them enters a state or sends a command.
  TimeUs in_state_us = 0;  // time in the current state
  bool retry_due = false;  // the state's repeated command is due again
  // Terrain following: this tick's mission progress and height loop (follow.cpp).
  std::optional<MissionProgress> mission;
  std::optional<TerrainPidReport> terrain_pid;

  Eigen::Vector2d p_xy() const { return in.local->p_ned_m.head<2>(); }
};

namespace flight_text {

// "1.23 m", for the event texts.
std::string metres(double value_m);
// "5 s", for the event texts.
std::string seconds(TimeUs t_us);
// "2/3": the retries made of the most allowed.
std::string retry_text(int retries, int max_retries);

}  // namespace flight_text

}  // namespace vtol
