// Terrain following's transitions and demand (FlightLogic::follow, follow_demand): the mission's
// carrot horizontally, the PID on the height above the terrain from the chosen source
// vertically (terrain_following.hpp). Without a valid source for height_timeout it holds (the
// setpoint frozen where it is), for height_abort it aborts. At the mission's end it hands back
// (the FC holds) or, with end = land, lands at the last waypoint (search there at h1).
#include <algorithm>

#include "flight_tick.hpp"
#include "vtolpilot/flight/flight_logic.hpp"

namespace vtol {

namespace {
constexpr int kLookaheadSamples = 10;  // points on the look-ahead path
}  // namespace

void FlightLogic::start_follow(Tick& k) {
  const TerrainFollowingOptions& o = options_.terrain;
  const Eigen::Vector2d here = k.in.local ? Eigen::Vector2d(k.p_xy()) : start_xy_;
  const double yaw_rad = k.in.attitude ? k.in.attitude->yaw_rad : 0.0;
  std::vector<MissionWaypoint> waypoints =
      follow_waypoints_.empty() ? generate_mission(o.mission, here, yaw_rad) : follow_waypoints_;
  mission_tracker_ = MissionTracker(std::move(waypoints), here, o.acceptance_radius_m,
                                    o.carrot_lead_m, o.mission.final_hold_us);
  terrain_pid_.reset();
  terrain_height_lost_us_.reset();
}

void FlightLogic::follow(Tick& k) {
  const TerrainFollowingOptions& o = options_.terrain;
  const FlightInput& in = k.in;
  if (terrain_choice_ && terrain_choice_->valid) {
    terrain_height_lost_us_.reset();
  } else {
    if (!terrain_height_lost_us_) terrain_height_lost_us_ = in.t_us;
    if (in.t_us - *terrain_height_lost_us_ >= o.height_abort_us) {
      enter(FlightState::kAbort, k,
            "no height above the terrain for " + flight_text::seconds(o.height_abort_us),
            kSeverityWarning);
      return;
    }
  }
  k.mission = mission_tracker_.step(in.t_us, k.p_xy());
  if (!k.mission->done) return;
  if (o.mission.end == "land" && !mission_tracker_.empty()) {
    const MissionWaypoint& last = mission_tracker_.waypoints().back();
    const double ground_z = ground_z_ned_m_.value_or(
        in.local->p_ned_m.z() + terrain_choice_.value_or(HeightChoice{}).height_m);
    mission_ = Mission::kLanding;
    start_ =
        default_start(options_.landing, Eigen::Vector3d(last.ne_m.x(), last.ne_m.y(), ground_z));
    start_xy_ = last.ne_m;
    retries_ = 0;
    enter(FlightState::kSearch, k, "mission complete, landing at its end");
  } else {
    enter(FlightState::kHandBack, k, "mission complete");
  }
}

void FlightLogic::follow_demand(Tick& k, Demand& d) {
  const TerrainFollowingOptions& o = options_.terrain;
  const FlightInput& in = k.in;
  const bool holding =
      terrain_height_lost_us_ && in.t_us - *terrain_height_lost_us_ >= o.height_timeout_us;
  if (!k.mission || !in.local || holding || !terrain_choice_ || !terrain_choice_->valid) {
    return;  // freeze: the setpoint stays where it is
  }
  const MissionProgress& m = *k.mission;
  const HeightChoice& c = *terrain_choice_;
  d.horizontal = Demand::Horizontal::kPoint;
  d.xy_ned_m = m.carrot_ne_m;
  // The carrot moves at the leg's speed: the setpoint may follow a little faster to catch up.
  d.max_speed_m_s =
      std::max(options_.controller.max_speed_m_s, m.speed_m_s + kFollowSpeedMargin_m_s);

  // The terrain's rise rate ahead at ground speed, from the map (feed-forward).
  double terrain_rate_m_s = 0.0;
  const Eigen::Vector2d p_xy = k.p_xy();
  const Eigen::Vector2d v_xy = in.local->v_ned_m_s.head<2>();
  // The clearance: the terrain's highest point on the path within the look-ahead raises the
  // target so that the vehicle passes it at least min_height above (a step up ahead).
  double clearance_target_m = 0.0;
  // The map's ground under the vehicle, once for both look-aheads.
  const std::optional<double> here =
      in.terrain_z_ned_m && (o.lookahead_s > 0 || o.clearance_lookahead_s > 0)
          ? in.terrain_z_ned_m(p_xy)
          : std::nullopt;
  if (o.lookahead_s > 0 && here) {
    const std::optional<double> ahead = in.terrain_z_ned_m(p_xy + v_xy * o.lookahead_s);
    if (ahead) terrain_rate_m_s = -(*ahead - *here) / o.lookahead_s;
  }
  if (o.clearance_lookahead_s > 0 && here) {
    for (int i = 1; i <= kLookaheadSamples; ++i) {
      const double f = static_cast<double>(i) / kLookaheadSamples;
      const std::optional<double> z =
          in.terrain_z_ned_m(p_xy + v_xy * (o.clearance_lookahead_s * f));
      if (z) clearance_target_m = std::max(clearance_target_m, *here - *z + o.min_height_m);
    }
  }
  // The height's rate: the source's own, else the vertical speed less the terrain's rise.
  const double rate_m_s = c.rate_known ? c.rate_m_s : -in.local->v_ned_m_s.z() - terrain_rate_m_s;
  const double target_m = std::max({o.min_height_m, m.height_target_m, clearance_target_m});
  k.terrain_pid = terrain_pid_.step(k.dt_s, target_m - c.height_m, rate_m_s, terrain_rate_m_s);
  d.vertical = Demand::Vertical::kZ;
  d.z_ned_m = in.local->p_ned_m.z() - k.terrain_pid->v_up_m_s / o.fc_vertical_gain;
  height_target_m_ = target_m;
}

}  // namespace vtol
