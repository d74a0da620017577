#include "vtolpilot/app/cmd_evaluate.hpp"

#include <filesystem>
#include <fstream>
#include <limits>
#include <ostream>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/evaluate/metrics.hpp"
#include "vtolpilot/evaluate/report.hpp"
#include "vtolpilot/evaluate/trajectory.hpp"

namespace vtol {

const char* const kUsageEvaluate =
    "usage: vtolpilot evaluate --ref FILE --est FILE [options]\n"
    "Associates an estimated trajectory with a reference in time, aligns it, and reports the\n"
    "absolute (APE) and relative (RPE) pose errors, the error against the reference's speed and\n"
    "acceleration and per area (docs/evaluate.md has every formula).\n"
    "  --ref FILE, --est FILE      the trajectories; each with, as --ref-X / --est-X:\n"
    "    --ref-format F            tum, euroc, csv, tlog, decisions, sim (default: from the name:\n"
    "                              *.tlog, decisions.jsonl or a flight directory, run_*.csv, "
    "*.txt)\n"
    "    --ref-select S            tlog: LOCAL_POSITION_NED, ODOMETRY, VISION_POSITION_ESTIMATE,\n"
    "                              ATT_POS_MOCAP, HIL_STATE_QUATERNION; decisions: pad, height,\n"
    "                              pose; sim: pose, pad, pad-est, height, height-est,\n"
    "                              terrain, terrain-est (true / the follower's height above the\n"
    "                              terrain at the true north, east); csv: the\n"
    "                              column mapping t=COL,x=COL,y=COL[,z=COL][,qw=..,qx=..,qy=..,\n"
    "                              qz=..|roll=..,pitch=..,yaw=.. "
    "(deg)][,t_scale=SECONDS_PER_UNIT]\n"
    "    --ref-sysid N             tlog: only this sender (default any)\n"
    "    --ref-time record|message tlog: the tlog's arrival stamps (default) or the message's own\n"
    "  --max-diff S                association: pairs at most S apart (default 0.01)\n"
    "  --offset S                  added to the estimate's times (default 0)\n"
    "  --estimate-offset S         find the offset within ±S that minimises the aligned RMSE\n"
    "  --align MODE                none (default), se3, sim3 (Umeyama), origin, translation\n"
    "  --align-first N             se3/sim3 on the first N pairs only\n"
    "  --rpe-delta D, --rpe-unit m|s   RPE over D metres travelled (default 1 m) or D seconds\n"
    "  --diff-window S             speed and acceleration over ±S (default 0.1)\n"
    "  --speed-bin V, --accel-bin A, --cell M   bin widths (0.5 m/s, 1 m/s2) and cell (0.5 m)\n"
    "  --out DIR                   report.json, summary.txt and PNG plots (trajectories,\n"
    "                              error_time, error_motion, error_map)\n"
    "  --json                      the report as one JSON object on stdout (else the summary)\n"
    "Exit status: 0 evaluated, 1 nothing to evaluate (no pairs, alignment impossible, an\n"
    "unreadable file), 2 bad arguments.\n";

const char* const kUsageExport =
    "usage: vtolpilot export --flight DIR --what pad|height|pose [--format tum] [--out FILE]\n"
    "Writes the daemon's own estimates from a flight directory's decisions.jsonl as a TUM\n"
    "trajectory (t x y z qx qy qz qw; to stdout without --out), for evo and other tools:\n"
    "  pad     the vehicle relative to its pad estimate, north/east (z 0), while it has one\n"
    "  height  the height above the ground it flew on, as z (x y 0), while valid\n"
    "  pose    the flight controller's local position and attitude as the flight logic saw them\n"
    "Orientation is the identity for pad and height.\n";

namespace {

int failed(std::ostream& err, const std::string& command, const std::string& message) {
  err << "vtolpilot " << command << ": " << message << "\n";
  return kExitFailed;
}

Expected<evaluate::TrajectorySource> source_of(const CommandArgs& args, const std::string& side) {
  evaluate::TrajectorySource s;
  s.path = args.get(side);
  s.format = args.get(side + "-format");
  s.select = args.get(side + "-select");
  s.time = args.get(side + "-time", "record");
  Expected<double> sysid = args.get_number(side + "-sysid", 0, 0, 255);
  if (!sysid) return sysid.error();
  s.sysid = static_cast<int>(*sysid);
  return s;
}

}  // namespace

int cmd_evaluate(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  std::vector<std::string> options = {
      "ref",       "est",         "max-diff",  "offset",   "estimate-offset",
      "align",     "align-first", "rpe-delta", "rpe-unit", "diff-window",
      "speed-bin", "accel-bin",   "cell",      "out"};
  for (const char* side : {"ref", "est"}) {
    for (const char* what : {"-format", "-select", "-sysid", "-time"}) {
      options.push_back(std::string(side) + what);
    }
  }
  Expected<CommandArgs> args = CommandArgs::parse(argv, options, {"json"});
  if (!args) return usage_error(err, "evaluate", args.error().message);
  if (!args->has("ref") || !args->has("est")) {
    return usage_error(err, "evaluate", "--ref FILE and --est FILE are required");
  }
  evaluate::EvaluateOptions o;
  constexpr double kBig = 1e9;
  const Expected<double> max_diff = args->get_number("max-diff", 0.01, 0.0, 3600);
  const Expected<double> offset = args->get_number("offset", 0.0, -kBig, kBig);
  const Expected<double> search = args->get_number("estimate-offset", 0.0, 0.0, 3600);
  const Expected<double> first_n = args->get_number("align-first", 0, 0, kBig);
  const Expected<double> delta = args->get_number("rpe-delta", 1.0, 1e-6, kBig);
  const Expected<double> window = args->get_number("diff-window", 0.1, 0.0, 3600);
  const Expected<double> speed_bin = args->get_number("speed-bin", 0.5, 1e-6, kBig);
  const Expected<double> accel_bin = args->get_number("accel-bin", 1.0, 1e-6, kBig);
  const Expected<double> cell = args->get_number("cell", 0.5, 1e-6, kBig);
  for (const auto* v :
       {&max_diff, &offset, &search, &first_n, &delta, &window, &speed_bin, &accel_bin, &cell}) {
    if (!*v) return usage_error(err, "evaluate", v->error().message);
  }
  const Expected<evaluate::AlignMode> mode = evaluate::parse_align_mode(args->get("align", "none"));
  if (!mode) return usage_error(err, "evaluate", mode.error().message);
  const std::string unit = args->get("rpe-unit", "m");
  if (unit != "m" && unit != "s") return usage_error(err, "evaluate", "--rpe-unit is m or s");
  o.association.max_diff_s = *max_diff;
  o.association.offset_s = *offset;
  o.offset_search_s = *search;
  o.align.mode = *mode;
  o.align.first_n = static_cast<std::size_t>(*first_n);
  o.rpe_delta = *delta;
  o.rpe_unit = unit == "m" ? evaluate::RpeUnit::kMetres : evaluate::RpeUnit::kSeconds;
  o.diff_window_s = *window;
  o.speed_bin_m_s = *speed_bin;
  o.accel_bin_m_s2 = *accel_bin;
  o.cell_m = *cell;

  std::vector<evaluate::Trajectory> trajectories;
  for (const char* side : {"ref", "est"}) {
    const Expected<evaluate::TrajectorySource> src = source_of(*args, side);
    if (!src) return usage_error(err, "evaluate", src.error().message);
    Expected<evaluate::Trajectory> t = evaluate::read_trajectory(*src);
    if (!t) return failed(err, "evaluate", t.error().message);
    trajectories.push_back(std::move(t).value());
  }
  const Expected<evaluate::Evaluation> e = evaluate::evaluate(trajectories[0], trajectories[1], o);
  if (!e) return failed(err, "evaluate", e.error().message);
  const std::string report = evaluate::to_json(*e).str();
  const std::string summary = evaluate::text_summary(*e);
  if (args->has("out")) {
    const std::string dir = args->get("out");
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    std::ofstream(dir + "/report.json") << report << "\n";
    std::ofstream(dir + "/summary.txt") << summary;
    const Expected<std::vector<std::string>> plots = evaluate::write_plots(*e, dir);
    if (!plots) return failed(err, "evaluate", plots.error().message);
  }
  out << (args->has("json") ? report + "\n" : summary);
  return kExitOk;
}

int cmd_export(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(argv, {"flight", "what", "format", "out"}, {});
  if (!args) return usage_error(err, "export", args.error().message);
  if (!args->has("flight") || !args->has("what")) {
    return usage_error(err, "export", "--flight DIR and --what pad|height|pose are required");
  }
  if (args->get("format", "tum") != "tum") return usage_error(err, "export", "--format is tum");
  const std::string what = args->get("what");
  if (what != "pad" && what != "height" && what != "pose") {
    return usage_error(err, "export", "--what is pad, height or pose");
  }
  evaluate::TrajectorySource src;
  src.path = args->get("flight");
  src.format = "decisions";
  src.select = what;
  const Expected<evaluate::Trajectory> t = evaluate::read_trajectory(src);
  if (!t) return failed(err, "export", t.error().message);
  if (args->has("out")) {
    const Status s = evaluate::write_tum(args->get("out"), *t);
    if (!s) return failed(err, "export", s.error().message);
    err << t->poses.size() << " poses to " << args->get("out") << "\n";
  } else {
    out << evaluate::to_tum(*t);
  }
  return kExitOk;
}

}  // namespace vtol
