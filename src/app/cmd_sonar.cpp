#include "vtolpilot/app/cmd_sonar.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <thread>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/hal/adc_backends.hpp"
#include "vtolpilot/loop/decision_log.hpp"
#include "vtolpilot/loop/service.hpp"
#include "vtolpilot/sense/sonar_height.hpp"

namespace vtol {

const char* const kUsageSonar =
    "usage: vtolpilot sonar --config FILE [--input CSV] [--json] [--max-samples N]\n"
    "\n"
    "Runs the sonar chain of FILE (<sonars> legs, filter and fusion, <height_filter>) over\n"
    "ADC samples and prints, per sample, the fused height at the vehicle centre, the ground's\n"
    "slope, the height filter's height and rate, and each leg's range and status (ok,\n"
    "no-reading, below-range, above-range, stuck, spike, stale).\n"
    "\n"
    "Samples come from --input CSV (an ADC recording: t_us,ch0..ch7, e.g. a flight directory's\n"
    "adc.csv), else from the configured <adc>: its recording when its type is csv, the live ADC\n"
    "otherwise, read at <adc rate> until SIGINT/SIGTERM or N samples.\n"
    "\n"
    "No attitude is available here: the vehicle is assumed LEVEL (roll = pitch = 0), so a tilted\n"
    "vehicle shows its tilt as ground slope, and the height filter sees the sonars only (no\n"
    "flight-controller altitude, no time-to-contact).\n"
    "\n"
    "  --json            one JSON object per sample: t_us, legs {name: {channel, counts,\n"
    "                    range_m, status}}, ground {valid, fit, legs_used, height_m,\n"
    "                    height_sigma_m, ground_roll_deg, ground_pitch_deg, residual_rms_m,\n"
    "                    axis_heading_deg, axis_slope_deg}, height {started, valid, fused,\n"
    "                    height_m, rate_m_s, height_sigma_m, rate_sigma_m_s, sonar_age_us}\n"
    "                    (null where not known)\n"
    "  --max-samples N   stop after N samples (0: all / until interrupted)\n";

namespace {

int sonar_usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot sonar: " << message << " (see 'vtolpilot sonar --help')\n";
  return kExitUsage;
}

// Prints the steps and counts the statuses for the closing summary.
class SonarPrinter {
 public:
  SonarPrinter(const SonarOptions& options, bool json, std::ostream& out)
      : options_(options), json_(json), out_(out) {}

  void print(const AdcSample& sample, const SonarHeightStep& step) {
    ++samples_;
    for (std::size_t i = 0; i < step.legs.size(); ++i)
      ++statuses_[i][to_string(step.legs[i].status)];
    ++fits_[to_string(step.ground.fit)];
    if (step.height.valid) ++height_valid_;
    if (json_) {
      JsonObject o;
      o.field("t_us", step.t_us);
      add_sonar_height_fields(o, options_, sample, step);
      out_ << o.str() << "\n";
      return;
    }
    const GroundEstimate& g = step.ground;
    char line[512];
    int n = std::snprintf(line, sizeof line, "%.3f s  ", us_to_s(step.t_us));
    if (g.valid) {
      n += std::snprintf(line + n, sizeof line - n, "height %.3f m ±%.3f (%s, %d legs)", g.height_m,
                         g.height_sigma_m, to_string(g.fit), g.legs_used);
    } else {
      n += std::snprintf(line + n, sizeof line - n, "height -");
    }
    constexpr double kDeg = 180.0 / M_PI;
    if (g.plane_valid) {
      n += std::snprintf(line + n, sizeof line - n, "  ground roll %+.1f° pitch %+.1f°",
                         g.ground_roll_rad * kDeg, g.ground_pitch_rad * kDeg);
    } else if (g.axis_valid) {
      n += std::snprintf(line + n, sizeof line - n, "  ground slope %+.1f° along %.0f°",
                         g.axis_slope_rad * kDeg,
                         std::atan2(g.axis_level.y(), g.axis_level.x()) * kDeg);
    } else {
      n += std::snprintf(line + n, sizeof line - n, "  ground slope -");
    }
    const HeightEstimate& h = step.height;
    if (h.started) {
      n += std::snprintf(line + n, sizeof line - n, "  filter %.3f m %+.2f m/s ±%.3f %s",
                         h.height_m, h.rate_m_s, h.height_sigma_m(), h.valid ? "valid" : "invalid");
    } else {
      n += std::snprintf(line + n, sizeof line - n, "  filter -");
    }
    out_ << line << "  |";
    for (std::size_t i = 0; i < step.legs.size() && i < options_.legs.size(); ++i) {
      const SonarRange& r = step.legs[i];
      std::snprintf(line, sizeof line, " %s %.2f %s", options_.legs[i].name.c_str(), r.range_m,
                    to_string(r.status));
      out_ << line;
    }
    out_ << "\n";
  }

  void summary() const {
    if (json_) return;
    out_ << samples_ << " samples; height filter valid on " << height_valid_ << "; fits:";
    for (const auto& [fit, count] : fits_) out_ << " " << fit << " " << count;
    out_ << "\n";
    for (std::size_t i = 0; i < options_.legs.size(); ++i) {
      out_ << "  " << options_.legs[i].name << " (channel " << options_.legs[i].channel << "):";
      const auto it = statuses_.find(i);
      if (it != statuses_.end())
        for (const auto& [status, count] : it->second) out_ << " " << status << " " << count;
      out_ << "\n";
    }
  }

 private:
  const SonarOptions& options_;
  bool json_;
  std::ostream& out_;
  std::uint64_t samples_ = 0;
  std::uint64_t height_valid_ = 0;
  std::map<std::size_t, std::map<std::string, std::uint64_t>> statuses_;
  std::map<std::string, std::uint64_t> fits_;
};

}  // namespace

int cmd_sonar(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args =
      CommandArgs::parse(argv, {"config", "input", "max-samples"}, {"json"});
  if (!args) return sonar_usage_error(err, args.error().message);
  if (!args->has("config")) return sonar_usage_error(err, "--config FILE is required");
  Expected<std::uint64_t> max_samples = args->get_count("max-samples", 0);
  if (!max_samples) return sonar_usage_error(err, max_samples.error().message);
  Expected<SimConfig> config = load_config(args->get("config"));
  if (!config) {
    err << config.error().message << "\n";
    return kExitUsage;
  }
  const std::uint8_t channel_mask = static_cast<std::uint8_t>(config->adc.channel_mask & 0xFF);
  SonarHeight chain(config->sonars, config->height_filter);
  SonarPrinter printer(config->sonars, args->has("json"), out);
  // Level: the attitude is not known to this command.
  auto process = [&](const AdcSample& sample) {
    printer.print(sample, chain.on_sample(sample, 0.0, 0.0));
  };

  const std::string input = args->has("input")          ? args->get("input")
                            : config->adc.type == "csv" ? config->adc.path
                                                        : "";
  if (!input.empty()) {
    const Expected<std::string> text = csv::read_file(input);
    if (!text) return sonar_usage_error(err, text.error().message);
    Expected<std::vector<AdcSample>> samples = parse_adc_csv(*text, input);
    if (!samples) {
      err << "vtolpilot sonar: " << samples.error().message << "\n";  // FILE:LINE: what
      return kExitUsage;
    }
    std::uint64_t count = 0;
    for (AdcSample sample : *samples) {
      if (*max_samples != 0 && count++ >= *max_samples) break;
      // As the csv ADC delivers it: only the channels <adc channel_mask> enables.
      sample.valid_mask &= channel_mask;
      process(sample);
    }
    printer.summary();
    return kExitOk;
  }

  // Live: the configured ADC at its rate, on the monotonic clock.
  MonotonicClock clock;
  Expected<std::unique_ptr<Adc>> adc = make_adc(config->adc, clock);
  if (!adc) return sonar_usage_error(err, adc.error().message);
  if (Status opened = (*adc)->open(clock.now_us()); !opened) {
    err << "vtolpilot sonar: " << opened.error().message << "\n";
    return kExitFailed;
  }
  SignalStop stop;
  const TimeUs period_us = s_to_us(1.0 / config->adc.rate_hz);
  TimeUs next_us = clock.now_us();
  std::string last_error;
  for (std::uint64_t count = 0; *max_samples == 0 || count < *max_samples; ++count) {
    if (stop.stop_requested()) break;
    const TimeUs now_us = clock.now_us();
    Expected<AdcSample> sample = (*adc)->read(now_us);
    if (sample) {
      process(*sample);
      last_error.clear();
    } else {
      if (sample.error().message != last_error) {
        last_error = sample.error().message;  // once per distinct failure, not per sample
        err << "vtolpilot sonar: " << last_error << "\n";
      }
      printer.print(AdcSample{}, chain.at(now_us));  // legs turn stale
    }
    next_us += period_us;
    if (next_us > clock.now_us()) {
      std::this_thread::sleep_for(std::chrono::microseconds(next_us - clock.now_us()));
    } else {
      next_us = clock.now_us();
    }
  }
  printer.summary();
  return kExitOk;
}

}  // namespace vtol
