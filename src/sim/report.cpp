#include "vtolpilot/sim/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <system_error>

#include "report_draw.hpp"

namespace vtol {

namespace {

using report_draw::format;
using report_draw::plural;

constexpr double kRadToDeg = 180.0 / M_PI;

JsonObject stats_json(const Stats& s) {
  JsonObject o;
  o.field("n", static_cast<std::uint64_t>(s.n));
  if (s.n == 0) {
    o.null_field("mean").null_field("p95").null_field("max");
  } else {
    o.field("mean", s.mean).field("p95", s.p95).field("max", s.max);
  }
  return o;
}

JsonObject& optional_field(JsonObject& o, const char* key, const std::optional<double>& value) {
  return value ? o.field(key, *value) : o.null_field(key);
}

// --- CSV -------------------------------------------------------------------------------------

std::string csv_number(double value) {
  return std::isfinite(value) ? json_number(value) : "nan";
}

std::string csv_text(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}
}  // namespace

const char* to_string(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kLanded:
      return "landed";
    case RunOutcome::kReached:
      return "reached";
    case RunOutcome::kAbortedSafely:
      return "aborted_safely";
    case RunOutcome::kUnsafe:
      break;
  }
  return "unsafe";
}

const char* to_string(ExpectedOutcome expected) {
  switch (expected) {
    case ExpectedOutcome::kSuccess:
      return "success";
    case ExpectedOutcome::kAbort:
      return "abort";
    case ExpectedOutcome::kSafe:
      break;
  }
  return "safe";
}

bool meets(RunOutcome outcome, ExpectedOutcome expected) {
  if (outcome == RunOutcome::kUnsafe) return false;
  const bool succeeded = outcome == RunOutcome::kLanded || outcome == RunOutcome::kReached;
  switch (expected) {
    case ExpectedOutcome::kSuccess:
      return succeeded;
    case ExpectedOutcome::kAbort:
      return outcome == RunOutcome::kAbortedSafely;
    case ExpectedOutcome::kSafe:
      break;
  }
  return true;
}

Stats stats_of(std::vector<double> values) {
  Stats s;
  s.n = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(s.n);
  const std::size_t rank = (95 * s.n + 99) / 100;  // ceil(0.95·n) without rounding error
  s.p95 = values[rank - 1];
  s.max = values.back();
  return s;
}

void SourceFractions::add(const SourceFractions& o) {
  vision += o.vision;
  sonar += o.sonar;
  laser += o.laser;
  none += o.none;
  vision_valid += o.vision_valid;
}

void SourceFractions::average(double n) {
  for (double* f : {&vision, &sonar, &laser, &none, &vision_valid}) *f /= n;
}

JsonObject& add_fields(JsonObject& o, const SourceFractions& f) {
  return o.field("vision", f.vision)
      .field("sonar", f.sonar)
      .field("laser", f.laser)
      .field("none", f.none)
      .field("vision_valid", f.vision_valid);
}

void WallTimeSplit::add(const WallTimeSplit& o) {
  setup_s += o.setup_s;
  camera_s += o.camera_s;
  vision_s += o.vision_s;
  record_s += o.record_s;
  rest_s += o.rest_s;
}

namespace {
JsonObject wall_json(const WallTimeSplit& w) {
  JsonObject j;
  j.field("setup", w.setup_s)
      .field("camera", w.camera_s)
      .field("vision", w.vision_s)
      .field("record", w.record_s)
      .field("rest", w.rest_s);
  return j;
}
}  // namespace

SimSummary summarise(const std::string& scenario, std::uint64_t seed,
                     const std::vector<RunResult>& runs) {
  SimSummary s;
  s.scenario = scenario;
  s.seed = seed;
  s.runs = static_cast<int>(runs.size());
  if (!runs.empty()) s.expected = runs.front().expected;
  std::vector<double> errors, drifts, times, follow_rms, follow_max;
  double sim_s = 0, wall_s = 0;
  for (const RunResult& r : runs) {
    if (r.follow && r.follow->ticks > 0) {
      const FollowFigures& f = *r.follow;
      follow_rms.push_back(f.error_rms_m);
      follow_max.push_back(f.error_max_m);
      s.follow_min_clearance_m = s.followed == 0
                                     ? f.min_clearance_m
                                     : std::min(s.follow_min_clearance_m, f.min_clearance_m);
      ++s.followed;
      s.sources.add(f.sources);
    }
    s.unexpected += !r.as_expected;
    switch (r.outcome) {
      case RunOutcome::kLanded:
        ++s.landed;
        if (r.touchdown_error_m) errors.push_back(*r.touchdown_error_m);
        break;
      case RunOutcome::kReached:
        ++s.reached;
        if (r.final_drift_m) drifts.push_back(*r.final_drift_m);
        break;
      case RunOutcome::kAbortedSafely:
        ++s.aborted_safely;
        break;
      case RunOutcome::kUnsafe:
        ++s.unsafe;
        break;
    }
    const bool succeeded = r.outcome == RunOutcome::kLanded || r.outcome == RunOutcome::kReached;
    if (succeeded && r.time_to_land_s) times.push_back(*r.time_to_land_s);
    s.max_roll_deg = std::max(s.max_roll_deg, r.max_roll_deg);
    s.max_pitch_deg = std::max(s.max_pitch_deg, r.max_pitch_deg);
    s.max_tilt_deg = std::max(s.max_tilt_deg, r.max_tilt_deg);
    s.retries_total += r.retries;
    s.retries_max = std::max(s.retries_max, r.retries);
    sim_s += r.sim_time_s;
    wall_s += r.wall_time_s;
    s.wall.add(r.wall);
  }
  s.sim_time_s = sim_s;
  s.touchdown_error_m = stats_of(std::move(errors));
  s.final_drift_m = stats_of(std::move(drifts));
  s.time_to_land_s = stats_of(std::move(times));
  s.follow_rms_m = stats_of(std::move(follow_rms));
  s.follow_max_m = stats_of(std::move(follow_max));
  if (s.followed > 0) s.sources.average(s.followed);
  s.real_time_factor = wall_s > 0 ? sim_s / wall_s : 0.0;
  return s;
}

JsonObject to_json(const SimSummary& s) {
  JsonObject o;
  o.field("scenario", s.scenario)
      .field("seed", s.seed)
      .field("runs", s.runs)
      .field("landed", s.landed)
      .field("reached", s.reached)
      .field("aborted_safely", s.aborted_safely)
      .field("unsafe", s.unsafe)
      .field("expected", to_string(s.expected))
      .field("unexpected", s.unexpected)
      .field("touchdown_error_m", stats_json(s.touchdown_error_m))
      .field("final_drift_m", stats_json(s.final_drift_m))
      .field("time_to_land_s", stats_json(s.time_to_land_s))
      .field("max_roll_deg", s.max_roll_deg)
      .field("max_pitch_deg", s.max_pitch_deg)
      .field("max_tilt_deg", s.max_tilt_deg)
      .field("retries", s.retries_total)
      .field("retries_max", s.retries_max)
      .field("wall_s", wall_json(s.wall));
  if (s.followed > 0) {
    JsonObject f;
    f.field("runs", s.followed)
        .field("rms_m", stats_json(s.follow_rms_m))
        .field("max_m", stats_json(s.follow_max_m))
        .field("min_clearance_m", s.follow_min_clearance_m);
    add_fields(f, s.sources);
    o.field("follow", f);
  }
  return s.real_time_factor > 0 ? o.field("real_time_factor", s.real_time_factor)
                                : o.null_field("real_time_factor");
}

JsonObject to_json(const RunResult& r) {
  JsonObject o;
  o.field("index", r.index)
      .field("seed", r.seed)
      .field("scenario", r.scenario)
      .field("outcome", to_string(r.outcome))
      .field("expected", to_string(r.expected))
      .field("as_expected", r.as_expected)
      .field("reason", r.reason);
  optional_field(o, "touchdown_error_m", r.touchdown_error_m);
  optional_field(o, "final_drift_m", r.final_drift_m);
  optional_field(o, "time_to_land_s", r.time_to_land_s);
  o.field("max_tilt_deg", r.max_tilt_deg)
      .field("max_roll_deg", r.max_roll_deg)
      .field("max_pitch_deg", r.max_pitch_deg)
      .field("max_tilt_t_s", r.max_tilt_t_s)
      .field("max_tilt_state", r.max_tilt_state)
      .field("max_tilt_height_m", r.max_tilt_height_m)
      .field("retries", r.retries)
      .field("sim_time_s", r.sim_time_s)
      .field("wall_time_s", r.wall_time_s)
      .field("wall_s", wall_json(r.wall))
      .field("pad_ne_m", std::vector<double>{r.pad_ne_m.x(), r.pad_ne_m.y()})
      .field("samples", static_cast<std::uint64_t>(r.trajectory.size()));
  if (r.follow) {
    const FollowFigures& f = *r.follow;
    JsonObject j;
    j.field("ticks", f.ticks)
        .field("error_mean_m", f.error_mean_m)
        .field("error_rms_m", f.error_rms_m)
        .field("error_max_m", f.error_max_m)
        .field("min_clearance_m", f.min_clearance_m);
    add_fields(j, f.sources)
        .field("completed", f.completed)
        .field("touched_ground", f.touched_ground);
    o.field("follow", j);
  }
  return o;
}

std::string progress_line(const RunResult& r, int runs_total) {
  std::string line = "run " + std::to_string(r.index + 1) + "/" + std::to_string(runs_total) +
                     " seed " + std::to_string(r.seed) + ": ";
  switch (r.outcome) {
    case RunOutcome::kLanded:
      line += "landed";
      if (r.touchdown_error_m) line += format(" %.2f m", *r.touchdown_error_m);
      break;
    case RunOutcome::kReached:
      if (r.follow) {
        line += format("followed: height error rms %.3f m", r.follow->error_rms_m) +
                format(", max %.3f m", r.follow->error_max_m) +
                format(", clearance %.2f m", r.follow->min_clearance_m);
        line += format(" (vision %.0f%%)", 100 * r.follow->sources.vision);
        break;
      }
      line += "reached h1";
      if (r.final_drift_m) line += format(", drift %.2f m", *r.final_drift_m);
      break;
    case RunOutcome::kAbortedSafely:
      line += "aborted safely";
      break;
    case RunOutcome::kUnsafe:
      line += "UNSAFE";
      break;
  }
  const bool succeeded = r.outcome == RunOutcome::kLanded || r.outcome == RunOutcome::kReached;
  if (succeeded && r.time_to_land_s) line += format(" in %.1f s", *r.time_to_land_s);
  if (!succeeded && !r.reason.empty()) line += " (" + r.reason + ")";
  line += format(", max tilt %.1f°, ", r.max_tilt_deg) + plural(r.retries, "retry", "retries");
  if (r.outcome != RunOutcome::kUnsafe && !r.as_expected) {
    line += std::string(", NOT AS EXPECTED (") + to_string(r.expected) + ")";
  }
  return line;
}

std::string summary_text(const SimSummary& s) {
  std::string out = "scenario " + s.scenario + ", seed " + std::to_string(s.seed) + ", " +
                    plural(s.runs, "run", "runs") + ": ";
  if (s.landed > 0 || s.reached == 0) out += std::to_string(s.landed) + " landed, ";
  if (s.reached > 0) {
    out += std::to_string(s.reached) + (s.followed > 0 ? " completed, " : " reached h1, ");
  }
  out += std::to_string(s.aborted_safely) + " aborted safely, " + std::to_string(s.unsafe) +
         " unsafe; expected " + to_string(s.expected) + ", " + std::to_string(s.unexpected) +
         " not as expected\n";
  auto stats_line = [&out](const char* what, const Stats& st, const char* unit, const char* of) {
    if (st.n == 0) return;
    out += std::string(what) + ": mean " + format("%.3f", st.mean) + ", p95 " +
           format("%.3f", st.p95) + ", max " + format("%.3f", st.max) + " " + unit + " (" +
           std::to_string(st.n) + " " + of + ")\n";
  };
  stats_line("touchdown error", s.touchdown_error_m, "m", "landings");
  stats_line("take-off drift", s.final_drift_m, "m", "take-offs");
  stats_line("height above terrain error rms", s.follow_rms_m, "m", "runs following");
  stats_line("height above terrain error max", s.follow_max_m, "m", "runs following");
  if (s.followed > 0) {
    out += format("lowest clearance %.2f m", s.follow_min_clearance_m) +
           format("; ticks on vision %.1f%%", 100 * s.sources.vision) +
           format(", sonar %.1f%%", 100 * s.sources.sonar) +
           format(", laser %.1f%%", 100 * s.sources.laser) +
           format(", none %.1f%%", 100 * s.sources.none) +
           format("; vision map valid on %.1f%%\n", 100 * s.sources.vision_valid);
  }
  stats_line(s.reached > 0 && s.landed == 0 ? "time to h1" : "time to land", s.time_to_land_s, "s",
             "runs");
  out += format("max roll %.1f°", s.max_roll_deg) + format(", max pitch %.1f°", s.max_pitch_deg) +
         format(", max tilt %.1f°; ", s.max_tilt_deg) + "retries " +
         std::to_string(s.retries_total) + " in total, at most " + std::to_string(s.retries_max) +
         " in a run\n";
  out += s.real_time_factor > 0 ? format("real-time factor %.1f×\n", s.real_time_factor)
                                : std::string("real-time factor unknown (no wall time)\n");
  const WallTimeSplit& w = s.wall;
  if (s.real_time_factor > 0) {
    // Per second simulated: what a run of real time would cost, stage by stage.
    const double per = 1e3 / s.sim_time_s;
    out += format("wall ms per simulated s: setup %.0f", w.setup_s * per) +
           format(", camera %.0f", w.camera_s * per) + format(", vision %.0f", w.vision_s * per) +
           format(", record %.0f", w.record_s * per) + format(", rest %.0f\n", w.rest_s * per);
  }
  return out;
}

Status write_trajectory_csv(const std::string& path, const RunResult& run) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return make_error(ErrorCode::kIo, "cannot write " + path);
  out << kTrajectoryCsvHeader << '\n';
  std::string row;
  for (const TrajectorySample& s : run.trajectory) {
    row.clear();
    auto add = [&row](const std::string& field) {
      if (!row.empty() || field.empty()) row += ',';
      row += field;
    };
    // The first field (t_s) is never empty, so `add` puts commas between fields only.
    row = csv_number(s.t_s);
    for (int i = 0; i < 3; ++i) add(csv_number(s.p_ned_m[i]));
    for (int i = 0; i < 3; ++i) add(csv_number(s.v_ned_m_s[i]));
    add(csv_number(s.roll_rad * kRadToDeg));
    add(csv_number(s.pitch_rad * kRadToDeg));
    add(csv_number(s.yaw_rad * kRadToDeg));
    add(csv_number(s.height_m));
    add(s.height_est_m ? csv_number(*s.height_est_m) : std::string());
    add(csv_text(s.state));
    add(s.pad_seen ? "1" : "0");
    for (int i = 0; i < 3; ++i) {
      add(s.setpoint_ned_m ? csv_number((*s.setpoint_ned_m)[i]) : std::string());
    }
    for (int i = 0; i < 3; ++i) add(csv_number(s.wind_ned_m_s[i]));
    add(std::to_string(s.t_loop_us));
    for (int i = 0; i < 2; ++i) add(csv_number(run.pad_ne_m[i]));
    for (int i = 0; i < 2; ++i) {
      add(s.rel_est_ne_m ? csv_number((*s.rel_est_ne_m)[i]) : std::string());
    }
    add(csv_text(s.height_source));
    add(s.terrain_height_m ? csv_number(*s.terrain_height_m) : std::string());
    add(s.height_target_m ? csv_number(*s.height_target_m) : std::string());
    out << row << '\n';
  }
  out.close();
  if (!out) return make_error(ErrorCode::kIo, "cannot write " + path);
  return {};
}

}  // namespace vtol
