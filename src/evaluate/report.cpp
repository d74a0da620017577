#include "vtolpilot/evaluate/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vtol::evaluate {

namespace {

JsonObject stats_json(const ErrorStats& s) {
  JsonObject o;
  o.field("n", static_cast<std::uint64_t>(s.n));
  o.field("rmse", s.rmse).field("mean", s.mean).field("median", s.median).field("std", s.std);
  o.field("min", s.min).field("max", s.max).field("sse", s.sse);
  return o;
}

std::vector<JsonObject> bins_json(const std::vector<Bin>& bins) {
  std::vector<JsonObject> out;
  for (const Bin& b : bins) {
    JsonObject o;
    o.field("lo", b.lo).field("hi", b.hi).field("trans_m", stats_json(b.stats));
    out.push_back(o);
  }
  return out;
}

const char* unit_name(RpeUnit u) {
  return u == RpeUnit::kMetres ? "m" : "s";
}

std::string line(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

std::string stats_line(const char* what, const ErrorStats& s, const char* unit) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%-16s n %zu  rmse %.4f  mean %.4f  median %.4f  std %.4f  min %.4f  max %.4f %s\n",
                what, s.n, s.rmse, s.mean, s.median, s.std, s.min, s.max, unit);
  return buf;
}

// ---- Plots -----------------------------------------------------------------------------------

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kGrey(170, 170, 170);

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, kBlack, 1, cv::LINE_AA);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Data to pixels in a rectangle of an image, with the axes and their end values drawn.
struct Axes {
  cv::Rect area;
  double x0, x1, y0, y1;
  cv::Point px(double x, double y) const {
    const double u = area.x + (x - x0) / (x1 - x0) * area.width;
    const double v = area.y + area.height - (y - y0) / (y1 - y0) * area.height;
    auto clamp = [](double p) {
      return static_cast<int>(std::lround(std::isfinite(p) ? std::clamp(p, -1e5, 1e5) : -1e5));
    };
    return {clamp(u), clamp(v)};
  }
  void draw(cv::Mat& img, const std::string& title, const std::string& x_label,
            const std::string& y_label) const {
    cv::rectangle(img, area, kBlack, 1);
    text(img, title, {area.x, area.y - 8}, 0.5);
    text(img, num(x0), {area.x - 4, area.y + area.height + 16});
    text(img, num(x1), {area.x + area.width - 24, area.y + area.height + 16});
    text(img, x_label, {area.x + area.width / 2 - 30, area.y + area.height + 32});
    text(img, num(y0), {area.x - 48, area.y + area.height});
    text(img, num(y1), {area.x - 48, area.y + 12});
    text(img, y_label, {area.x - 48, area.y + area.height / 2});
  }
};

// Widens [lo, hi] to a non-empty range with a margin.
std::pair<double, double> padded(double lo, double hi) {
  if (!(hi > lo)) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double m = 0.05 * (hi - lo);
  return {lo - m, hi + m};
}

// A colour from the jet map for f in [0, 1].
cv::Scalar colour_of(double f) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
    cv::Mat out;
    cv::applyColorMap(ramp, out, cv::COLORMAP_JET);
    return out;
  }();
  const int i = std::clamp(static_cast<int>(std::lround(f * 255.0)), 0, 255);
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, i);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

void colour_bar(cv::Mat& img, cv::Point at, double lo, double hi, const std::string& label) {
  for (int i = 0; i < 200; ++i) {
    cv::line(img, {at.x, at.y + 200 - i}, {at.x + 16, at.y + 200 - i}, colour_of(i / 199.0));
  }
  text(img, num(hi), {at.x + 20, at.y + 10});
  text(img, num(lo), {at.x + 20, at.y + 200});
  text(img, label, {at.x - 10, at.y - 10});
}

cv::Mat trajectories_plot(const Evaluation& e) {
  cv::Mat img(640, 1280, CV_8UC3, kWhite);
  double lo = 0, hi = 0;
  for (const PairError& p : e.pairs) hi = std::max(hi, p.trans_m);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300, zmin = 1e300, zmax = -1e300;
  for (const PairError& p : e.pairs) {
    for (const Eigen::Vector3d& q : {p.p_ref_m, p.p_est_m}) {
      xmin = std::min(xmin, q.x());
      xmax = std::max(xmax, q.x());
      ymin = std::min(ymin, q.y());
      ymax = std::max(ymax, q.y());
      zmin = std::min(zmin, -q.z());
      zmax = std::max(zmax, -q.z());
    }
  }
  // Top view, equal scales: east across, north up.
  auto [e0, e1] = padded(ymin, ymax);
  auto [n0, n1] = padded(xmin, xmax);
  const double span = std::max(e1 - e0, n1 - n0);
  const double ec = 0.5 * (e0 + e1), nc = 0.5 * (n0 + n1);
  const Axes top{{70, 40, 520, 520}, ec - span / 2, ec + span / 2, nc - span / 2, nc + span / 2};
  auto [s0, s1] = padded(xmin, xmax);
  auto [u0, u1] = padded(zmin, zmax);
  const Axes side{{680, 40, 480, 520}, s0, s1, u0, u1};
  for (std::size_t k = 1; k < e.pairs.size(); ++k) {
    const Eigen::Vector3d& a = e.pairs[k - 1].p_ref_m;
    const Eigen::Vector3d& b = e.pairs[k].p_ref_m;
    cv::line(img, top.px(a.y(), a.x()), top.px(b.y(), b.x()), kGrey, 2, cv::LINE_AA);
    cv::line(img, side.px(a.x(), -a.z()), side.px(b.x(), -b.z()), kGrey, 2, cv::LINE_AA);
  }
  for (const PairError& p : e.pairs) {
    const cv::Scalar c = colour_of(hi > lo ? (p.trans_m - lo) / (hi - lo) : 0.0);
    cv::circle(img, top.px(p.p_est_m.y(), p.p_est_m.x()), 2, c, cv::FILLED, cv::LINE_AA);
    cv::circle(img, side.px(p.p_est_m.x(), -p.p_est_m.z()), 2, c, cv::FILLED, cv::LINE_AA);
  }
  top.draw(img, "from above: reference (grey), estimate coloured by APE", "y / east (m)", "x (m)");
  side.draw(img, "from the side", "x / north (m)", "-z (m)");
  colour_bar(img, {1200, 120}, lo, hi, "APE m");
  return img;
}

cv::Mat error_time_plot(const Evaluation& e) {
  cv::Mat img(420, 960, CV_8UC3, kWhite);
  double hi = 0;
  for (const PairError& p : e.pairs) hi = std::max(hi, p.trans_m);
  // Time from the first pair: clocks since the epoch or since boot read badly on an axis.
  const double start_s = e.pairs.front().t_s;
  auto [t0, t1] = padded(0.0, e.pairs.back().t_s - start_s);
  const Axes ax{{80, 40, 840, 320}, t0, t1, 0.0, hi > 0 ? hi * 1.05 : 1.0};
  for (std::size_t k = 1; k < e.pairs.size(); ++k) {
    cv::line(img, ax.px(e.pairs[k - 1].t_s - start_s, e.pairs[k - 1].trans_m),
             ax.px(e.pairs[k].t_s - start_s, e.pairs[k].trans_m), {200, 80, 0}, 1, cv::LINE_AA);
  }
  const double rmse = e.ape_trans_m.rmse;
  cv::line(img, ax.px(t0, rmse), ax.px(t1, rmse), {0, 0, 200}, 1);
  text(img, "rmse " + num(rmse) + " m", ax.px(t0, rmse) + cv::Point(6, -6));
  char from[64];
  std::snprintf(from, sizeof from, "t (s) from %.3f s", start_s);
  ax.draw(img, "APE (translation) over time", from, "m");
  return img;
}

void bar_chart(cv::Mat& img, const Axes& ax, const std::vector<Bin>& bins) {
  for (const Bin& b : bins) {
    const cv::Point p0 = ax.px(b.lo, 0.0), p1 = ax.px(b.hi, b.stats.rmse);
    cv::rectangle(img, cv::Rect(cv::Point(p0.x + 1, p1.y), cv::Point(p1.x - 1, p0.y)),
                  {200, 140, 60}, cv::FILLED);
    text(img, std::to_string(b.stats.n), {p0.x + 2, p1.y - 4}, 0.35);
  }
}

cv::Mat error_motion_plot(const Evaluation& e) {
  cv::Mat img(420, 1280, CV_8UC3, kWhite);
  auto axes_for = [](const std::vector<Bin>& bins, cv::Rect area) {
    double x1 = 1.0, y1 = 0.0;
    for (const Bin& b : bins) {
      x1 = std::max(x1, b.hi);
      y1 = std::max(y1, b.stats.rmse);
    }
    return Axes{area, 0.0, x1, 0.0, y1 > 0 ? y1 * 1.15 : 1.0};
  };
  const Axes speed = axes_for(e.by_speed, {80, 40, 520, 320});
  const Axes accel = axes_for(e.by_accel, {720, 40, 520, 320});
  bar_chart(img, speed, e.by_speed);
  bar_chart(img, accel, e.by_accel);
  speed.draw(img, "APE rmse against speed (count over each bar)", "speed (m/s)", "m");
  accel.draw(img, "APE rmse against acceleration", "acceleration (m/s2)", "m");
  return img;
}

cv::Mat error_map_plot(const Evaluation& e) {
  cv::Mat img(640, 720, CV_8UC3, kWhite);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300, lo = 1e300, hi = 0;
  for (const GridCell& c : e.grid) {
    xmin = std::min(xmin, c.x0_m);
    xmax = std::max(xmax, c.x0_m + e.cell_m);
    ymin = std::min(ymin, c.y0_m);
    ymax = std::max(ymax, c.y0_m + e.cell_m);
    lo = std::min(lo, c.stats.rmse);
    hi = std::max(hi, c.stats.rmse);
  }
  const double span = std::max(xmax - xmin, ymax - ymin);
  const Axes ax{{70, 40, 540, 540}, ymin, ymin + span, xmin, xmin + span};
  for (const GridCell& c : e.grid) {
    const cv::Point a = ax.px(c.y0_m, c.x0_m), b = ax.px(c.y0_m + e.cell_m, c.x0_m + e.cell_m);
    const cv::Rect cell(cv::Point(a.x, b.y), cv::Point(b.x, a.y));
    cv::rectangle(img, cell, colour_of(hi > lo ? (c.stats.rmse - lo) / (hi - lo) : 0.5),
                  cv::FILLED);
    cv::rectangle(img, cell, kWhite, 1);
    if (cell.width >= 48) {  // the cell's numbers where they fit
      text(img, num(c.stats.rmse), {cell.x + 3, cell.y + 14}, 0.35);
      text(img, "n " + std::to_string(c.stats.n), {cell.x + 3, cell.y + 28}, 0.35);
    }
  }
  ax.draw(img, "APE rmse (m) per " + num(e.cell_m) + " m cell of the reference position",
          "y / east (m)", "x (m)");
  colour_bar(img, {640, 120}, lo, hi, "rmse m");
  return img;
}

}  // namespace

JsonObject to_json(const Evaluation& e) {
  JsonObject j;
  j.field("reference", e.ref_name).field("estimate", e.est_name);
  j.field("reference_poses", static_cast<std::uint64_t>(e.ref_poses));
  j.field("estimate_poses", static_cast<std::uint64_t>(e.est_poses));
  j.field("pairs", static_cast<std::uint64_t>(e.pairs.size()));
  j.field("offset_s", e.offset_s).field("offset_estimated", e.offset_estimated);
  JsonObject a;
  a.field("mode", to_string(e.align.mode))
      .field("first_n", static_cast<std::uint64_t>(e.align.first_n));
  const Eigen::Matrix3d& R = e.transform.R;
  a.field("R", std::vector<double>{R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                   R(2, 1), R(2, 2)});
  a.field("t", std::vector<double>{e.transform.t.x(), e.transform.t.y(), e.transform.t.z()});
  a.field("scale", e.transform.s);
  j.field("alignment", a);
  JsonObject ape;
  ape.field("trans_m", stats_json(e.ape_trans_m));
  if (e.ape_rot_deg) {
    ape.field("rot_deg", stats_json(*e.ape_rot_deg));
  } else {
    ape.null_field("rot_deg");
  }
  j.field("ape", ape);
  JsonObject rpe;
  rpe.field("delta", e.rpe_delta).field("unit", unit_name(e.rpe_unit));
  rpe.field("trans_m", stats_json(e.rpe_trans_m));
  if (e.rpe_rot_deg) {
    rpe.field("rot_deg", stats_json(*e.rpe_rot_deg));
  } else {
    rpe.null_field("rot_deg");
  }
  j.field("rpe", rpe);
  j.field("by_speed_m_s", bins_json(e.by_speed));
  j.field("by_accel_m_s2", bins_json(e.by_accel));
  std::vector<JsonObject> cells;
  for (const GridCell& c : e.grid) {
    JsonObject o;
    o.field("x0_m", c.x0_m).field("y0_m", c.y0_m).field("trans_m", stats_json(c.stats));
    cells.push_back(o);
  }
  j.field("cell_m", e.cell_m).field("grid", cells);
  return j;
}

std::string text_summary(const Evaluation& e) {
  std::string s;
  s += "reference  " + e.ref_name + " (" + std::to_string(e.ref_poses) + " poses)\n";
  s += "estimate   " + e.est_name + " (" + std::to_string(e.est_poses) + " poses)\n";
  s += "pairs      " + std::to_string(e.pairs.size()) + line(", time offset %+.4f s", e.offset_s) +
       (e.offset_estimated ? " (estimated)\n" : "\n");
  s += std::string("alignment  ") + to_string(e.align.mode) +
       line(": t = [%.4f %.4f %.4f] m, scale %.6f", e.transform.t.x(), e.transform.t.y(),
            e.transform.t.z(), e.transform.s) +
       line(", rotation %.3f deg\n", Eigen::AngleAxisd(e.transform.R).angle() * 180.0 / M_PI);
  s += stats_line("APE translation", e.ape_trans_m, "m");
  if (e.ape_rot_deg) s += stats_line("APE rotation", *e.ape_rot_deg, "deg");
  s += line("RPE over %.3g ", e.rpe_delta) + unit_name(e.rpe_unit) + "\n";
  s += stats_line("RPE translation", e.rpe_trans_m, "m");
  if (e.rpe_rot_deg) s += stats_line("RPE rotation", *e.rpe_rot_deg, "deg");
  s += "APE against speed (m/s):\n";
  for (const Bin& b : e.by_speed) {
    s += line("  %5.2f-%5.2f  rmse %.4f m", b.lo, b.hi, b.stats.rmse) + "  n " +
         std::to_string(b.stats.n) + "\n";
  }
  s += "APE against acceleration (m/s2):\n";
  for (const Bin& b : e.by_accel) {
    s += line("  %5.2f-%5.2f  rmse %.4f m", b.lo, b.hi, b.stats.rmse) + "  n " +
         std::to_string(b.stats.n) + "\n";
  }
  return s;
}

Expected<std::vector<std::string>> write_plots(const Evaluation& e, const std::string& dir) {
  if (e.pairs.empty()) return make_error(ErrorCode::kInvalidArgument, "nothing to plot");
  const std::vector<std::pair<std::string, cv::Mat>> plots = {
      {"trajectories.png", trajectories_plot(e)},
      {"error_time.png", error_time_plot(e)},
      {"error_motion.png", error_motion_plot(e)},
      {"error_map.png", error_map_plot(e)}};
  std::vector<std::string> written;
  for (const auto& [name, img] : plots) {
    const std::string path = (std::filesystem::path(dir) / name).string();
    if (!cv::imwrite(path, img)) return make_error(ErrorCode::kIo, "cannot write " + path);
    written.push_back(path);
  }
  return written;
}

}  // namespace vtol::evaluate
