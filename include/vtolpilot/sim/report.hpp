// Results of `vtolpilot sim`: what one simulated landing or take-off did (RunResult with its true
// trajectory), the Monte-Carlo summary over all runs, and the files written from them (JSON,
// human text, per-run trajectory CSV); the PNG plots are sim/plots.hpp's, the annotated video of
// one run sim/video.hpp's.
//
// Everything but the writers is pure; angles are radians in the structs and degrees in the
// outputs, as the names say.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

enum class RunOutcome {
  kLanded,         // landing: touched down
  kReached,        // take-off: reached h1 and handed back
  kAbortedSafely,  // held or handed back, never engaged, FC kept control, vehicle not crashed
  kUnsafe,         // anything else (crash, tilt limit, touchdown off the pad, ...)
};
// "landed", "reached", "aborted_safely", "unsafe".
const char* to_string(RunOutcome outcome);

// What a scenario should end in, stated with it (issue 12 §3); the judge checks every run's
// outcome against it. Unsafe is never expected.
enum class ExpectedOutcome {
  kSuccess,  // landed on the pad (landing) or reached (take-off, terrain following)
  kAbort,    // aborted safely: the fault must end the request, the FC keeping control
  kSafe,     // either: above the envelope, hold or abort, never crash
};
// "success", "abort", "safe".
const char* to_string(ExpectedOutcome expected);
bool meets(RunOutcome outcome, ExpectedOutcome expected);

// One per loop tick (30 Hz) of one run.
struct TrajectorySample {
  double t_s = 0;                                     // since the run's start
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();  // TRUE position (world NED, ground z = 0)
  Eigen::Vector3d v_ned_m_s = Eigen::Vector3d::Zero();
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  double height_m = 0;                            // true height of the body origin above the ground
  std::optional<double> height_est_m;             // the autopilot's height estimate, when valid
  std::string state;                              // flight state name ("search", "descend", ...)
  bool pad_seen = false;                          // the pad was detected in this tick's frame
  std::optional<Eigen::Vector3d> setpoint_ned_m;  // in the FC's frame (may be offset by GPS bias)
  bool setpoint_at_vehicle = false;               // held where the vehicle is: control not ours yet
  Eigen::Vector3d wind_ned_m_s = Eigen::Vector3d::Zero();
  TimeUs t_loop_us = 0;  // the loop's clock at this sample (decisions.jsonl's t_us)
  // The autopilot's estimate of the vehicle relative to the pad (its local position minus its
  // pad estimate), when it has both; the truth is p_ned_m − RunResult::pad_ne_m.
  std::optional<Eigen::Vector2d> rel_est_ne_m;
  // Terrain following: the height source used ("vision", "laser", "sonar", "none"; empty outside
  // the follow state), the height above the terrain it gave, the mission's height target.
  std::string height_source;
  std::optional<double> terrain_height_m, height_target_m;
};

// Terrain following: the fraction of the ticks on each height source, and with the vision map
// valid. Counted as ticks (add), then divided by their number (average).
struct SourceFractions {
  double vision = 0, sonar = 0, laser = 0, none = 0, vision_valid = 0;
  void add(const SourceFractions& other);
  void average(double n);  // divides every field by n > 0
};
// Adds "vision","sonar","laser","none","vision_valid" to o.
JsonObject& add_fields(JsonObject& o, const SourceFractions& f);

// Terrain following (mission follow): the true height above the terrain against the mission's
// height, over the ticks in the follow state after its first settle_time (the start's
// transient), and which height source the autopilot used on those ticks.
struct FollowFigures {
  int ticks = 0;
  double error_mean_m = 0, error_rms_m = 0, error_max_m = 0;  // |true − wanted| max
  double min_clearance_m = 0;  // the lowest true height above the terrain while following
  SourceFractions sources;
  bool completed = false;  // the mission's end reached (handed back or landing)
  bool touched_ground = false;
};

// Where a run's wall time went: building the world (terrain, renderer, noise bank), the loop's
// camera stage (the render, in the simulator), its vision stage, its record stage, and the
// rest (physics, the FC model, flight logic, the video, the judge).
struct WallTimeSplit {
  double setup_s = 0, camera_s = 0, vision_s = 0, record_s = 0, rest_s = 0;
  void add(const WallTimeSplit& o);
};

struct RunResult {
  int index = 0;  // 0-based; progress_line() prints index + 1
  std::uint64_t seed = 0;
  std::string scenario;
  RunOutcome outcome = RunOutcome::kUnsafe;
  ExpectedOutcome expected = ExpectedOutcome::kSafe;  // the scenario's
  bool as_expected = false;                           // meets(outcome, expected)
  std::string reason;  // why, e.g. "touchdown 0.07 m from the pad", "aborted: pad never found"
  std::optional<double> touchdown_error_m;  // landing: horizontal body origin → pad centre
  std::optional<double> final_drift_m;      // take-off: horizontal distance from the pad at h1
  double max_tilt_deg = 0;                  // max over the run of max(|roll|, |pitch|) engaged
  double max_roll_deg = 0, max_pitch_deg = 0;
  // Where the largest tilt was: seconds from the start, the flight state, height over the ground.
  double max_tilt_t_s = 0, max_tilt_height_m = 0;
  std::string max_tilt_state;
  std::optional<double> time_to_land_s;  // or to reach h1 for take-off
  int retries = 0;
  double sim_time_s = 0, wall_time_s = 0;  // for the real-time factor
  WallTimeSplit wall;                      // where wall_time_s went
  Eigen::Vector2d pad_ne_m = Eigen::Vector2d::Zero();
  std::optional<FollowFigures> follow;  // mission follow
  std::vector<TrajectorySample> trajectory;
  // Terrain following, with the trajectory: the terrain map's live points at the run's end.
  std::vector<Eigen::Vector3d> terrain_map_ned_m;
};

// p95 is the nearest-rank percentile: the ceil(0.95·n)-th smallest value (n = 20 → the 19th,
// n = 1 → the value itself), always one of the values. All zero when n = 0.
struct Stats {
  std::size_t n = 0;
  double mean = 0, p95 = 0, max = 0;
};
Stats stats_of(std::vector<double> values);

struct SimSummary {
  std::string scenario;
  std::uint64_t seed = 0;
  int runs = 0;
  int landed = 0;   // runs with kLanded
  int reached = 0;  // runs with kReached (take-off)
  int aborted_safely = 0;
  int unsafe = 0;
  int unexpected = 0;  // runs whose outcome is not the scenario's expected one (unsafe included)
  ExpectedOutcome expected = ExpectedOutcome::kSafe;  // the first run's
  Stats touchdown_error_m;  // over landed runs that have a touchdown error
  Stats final_drift_m;      // over reached runs that have a drift
  Stats time_to_land_s;     // over landed or reached runs that have a time
  double max_roll_deg = 0, max_pitch_deg = 0, max_tilt_deg = 0;  // over all runs
  int retries_total = 0, retries_max = 0;                        // over all runs
  double real_time_factor = 0;  // total sim time / total wall time; 0 when no wall time
  WallTimeSplit wall;           // summed over runs
  double sim_time_s = 0;        // summed over runs
  // Terrain following, over the runs that followed: per-run rms and max error, the lowest
  // clearance of any run, the mean fraction of ticks on each source.
  int followed = 0;
  Stats follow_rms_m, follow_max_m;
  double follow_min_clearance_m = 0;
  SourceFractions sources;
};
SimSummary summarise(const std::string& scenario, std::uint64_t seed,
                     const std::vector<RunResult>& runs);

// {"scenario","seed","runs","landed","reached","aborted_safely","unsafe","expected","unexpected",
//  "touchdown_error_m":{"n","mean","p95","max"},"final_drift_m":{...},"time_to_land_s":{...},
//  "max_roll_deg","max_pitch_deg","max_tilt_deg","retries" (total),"retries_max",
//  "real_time_factor","wall_s":{"setup","camera","vision","record","rest"} (summed over runs)
//  [, "follow":{"runs","rms_m":{...},"max_m":{...},"min_clearance_m",
//  "vision","sonar","laser","none","vision_valid"}]}; mean/p95/max are null when n = 0,
//  real_time_factor null when unknown.
JsonObject to_json(const SimSummary& summary);
// One run without its trajectory: {"index","seed","scenario","outcome","expected","as_expected",
//  "reason",
//  "touchdown_error_m","final_drift_m","time_to_land_s" (null when absent),"max_tilt_deg",
//  "max_roll_deg","max_pitch_deg","max_tilt_t_s","max_tilt_state","max_tilt_height_m",
//  "retries","sim_time_s","wall_time_s","wall_s":{"setup","camera","vision","record","rest"},
//  "pad_ne_m":[n,e],
//  "samples"[, "follow":{"ticks","error_mean_m","error_rms_m","error_max_m","min_clearance_m",
//  "vision","sonar","laser","none","vision_valid","completed","touched_ground"}]}.
JsonObject to_json(const RunResult& run);

// "run 3/100 seed 1234: landed 0.06 m in 41.2 s, max tilt 6.1°, 0 retries"; a safe outcome
// the scenario does not expect adds ", NOT AS EXPECTED (abort)".
std::string progress_line(const RunResult& run, int runs_total);
// A few lines for people, each ending in '\n'.
std::string summary_text(const SimSummary& summary);

// header + one row per sample, columns:
//   t_s, north_m, east_m, down_m            true position (world NED)
//   vn_m_s, ve_m_s, vd_m_s                  true velocity
//   roll_deg, pitch_deg, yaw_deg
//   height_m, height_est_m                  true height, estimate (empty when not valid)
//   state, pad_seen (0/1)
//   sp_north_m, sp_east_m, sp_down_m        FC-frame setpoint (empty when none)
//   wind_n_m_s, wind_e_m_s, wind_d_m_s
// Numbers in their shortest round-trip form; a state with a comma or quote is CSV-quoted.
inline constexpr const char* kTrajectoryCsvHeader =
    "t_s,north_m,east_m,down_m,vn_m_s,ve_m_s,vd_m_s,roll_deg,pitch_deg,yaw_deg,height_m,"
    "height_est_m,state,pad_seen,sp_north_m,sp_east_m,sp_down_m,wind_n_m_s,wind_e_m_s,wind_d_m_s,"
    "t_loop_us,pad_north_m,pad_east_m,rel_est_north_m,rel_est_east_m,height_source,terrain_est_m,"
    "height_target_m";
Status write_trajectory_csv(const std::string& path, const RunResult& run);

}  // namespace vtol
