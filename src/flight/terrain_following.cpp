#include "vtolpilot/flight/terrain_following.hpp"

#include <algorithm>
#include <cmath>

#include "vtolpilot/core/csv.hpp"

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, MissionOptions& o) {
  s.choice("pattern", o.pattern, {"line", "square", "circle", "lawnmower", "file"},
           "The mission: a pattern laid out from where the vehicle is and the way it faces when "
           "the mode is engaged, or the waypoints of `file`");
  s.path("file", o.file,
         "Mission CSV (pattern file): a header naming the columns north_m,east_m (local NED) or "
         "lat_deg,lon_deg, optionally height_m, speed_m_s, hold_s; one row per waypoint");
  s.number("length", o.length_m, Dimension::kLength, 1, 10000,
           "Line length, square side, lawnmower leg length");
  s.number("width", o.width_m, Dimension::kLength, 0, 10000, "Lawnmower: extent across the legs");
  s.number("spacing", o.spacing_m, Dimension::kLength, 0.5, 1000,
           "Lawnmower: distance between the legs");
  s.number("radius", o.radius_m, Dimension::kLength, 1, 10000, "Circle radius");
  s.integer("circle_points", o.circle_points, 4, 360, "Circle: waypoints on it");
  s.number("height", o.height_m, Dimension::kLength, 0.5, 100,
           "Height above the terrain of generated waypoints and of file rows without one");
  s.number("speed", o.speed_m_s, Dimension::kSpeed, 0.05, 10,
           "Ground speed on the legs (generated, and file rows without one)");
  s.duration("hold", o.hold_us, 0, 600 * kUsPerSecond,
             "Hold at each waypoint (generated, and file rows without one)");
  s.duration("final_hold", o.final_hold_us, 0, 600 * kUsPerSecond,
             "Hold at the last waypoint before the end");
  s.choice("end", o.end, {"hold", "land"},
           "At the end: hand control back (the flight controller holds), or land there with "
           "the landing mode");
  s.require(o.pattern != "file" || !o.file.empty(), "pattern file needs a file");
}

std::vector<MissionWaypoint> generate_mission(const MissionOptions& o,
                                              const Eigen::Vector2d& start_ne_m,
                                              double heading_rad) {
  const Eigen::Vector2d fwd(std::cos(heading_rad), std::sin(heading_rad));
  const Eigen::Vector2d right(-fwd.y(), fwd.x());
  std::vector<Eigen::Vector2d> points;  // forward, right offsets in metres
  if (o.pattern == "line") {
    points = {{o.length_m, 0.0}};
  } else if (o.pattern == "square") {
    points = {{o.length_m, 0.0}, {o.length_m, o.length_m}, {0.0, o.length_m}, {0.0, 0.0}};
  } else if (o.pattern == "circle") {
    // Centred radius to the right, starting and ending where the vehicle is.
    for (int i = 1; i <= o.circle_points; ++i) {
      const double a = 2.0 * M_PI * i / o.circle_points;
      points.emplace_back(o.radius_m * std::sin(a), o.radius_m * (1.0 - std::cos(a)));
    }
  } else if (o.pattern == "lawnmower") {
    const int legs = std::max(1, static_cast<int>(std::floor(o.width_m / o.spacing_m)) + 1);
    for (int i = 0; i < legs; ++i) {
      const double across = i * o.spacing_m;
      const bool out = i % 2 == 0;
      if (i > 0) points.emplace_back(out ? 0.0 : o.length_m, across);
      points.emplace_back(out ? o.length_m : 0.0, across);
    }
  }
  std::vector<MissionWaypoint> mission;
  for (const Eigen::Vector2d& fr : points) {
    MissionWaypoint w;
    w.ne_m = start_ne_m + fwd * fr.x() + right * fr.y();
    w.height_m = o.height_m;
    w.speed_m_s = o.speed_m_s;
    w.hold_us = o.hold_us;
    mission.push_back(w);
  }
  return mission;
}

Expected<std::vector<MissionWaypoint>> parse_mission_csv(const std::string& text,
                                                         const std::string& source,
                                                         const MissionOptions& o,
                                                         LatLonToLocal to_local,
                                                         const void* context) {
  const std::size_t eol = text.find_first_of("\r\n");
  const std::string header = text.substr(0, eol);
  std::vector<std::string> columns;
  for (std::string_view c : csv::split(header)) columns.emplace_back(c);
  auto index = [&columns](const char* name) -> int {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  };
  const int n = index("north_m"), e = index("east_m"), lat = index("lat_deg"),
            lon = index("lon_deg"), h = index("height_m"), v = index("speed_m_s"),
            hold = index("hold_s");
  const bool local = n >= 0 && e >= 0;
  const bool global = lat >= 0 && lon >= 0;
  if (local == global) {
    return make_error(ErrorCode::kInvalidArgument,
                      source + ":1: the header needs north_m,east_m or lat_deg,lon_deg");
  }
  if (global && !to_local) {
    return make_error(ErrorCode::kInvalidArgument,
                      source + ":1: lat_deg,lon_deg need the flight controller's home");
  }
  csv::LineReader reader(text, source);
  if (Status st = reader.read_header(header); !st) return st.error();
  std::vector<MissionWaypoint> mission;
  while (auto row = reader.next_row()) {
    const std::vector<std::string_view> f = csv::split(*row);
    if (f.size() != columns.size()) {
      return reader.error("expected " + std::to_string(columns.size()) + " fields");
    }
    auto number = [&f](int i, double& out) {
      return csv::parse_double(f[static_cast<size_t>(i)], out);
    };
    MissionWaypoint w;
    w.height_m = o.height_m;
    w.speed_m_s = o.speed_m_s;
    w.hold_us = o.hold_us;
    double a = 0.0, b = 0.0;
    if (!number(local ? n : lat, a) || !number(local ? e : lon, b)) {
      return reader.error("not a number in the position");
    }
    if (local) {
      w.ne_m = Eigen::Vector2d(a, b);
    } else {
      // A latitude of 2e307 is a finite number, but the flat-earth conversion makes it an
      // infinite north: a waypoint the controller would chase (found by mission_csv_fuzz).
      if (std::abs(a) > 90 || std::abs(b) > 180) {
        return reader.error("lat_deg must be in [-90, 90] and lon_deg in [-180, 180]");
      }
      const std::optional<Eigen::Vector2d> ne = to_local(a, b, context);
      if (!ne || !ne->allFinite()) {
        return reader.error("cannot convert the latitude/longitude to the local frame");
      }
      w.ne_m = *ne;
    }
    double value = 0.0;
    if (h >= 0) {
      if (!number(h, value) || value < 0.5 || value > 100) {
        return reader.error("height_m must be a number in [0.5, 100]");
      }
      w.height_m = value;
    }
    if (v >= 0) {
      if (!number(v, value) || value < 0.05 || value > 10) {
        return reader.error("speed_m_s must be a number in [0.05, 10]");
      }
      w.speed_m_s = value;
    }
    if (hold >= 0) {
      if (!number(hold, value) || value < 0 || value > 600) {
        return reader.error("hold_s must be a number in [0, 600]");
      }
      w.hold_us = s_to_us(value);
    }
    mission.push_back(w);
  }
  if (mission.empty()) {
    return make_error(ErrorCode::kInvalidArgument, source + ": no waypoints");
  }
  return mission;
}

MissionTracker::MissionTracker(std::vector<MissionWaypoint> waypoints,
                               const Eigen::Vector2d& from_ne_m, double acceptance_radius_m,
                               double carrot_lead_m, TimeUs final_hold_us)
    : waypoints_(std::move(waypoints)),
      from_ne_m_(from_ne_m),
      acceptance_m_(acceptance_radius_m),
      lead_m_(carrot_lead_m),
      final_hold_us_(final_hold_us) {}

MissionProgress MissionTracker::step(TimeUs t_us, const Eigen::Vector2d& p_ne_m) {
  MissionProgress out;
  if (waypoints_.empty()) {
    out.done = true;
    out.carrot_ne_m = p_ne_m;
    return out;
  }
  const double dt_s = last_t_us_ && t_us > *last_t_us_ ? us_to_s(t_us - *last_t_us_) : 0.0;
  last_t_us_ = t_us;
  const MissionWaypoint& w = waypoints_[leg_];
  const Eigen::Vector2d a = leg_ == 0 ? from_ne_m_ : waypoints_[leg_ - 1].ne_m;
  const Eigen::Vector2d ab = w.ne_m - a;
  const double length = ab.norm();
  const Eigen::Vector2d dir = length > 1e-6 ? Eigen::Vector2d(ab / length) : Eigen::Vector2d(0, 0);
  out.leg = leg_;
  out.leg_direction = dir;
  out.height_target_m = w.height_m;
  out.distance_to_waypoint_m = (w.ne_m - p_ne_m).norm();

  if (done_) {
    out.carrot_ne_m = w.ne_m;
    out.holding = true;
    out.done = true;
    return out;
  }
  if (reached_us_) {
    out.carrot_ne_m = w.ne_m;
    out.holding = true;
    const bool last = leg_ + 1 == waypoints_.size();
    const TimeUs hold = last ? std::max(w.hold_us, final_hold_us_) : w.hold_us;
    if (t_us - *reached_us_ >= hold) {
      if (last) {
        done_ = true;
        out.done = true;
        return out;
      }
      ++leg_;
      along_m_ = 0.0;
      reached_us_.reset();
    }
    return out;
  }
  // The carrot: moves at the leg's speed, never more than lead ahead of the vehicle's
  // projection, never back, never past the waypoint.
  const double projection = std::clamp((p_ne_m - a).dot(dir), 0.0, length);
  along_m_ = std::max(along_m_, projection);
  along_m_ = std::min({along_m_ + w.speed_m_s * dt_s, projection + lead_m_, length});
  out.carrot_ne_m = a + dir * along_m_;
  out.speed_m_s = w.speed_m_s;
  if (out.distance_to_waypoint_m <= acceptance_m_ && along_m_ >= length - 1e-9) {
    reached_us_ = t_us;
    out.holding = true;
    out.carrot_ne_m = w.ne_m;
    if (leg_ + 1 == waypoints_.size() && std::max(w.hold_us, final_hold_us_) == 0) {
      done_ = true;
      out.done = true;
    } else if (leg_ + 1 < waypoints_.size() && w.hold_us == 0) {
      ++leg_;
      along_m_ = 0.0;
      reached_us_.reset();
      out.holding = false;
    }
  }
  return out;
}

const char* to_string(HeightSource source) {
  switch (source) {
    case HeightSource::kNone:
      return "none";
    case HeightSource::kVision:
      return "vision";
    case HeightSource::kSonar:
      return "sonar";
    case HeightSource::kLaser:
      return "laser";
  }
  return "?";
}

const HeightReading& HeightReadings::of(HeightSource s) const {
  switch (s) {
    case HeightSource::kVision:
      return vision;
    case HeightSource::kLaser:
      return laser;
    case HeightSource::kSonar:
    case HeightSource::kNone:
      break;
  }
  return sonar;
}

std::vector<HeightSource> parse_priority(const std::string& text) {
  std::vector<HeightSource> out;
  for (std::string_view name : csv::split(text)) {
    HeightSource s = HeightSource::kNone;
    if (name == "vision") s = HeightSource::kVision;
    if (name == "sonar") s = HeightSource::kSonar;
    if (name == "laser") s = HeightSource::kLaser;
    if (s == HeightSource::kNone || std::find(out.begin(), out.end(), s) != out.end()) return {};
    out.push_back(s);
  }
  return out;
}

void describe(config::Schema& s, HeightSwitchOptions& o) {
  s.text("priority", o.priority,
         "Height sources in order of preference, comma-separated (vision, laser, sonar; any "
         "subset): the first healthy one is used");
  s.duration("healthy_after", o.healthy_after_us, 0, 60 * kUsPerSecond,
             "A source is healthy once valid this long without a gap");
  s.duration("min_dwell", o.min_dwell_us, 0, 600 * kUsPerSecond,
             "A valid active source is kept at least this long before a preferred one takes "
             "over (hysteresis); an invalid one is left at once");
  s.flag("blend", o.blend,
         "Blend the healthy sources that agree with the active one by inverse variance");
  s.number("blend_max_difference", o.blend_max_difference_m, Dimension::kLength, 0, 10,
           "Sources further apart than this are not blended (the active one alone is used)");
  s.number("handover_max_difference", o.handover_max_difference_m, Dimension::kLength, 0, 100,
           "A preferred source takes over from a valid active one only when they agree this "
           "closely (an invalid active one is left whatever the next one says)");
  s.require(!parse_priority(o.priority).empty(),
            "priority must list vision, laser and/or sonar, each at most once");
}

HeightSourceSwitch::HeightSourceSwitch(const HeightSwitchOptions& options)
    : options_(options), priority_(parse_priority(options.priority)) {}

void HeightSourceSwitch::reset() {
  active_ = HeightSource::kNone;
  for (auto& v : valid_since_us_) v.reset();
}

bool HeightSourceSwitch::healthy(HeightSource s, TimeUs t_us) const {
  const auto& since = valid_since_us_[static_cast<int>(s)];
  return since && t_us - *since >= options_.healthy_after_us;
}

HeightChoice HeightSourceSwitch::step(TimeUs t_us, const HeightReadings& readings) {
  for (HeightSource s : {HeightSource::kVision, HeightSource::kSonar, HeightSource::kLaser}) {
    auto& since = valid_since_us_[static_cast<int>(s)];
    if (!readings.of(s).valid) {
      since.reset();
    } else if (!since) {
      since = t_us;
    }
  }
  const HeightSource before = active_;
  const bool active_valid = active_ != HeightSource::kNone && readings.of(active_).valid;
  const bool may_upgrade = active_valid && t_us - active_since_us_ >= options_.min_dwell_us;
  HeightSource refused = HeightSource::kNone;
  if (!active_valid || may_upgrade) {
    HeightSource next = active_valid ? active_ : HeightSource::kNone;
    for (HeightSource s : priority_) {
      if (s == active_ && active_valid) break;  // nothing preferred over it is healthy
      if (!healthy(s, t_us)) continue;
      if (active_valid && std::abs(readings.of(s).height_m - readings.of(active_).height_m) >
                              options_.handover_max_difference_m) {
        if (refused == HeightSource::kNone) refused = s;
        continue;  // contradicts the source in use: not yet
      }
      next = s;
      break;
    }
    if (next == HeightSource::kNone) {  // nothing healthy: any valid source, by priority
      for (HeightSource s : priority_) {
        if (readings.of(s).valid) {
          next = s;
          break;
        }
      }
    }
    if (next != active_) {
      active_ = next;
      active_since_us_ = t_us;
    }
  }
  HeightChoice out;
  out.active = active_;
  out.switched = active_ != before;
  if (!out.switched) out.refused = refused;
  if (active_ == HeightSource::kNone) return out;
  const HeightReading& a = readings.of(active_);
  out.valid = true;
  out.height_m = a.height_m;
  out.sigma_m = a.sigma_m;
  out.rate_m_s = a.rate_m_s;
  out.rate_known = a.rate_known;
  out.blended_count = 1;
  if (!options_.blend) return out;
  double w_sum = 0.0, h_sum = 0.0;
  for (HeightSource s : priority_) {
    const HeightReading& r = readings.of(s);
    const bool usable =
        s == active_ || (healthy(s, t_us) && r.valid &&
                         std::abs(r.height_m - a.height_m) <= options_.blend_max_difference_m);
    if (!usable || r.sigma_m <= 0) continue;
    const double w = 1.0 / (r.sigma_m * r.sigma_m);
    w_sum += w;
    h_sum += w * r.height_m;
    if (s != active_) ++out.blended_count;
  }
  if (out.blended_count > 1) {
    out.blended = true;
    out.height_m = h_sum / w_sum;
    out.sigma_m = std::sqrt(1.0 / w_sum);
  }
  return out;
}

void describe(config::Schema& s, TerrainPidOptions& o) {
  s.number("kp", o.kp, Dimension::kRatio, 0, 20, "Climb rate per metre of height error (1/s)");
  s.number("ki", o.ki, Dimension::kRatio, 0, 20, "Integral gain (1/s²)");
  s.number("kd", o.kd, Dimension::kRatio, 0, 20, "Gain on the height's rate (damping)");
  s.number("kff", o.kff, Dimension::kRatio, 0, 2,
           "Gain on the terrain's rise rate ahead (the look-ahead feed-forward)");
  s.number("integral_limit", o.integral_limit_m_s, Dimension::kSpeed, 0, 5,
           "The integral term's bound");
  s.number("max_climb_rate", o.max_climb_rate_m_s, Dimension::kSpeed, 0.05, 10,
           "Climb rate command bound");
  s.number("max_descent_rate", o.max_descent_rate_m_s, Dimension::kSpeed, 0.05, 10,
           "Descent rate command bound");
}

TerrainPidReport TerrainPid::step(double dt_s, double error_m, double height_rate_m_s,
                                  double terrain_rate_m_s) {
  TerrainPidReport r;
  r.error_m = error_m;
  r.p_m_s = options_.kp * error_m;
  r.d_m_s = -options_.kd * height_rate_m_s;
  r.ff_m_s = options_.kff * terrain_rate_m_s;
  const double lo = -options_.max_descent_rate_m_s, hi = options_.max_climb_rate_m_s;
  const double unclamped = r.p_m_s + integral_m_s_ + r.d_m_s + r.ff_m_s;
  const bool pushing_out = (unclamped >= hi && error_m > 0) || (unclamped <= lo && error_m < 0);
  if (dt_s > 0 && !pushing_out) {
    integral_m_s_ = std::clamp(integral_m_s_ + options_.ki * error_m * dt_s,
                               -options_.integral_limit_m_s, options_.integral_limit_m_s);
  }
  r.i_m_s = integral_m_s_;
  const double v = r.p_m_s + r.i_m_s + r.d_m_s + r.ff_m_s;
  r.v_up_m_s = std::clamp(v, lo, hi);
  r.saturated = r.v_up_m_s != v;
  return r;
}

void describe(config::Schema& s, TerrainFollowingOptions& o) {
  s.number("lookahead", o.lookahead_s, Dimension::kRatio, 0, 10,
           "Seconds ahead at ground speed where the terrain's rise is read for the feed-forward "
           "(0: none)");
  s.number("clearance_lookahead", o.clearance_lookahead_s, Dimension::kRatio, 0, 30,
           "Seconds ahead at ground speed over which the highest terrain raises the height "
           "target to pass it min_height above (0: none)");
  s.number("acceptance_radius", o.acceptance_radius_m, Dimension::kLength, 0.05, 50,
           "A waypoint is reached within this distance");
  s.number("carrot_lead", o.carrot_lead_m, Dimension::kLength, 0.1, 50,
           "The point followed on a leg is at most this far ahead of the vehicle");
  s.number("fc_vertical_gain", o.fc_vertical_gain, Dimension::kRatio, 0.1, 10,
           "The flight controller's vertical position gain (PX4 MPC_Z_P, ArduPilot PSC_POSZ_P): "
           "the climb rate command is sent as a z setpoint rate/gain away");
  s.duration("height_timeout", o.height_timeout_us, 0, 60 * kUsPerSecond,
             "No valid height source for this long: hold where the vehicle is");
  s.duration("height_abort", o.height_abort_us, 0, 600 * kUsPerSecond,
             "... and for this long: abort (control handed back)");
  s.number("min_height", o.min_height_m, Dimension::kLength, 0.2, 100,
           "The height target is never below this");
  s.child("mission", "The waypoints flown", [&o](config::Schema& c) { describe(c, o.mission); });
  s.child("sources", "The height sources and the switch between them",
          [&o](config::Schema& c) { describe(c, o.sources); });
  s.child("pid", "The outer loop on the height above the terrain",
          [&o](config::Schema& c) { describe(c, o.pid); });
  s.require(o.height_timeout_us <= o.height_abort_us,
            "height_timeout must not exceed height_abort");
}

}  // namespace vtol
