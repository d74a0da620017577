#include "vtolpilot/sim/plots.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "report_draw.hpp"

namespace vtol {

namespace {

using report_draw::format;
using report_draw::kBlack;
using report_draw::kFont;
using report_draw::kWhite;
using report_draw::plural;
using report_draw::px;
using report_draw::text;

const cv::Scalar kGrid(225, 225, 225), kAxisGrey(90, 90, 90);
const cv::Scalar kPadRed(40, 40, 200);  // as the renderer's pad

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

// Terrain following: the first run that followed, its follow ticks only.
struct FollowTrack {
  const RunResult* run = nullptr;
  std::vector<const TrajectorySample*> samples;
  std::vector<double> along_m;  // horizontal path length from the first follow tick
};

FollowTrack follow_track(const std::vector<RunResult>& runs) {
  FollowTrack track;
  for (const RunResult& r : runs) {
    for (const TrajectorySample& s : r.trajectory) {
      if (s.height_source.empty()) continue;
      const double step =
          track.samples.empty()
              ? 0.0
              : (s.p_ned_m.head<2>() - track.samples.back()->p_ned_m.head<2>()).norm();
      track.along_m.push_back(track.along_m.empty() ? 0.0 : track.along_m.back() + step);
      track.samples.push_back(&s);
    }
    if (!track.samples.empty()) {
      track.run = &r;
      break;
    }
  }
  return track;
}

cv::Scalar source_colour(const std::string& source) {
  if (source == "vision") return {0, 160, 0};
  if (source == "laser") return {255, 120, 0};
  if (source == "sonar") return {160, 0, 160};
  return {150, 150, 150};  // none
}

// The terrain profile along the path (the source design's figure): the true ground, the map
// points within kProfileBand_m of the path (side view), the ground the autopilot's height
// placed under the vehicle, the vehicle, the wanted height over the true ground and the
// setpoint; below, which source each tick used.
constexpr double kProfileBand_m = 1.0;

cv::Mat terrain_profile_plot(const FollowTrack& track) {
  cv::Mat img(kProfilePlotHeightPx, kProfilePlotWidthPx, CV_8UC3, kWhite);
  const auto ground_up = [](const TrajectorySample& s) { return -(s.p_ned_m.z() + s.height_m); };
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  for (const TrajectorySample* s : track.samples) {
    y_min = std::min(y_min, ground_up(*s));
    y_max = std::max(y_max, -s->p_ned_m.z());
  }
  PlotAxes axes;
  axes.area_px = cv::Rect(70, 45, 760, kProfilePlotHeightPx - 45 - 120);
  axes.x_max = std::max(1.0, track.along_m.back());
  axes.y_min = y_min - 0.5;
  axes.y_max = y_max + 0.5;
  draw_axes(img, axes, "along the path [m]", "height [m]",
            "terrain profile: run " + std::to_string(track.run->index + 1) + ", seed " +
                std::to_string(track.run->seed));
  cv::Mat plot = img(axes.area_px);
  const cv::Point origin = axes.area_px.tl();
  const auto at = [&](double x, double y) { return px(axes.to_px(x, y)) - origin; };
  // Map points near the path, each at the path length of its nearest tick.
  const cv::Scalar kPoints(190, 190, 190);
  const std::size_t stride = std::max<std::size_t>(1, track.run->terrain_map_ned_m.size() / 20000);
  for (std::size_t k = 0; k < track.run->terrain_map_ned_m.size(); k += stride) {
    const Eigen::Vector3d& p = track.run->terrain_map_ned_m[k];
    double best = kProfileBand_m;
    std::size_t nearest = track.samples.size();
    for (std::size_t i = 0; i < track.samples.size(); i += 3) {
      const double d = (track.samples[i]->p_ned_m.head<2>() - p.head<2>()).norm();
      if (d < best) best = d, nearest = i;
    }
    if (nearest < track.samples.size())
      cv::circle(plot, at(track.along_m[nearest], -p.z()), 1, kPoints, cv::FILLED);
  }
  const auto line = [&](const auto& value, const cv::Scalar& colour, int thickness) {
    std::vector<cv::Point> points;
    for (std::size_t i = 0; i < track.samples.size(); ++i) {
      const std::optional<double> y = value(*track.samples[i]);
      if (y) points.push_back(at(track.along_m[i], *y));
    }
    cv::polylines(plot, points, false, colour, thickness, cv::LINE_AA);
  };
  const cv::Scalar kGround(40, 90, 140), kEstimate(0, 140, 255), kVehicle(200, 80, 0),
      kWanted(0, 0, 0), kSetpoint(160, 160, 0);
  line([&](const TrajectorySample& s) { return std::optional<double>(ground_up(s)); }, kGround, 2);
  line(
      [](const TrajectorySample& s) -> std::optional<double> {
        if (!s.terrain_height_m) return std::nullopt;
        return -s.p_ned_m.z() - *s.terrain_height_m;
      },
      kEstimate, 1);
  line(
      [&](const TrajectorySample& s) -> std::optional<double> {
        if (!s.height_target_m) return std::nullopt;
        return ground_up(s) + *s.height_target_m;
      },
      kWanted, 1);
  line(
      [](const TrajectorySample& s) -> std::optional<double> {
        if (!s.setpoint_ned_m) return std::nullopt;
        return -s.setpoint_ned_m->z();
      },
      kSetpoint, 1);
  line([](const TrajectorySample& s) { return std::optional<double>(-s.p_ned_m.z()); }, kVehicle,
       2);
  // The source timeline under the plot.
  const cv::Rect strip(axes.area_px.x, axes.area_px.br().y + 55, axes.area_px.width, 18);
  for (std::size_t i = 0; i + 1 < track.samples.size(); ++i) {
    const int u0 = px(axes.to_px(track.along_m[i], 0)).x;
    const int u1 = std::max(u0 + 1, px(axes.to_px(track.along_m[i + 1], 0)).x);
    cv::rectangle(img, cv::Rect(u0, strip.y, u1 - u0, strip.height),
                  source_colour(track.samples[i]->height_source), cv::FILLED);
  }
  cv::rectangle(img, strip, kAxisGrey);
  text(img, "height source", {strip.x, strip.y - 6});
  draw_legend(img, {axes.area_px.br().x + 15, axes.area_px.y},
              {{"true ground", kGround},
               {"map points within 1 m", kPoints, LegendEntry::Key::kDot},
               {"ground by the height used", kEstimate},
               {"wanted: ground + target", kWanted},
               {"setpoint", kSetpoint},
               {"vehicle", kVehicle},
               {"source: vision", source_colour("vision"), LegendEntry::Key::kDisc},
               {"source: laser", source_colour("laser"), LegendEntry::Key::kDisc},
               {"source: sonar", source_colour("sonar"), LegendEntry::Key::kDisc},
               {"source: none", source_colour("none"), LegendEntry::Key::kDisc}});
  return img;
}

// The terrain map at the run's end seen from above: every point coloured by its height (jet,
// the scale on the right), the path over it.
cv::Mat terrain_map_plot(const FollowTrack& track) {
  cv::Mat img(kTopViewHeightPx, kTopViewWidthPx, CV_8UC3, kWhite);
  const std::vector<Eigen::Vector3d>& points = track.run->terrain_map_ned_m;
  Eigen::Vector2d lo(std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  double h_lo = std::numeric_limits<double>::infinity(), h_hi = -h_lo;
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
    h_lo = std::min(h_lo, -p.z());
    h_hi = std::max(h_hi, -p.z());
  }
  for (const TrajectorySample* s : track.samples) {
    lo = lo.cwiseMin(s->p_ned_m.head<2>());
    hi = hi.cwiseMax(s->p_ned_m.head<2>());
  }
  if (!std::isfinite(h_lo)) h_lo = 0, h_hi = 1;
  h_hi = std::max(h_hi, h_lo + 0.1);
  if (!lo.allFinite()) lo = hi = Eigen::Vector2d::Zero();
  const PlotAxes axes =
      equal_scale_ne_axes(lo, hi, cv::Rect(70, 45, 760, kTopViewHeightPx - 45 - 60));
  draw_axes(img, axes, "east [m]", "north [m]",
            "terrain map at the end of run " + std::to_string(track.run->index + 1) + ": " +
                std::to_string(points.size()) + " points");
  cv::Mat plot = img(axes.area_px);
  const cv::Point origin = axes.area_px.tl();
  cv::Mat level(1, 256, CV_8U), jet;
  for (int i = 0; i < 256; ++i) level.at<unsigned char>(i) = static_cast<unsigned char>(i);
  cv::applyColorMap(level, jet, cv::COLORMAP_JET);
  const auto colour = [&](double h) {
    const int i = std::clamp(static_cast<int>((h - h_lo) / (h_hi - h_lo) * 255.0), 0, 255);
    const cv::Vec3b c = jet.at<cv::Vec3b>(i);
    return cv::Scalar(c[0], c[1], c[2]);
  };
  for (const Eigen::Vector3d& p : points) {
    cv::circle(plot, px(axes.to_px(p.y(), p.x())) - origin, 1, colour(-p.z()), cv::FILLED);
  }
  std::vector<cv::Point> path;
  for (const TrajectorySample* s : track.samples)
    path.push_back(px(axes.to_px(s->p_ned_m.y(), s->p_ned_m.x())) - origin);
  cv::polylines(plot, path, false, kBlack, 2, cv::LINE_AA);
  // The colour scale.
  const cv::Rect bar(axes.area_px.br().x + 30, axes.area_px.y + 20, 24, axes.area_px.height - 40);
  for (int v = 0; v < bar.height; ++v) {
    cv::line(img, {bar.x, bar.br().y - v}, {bar.br().x, bar.br().y - v},
             colour(h_lo + (h_hi - h_lo) * v / double(bar.height)));
  }
  cv::rectangle(img, bar, kAxisGrey);
  text(img, format("%.2f m", h_hi), {bar.x, bar.y - 6});
  text(img, format("%.2f m", h_lo), {bar.x, bar.br().y + 18});
  text(img, "height", {bar.x, bar.br().y + 38});
  text(img, "black: path", {bar.x, bar.br().y + 58});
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

}  // namespace

cv::Point2d PlotAxes::to_px(double x, double y) const {
  return {area_px.x + (x - x_min) / (x_max - x_min) * area_px.width,
          area_px.y + (y_max - y) / (y_max - y_min) * area_px.height};
}

PlotAxes equal_scale_ne_axes(const Eigen::Vector2d& lo_ne_m, const Eigen::Vector2d& hi_ne_m,
                             const cv::Rect& area_px) {
  // A metre is as long north as east: the box (plus 10 %, at least 2 m) fits the tighter
  // direction, the other one is widened around the same centre.
  const double px_ratio = area_px.width / double(area_px.height);
  const Eigen::Vector2d centre = 0.5 * (lo_ne_m + hi_ne_m);
  const Eigen::Vector2d span = hi_ne_m - lo_ne_m;
  const double half_north = std::max(1.0, 0.55 * std::max(span.x(), span.y() / px_ratio));
  const double half_east = half_north * px_ratio;
  PlotAxes axes;
  axes.area_px = area_px;
  axes.x_min = centre.y() - half_east;
  axes.x_max = centre.y() + half_east;
  axes.y_min = centre.x() - half_north;
  axes.y_max = centre.x() + half_north;
  return axes;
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
  const int side = kTopViewHeightPx - 50 - 60;
  return equal_scale_ne_axes(lo, hi, cv::Rect(75, 50, side, side));
}

Status write_plots(const std::string& dir, const std::vector<RunResult>& runs,
                   double pad_radius_m) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create " + dir + ": " + ec.message());
  if (Status s = write_png(dir + "/top_view.png", top_view(runs, pad_radius_m)); !s) return s;
  if (Status s = write_png(dir + "/height.png", height_plot(runs)); !s) return s;
  if (const FollowTrack track = follow_track(runs); track.run) {
    if (Status s = write_png(dir + "/terrain_profile.png", terrain_profile_plot(track)); !s)
      return s;
    if (Status s = write_png(dir + "/terrain_map.png", terrain_map_plot(track)); !s) return s;
  }
  return write_png(dir + "/error_hist.png", error_histogram(runs));
}

}  // namespace vtol
