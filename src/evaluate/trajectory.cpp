#include "vtolpilot/evaluate/trajectory.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <string_view>

#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/core/geodetic.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/core/rotation.hpp"
#include "vtolpilot/link/mavlink_messages.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace vtol::evaluate {

namespace {

namespace fs = std::filesystem;
constexpr double kDegToRad = M_PI / 180.0;

Error bad(const std::string& where, const std::string& what) {
  return make_error(ErrorCode::kInvalidArgument, where + ": " + what);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::optional<double> number(std::string_view s) {
  s = trim(s);
  if (s.empty()) return std::nullopt;
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

// One CSV row's fields; a field in double quotes may hold commas and "" for a quote.
std::vector<std::string> split_row(std::string_view row) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < row.size(); ++i) {
    const char c = row[i];
    if (quoted) {
      if (c == '"' && i + 1 < row.size() && row[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

Eigen::Quaterniond from_euler(double roll_rad, double pitch_rad, double yaw_rad) {
  return Eigen::Quaterniond(rotation_ned_body(roll_rad, pitch_rad, yaw_rad));
}

Eigen::Quaterniond from_wxyz(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z).normalized();
}

// Lines of a text, numbered from 1, without their line ends.
template <typename OnLine>
Status for_each_line(std::string_view text, OnLine&& on_line) {
  std::string_view rest = text;
  int line_no = 0;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    Status s = on_line(line_no, line);
    if (!s) return s;
  }
  return {};
}

Expected<Trajectory> read_tum(const std::string& path, std::string_view text) {
  Trajectory t;
  t.has_orientation = true;
  Status s = for_each_line(text, [&](int n, std::string_view line) -> Status {
    line = trim(line);
    if (line.empty() || line.front() == '#') return {};
    std::vector<double> v;
    std::size_t pos = 0;
    while (pos < line.size()) {
      while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t')) ++pos;
      std::size_t end = pos;
      while (end < line.size() && line[end] != ' ' && line[end] != '\t') ++end;
      if (end > pos) {
        const std::optional<double> x = number(line.substr(pos, end - pos));
        if (!x) return bad(path + ":" + std::to_string(n), "not a number");
        v.push_back(*x);
      }
      pos = end;
    }
    if (v.size() != 8) return bad(path + ":" + std::to_string(n), "TUM wants 8 numbers");
    t.poses.push_back({v[0], {v[1], v[2], v[3]}, from_wxyz(v[7], v[4], v[5], v[6])});
    return {};
  });
  if (!s) return s.error();
  return t;
}

Expected<Trajectory> read_euroc(const std::string& path, std::string_view text) {
  Trajectory t;
  t.has_orientation = true;
  Status s = for_each_line(text, [&](int n, std::string_view line) -> Status {
    line = trim(line);
    if (line.empty() || line.front() == '#') return {};
    const std::vector<std::string> f = split_row(line);
    if (f.size() < 8) return bad(path + ":" + std::to_string(n), "EuRoC wants 8 columns or more");
    std::int64_t t_ns = 0;
    if (!csv::parse_int(trim(f[0]), t_ns)) {
      return bad(path + ":" + std::to_string(n), "the time is not an integer of nanoseconds");
    }
    double v[7];
    for (int i = 0; i < 7; ++i) {
      const std::optional<double> x = number(f[static_cast<std::size_t>(i) + 1]);
      if (!x) return bad(path + ":" + std::to_string(n), "not a number");
      v[i] = *x;
    }
    t.poses.push_back(
        {static_cast<double>(t_ns) * 1e-9, {v[0], v[1], v[2]}, from_wxyz(v[3], v[4], v[5], v[6])});
    return {};
  });
  if (!s) return s.error();
  return t;
}

// A CSV read by column names: the header's, then each row as name → field.
Status for_each_named_row(
    std::string_view text,
    const std::function<Status(int, const std::map<std::string, std::string>&)>& on_row,
    std::vector<std::string>* header_out) {
  std::vector<std::string> header;
  return for_each_line(text, [&](int n, std::string_view line) -> Status {
    if (trim(line).empty()) return {};
    std::vector<std::string> f = split_row(line);
    for (std::string& field : f) field = std::string(trim(field));
    if (header.empty()) {
      header = f;
      if (header_out) *header_out = header;
      return {};
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    return on_row(n, row);
  });
}

Expected<Trajectory> read_csv(const std::string& path, std::string_view text,
                              const std::string& select) {
  std::map<std::string, std::string> map;
  for (const std::string_view item : csv::split(select)) {
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos)
      return bad("--select", "'" + std::string(item) + "' is not key=column");
    map[std::string(trim(item.substr(0, eq)))] = std::string(trim(item.substr(eq + 1)));
  }
  double t_scale = 1.0;
  if (map.count("t_scale")) {
    const std::optional<double> x = number(map["t_scale"]);
    if (!x || *x <= 0) return bad("--select", "t_scale must be a positive number");
    t_scale = *x;
    map.erase("t_scale");
  }
  for (const char* key : {"t", "x", "y"}) {
    if (!map.count(key))
      return bad("--select", std::string("no column for ") + key + " (t=,x=,y= are needed)");
  }
  const bool quaternion = map.count("qw") != 0;
  const bool euler = map.count("yaw") != 0;
  Trajectory t;
  t.has_orientation = quaternion || euler;
  std::vector<std::string> header;
  Status s = for_each_named_row(
      text,
      [&](int n, const std::map<std::string, std::string>& row) -> Status {
        auto get = [&](const char* key, double fallback) -> std::optional<double> {
          const auto m = map.find(key);
          if (m == map.end()) return fallback;
          const auto f = row.find(m->second);
          if (f == row.end()) return std::nullopt;
          return number(f->second);
        };
        const std::optional<double> tt = get("t", 0), x = get("x", 0), y = get("y", 0),
                                    z = get("z", 0);
        if (!tt || !x || !y || !z) return {};  // a row without the numbers: skipped
        PoseSample p{*tt * t_scale, {*x, *y, *z}, Eigen::Quaterniond::Identity()};
        if (quaternion) {
          const auto w = get("qw", 1), qx = get("qx", 0), qy = get("qy", 0), qz = get("qz", 0);
          if (!w || !qx || !qy || !qz) return bad(path + ":" + std::to_string(n), "no quaternion");
          p.q = from_wxyz(*w, *qx, *qy, *qz);
        } else if (euler) {
          const auto r = get("roll", 0), pi = get("pitch", 0), ya = get("yaw", 0);
          if (!r || !pi || !ya) return bad(path + ":" + std::to_string(n), "no attitude");
          p.q = from_euler(*r * kDegToRad, *pi * kDegToRad, *ya * kDegToRad);
        }
        t.poses.push_back(p);
        return {};
      },
      &header);
  if (!s) return s.error();
  for (const auto& [key, column] : map) {
    if (std::find(header.begin(), header.end(), column) == header.end()) {
      return bad(path, "no column '" + column + "' (for " + key + ")");
    }
  }
  return t;
}

Expected<Trajectory> read_tlog(const TrajectorySource& src) {
  using namespace mavlink;
  Expected<TlogReader> reader = TlogReader::open(src.path);
  if (!reader) return reader.error();
  const std::string& m = src.select;
  if (m != "LOCAL_POSITION_NED" && m != "ODOMETRY" && m != "VISION_POSITION_ESTIMATE" &&
      m != "ATT_POS_MOCAP" && m != "HIL_STATE_QUATERNION") {
    return bad("--select",
               "tlog takes LOCAL_POSITION_NED, ODOMETRY, VISION_POSITION_ESTIMATE, "
               "ATT_POS_MOCAP or HIL_STATE_QUATERNION, not '" +
                   m + "'");
  }
  const bool own_time = src.time == "message";
  if (!own_time && src.time != "record") return bad("--time", "record or message");
  Trajectory t;
  t.has_orientation = m != "LOCAL_POSITION_NED";
  std::optional<GeodeticOrigin> origin;
  while (const std::optional<TlogRecord> r = reader->next()) {
    const Frame& f = r->frame;
    if (src.sysid != 0 && f.system_id != src.sysid) continue;
    PoseSample p;
    double t_msg_s = 0.0;
    if (const auto lp = unpack<LocalPositionNed>(f); lp && m == "LOCAL_POSITION_NED") {
      p.p_m = {lp->x_m, lp->y_m, lp->z_m};
      t_msg_s = lp->time_boot_ms * 1e-3;
    } else if (const auto od = unpack<Odometry>(f); od && m == "ODOMETRY") {
      p.p_m = {od->x_m, od->y_m, od->z_m};
      p.q = from_wxyz(od->q[0], od->q[1], od->q[2], od->q[3]);
      t_msg_s = od->time_usec * 1e-6;
    } else if (const auto vp = unpack<VisionPositionEstimate>(f);
               vp && m == "VISION_POSITION_ESTIMATE") {
      p.p_m = {vp->x_m, vp->y_m, vp->z_m};
      p.q = from_euler(vp->roll_rad, vp->pitch_rad, vp->yaw_rad);
      t_msg_s = vp->usec * 1e-6;
    } else if (const auto mc = unpack<AttPosMocap>(f); mc && m == "ATT_POS_MOCAP") {
      p.p_m = {mc->x_m, mc->y_m, mc->z_m};
      p.q = from_wxyz(mc->q[0], mc->q[1], mc->q[2], mc->q[3]);
      t_msg_s = mc->time_usec * 1e-6;
    } else if (const auto hs = unpack<HilStateQuaternion>(f); hs && m == "HIL_STATE_QUATERNION") {
      const double lat = hs->lat_1e7deg * 1e-7, lon = hs->lon_1e7deg * 1e-7;
      const double alt = hs->alt_mm * 1e-3;
      if (!origin) origin = GeodeticOrigin{lat, lon, alt};
      p.p_m = local_ned_m(*origin, lat, lon, alt);
      const auto& q = hs->attitude_quaternion;
      p.q = from_wxyz(q[0], q[1], q[2], q[3]);
      t_msg_s = hs->time_usec * 1e-6;
    } else {
      continue;
    }
    if (!p.p_m.allFinite()) continue;
    p.t_s = own_time ? t_msg_s : r->t_epoch_us * 1e-6;
    t.poses.push_back(p);
  }
  if (reader->error()) return *reader->error();
  return t;
}

Expected<Trajectory> read_decisions(const std::string& path, std::string_view text,
                                    const std::string& what) {
  if (what != "pad" && what != "height" && what != "pose") {
    return bad("--select", "decisions take pad, height or pose, not '" + what + "'");
  }
  Trajectory t;
  t.has_orientation = what == "pose";
  Status s = for_each_line(text, [&](int n, std::string_view line) -> Status {
    if (trim(line).empty()) return {};
    Expected<JsonValue> j = parse_json(line);
    if (!j) return bad(path + ":" + std::to_string(n), j.error().message);
    const std::optional<double> t_us = j->get("t_us") ? j->get("t_us")->as_number() : std::nullopt;
    const JsonValue* flight = j->get("flight");
    if (!t_us || !flight) return {};
    const JsonValue* pos_v = flight->get("pos");
    const std::optional<std::vector<double>> pos = pos_v ? pos_v->as_numbers(3) : std::nullopt;
    PoseSample p;
    p.t_s = *t_us * 1e-6;
    if (what == "pad") {
      const JsonValue* ne_v = flight->path({"pad", "ne"});
      const std::optional<std::vector<double>> ne = ne_v ? ne_v->as_numbers(2) : std::nullopt;
      if (!pos || !ne) return {};
      p.p_m = {(*pos)[0] - (*ne)[0], (*pos)[1] - (*ne)[1], 0.0};
    } else if (what == "height") {
      const JsonValue* h = flight->get("h");
      const JsonValue* valid = flight->get("h_valid");
      if (!h || !h->as_number() || !valid || valid->as_bool() != true) return {};
      p.p_m = {0.0, 0.0, *h->as_number()};
    } else {
      const JsonValue* att_v = flight->get("att_deg");
      const std::optional<std::vector<double>> att = att_v ? att_v->as_numbers(3) : std::nullopt;
      if (!pos || !att) return {};
      p.p_m = {(*pos)[0], (*pos)[1], (*pos)[2]};
      p.q = from_euler((*att)[0] * kDegToRad, (*att)[1] * kDegToRad, (*att)[2] * kDegToRad);
    }
    t.poses.push_back(p);
    return {};
  });
  if (!s) return s.error();
  return t;
}

Expected<Trajectory> read_sim(const std::string& path, std::string_view text,
                              const std::string& what) {
  if (what != "pose" && what != "pad" && what != "pad-est" && what != "height" &&
      what != "height-est" && what != "terrain" && what != "terrain-est") {
    return bad("--select",
               "sim takes pose, pad, pad-est, height, height-est, terrain or terrain-est, not '" +
                   what + "'");
  }
  Trajectory t;
  t.has_orientation = what == "pose";
  std::vector<std::string> header;
  Status s = for_each_named_row(
      text,
      [&](int, const std::map<std::string, std::string>& row) -> Status {
        auto get = [&row](const char* key) -> std::optional<double> {
          const auto f = row.find(key);
          return f == row.end() ? std::nullopt : number(f->second);
        };
        // The loop's clock when the file has it (so that decisions.jsonl associates exactly).
        const std::optional<double> t_loop_us = get("t_loop_us");
        const std::optional<double> t_s =
            t_loop_us ? std::optional<double>(*t_loop_us * 1e-6) : get("t_s");
        if (!t_s) return {};
        PoseSample p;
        p.t_s = *t_s;
        if (what == "pose") {
          const auto n = get("north_m"), e = get("east_m"), d = get("down_m");
          const auto r = get("roll_deg"), pi = get("pitch_deg"), y = get("yaw_deg");
          if (!n || !e || !d || !r || !pi || !y) return {};
          p.p_m = {*n, *e, *d};
          p.q = from_euler(*r * kDegToRad, *pi * kDegToRad, *y * kDegToRad);
        } else if (what == "pad") {
          const auto n = get("north_m"), e = get("east_m");
          const auto pn = get("pad_north_m"), pe = get("pad_east_m");
          if (!n || !e || !pn || !pe) return {};
          p.p_m = {*n - *pn, *e - *pe, 0.0};
        } else if (what == "pad-est") {
          const auto n = get("rel_est_north_m"), e = get("rel_est_east_m");
          if (!n || !e) return {};
          p.p_m = {*n, *e, 0.0};
        } else if (what == "terrain" || what == "terrain-est") {
          // A height above the terrain placed at the true north/east: the error is the height's
          // alone, and the area map and the speed bins are over the ground flown.
          const auto n = get("north_m"), e = get("east_m");
          const auto h = get(what == "terrain" ? "height_m" : "terrain_est_m");
          if (!n || !e || !h) return {};
          p.p_m = {*n, *e, *h};
        } else {
          const auto h = get(what == "height" ? "height_m" : "height_est_m");
          if (!h) return {};
          p.p_m = {0.0, 0.0, *h};
        }
        t.poses.push_back(p);
        return {};
      },
      &header);
  if (!s) return s.error();
  if (std::find(header.begin(), header.end(), "north_m") == header.end()) {
    return bad(path, "not a simulator trajectory (no north_m column)");
  }
  return t;
}

std::string format_from_name(const std::string& path) {
  const fs::path p(path);
  const std::string name = p.filename().string();
  if (fs::is_directory(p) || name == "decisions.jsonl") return "decisions";
  if (p.extension() == ".tlog") return "tlog";
  if (name.rfind("run_", 0) == 0 && p.extension() == ".csv") return "sim";
  if (p.extension() == ".txt" || p.extension() == ".tum") return "tum";
  return "";
}

}  // namespace

void sort_by_time(Trajectory& trajectory) {
  auto& poses = trajectory.poses;
  std::stable_sort(poses.begin(), poses.end(),
                   [](const PoseSample& a, const PoseSample& b) { return a.t_s < b.t_s; });
  poses.erase(std::unique(poses.begin(), poses.end(),
                          [](const PoseSample& a, const PoseSample& b) { return a.t_s == b.t_s; }),
              poses.end());
}

namespace {

// The format named, or guessed from the file name.
std::string format_of(const TrajectorySource& source) {
  return source.format.empty() ? format_from_name(source.path) : source.format;
}

// A text format's reader over the file's text (path names it in messages).
Expected<Trajectory> read_text(const TrajectorySource& source, const std::string& format,
                               const std::string& path, std::string_view text) {
  if (format == "tum") return read_tum(path, text);
  if (format == "euroc") return read_euroc(path, text);
  if (format == "csv") return read_csv(path, text, source.select);
  if (format == "decisions") {
    return read_decisions(path, text, source.select.empty() ? "pad" : source.select);
  }
  if (format == "sim") return read_sim(path, text, source.select.empty() ? "pose" : source.select);
  if (format.empty()) {
    return bad(source.path, "say its format (tum, euroc, csv, tlog, decisions, sim)");
  }
  return bad("--format", "unknown format '" + format + "'");
}

// Every reader's last step: the name, time order, and at least one pose.
Expected<Trajectory> finish(const TrajectorySource& source, Expected<Trajectory> t) {
  if (!t) return t;
  t->name = source.path + (source.select.empty() ? "" : " (" + source.select + ")");
  sort_by_time(*t);
  if (t->poses.empty()) return bad(source.path, "no poses of that kind in it");
  return t;
}

}  // namespace

Expected<Trajectory> read_trajectory(const TrajectorySource& source) {
  const std::string format = format_of(source);
  if (format == "tlog") return finish(source, read_tlog(source));
  // The text formats: the file's text through the same parser as parse_trajectory.
  const std::string path = format == "decisions" && fs::is_directory(source.path)
                               ? (fs::path(source.path) / "decisions.jsonl").string()
                               : source.path;
  const bool known = format == "tum" || format == "euroc" || format == "csv" ||
                     format == "decisions" || format == "sim";
  if (!known) return read_text(source, format, path, {});
  const Expected<std::string> text = csv::read_file(path);
  if (!text) return text.error();
  return finish(source, read_text(source, format, path, *text));
}

Expected<Trajectory> parse_trajectory(const TrajectorySource& source, const std::string& text) {
  const std::string format = format_of(source);
  if (format == "tlog") {
    return bad(source.path, "a tlog is binary: read it from its file (read_trajectory)");
  }
  return finish(source, read_text(source, format, source.path, text));
}

std::string to_tum(const Trajectory& trajectory) {
  std::string out = "# t x y z qx qy qz qw (" + trajectory.name + ")\n";
  char line[256];
  for (const PoseSample& p : trajectory.poses) {
    std::snprintf(line, sizeof line, "%.9f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", p.t_s, p.p_m.x(),
                  p.p_m.y(), p.p_m.z(), p.q.x(), p.q.y(), p.q.z(), p.q.w());
    out += line;
  }
  return out;
}

Status write_tum(const std::string& path, const Trajectory& trajectory) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return make_error(ErrorCode::kIo, "cannot write " + path);
  out << to_tum(trajectory);
  out.close();
  if (!out) return make_error(ErrorCode::kIo, "cannot write " + path);
  return {};
}

}  // namespace vtol::evaluate
