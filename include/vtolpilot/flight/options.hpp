// Options of the flight logic (landing and take-off state machines, failsafes) and the top-level
// <flight> block that gathers them with the pad filter's and the controller's.
#pragma once

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/flight/controller.hpp"
#include "vtolpilot/flight/fc_bias.hpp"
#include "vtolpilot/flight/pad_filter.hpp"
#include "vtolpilot/flight/search.hpp"
#include "vtolpilot/flight/terrain_following.hpp"

namespace vtol {

struct LandingOptions {
  // The source design's heights: search and align at h1, descend on vision to h2, touch down
  // below h2 on the sonars. Defaults of a request's start point (FlightStart).
  double h1_m = 5.0;
  double h2_m = 2.0;
  SearchOptions search;
  int min_fixes = 3;  // fused pad fixes (no gate or coast timeout between) that mean "found"
  double align_tolerance_m = 0.3;  // horizontal error that counts as centred
  TimeUs align_dwell_us = 2 * kUsPerSecond;
  double descent_rate_m_s = 0.5;     // h1 → h2
  double pause_error_m = 0.6;        // the descent pauses above this error, resumes when centred
  double height_tolerance_m = 0.15;  // a height within this is reached
  double touchdown_rate_m_s = 0.25;  // below h2
  // Below this height the sonars cannot see the ground (minimum range + their mounting): the
  // final descent continues on the flight controller's altitude.
  double blind_height_m = 0.6;
  double landed_height_m = 0.35;  // body origin above the ground standing on the legs, + margin
  double landed_speed_m_s = 0.1;  // vertical speed that counts as stopped
  double touchdown_push_m = 0.3;  // the final height target is this far below landed_height
  TimeUs landed_dwell_us = 1 * kUsPerSecond;  // touchdown conditions held this long
  TimeUs disarm_delay_us = 500'000;           // after touchdown, before disarming
  // Still armed this long into the disarm: the FC's land mode (at once on ArduPilot, whose
  // GUIDED never decides with the setpoint below the ground).
  TimeUs land_mode_delay_us = 1 * kUsPerSecond;
  // In the touchdown, at or below this height (valid or from the FC's altitude) the FC's land
  // mode takes the last centimetres: PX4's land detector only decides in a commanded descent,
  // which OFFBOARD position setpoints are not (there it took 10 s and more, its horizontal loop
  // tilting the vehicle on its legs against a biased velocity estimate). 0: never.
  double land_mode_height_m = 0.6;
  double land_mode_error_m = 0.15;               // ... handed over only this well centred
  TimeUs land_mode_wait_us = 10 * kUsPerSecond;  // ... or after waiting this long for it
  // Still armed this long into the disarm: left in the land mode, with a critical warning.
  TimeUs disarm_timeout_us = 12 * kUsPerSecond;
};
void describe(config::Schema& s, LandingOptions& o);

struct TakeoffOptions {
  double ascent_rate_m_s = 0.5;
  // Below this height the pad may fill the view: losing it is expected and the climb goes on
  // over its last estimate; above it, losing it is the target-lost failsafe.
  double track_height_m = 1.5;
  TimeUs hover_dwell_us = 2 * kUsPerSecond;  // hold over the pad at h1 before handing back
  TimeUs arm_timeout_us = 5 * kUsPerSecond;
  // The vehicle must rise climb_min (local position) within climb_timeout of the ascent's start.
  double climb_min_m = 0.3;
  TimeUs climb_timeout_us = 5 * kUsPerSecond;
};
void describe(config::Schema& s, TakeoffOptions& o);

struct FailsafeOptions {
  TimeUs lost_timeout_us = 4 * kUsPerSecond;  // hold and wait for a lost pad this long
  int max_retries = 3;              // returns to the start point (and searches) before abort
  double return_tolerance_m = 0.5;  // the start point at h1 is reached within this
  TimeUs camera_timeout_us = 1 * kUsPerSecond;  // no frame for this long: camera stalled
  TimeUs height_timeout_us = 5 * kUsPerSecond;  // at h2 without a valid height: abort
  // No local position this long aborts; a shorter gap (a lossy link) holds, braking.
  TimeUs position_timeout_us = 1 * kUsPerSecond;
  // PX4 accepts OFFBOARD only after a setpoint stream: stream this long before asking.
  TimeUs control_request_delay_us = 500'000;
  TimeUs control_timeout_us = 3 * kUsPerSecond;    // the FC must be in our mode by then
  TimeUs command_retry_us = 1 * kUsPerSecond;      // arm, disarm, hand-back re-sent this often
  TimeUs hand_back_timeout_us = 3 * kUsPerSecond;  // from the first hand-back request
  // Abort and the take-off's end brake first: the hand-back waits until the vehicle's
  // horizontal speed is below this (the FC's own hold stops a moving vehicle as hard as it
  // can), or hand_back_brake_time has passed.
  double hand_back_max_speed_m_s = 0.3;
  TimeUs hand_back_brake_time_us = 5 * kUsPerSecond;
};
void describe(config::Schema& s, FailsafeOptions& o);

struct FlightOptions {
  PadFilterOptions pad_filter;
  FcBiasOptions fc_bias;
  ControllerOptions controller;
  LandingOptions landing;
  TakeoffOptions takeoff;
  FailsafeOptions failsafe;
  TerrainFollowingOptions terrain;
};
// The <flight> block: <pad_filter>, <controller>, <landing> (with <search>), <takeoff>,
// <failsafe>, <terrain_following>.
void describe(config::Schema& s, FlightOptions& o);

}  // namespace vtol
