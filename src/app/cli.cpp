#include "vtolpilot/app/cli.hpp"

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <sstream>

#include "vtolpilot/app/cmd_calibrate_camera.hpp"
#include "vtolpilot/app/cmd_calibrate_hsv.hpp"
#include "vtolpilot/app/cmd_detect.hpp"
#include "vtolpilot/app/cmd_evaluate.hpp"
#include "vtolpilot/app/cmd_flow.hpp"
#include "vtolpilot/app/cmd_mavlink.hpp"
#include "vtolpilot/app/cmd_padsize.hpp"
#include "vtolpilot/app/cmd_selftest.hpp"
#include "vtolpilot/app/cmd_sim.hpp"
#include "vtolpilot/app/cmd_sonar.hpp"
#include "vtolpilot/core/build_info.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/core/resources.hpp"
#include "vtolpilot/loop/loop.hpp"
#include "vtolpilot/record/flight_dir.hpp"

namespace vtol {

int usage_error(std::ostream& err, const std::string& command, const std::string& message) {
  err << "vtolpilot " << command << ": " << message << " (see 'vtolpilot " << command
      << " --help')\n";
  return kExitUsage;
}

// Loads the configuration or prints every error it has; nothing is touched on failure.
Expected<SimConfig> load_or_report(const CommandArgs& args, const std::string& command,
                                   std::ostream& err) {
  if (!args.has("config")) {
    usage_error(err, command, "--config FILE is required");
    return make_error(ErrorCode::kInvalidArgument, "no config");
  }
  Expected<SimConfig> config = load_config(args.get("config"));
  if (!config) err << config.error().message << "\n";
  return config;
}

void sleep_until_monotonic(TimeUs t_us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_us / kUsPerSecond);
  ts.tv_nsec = static_cast<long>((t_us % kUsPerSecond) * 1000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

namespace {

struct Command {
  const char* name;
  const char* summary;
  const char* usage;  // full help text
  int (*handler)(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
};

const char* kMainHelp =
    "usage: vtolpilot <command> [options]\n"
    "\n"
    "Lands a multicopter on a marked pad, and launches it from one, with a downward fisheye\n"
    "camera, four sonars and MAVLink to the flight controller.\n"
    "\n"
    "commands:\n";

bool help_requested(const std::vector<std::string>& args) {
  return std::find(args.begin(), args.end(), "--help") != args.end() ||
         std::find(args.begin(), args.end(), "-h") != args.end();
}

void print_summary(std::ostream& out, const char* what, const LoopSummary& s) {
  out << "vtolpilot " << what << ": " << s.ticks << " ticks, " << s.frames
      << " frames, stopped: " << to_string(s.reason) << "\n";
  out << "final state: " << to_string(s.final_state) << "\n";
  out << "link: " << s.link.frames_from_fc << " frames from the flight controller ("
      << s.link.heartbeats << " heartbeats, " << s.link.frames_ignored << " from others ignored), "
      << s.link.frames_sent << " sent; parser: " << s.parser.frames_ok << " ok, "
      << s.parser.crc_errors << " CRC errors, " << s.parser.lost_frames << " lost, "
      << s.parser.garbage_bytes << " garbage bytes\n";
  out << s.timing.table();
  const ProcessResources r = process_resources();
  char line[128];
  std::snprintf(line, sizeof line, "resources: peak RSS %.1f MB, CPU %.2f ms per tick\n",
                r.peak_rss_mb, s.ticks > 0 ? r.cpu_s * 1e3 / static_cast<double>(s.ticks) : 0.0);
  out << line;
}

// Runs the loop over the configuration's devices; `record_dir` empty: no recording.
int run_loop(const SimConfig& config, const std::string& record_dir, const std::string& source,
             std::uint64_t max_ticks, const FlightMeta* input_meta, std::ostream& out,
             std::ostream& err) {
  MonotonicClock monotonic;
  SimClock replay_clock;
  const bool replayed = config.loop.clock == "replay";
  const Clock& clock = replayed ? static_cast<const Clock&>(replay_clock) : monotonic;

  Expected<OwnedDevices> devices = make_devices(
      {config.camera, config.adc, config.serial, config.status_light, config.rangefinder}, clock);
  if (!devices) {
    err << "vtolpilot: " << devices.error().message << "\n";
    return kExitUsage;
  }

  std::unique_ptr<FlightRecorder> recorder;
  if (!record_dir.empty()) {
    FlightMeta meta;
    meta.producer =
        std::string("vtolpilot ") + build_info().version + " " + build_info().git_revision;
    meta.source = source;
    // Replays keep the recording's offset so that their tlogs carry the same stamps.
    meta.epoch_offset_us = input_meta != nullptr ? input_meta->epoch_offset_us
                           : replayed            ? 0
                                                 : wall_clock_epoch_us() - monotonic.now_us();
    RecorderContents contents;
    contents.sensors = source != "replay";
    Expected<std::unique_ptr<FlightRecorder>> opened =
        FlightRecorder::open(record_dir, config.record, contents, meta, print_config(config));
    if (!opened) {
      err << "vtolpilot: " << opened.error().message << "\n";
      return kExitFailed;
    }
    recorder = std::move(opened).value();
  }

  SystemdNotifier notifier;
  SignalStop stop;
  LoopDevices loop_devices{*devices->camera, *devices->adc, *devices->serial, *devices->light,
                           devices->rangefinder.get()};
  LoopTime time{clock, replayed ? &replay_clock : nullptr, monotonic,
                replayed ? std::function<void(TimeUs)>() : sleep_until_monotonic};
  LoopServices services{notifier, stop, recorder.get(), [&err, &clock](const std::string& line) {
                          char stamp[32];
                          std::snprintf(stamp, sizeof stamp, "[%10.3f] ", us_to_s(clock.now_us()));
                          err << stamp << line << "\n";
                        }};
  Loop loop(config, loop_devices, time, services);
  if (replayed) {
    // Recorded inputs that cannot be read are bad input, not a fault to wait out: say where.
    loop.start();
    if (!loop.devices_opened()) {
      err << "vtolpilot " << source << ": " << loop.open_failure() << "\n";
      return kExitUsage;
    }
  }
  const LoopSummary summary = loop.run(max_ticks);
  print_summary(out, source.c_str(), summary);
  if (recorder) {
    // A recording stopped mid-run is still closed: what it holds is readable.
    const Status finished = recorder->finish(summary.timing.json());
    if (!summary.recording_failure.empty()) {
      err << "vtolpilot: recording stopped: " << summary.recording_failure << "\n";
    } else if (!finished) {
      err << "vtolpilot: " << finished.error().message << "\n";
    }
    out << "flight directory: " << recorder->paths().dir << "\n";
    if (!summary.recording_failure.empty() || !finished) return kExitFailed;
  }
  return kExitOk;
}

// ---- commands -----------------------------------------------------------------------------------

int cmd_run(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(argv, {"config", "record", "max-ticks"}, {});
  if (!args) return usage_error(err, "run", args.error().message);
  Expected<SimConfig> config = load_or_report(*args, "run", err);
  if (!config) return kExitUsage;
  Expected<std::uint64_t> max_ticks = args->get_count("max-ticks", 0);
  if (!max_ticks) return usage_error(err, "run", max_ticks.error().message);
  return run_loop(*config, args->get("record"), "run", *max_ticks, nullptr, out, err);
}

int cmd_record(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(argv, {"config", "out", "max-ticks"}, {});
  if (!args) return usage_error(err, "record", args.error().message);
  if (!args->has("out")) return usage_error(err, "record", "--out DIR is required");
  Expected<SimConfig> config = load_or_report(*args, "record", err);
  if (!config) return kExitUsage;
  Expected<std::uint64_t> max_ticks = args->get_count("max-ticks", 0);
  if (!max_ticks) return usage_error(err, "record", max_ticks.error().message);
  return run_loop(*config, args->get("out"), "record", *max_ticks, nullptr, out, err);
}

int cmd_replay(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args =
      CommandArgs::parse(argv, {"config", "flight", "out", "max-ticks"}, {});
  if (!args) return usage_error(err, "replay", args.error().message);
  if (!args->has("flight")) return usage_error(err, "replay", "--flight DIR is required");
  Expected<SimConfig> config = load_or_report(*args, "replay", err);
  if (!config) return kExitUsage;
  Expected<std::uint64_t> max_ticks = args->get_count("max-ticks", 0);
  if (!max_ticks) return usage_error(err, "replay", max_ticks.error().message);
  Expected<FlightMeta> meta = read_flight_meta(args->get("flight"));
  if (!meta) {
    err << "vtolpilot replay: " << meta.error().message << "\n";
    return kExitUsage;
  }
  Expected<SimConfig> replayed = replay_config(*config, args->get("flight"));
  if (!replayed) {
    err << "vtolpilot replay: " << replayed.error().message << "\n";
    return kExitUsage;
  }
  return run_loop(*replayed, args->get("out"), "replay", *max_ticks, &*meta, out, err);
}

int cmd_config(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(argv, {"config"}, {"print", "reference"});
  if (!args) return usage_error(err, "config", args.error().message);
  if (args->has("reference")) {
    out << config_reference_markdown();
    return kExitOk;
  }
  if (!args->has("print")) return usage_error(err, "config", "say --print or --reference");
  Expected<SimConfig> config = load_or_report(*args, "config", err);
  if (!config) return kExitUsage;
  out << print_config(*config);
  return kExitOk;
}

int cmd_version(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(argv, {}, {});
  if (!args) return usage_error(err, "version", args.error().message);
  const BuildInfo& b = build_info();
  out << "vtolpilot " << b.version << "\n"
      << "git revision: " << b.git_revision << "\n"
      << "build type: " << b.build_type << "\n"
      << "target architecture: " << b.target_arch << "\n"
      << "compiler: " << b.compiler << "\n";
  return kExitOk;
}

const char* const kUsageCalibrate =
    "usage: vtolpilot calibrate camera --images DIR --board WxH --square M [--config FILE] [--out "
    "FILE]\n"
    "       vtolpilot calibrate hsv --input VIDEO|DIR --profile NAME [--roi x,y,w,h] [--config "
    "FILE] [--out FILE]\n"
    "camera: fisheye (Kannala-Brandt) calibration from chessboard images; writes the <camera> lens "
    "block.\n"
    "hsv: proposes colour thresholds for the pad from frames showing it; writes a named profile.\n";

// `calibrate` has two subjects, each its own command.
int cmd_calibrate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty()) return usage_error(err, "calibrate", "say what to calibrate: camera or hsv");
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  const bool help = help_requested(rest);
  if (args[0] == "camera") {
    if (help) {
      out << kUsageCalibrateCamera;
      return kExitOk;
    }
    return cmd_calibrate_camera(rest, out, err);
  }
  if (args[0] == "hsv") {
    if (help) {
      out << kUsageCalibrateHsv;
      return kExitOk;
    }
    return cmd_calibrate_hsv(rest, out, err);
  }
  return usage_error(err, "calibrate", "unknown subject '" + args[0] + "' (camera or hsv)");
}

const std::vector<Command>& commands() {
  static const std::vector<Command> kCommands = {
      {"run", "the daemon: the loop on the configured devices",
       "usage: vtolpilot run --config FILE [--record DIR] [--max-ticks N]\n"
       "Runs the loop on the devices the configuration names until SIGINT/SIGTERM (or N ticks).\n"
       "With a replay clock in the configuration it runs as fast as the CPU allows.\n"
       "  --record DIR   also write a flight directory (frames, ADC, tlog, decisions)\n",
       cmd_run},
      {"record", "run and write a flight directory",
       "usage: vtolpilot record --config FILE --out DIR [--max-ticks N]\n"
       "The same as 'run --record DIR': the loop on the configured devices, recorded.\n",
       cmd_record},
      {"replay", "the loop over a recorded flight, deterministic",
       "usage: vtolpilot replay --config FILE --flight DIR [--out DIR] [--max-ticks N]\n"
       "Feeds a flight directory's frames, ADC samples and received MAVLink to the same loop, on\n"
       "the recording's time, as fast as the CPU allows. The same inputs give byte-identical\n"
       "decisions.jsonl and flight.tlog in --out (timing.json holds the measured durations).\n",
       cmd_replay},
      {"selftest", "open and exercise every configured device", kUsageSelftest, cmd_selftest},
      {"config", "print the effective configuration or the reference",
       "usage: vtolpilot config --config FILE --print\n"
       "       vtolpilot config --reference\n"
       "--print: the configuration with every default filled in (XML that loads back the same).\n"
       "--reference: the Markdown table of every element and attribute (docs/configuration.md).\n",
       cmd_config},
      {"detect", "landing-pad detection over a video or an image directory", kUsageDetect,
       cmd_detect},
      {"flow", "optical flow, focus of expansion and time-to-contact over frames", kUsageFlow,
       cmd_flow},
      {"calibrate", "camera (fisheye) or pad-colour (HSV) calibration", kUsageCalibrate,
       cmd_calibrate},
      {"padsize", "the pad's apparent radius at heights and offsets", kUsagePadsize, cmd_padsize},
      {"mavlink", "decode a telemetry log (.tlog): one line per message", kUsageMavlink,
       cmd_mavlink},
      {"sim", "closed-loop simulator and Monte-Carlo evaluation", kUsageSim, cmd_sim},
      {"evaluate", "an estimated trajectory against a reference: APE, RPE, error maps",
       kUsageEvaluate, cmd_evaluate},
      {"export", "a flight directory's own estimates as a TUM trajectory", kUsageExport,
       cmd_export},
      {"sonar", "sonar filter, ground plane and height filter, live or from a CSV", kUsageSonar,
       cmd_sonar},
      {"version", "version, git revision, build type, target architecture",
       "usage: vtolpilot version\n", cmd_version},
  };
  return kCommands;
}

}  // namespace

Expected<CommandArgs> CommandArgs::parse(const std::vector<std::string>& args,
                                         const std::vector<std::string>& value_options,
                                         const std::vector<std::string>& flags) {
  CommandArgs parsed;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0)
      return make_error(ErrorCode::kInvalidArgument, "unexpected argument '" + a + "'");
    const std::string name = a.substr(2);
    if (std::find(flags.begin(), flags.end(), name) != flags.end()) {
      parsed.values_[name] = "true";
    } else if (std::find(value_options.begin(), value_options.end(), name) != value_options.end()) {
      if (i + 1 >= args.size())
        return make_error(ErrorCode::kInvalidArgument, a + " needs a value");
      parsed.values_[name] = args[++i];
    } else {
      return make_error(ErrorCode::kInvalidArgument, "unknown option '" + a + "'");
    }
  }
  return parsed;
}

std::string CommandArgs::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

Expected<std::uint64_t> CommandArgs::get_count(const std::string& name,
                                               std::uint64_t fallback) const {
  if (!has(name)) return fallback;
  const std::string v = get(name);
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || v[0] == '-') {
    return make_error(ErrorCode::kInvalidArgument,
                      "--" + name + " needs a whole number, got '" + v + "'");
  }
  return static_cast<std::uint64_t>(n);
}

Expected<double> CommandArgs::get_seconds(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  const std::string v = get(name);
  char* end = nullptr;
  const double s = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(s > 0) || s > 3600) {
    return make_error(ErrorCode::kInvalidArgument,
                      "--" + name + " needs seconds in (0, 3600], got '" + v + "'");
  }
  return s;
}

Expected<double> CommandArgs::get_number(const std::string& name, double fallback, double lo,
                                         double hi) const {
  if (!has(name)) return fallback;
  const std::string v = get(name);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x >= lo && x <= hi)) {
    return make_error(ErrorCode::kInvalidArgument, "--" + name + " needs a number in [" +
                                                       json_number(lo) + ", " + json_number(hi) +
                                                       "], got '" + v + "'");
  }
  return x;
}

Expected<SimConfig> replay_config(const SimConfig& base, const std::string& flight_dir) {
  Expected<FlightMeta> meta = read_flight_meta(flight_dir);
  if (!meta) return meta.error();
  const FlightPaths paths{std::filesystem::absolute(flight_dir).lexically_normal().string()};
  SimConfig c = base;
  c.camera.type = "images";
  c.camera.path = paths.frames();
  c.camera.timestamps = paths.frames_csv();
  c.adc.type = "csv";
  c.adc.path = paths.adc();
  c.serial.type = "tlog";
  c.serial.path = paths.tlog();
  c.serial.replay_system_id = c.mavlink.fc_system_id;
  c.serial.replay_component_id = c.mavlink.fc_component_id;
  c.serial.tlog_epoch_offset_us = meta->epoch_offset_us;
  c.status_light.type = "memory";
  c.loop.clock = "replay";
  return c;
}

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::ostream& to = args.empty() ? err : out;
    to << kMainHelp;
    for (const Command& c : commands()) {
      char line[128];
      std::snprintf(line, sizeof line, "  %-10s %s\n", c.name, c.summary);
      to << line;
    }
    to << "\n'vtolpilot <command> --help' describes a command.\n";
    return args.empty() ? kExitUsage : kExitOk;
  }
  if (args[0] == "--version") return cmd_version({}, out, err);
  for (const Command& c : commands()) {
    if (args[0] != c.name) continue;
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    // `calibrate SUBJECT --help` is answered by the subject's own usage.
    const bool has_subject =
        c.handler == cmd_calibrate && !rest.empty() && rest[0].rfind("--", 0) != 0;
    if (!has_subject && help_requested(rest)) {
      out << c.usage;
      return kExitOk;
    }
    return c.handler(rest, out, err);
  }
  err << "vtolpilot: unknown command '" << args[0] << "' (see 'vtolpilot --help')\n";
  return kExitUsage;
}

}  // namespace vtol
