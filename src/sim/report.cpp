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

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vtol {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::string format(const char* fmt, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, value);
  return buf;
}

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

std::string plural(int count, const char* one, const char* many) {
  return std::to_string(count) + " " + (count == 1 ? one : many);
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

// --- Plot drawing ----------------------------------------------------------------------------

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kGrid(225, 225, 225),
    kAxisGrey(90, 90, 90);
const cv::Scalar kPadRed(40, 40, 200);  // as the renderer's pad
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar outcome_colour(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kLanded:
      return {200, 110, 20};  // blue
    case RunOutcome::kReached:
      return {60, 150, 30};  // green
    case RunOutcome::kAbortedSafely:
      return {0, 150, 240};  // orange
    case RunOutcome::kUnsafe:
      break;
  }
  return {150, 0, 150};  // purple
}

constexpr RunOutcome kOutcomes[] = {RunOutcome::kLanded, RunOutcome::kReached,
                                    RunOutcome::kAbortedSafely, RunOutcome::kUnsafe};

// 1, 2 or 5 × 10^k, about span/target_ticks.
double nice_step(double span, int target_ticks) {
  const double raw = std::max(span, 1e-9) / target_ticks;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  return (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * magnitude;
}

std::string tick_label(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(value) < step * 1e-6 ? 0.0 : value);
  return buf;
}

// Rounded to a pixel; far-off or non-finite points (a fly-away, a NaN) are pinned well outside
// the image so that the int conversion stays defined and drawing clips them.
cv::Point px(const cv::Point2d& p) {
  auto pixel = [](double v) {
    return static_cast<int>(std::lround(std::isfinite(v) ? std::clamp(v, -1e6, 1e6) : -1e6));
  };
  return {pixel(p.x), pixel(p.y)};
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45,
          const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

int text_width(const std::string& s, double scale = 0.45) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, 1, &baseline).width;
}

// Text on a white box, legible over bars and lines.
void boxed_text(cv::Mat& img, const std::string& s, cv::Point at, double scale,
                const cv::Scalar& colour) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(s, kFont, scale, 1, &baseline);
  cv::rectangle(img, cv::Rect(at.x - 2, at.y - size.height - 2, size.width + 4, size.height + 5),
                kWhite, cv::FILLED);
  text(img, s, at, scale, colour);
}

// Grid, ticks with labels, frame, axis labels and title around axes.area_px (min_y_step 1 keeps
// count ticks whole).
void draw_axes(cv::Mat& img, const PlotAxes& axes, const std::string& x_label,
               const std::string& y_label, const std::string& title, double min_y_step = 0) {
  const cv::Rect& a = axes.area_px;
  const double x_step = nice_step(axes.x_max - axes.x_min, 8);
  const double y_step = std::max(min_y_step, nice_step(axes.y_max - axes.y_min, 8));
  for (double x = std::ceil(axes.x_min / x_step) * x_step; x <= axes.x_max + 1e-9 * x_step;
       x += x_step) {
    const int u = px(axes.to_px(x, axes.y_min)).x;
    cv::line(img, {u, a.y}, {u, a.br().y}, kGrid);
    cv::line(img, {u, a.br().y}, {u, a.br().y + 5}, kAxisGrey);
    const std::string label = tick_label(x, x_step);
    text(img, label, {u - text_width(label) / 2, a.br().y + 20});
  }
  for (double y = std::ceil(axes.y_min / y_step) * y_step; y <= axes.y_max + 1e-9 * y_step;
       y += y_step) {
    const int v = px(axes.to_px(axes.x_min, y)).y;
    cv::line(img, {a.x, v}, {a.br().x, v}, kGrid);
    cv::line(img, {a.x - 5, v}, {a.x, v}, kAxisGrey);
    const std::string label = tick_label(y, y_step);
    text(img, label, {a.x - 8 - text_width(label), v + 5});
  }
  cv::rectangle(img, a, kAxisGrey);
  text(img, x_label, {a.x + a.width / 2 - text_width(x_label) / 2, a.br().y + 42}, 0.5);
  text(img, y_label, {8, a.y - 10}, 0.5);
  text(img, title, {a.x + a.width / 2 - text_width(title, 0.6) / 2, 26}, 0.6, kBlack, 1);
}

// A legend box at top_left; each entry draws its own key in a 24×14 px cell.
struct LegendEntry {
  std::string label;
  cv::Scalar colour;
  enum class Key { kLine, kDisc, kDot } key = Key::kLine;
};

void draw_legend(cv::Mat& img, cv::Point top_left, const std::vector<LegendEntry>& entries) {
  int width = 0;
  for (const LegendEntry& e : entries) width = std::max(width, text_width(e.label));
  const cv::Rect box(top_left.x, top_left.y, width + 50, 22 * static_cast<int>(entries.size()) + 8);
  cv::rectangle(img, box, kWhite, cv::FILLED);
  cv::rectangle(img, box, kAxisGrey);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const int v = box.y + 18 + 22 * static_cast<int>(i);
    const cv::Point key(box.x + 20, v - 5);
    switch (e.key) {
      case LegendEntry::Key::kLine:
        cv::line(img, key - cv::Point(12, 0), key + cv::Point(12, 0), e.colour, 2, cv::LINE_AA);
        break;
      case LegendEntry::Key::kDisc:
        cv::circle(img, key, 7, e.colour, cv::FILLED, cv::LINE_AA);
        break;
      case LegendEntry::Key::kDot:
        cv::circle(img, key, 4, e.colour, cv::FILLED, cv::LINE_AA);
        break;
    }
    text(img, e.label, {box.x + 40, v});
  }
}

void dashed_vline(cv::Mat& img, int u, int v_top, int v_bottom, const cv::Scalar& colour) {
  for (int v = v_top; v < v_bottom; v += 10) {
    cv::line(img, {u, v}, {u, std::min(v + 5, v_bottom)}, colour, 1);
  }
}

Status write_png(const std::string& path, const cv::Mat& img) {
  bool written = false;
  try {
    written = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kIo, "cannot write " + path + ": " + e.what());
  }
  if (!written) return make_error(ErrorCode::kIo, "cannot write " + path);
  return {};
}

std::vector<LegendEntry> outcome_legend(const std::vector<RunResult>& runs) {
  std::vector<LegendEntry> entries;
  for (const RunOutcome outcome : kOutcomes) {
    const auto count = std::count_if(runs.begin(), runs.end(),
                                     [&](const RunResult& r) { return r.outcome == outcome; });
    if (count == 0) continue;
    entries.push_back({std::string(to_string(outcome)) + " (" + std::to_string(count) + ")",
                       outcome_colour(outcome)});
  }
  return entries;
}

// Touchdown scatter at the scale of the targets: each run's end relative to its own pad, with
// the pad disc and the 0.1/0.2/0.3 m rings (invisible at the scale of the whole top view).
void draw_touchdown_inset(cv::Mat& img, const cv::Rect& area, const std::vector<RunResult>& runs,
                          double pad_radius_m) {
  // Unsafe runs too: where they ended matters most.
  auto shown = [](const RunResult& r) {
    return !r.trajectory.empty() &&
           (r.outcome == RunOutcome::kLanded || r.outcome == RunOutcome::kUnsafe);
  };
  double half_span_m = std::max(0.4, 1.1 * pad_radius_m);
  for (const RunResult& r : runs) {
    if (r.outcome == RunOutcome::kLanded && r.touchdown_error_m) {
      half_span_m = std::max(half_span_m, 1.15 * *r.touchdown_error_m);
    }
  }
  PlotAxes axes;
  axes.area_px = area;
  axes.x_min = axes.y_min = -half_span_m;
  axes.x_max = axes.y_max = half_span_m;
  cv::rectangle(img, area, kAxisGrey);
  text(img, "touchdowns, pad-relative", {area.x, area.y - 8}, 0.42);
  cv::Mat plot = img(area);
  const double px_per_m = area.width / (2 * half_span_m);
  const cv::Point centre = px(axes.to_px(0, 0)) - area.tl();
  if (pad_radius_m > 0) {
    cv::circle(plot, centre, static_cast<int>(std::lround(pad_radius_m * px_per_m)), kPadRed,
               cv::FILLED, cv::LINE_AA);
  }
  for (const double ring_m : {0.1, 0.2, 0.3}) {
    cv::circle(plot, centre, static_cast<int>(std::lround(ring_m * px_per_m)), kWhite, 1,
               cv::LINE_AA);
  }
  for (const RunResult& r : runs) {
    if (!shown(r)) continue;
    const Eigen::Vector2d d = r.trajectory.back().p_ned_m.head<2>() - r.pad_ne_m;
    const cv::Point at = px(axes.to_px(d.y(), d.x())) - area.tl();
    if (r.outcome == RunOutcome::kLanded) {
      cv::circle(plot, at, 3, outcome_colour(r.outcome), cv::FILLED, cv::LINE_AA);
    } else {
      cv::drawMarker(plot, at, outcome_colour(r.outcome), cv::MARKER_TILTED_CROSS, 9, 2);
    }
  }
  text(img, "rings 0.1/0.2/0.3 m, " + format("+/-%.2f m", half_span_m), {area.x, area.br().y + 16},
       0.38);
}

cv::Mat top_view(const std::vector<RunResult>& runs, double pad_radius_m) {
  cv::Mat img(kTopViewHeightPx, kTopViewWidthPx, CV_8UC3, kWhite);
  const PlotAxes axes = top_view_axes(runs, pad_radius_m);
  draw_axes(img, axes, "east [m]", "north [m]",
            "top view: " + plural(static_cast<int>(runs.size()), "run", "runs") + ", pad radius " +
                format("%.2f m", pad_radius_m));
  const double px_per_m = axes.area_px.width / (axes.x_max - axes.x_min);
  cv::Mat plot = img(axes.area_px);  // drawing through the view clips to the plot area
  const cv::Point origin = axes.area_px.tl();
  auto to_plot = [&](const Eigen::Vector2d& ne) { return px(axes.to_px(ne.y(), ne.x())) - origin; };
  if (pad_radius_m > 0) {
    for (const RunResult& r : runs) {
      cv::circle(plot, to_plot(r.pad_ne_m), static_cast<int>(std::lround(pad_radius_m * px_per_m)),
                 kPadRed, cv::FILLED, cv::LINE_AA);
    }
  }
  for (const RunResult& r : runs) {
    std::vector<cv::Point> line;
    line.reserve(r.trajectory.size());
    for (const TrajectorySample& s : r.trajectory) {
      line.push_back(to_plot(s.p_ned_m.head<2>()));
    }
    cv::polylines(plot, line, false, outcome_colour(r.outcome), 1, cv::LINE_AA);
  }
  // Run ends on top of all lines: where each run touched down, reached h1 or gave up.
  for (const RunResult& r : runs) {
    if (r.trajectory.empty()) continue;
    const cv::Point end = to_plot(r.trajectory.back().p_ned_m.head<2>());
    const cv::Scalar colour = outcome_colour(r.outcome);
    if (r.outcome == RunOutcome::kUnsafe || r.outcome == RunOutcome::kAbortedSafely) {
      cv::drawMarker(plot, end, colour, cv::MARKER_TILTED_CROSS, 9, 2, cv::LINE_AA);
    } else {
      cv::circle(plot, end, 3, colour, cv::FILLED, cv::LINE_AA);
    }
  }
  std::vector<LegendEntry> legend = outcome_legend(runs);
  legend.push_back({"pad", kPadRed, LegendEntry::Key::kDisc});
  legend.push_back({"dot: run end", kAxisGrey, LegendEntry::Key::kDot});
  draw_legend(img, {axes.area_px.br().x + 15, axes.area_px.y}, legend);
  const int below_legend = axes.area_px.y + 22 * static_cast<int>(legend.size()) + 8;
  text(img, "x = unsafe or", {axes.area_px.br().x + 15, below_legend + 22});
  text(img, "aborted end", {axes.area_px.br().x + 15, below_legend + 40});
  const int inset_side = img.cols - axes.area_px.br().x - 25;
  draw_touchdown_inset(
      img, cv::Rect(axes.area_px.br().x + 15, below_legend + 80, inset_side, inset_side), runs,
      pad_radius_m);
  return img;
}

cv::Mat height_plot(const std::vector<RunResult>& runs) {
  cv::Mat img(kHeightPlotHeightPx, kHeightPlotWidthPx, CV_8UC3, kWhite);
  double t_max = 1, h_max = 1;
  for (const RunResult& r : runs) {
    for (const TrajectorySample& s : r.trajectory) {
      t_max = std::max(t_max, s.t_s);
      h_max = std::max(h_max, s.height_m);
    }
  }
  PlotAxes axes;
  axes.area_px = cv::Rect(70, 45, 720, kHeightPlotHeightPx - 45 - 60);
  axes.x_max = t_max;
  axes.y_min = std::min(0.0, -0.02 * h_max);
  axes.y_max = 1.08 * h_max;
  draw_axes(img, axes, "time [s]", "true height [m]",
            "height: " + plural(static_cast<int>(runs.size()), "run", "runs"));
  cv::Mat plot = img(axes.area_px);
  const cv::Point origin = axes.area_px.tl();
  // State colours in order of first appearance; enough distinct ones for a flight's states.
  static const cv::Scalar kStateColours[] = {{0, 0, 0},     {0, 160, 0},   {255, 0, 0},
                                             {0, 140, 255}, {160, 0, 160}, {0, 200, 200},
                                             {120, 120, 0}, {90, 60, 140}};
  std::map<std::string, std::size_t> state_index;
  std::vector<LegendEntry> state_legend;
  auto state_colour = [&](const std::string& state) {
    const auto [it, added] = state_index.emplace(state, state_index.size());
    const cv::Scalar colour = kStateColours[it->second % std::size(kStateColours)];
    if (added) state_legend.push_back({state, colour, LegendEntry::Key::kDot});
    return colour;
  };
  for (const RunResult& r : runs) {
    std::vector<cv::Point> line;
    line.reserve(r.trajectory.size());
    for (const TrajectorySample& s : r.trajectory) {
      line.push_back(px(axes.to_px(s.t_s, s.height_m)) - origin);
    }
    cv::polylines(plot, line, false, outcome_colour(r.outcome), 1, cv::LINE_AA);
  }
  for (const RunResult& r : runs) {
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
      const TrajectorySample& s = r.trajectory[i];
      if (i > 0 && s.state == r.trajectory[i - 1].state) continue;
      cv::circle(plot, px(axes.to_px(s.t_s, s.height_m)) - origin, 4, state_colour(s.state),
                 cv::FILLED, cv::LINE_AA);
    }
  }
  std::vector<LegendEntry> legend = outcome_legend(runs);
  constexpr std::size_t kMaxStatesShown = 10;
  if (state_legend.size() > kMaxStatesShown) state_legend.resize(kMaxStatesShown);
  legend.insert(legend.end(), state_legend.begin(), state_legend.end());
  draw_legend(img, {axes.area_px.br().x + 15, axes.area_px.y}, legend);
  text(img, "dots: state entered", {axes.area_px.br().x + 15, axes.area_px.br().y + 20});
  return img;
}

cv::Mat error_histogram(const std::vector<RunResult>& runs) {
  cv::Mat img(kHistogramHeightPx, kHistogramWidthPx, CV_8UC3, kWhite);
  std::vector<double> values;
  for (const RunResult& r : runs) {
    if (r.outcome == RunOutcome::kLanded && r.touchdown_error_m)
      values.push_back(*r.touchdown_error_m);
  }
  bool drift = false;
  if (values.empty()) {
    for (const RunResult& r : runs) {
      if (r.outcome == RunOutcome::kReached && r.final_drift_m) values.push_back(*r.final_drift_m);
    }
    drift = !values.empty();
  }
  const Stats stats = stats_of(values);
  PlotAxes axes;
  axes.area_px = cv::Rect(70, 45, kHistogramWidthPx - 70 - 30, kHistogramHeightPx - 45 - 60);
  axes.x_max = std::max(0.35, 1.05 * stats.max);
  const double bin_m = nice_step(axes.x_max, 35);
  const auto bins = static_cast<std::size_t>(std::ceil(axes.x_max / bin_m));
  axes.x_max = static_cast<double>(bins) * bin_m;
  std::vector<int> counts(bins, 0);
  for (const double v : values) {
    const auto bin = static_cast<std::size_t>(std::max(0.0, v) / bin_m);
    ++counts[std::min(bin, bins - 1)];
  }
  const int count_max = counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end());
  axes.y_max = std::max(1.0, 1.1 * count_max);
  const std::string what = drift ? "take-off drift" : "touchdown error";
  draw_axes(
      img, axes, what + " [m]", "runs",
      what + ": n " + std::to_string(stats.n) +
          (stats.n == 0 ? " (no landings)"
                        : ", mean " + format("%.3f", stats.mean) + ", p95 " +
                              format("%.3f", stats.p95) + ", max " + format("%.3f m", stats.max)),
      1.0);
  for (std::size_t i = 0; i < bins; ++i) {
    if (counts[i] == 0) continue;
    const cv::Point a = px(axes.to_px(static_cast<double>(i) * bin_m, counts[i]));
    const cv::Point b = px(axes.to_px(static_cast<double>(i + 1) * bin_m, 0));
    cv::rectangle(img, cv::Rect(a, b), cv::Scalar(210, 150, 70), cv::FILLED);
    cv::rectangle(img, cv::Rect(a, b), cv::Scalar(140, 90, 30));
  }
  const int top = axes.area_px.y, bottom = axes.area_px.br().y;
  for (const double target_m : {0.10, 0.20, 0.30}) {
    const int u = px(axes.to_px(target_m, 0)).x;
    dashed_vline(img, u, top, bottom, kAxisGrey);
    boxed_text(img, format("%.2f m", target_m), {u + 4, bottom - 6}, 0.4, kAxisGrey);
  }
  if (stats.n > 0) {
    struct Mark {
      const char* name;
      double value;
      cv::Scalar colour;
    };
    const Mark marks[] = {{"mean", stats.mean, {0, 150, 0}},
                          {"p95", stats.p95, {0, 130, 255}},
                          {"max", stats.max, {150, 0, 150}}};
    for (std::size_t i = 0; i < std::size(marks); ++i) {
      const int u = px(axes.to_px(marks[i].value, 0)).x;
      cv::line(img, {u, top}, {u, bottom}, marks[i].colour, 2);
      text(img, marks[i].name, {u + 4, top + 16 + 16 * static_cast<int>(i)}, 0.45, marks[i].colour);
    }
  }
  return img;
}

cv::Scalar overlay_colour(bool good) {
  return good ? cv::Scalar(80, 255, 80) : cv::Scalar(60, 200, 255);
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

SimSummary summarise(const std::string& scenario, std::uint64_t seed,
                     const std::vector<RunResult>& runs) {
  SimSummary s;
  s.scenario = scenario;
  s.seed = seed;
  s.runs = static_cast<int>(runs.size());
  std::vector<double> errors, drifts, times;
  double sim_s = 0, wall_s = 0;
  for (const RunResult& r : runs) {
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
  }
  s.touchdown_error_m = stats_of(std::move(errors));
  s.final_drift_m = stats_of(std::move(drifts));
  s.time_to_land_s = stats_of(std::move(times));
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
      .field("touchdown_error_m", stats_json(s.touchdown_error_m))
      .field("final_drift_m", stats_json(s.final_drift_m))
      .field("time_to_land_s", stats_json(s.time_to_land_s))
      .field("max_roll_deg", s.max_roll_deg)
      .field("max_pitch_deg", s.max_pitch_deg)
      .field("max_tilt_deg", s.max_tilt_deg)
      .field("retries", s.retries_total)
      .field("retries_max", s.retries_max);
  return s.real_time_factor > 0 ? o.field("real_time_factor", s.real_time_factor)
                                : o.null_field("real_time_factor");
}

JsonObject to_json(const RunResult& r) {
  JsonObject o;
  o.field("index", r.index)
      .field("seed", r.seed)
      .field("scenario", r.scenario)
      .field("outcome", to_string(r.outcome))
      .field("reason", r.reason);
  optional_field(o, "touchdown_error_m", r.touchdown_error_m);
  optional_field(o, "final_drift_m", r.final_drift_m);
  optional_field(o, "time_to_land_s", r.time_to_land_s);
  return o.field("max_tilt_deg", r.max_tilt_deg)
      .field("max_roll_deg", r.max_roll_deg)
      .field("max_pitch_deg", r.max_pitch_deg)
      .field("retries", r.retries)
      .field("sim_time_s", r.sim_time_s)
      .field("wall_time_s", r.wall_time_s)
      .field("pad_ne_m", std::vector<double>{r.pad_ne_m.x(), r.pad_ne_m.y()})
      .field("samples", static_cast<std::uint64_t>(r.trajectory.size()));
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
  return line + format(", max tilt %.1f°, ", r.max_tilt_deg) +
         plural(r.retries, "retry", "retries");
}

std::string summary_text(const SimSummary& s) {
  std::string out = "scenario " + s.scenario + ", seed " + std::to_string(s.seed) + ", " +
                    plural(s.runs, "run", "runs") + ": ";
  if (s.landed > 0 || s.reached == 0) out += std::to_string(s.landed) + " landed, ";
  if (s.reached > 0) out += std::to_string(s.reached) + " reached h1, ";
  out += std::to_string(s.aborted_safely) + " aborted safely, " + std::to_string(s.unsafe) +
         " unsafe\n";
  auto stats_line = [&out](const char* what, const Stats& st, const char* unit, const char* of) {
    if (st.n == 0) return;
    out += std::string(what) + ": mean " + format("%.3f", st.mean) + ", p95 " +
           format("%.3f", st.p95) + ", max " + format("%.3f", st.max) + " " + unit + " (" +
           std::to_string(st.n) + " " + of + ")\n";
  };
  stats_line("touchdown error", s.touchdown_error_m, "m", "landings");
  stats_line("take-off drift", s.final_drift_m, "m", "take-offs");
  stats_line(s.reached > 0 && s.landed == 0 ? "time to h1" : "time to land", s.time_to_land_s, "s",
             "runs");
  out += format("max roll %.1f°", s.max_roll_deg) + format(", max pitch %.1f°", s.max_pitch_deg) +
         format(", max tilt %.1f°; ", s.max_tilt_deg) + "retries " +
         std::to_string(s.retries_total) + " in total, at most " + std::to_string(s.retries_max) +
         " in a run\n";
  out += s.real_time_factor > 0 ? format("real-time factor %.1f×\n", s.real_time_factor)
                                : std::string("real-time factor unknown (no wall time)\n");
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
    out << row << '\n';
  }
  out.close();
  if (!out) return make_error(ErrorCode::kIo, "cannot write " + path);
  return {};
}

cv::Point2d PlotAxes::to_px(double x, double y) const {
  return {area_px.x + (x - x_min) / (x_max - x_min) * area_px.width,
          area_px.y + (y_max - y) / (y_max - y_min) * area_px.height};
}

PlotAxes top_view_axes(const std::vector<RunResult>& runs, double pad_radius_m) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector2d lo(kInf, kInf), hi(-kInf, -kInf);  // (north, east)
  const double r = std::max(pad_radius_m, 0.0);
  for (const RunResult& run : runs) {
    lo = lo.cwiseMin(run.pad_ne_m - Eigen::Vector2d(r, r));
    hi = hi.cwiseMax(run.pad_ne_m + Eigen::Vector2d(r, r));
    for (const TrajectorySample& s : run.trajectory) {
      if (!s.p_ned_m.head<2>().allFinite()) continue;
      lo = lo.cwiseMin(s.p_ned_m.head<2>());
      hi = hi.cwiseMax(s.p_ned_m.head<2>());
    }
  }
  if (runs.empty()) lo = hi = Eigen::Vector2d::Zero();
  // Square, so that a metre is as long north as east.
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  const double half_span = std::max(1.0, 0.55 * (hi - lo).maxCoeff());
  PlotAxes axes;
  const int side = kTopViewHeightPx - 50 - 60;
  axes.area_px = cv::Rect(75, 50, side, side);
  axes.x_min = centre.y() - half_span;
  axes.x_max = centre.y() + half_span;
  axes.y_min = centre.x() - half_span;
  axes.y_max = centre.x() + half_span;
  return axes;
}

Status write_plots(const std::string& dir, const std::vector<RunResult>& runs,
                   double pad_radius_m) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create " + dir + ": " + ec.message());
  if (Status s = write_png(dir + "/top_view.png", top_view(runs, pad_radius_m)); !s) return s;
  if (Status s = write_png(dir + "/height.png", height_plot(runs)); !s) return s;
  return write_png(dir + "/error_hist.png", error_histogram(runs));
}

Status AnnotatedVideo::open(const std::string& path, cv::Size size, double fps) {
  if (size.width <= 0 || size.height <= 0 || !(fps > 0)) {
    return make_error(ErrorCode::kInvalidArgument, "video " + path + ": bad size or frame rate");
  }
  if (writer_.isOpened()) writer_.release();
  const int fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  try {
    // FFmpeg first (what this machine's OpenCV 4.6 has); the built-in MJPEG AVI writer otherwise.
    if (!writer_.open(path, cv::CAP_FFMPEG, fourcc, fps, size)) {
      writer_.open(path, cv::CAP_OPENCV_MJPEG, fourcc, fps, size);
    }
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kIo, "cannot write video " + path + ": " + e.what());
  }
  if (!writer_.isOpened()) return make_error(ErrorCode::kIo, "cannot write video " + path);
  path_ = path;
  size_ = size;
  frames_ = 0;
  return {};
}

Status AnnotatedVideo::add(const cv::Mat& bgr, const Overlay& o) {
  if (!writer_.isOpened()) return make_error(ErrorCode::kInvalidArgument, "video is not open");
  if (bgr.size() != size_ || (bgr.type() != CV_8UC3 && bgr.type() != CV_8UC1)) {
    return make_error(ErrorCode::kInvalidArgument, "video " + path_ + ": frame is not 8-bit " +
                                                       std::to_string(size_.width) + "x" +
                                                       std::to_string(size_.height));
  }
  cv::Mat frame;
  if (bgr.type() == CV_8UC1) {
    cv::cvtColor(bgr, frame, cv::COLOR_GRAY2BGR);
  } else {
    frame = bgr.clone();
  }
  if (o.pad_px) {
    const cv::Point centre = px(*o.pad_px);
    if (o.pad_radius_px) {
      cv::circle(frame, centre, static_cast<int>(std::lround(*o.pad_radius_px)),
                 cv::Scalar(0, 255, 0), 2, cv::LINE_AA);
    }
    cv::drawMarker(frame, centre, cv::Scalar(0, 255, 0), cv::MARKER_CROSS, 14, 2);
  }
  const Eigen::Vector3d& w = o.wind_ned_m_s;
  const std::string lines[] = {
      format("t %.2f s", o.t_s) + "  " + o.state,
      format("height %.2f m", o.height_m) +
          (o.height_est_m ? format("  est %.2f m", *o.height_est_m) : std::string("  est --")),
      format("tilt %.1f deg", o.tilt_deg),
      format("wind N %.1f", w.x()) + format(" E %.1f", w.y()) + format(" D %.1f m/s", w.z()),
      o.pad_px ? "pad seen" : "pad not seen",
  };
  // A darkened band keeps the text legible on any ground.
  const cv::Rect band(0, 0, std::min(frame.cols, 300), std::min(frame.rows, 20 * 5 + 8));
  frame(band) *= 0.4;
  for (std::size_t i = 0; i < std::size(lines); ++i) {
    const bool pad_line = i + 1 == std::size(lines);
    text(frame, lines[i], {6, 20 + 20 * static_cast<int>(i)}, 0.5,
         pad_line ? overlay_colour(o.pad_px.has_value()) : kWhite);
  }
  writer_.write(frame);
  ++frames_;
  return {};
}

Status AnnotatedVideo::close() {
  if (!writer_.isOpened()) return {};
  writer_.release();
  // VideoWriter::write() reports nothing: an empty or missing file is the only sign of failure.
  std::error_code ec;
  if (frames_ > 0 && std::filesystem::file_size(path_, ec) == 0) {
    return make_error(ErrorCode::kIo, "video " + path_ + ": nothing was written");
  }
  if (ec) return make_error(ErrorCode::kIo, "video " + path_ + ": " + ec.message());
  return {};
}

}  // namespace vtol
