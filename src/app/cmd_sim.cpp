#include "vtolpilot/app/cmd_sim.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <ostream>
#include <thread>

#include <opencv2/core/utility.hpp>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/core/resources.hpp"
#include "vtolpilot/sim/plots.hpp"
#include "vtolpilot/sim/scenario.hpp"

namespace vtol {

const char* const kUsageSim =
    "usage: vtolpilot sim --config FILE [--scenario NAME] [--runs N] [--seed K] [--jobs J]\n"
    "                     [--json] [--out DIR] [--record-runs N] [--fc model|px4-sitl]\n"
    "                     [--px4-dir DIR]\n"
    "Flies the real autopilot (the loop, stages and state machines of 'run') against a\n"
    "simulated quadrotor, flight controller (MAVLink), wind, camera and sonars, in lock-step\n"
    "simulated time, N times with seeds K, K+1, ... and judges every run: landed (or reached,\n"
    "for a take-off), aborted safely, or unsafe, and against the outcome its scenario expects\n"
    "(success, abort, or either). One progress line per run, then a summary.\n"
    "  --scenario NAME  a preset over the XML's <sim> (default: its scenario attribute):\n"
    "                   landing        from 5 m, up to 2 m off the pad, still air\n"
    "                   landing-gusts  the same in gusts up to 3 m/s, 0.3 m/s turbulence\n"
    "                   precland       PX4 lands itself (AUTO.PRECLAND) on our LANDING_TARGET\n"
    "                                  (--fc px4-sitl only)\n"
    "                   takeoff        take-off to 5 m from the pad, still air\n"
    "                   takeoff-wind   take-off to 5 m in a 3 m/s side wind\n"
    "                   occlusion      the pad covered for 3 s from 3.5 m on the way down\n"
    "                   no-pad         no pad to be found: must abort safely\n"
    "                   sonar-failure  every sonar dies at 3 m on the way down\n"
    "                   camera-stall   the camera stalls for 3 s at 3 m\n"
    "                   link-loss      the serial link is silent for 5 s at 3 m\n"
    "                   distractors    six red patches around the pad\n"
    "                   two-sonars-dead  two of the four sonars die at 3 m\n"
    "                   decoy-pad      a second pad (the same red disc) 4 m from the pad\n"
    "                   gps-glitch     the FC's local position jumps 5 m at 3 m\n"
    "                   gusts-5        gusts up to 5 m/s: above the design's envelope\n"
    "                   pilot-takeover-search, pilot-takeover-descend,\n"
    "                   pilot-takeover-touchdown, pilot-takeover-ascend  the pilot switches\n"
    "                                  the FC to position hold as that state begins\n"
    "                   nav-land-repeated  NAV_LAND again every 2 s while landing\n"
    "                   fc-refuses-control  the FC denies OFFBOARD / GUIDED\n"
    "                   fc-refuses-arming  the FC will not arm for the take-off\n"
    "                   land-on-ground  NAV_LAND with the vehicle disarmed on the pad\n"
    "                   fc-reboot      the FC reboots at 3 m on the way down (2 s silent,\n"
    "                                  a new clock and origin)\n"
    "                   serial-garbage  random-byte bursts on the serial line, 2/s each way\n"
    "                   lossy-link     half the MAVLink frames lost each way, all flight\n"
    "                   frame-drops    bursts of up to 10 dropped camera frames every ~2 s\n"
    "                   exposure-jitter  each camera frame up to 200 ms late\n"
    "                   sonar-stuck    one sonar sticks at its 3 m reading\n"
    "                   sloped-ground  the ground tilted 10°, the pad on a level disc in it\n"
    "                   sloped-pad     the pad on ground tilted 10°\n"
    "                   search-fast    the pad up to 12 m off, searched for at 3 m/s, PX4 SITL's\n"
    "                                  link timing\n"
    "                   follow-hills   terrain following: 40 m at 2 m/s, 3 m above hills\n"
    "                   follow-hills-slow  the same at 0.5 m/s\n"
    "                   follow-low     40 m at 2 m/s, 1 m above hills\n"
    "                   follow-step    a 1 m step up at 1 m/s, 2 m above\n"
    "                   follow-slope   a 30 % slope at 1 m/s, 2 m above\n"
    "                   follow-featureless  hills with feature-poor patches (vision starves)\n"
    "                   follow-high    8 m above hills: beyond the sonars' range\n"
    "  --runs N         runs (default 1); --seed K: the first run's seed (default 1)\n"
    "  --jobs J         runs in parallel (default 1)\n"
    "  --json           the summary as one JSON object on stdout (progress on stderr)\n"
    "  --out DIR        per-run CSV trajectories (runs/), PNG plots, summary.json, runs.jsonl,\n"
    "                   an annotated video of the first run and the flight directories\n"
    "                   (replayable with 'vtolpilot replay') of the first --record-runs runs\n"
    "                   (default 1)\n"
    "  --fc STACK       who flies the vehicle (default: the XML's <sim flight_stack>):\n"
    "                   model      our vehicle and flight-controller models, simulated time\n"
    "                   px4-sitl   PX4 SITL (SIH) as vehicle and flight controller, real time:\n"
    "                              the daemon talks to it over UDP; started and stopped per run\n"
    "                              (no wind: the wind scenarios are refused)\n"
    "  --px4-dir DIR    the PX4 SITL package (default: <sim><px4_sitl dir>, ../shared/px4-sitl)\n"
    "  --verbose        the loop's log (state changes, events) of every run, on stderr\n"
    "Exit status: 0 when every run was safe and as its scenario expects, 1 otherwise, 2 on\n"
    "bad arguments.\n";

namespace {

int sim_usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot sim: " << message << " (see 'vtolpilot sim --help')\n";
  return kExitUsage;
}

std::string run_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "run_%03d", index);
  return name;
}

}  // namespace

int cmd_sim(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(
      argv, {"config", "scenario", "runs", "seed", "jobs", "out", "record-runs", "fc", "px4-dir"},
      {"json", "verbose"});
  if (!args) return sim_usage_error(err, args.error().message);
  if (!args->has("config")) return sim_usage_error(err, "--config FILE is required");
  Expected<std::uint64_t> runs = args->get_count("runs", 1);
  Expected<std::uint64_t> seed = args->get_count("seed", 1);
  Expected<std::uint64_t> jobs = args->get_count("jobs", 1);
  Expected<std::uint64_t> record_runs = args->get_count("record-runs", 1);
  for (const auto* e : {&runs, &seed, &jobs, &record_runs}) {
    if (!*e) return sim_usage_error(err, e->error().message);
  }
  if (*runs == 0 || *jobs == 0) return sim_usage_error(err, "--runs and --jobs must be at least 1");
  Expected<SimConfig> loaded = load_config(args->get("config"));
  if (!loaded) {
    err << loaded.error().message << "\n";
    return kExitUsage;
  }
  SimConfig config = std::move(loaded).value();
  const std::string scenario_name = args->get("scenario", config.sim.scenario);
  const Scenario* scenario = find_scenario(scenario_name);
  if (scenario == nullptr) return sim_usage_error(err, "unknown scenario '" + scenario_name + "'");
  scenario->apply(config);
  config.sim.scenario = scenario_name;
  config.sim.flight_stack = args->get("fc", config.sim.flight_stack);
  config.sim.px4.dir = args->get("px4-dir", config.sim.px4.dir);
  if (config.sim.flight_stack != "model" && config.sim.flight_stack != "px4-sitl") {
    return sim_usage_error(err, "--fc must be model or px4-sitl");
  }
  if (config.sim.role == "report" && config.sim.flight_stack != "px4-sitl") {
    return sim_usage_error(err, "scenario '" + scenario_name +
                                    "' lands by the FC's own precision landing: --fc px4-sitl");
  }
  const WindOptions& wind = config.sim.wind;
  if (config.sim.flight_stack == "px4-sitl" &&
      (wind.steady_north_m_s != 0 || wind.steady_east_m_s != 0 || wind.gust_max_m_s != 0 ||
       wind.turbulence_sigma_m_s != 0 || wind.turbulence_vertical_sigma_m_s != 0)) {
    return sim_usage_error(err, "scenario '" + scenario_name +
                                    "' has wind, which the px4-sitl flight stack does not "
                                    "simulate (SIH here has none)");
  }

  const bool json = args->has("json");
  const bool verbose = args->has("verbose");
  std::ostream& progress = json ? err : out;
  const std::string out_dir = args->get("out");
  if (!out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(out_dir) / "runs", ec);
    if (ec) {
      err << "vtolpilot sim: cannot create " << out_dir << ": " << ec.message() << "\n";
      return kExitFailed;
    }
  }

  // With --jobs > 1 runs are the unit of parallelism: OpenCV's own worker threads would only
  // contend. One job keeps them (the renderer and vision use both cores).
  if (*jobs > 1) cv::setNumThreads(1);
  const int n = static_cast<int>(*runs);
  std::vector<RunResult> results(static_cast<std::size_t>(n));
  std::atomic<int> next{0};
  std::mutex print;
  auto worker = [&] {
    for (int i = next++; i < n; i = next++) {
      RunOutputs outputs;
      if (!out_dir.empty()) {
        if (static_cast<std::uint64_t>(i) < *record_runs)
          outputs.flight_dir = out_dir + "/flights/" + run_name(i);
        if (i == 0) outputs.video_path = out_dir + "/" + run_name(i) + ".avi";
      }
      std::function<void(const std::string&)> log;
      if (verbose) {
        log = [&err, &print, i](const std::string& line) {
          std::lock_guard<std::mutex> lock(print);
          err << "[run " << i + 1 << "] " << line << "\n";
        };
      }
      RunResult r = run_simulation(config, scenario_name, i, *seed + static_cast<std::uint64_t>(i),
                                   outputs, JudgeOptions{}, log);
      if (!out_dir.empty())
        (void)write_trajectory_csv(out_dir + "/runs/" + run_name(i) + ".csv", r);
      std::lock_guard<std::mutex> lock(print);
      progress << progress_line(r, n) << std::endl;
      r.trajectory.shrink_to_fit();
      results[static_cast<std::size_t>(i)] = std::move(r);
    }
  };
  std::vector<std::thread> threads;
  for (std::uint64_t j = 1; j < std::min<std::uint64_t>(*jobs, *runs); ++j)
    threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();

  const SimSummary summary = summarise(scenario_name, *seed, results);
  char rss[48];
  std::snprintf(rss, sizeof rss, "peak RSS %.1f MB\n", process_resources().peak_rss_mb);
  progress << rss;
  if (json) {
    out << to_json(summary).str() << "\n";
  } else {
    out << summary_text(summary);
  }
  if (!out_dir.empty()) {
    std::ofstream(out_dir + "/summary.json") << to_json(summary).str() << "\n";
    std::ofstream runs_file(out_dir + "/runs.jsonl");
    for (const RunResult& r : results) runs_file << to_json(r).str() << "\n";
    if (Status s = write_plots(out_dir, results, config.detector.pad_radius_m); !s)
      err << "vtolpilot sim: " << s.error().message << "\n";
  }
  return summary.unsafe == 0 && summary.unexpected == 0 ? kExitOk : kExitFailed;
}

}  // namespace vtol
