// Terrain following, the second source design's flight mode (its chapter 3): fly a mission's legs
// at a constant speed and a constant height above the ground under the vehicle. Three pure
// pieces, each stepped once per loop tick by the flight logic (state kFollow):
//
// Mission: waypoints (north, east in local NED, a height above the terrain, a speed, a hold
//   time), from a CSV file or generated from a pattern (line, square, circle, lawnmower) laid out
//   from where the vehicle is and the way it faces when the mode is engaged. The vehicle flies
//   leg by leg: a carrot moves along the leg at the leg's speed from the projection of the
//   vehicle onto it, at most `carrot_lead` ahead of it; a waypoint is reached within
//   acceptance_radius, then held for its hold time.
//
// Height sources and the switch (HeightSourceSwitch): the vision map, the sonar array and the
//   laser altimeter each give a height above the terrain (valid or not, with σ). A source is
//   healthy once valid for `healthy_after` without a gap; the active source stays while valid;
//   when it is not, the first healthy source in `priority` order takes over at once (any valid
//   one if none is healthy yet); a healthier source of higher priority takes over only after the
//   active one has been held for `min_dwell` (no chattering between two sources that come and go),
//   and only when it agrees with the active one within handover_max_difference (a map that has
//   just become valid on a few bad points is not taken over a laser it contradicts; an active
//   source that goes invalid is left for the first healthy one whatever it says).
//   Where another healthy source agrees with the active one within blend_max_difference, the two
//   (or three) are blended by inverse variance; else the active one alone is used.
//
// Height controller (TerrainPid): the outer loop of the source design's figure 3.6 on the height
//   above the terrain, e = h_target − h, to a vertical velocity (up):
//     v = k_p·e + k_i·∫e + k_d·de/dt + k_ff·v_terrain
//   de/dt from the height's own rate (a derivative of the measurement would kick when the source
//   switches); v_terrain = (g(p + v_xy·T) − g(p)) / T, the rate at which the terrain under the
//   vehicle rises at its ground speed (g the terrain height ahead, T = lookahead), the
//   feed-forward. v is clamped to the climb and descent rates; the integral is only accumulated
//   while v is not clamped in the direction of e (anti-windup) and is bounded by integral_limit.
//   The clearance: the height target is raised to c − g(p) + min_height where c is the highest
//   terrain on the path within clearance_lookahead (sampled), so that a step up ahead is climbed
//   before the vehicle reaches it.
//   The flight logic sends v through the position setpoint: z_sp = z − v / K_z, K_z the flight
//   controller's vertical position gain (PX4 MPC_Z_P, ArduPilot PSC_POSZ_P), so its loop
//   K_z·(z_sp − z) commands v.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

// The setpoint may move this much faster than a leg's speed, to catch up with the carrot (within
// the controller's bound 2·√(max_step·g·tan θ_max) on any speed).
constexpr double kFollowSpeedMargin_m_s = 0.25;

struct MissionWaypoint {
  Eigen::Vector2d ne_m = Eigen::Vector2d::Zero();  // local NED
  double height_m = 3.0;                           // above the terrain
  double speed_m_s = 1.0;                          // on the leg towards this waypoint
  TimeUs hold_us = 0;                              // held here once reached
};

struct MissionOptions {
  // line | square | circle | lawnmower: generated from the engage point and heading; file: the
  // CSV at `file`.
  std::string pattern = "line";
  std::string file;
  double length_m = 20.0;  // line, square side, lawnmower leg
  double width_m = 10.0;   // lawnmower: across the legs
  double spacing_m = 3.0;  // lawnmower: between legs
  double radius_m = 5.0;   // circle
  int circle_points = 16;  // circle: waypoints on it
  double height_m = 3.0;   // generated waypoints, and file rows without a height
  double speed_m_s = 1.0;  // likewise
  TimeUs hold_us = 0;      // likewise (the last waypoint holds final_hold instead)
  TimeUs final_hold_us = 2 * kUsPerSecond;
  std::string end = "hold";  // hold: hand back at the end; land: land there (landing mode)
};
void describe(config::Schema& s, MissionOptions& o);

// The pattern's waypoints from start_ne_m, the first leg along heading_rad (yaw, from north).
std::vector<MissionWaypoint> generate_mission(const MissionOptions& o,
                                              const Eigen::Vector2d& start_ne_m,
                                              double heading_rad);

// Converts a latitude/longitude (degrees) to local north/east, or nullopt when it cannot.
using LatLonToLocal = std::optional<Eigen::Vector2d> (*)(double lat_deg, double lon_deg,
                                                         const void* context);

// A mission CSV: a header naming columns, then one row per waypoint. Columns: either north_m and
// east_m (local NED) or lat_deg and lon_deg (within ±90 and ±180, converted by to_local, required
// then, to a finite north/east); optional height_m, speed_m_s, hold_s (defaults from o). Errors
// name the source and line.
Expected<std::vector<MissionWaypoint>> parse_mission_csv(const std::string& text,
                                                         const std::string& source,
                                                         const MissionOptions& o,
                                                         LatLonToLocal to_local = nullptr,
                                                         const void* context = nullptr);

// The carrot on the current leg and whether its waypoint is reached.
struct MissionProgress {
  std::size_t leg = 0;  // index of the waypoint flown to
  Eigen::Vector2d carrot_ne_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d leg_direction = Eigen::Vector2d::Zero();  // unit, zero on a degenerate leg
  double speed_m_s = 0.0;
  double height_target_m = 0.0;
  double distance_to_waypoint_m = 0.0;
  bool holding = false;
  bool done = false;  // the last waypoint reached and held
};

class MissionTracker {
 public:
  MissionTracker() = default;
  // from_ne_m: where the first leg starts (the vehicle on engaging).
  MissionTracker(std::vector<MissionWaypoint> waypoints, const Eigen::Vector2d& from_ne_m,
                 double acceptance_radius_m, double carrot_lead_m, TimeUs final_hold_us);
  MissionProgress step(TimeUs t_us, const Eigen::Vector2d& p_ne_m);
  const std::vector<MissionWaypoint>& waypoints() const { return waypoints_; }
  bool empty() const { return waypoints_.empty(); }
  // The local frame moved by d (new − old): the same legs, new coordinates.
  void shift(const Eigen::Vector2d& d_ne_m) {
    for (MissionWaypoint& w : waypoints_) w.ne_m += d_ne_m;
    from_ne_m_ += d_ne_m;
  }

 private:
  std::vector<MissionWaypoint> waypoints_;
  Eigen::Vector2d from_ne_m_ = Eigen::Vector2d::Zero();
  double acceptance_m_ = 0.5;
  double lead_m_ = 2.0;
  TimeUs final_hold_us_ = 0;
  std::size_t leg_ = 0;
  double along_m_ = 0.0;  // the carrot's distance along the leg (never goes back)
  std::optional<TimeUs> last_t_us_;
  std::optional<TimeUs> reached_us_;
  bool done_ = false;
};

enum class HeightSource { kNone, kVision, kSonar, kLaser };
const char* to_string(HeightSource source);

struct HeightReading {
  bool valid = false;
  double height_m = 0.0;  // above the terrain under the vehicle
  double sigma_m = 0.1;
  double rate_m_s = 0.0;  // d(height)/dt, when known
  bool rate_known = false;
};

struct HeightReadings {
  HeightReading vision, sonar, laser;
  const HeightReading& of(HeightSource s) const;
};

struct HeightSwitchOptions {
  std::string priority = "vision,laser,sonar";  // first healthy one wins
  TimeUs healthy_after_us = 500'000;
  TimeUs min_dwell_us = 2 * kUsPerSecond;
  bool blend = true;
  double blend_max_difference_m = 0.3;
  double handover_max_difference_m = 0.5;
};
void describe(config::Schema& s, HeightSwitchOptions& o);
// The priority list parsed ("vision,laser,sonar"); empty when it names anything else or repeats.
std::vector<HeightSource> parse_priority(const std::string& text);

struct HeightChoice {
  HeightSource active = HeightSource::kNone;
  bool valid = false;
  bool blended = false;
  int blended_count = 0;  // sources in the value (1 when not blended)
  double height_m = 0.0;
  double sigma_m = 0.0;
  double rate_m_s = 0.0;
  bool rate_known = false;
  bool switched = false;  // the active source changed on this tick
  // A preferred healthy source was not taken over the valid active one: they disagree by more
  // than handover_max_difference.
  HeightSource refused = HeightSource::kNone;
};

class HeightSourceSwitch {
 public:
  explicit HeightSourceSwitch(const HeightSwitchOptions& options);
  HeightChoice step(TimeUs t_us, const HeightReadings& readings);
  void reset();
  HeightSource active() const { return active_; }

 private:
  bool healthy(HeightSource s, TimeUs t_us) const;

  HeightSwitchOptions options_;
  std::vector<HeightSource> priority_;
  HeightSource active_ = HeightSource::kNone;
  TimeUs active_since_us_ = 0;
  std::optional<TimeUs> valid_since_us_[4];  // per source (by enum value)
};

struct TerrainPidOptions {
  double kp = 1.0;                  // 1/s: m/s of climb per metre of height error
  double ki = 0.1;                  // 1/s²
  double kd = 0.2;                  // on the height's rate
  double kff = 1.0;                 // on the terrain's rise rate ahead
  double integral_limit_m_s = 0.3;  // |k_i·∫e| at most
  double max_climb_rate_m_s = 1.0;
  double max_descent_rate_m_s = 0.7;
};
void describe(config::Schema& s, TerrainPidOptions& o);

struct TerrainPidReport {
  double error_m = 0.0;
  double p_m_s = 0.0, i_m_s = 0.0, d_m_s = 0.0, ff_m_s = 0.0;
  double v_up_m_s = 0.0;  // the command (clamped)
  bool saturated = false;
};

class TerrainPid {
 public:
  explicit TerrainPid(const TerrainPidOptions& options) : options_(options) {}
  // One step: dt_s since the last (0 on the first: no integration), the height error, the
  // height's rate (up positive; 0 when unknown), the terrain's rise rate ahead (feed-forward).
  TerrainPidReport step(double dt_s, double error_m, double height_rate_m_s,
                        double terrain_rate_m_s);
  void reset() { integral_m_s_ = 0.0; }

 private:
  TerrainPidOptions options_;
  double integral_m_s_ = 0.0;  // k_i·∫e, bounded
};

struct TerrainFollowingOptions {
  MissionOptions mission;
  HeightSwitchOptions sources;
  TerrainPidOptions pid;
  double lookahead_s = 1.0;  // T of the feed-forward: the terrain this far ahead at ground speed
  // The clearance look-ahead: the highest terrain on the path this far ahead raises the height
  // target so that it is passed min_height above (time to climb over a step before it comes).
  double clearance_lookahead_s = 3.0;
  double acceptance_radius_m = 0.75;
  double carrot_lead_m = 2.0;
  double fc_vertical_gain = 1.0;  // K_z: PX4 MPC_Z_P, ArduPilot PSC_POSZ_P (1/s)
  // No valid height source for this long: hold (freeze) and then, after height_abort, abort.
  TimeUs height_timeout_us = 500'000;
  TimeUs height_abort_us = 5 * kUsPerSecond;
  double min_height_m = 0.5;  // the height target never below this
};
void describe(config::Schema& s, TerrainFollowingOptions& o);

}  // namespace vtol
