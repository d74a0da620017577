#include "vtolpilot/app/cmd_calibrate_hsv.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <optional>
#include <ostream>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/app/frame_source.hpp"
#include "vtolpilot/vision/hsv.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {

const char* const kUsageCalibrateHsv =
    "usage: vtolpilot calibrate hsv --input VIDEO|DIR --profile NAME [--roi x,y,w,h]\n"
    "                               [--config FILE] [--out FILE] [--max-frames N]\n"
    "\n"
    "Proposes colour thresholds for the pad from frames that show it: the pixels inside the\n"
    "ellipse inscribed in --roi, or, without it, those of the dominant saturated red-ish disc\n"
    "of each frame. Prints the <hsv_profile name=NAME .../> element, or writes it to --out;\n"
    "paste it into the <detector> element of the configuration and select it with\n"
    "<detector hsv=\"NAME\">. With --config, also reports in how many frames the detector of\n"
    "that configuration finds the pad with the proposed profile.\n"
    "  --max-frames N  use at most N frames (default 200)\n";

namespace {

int hsv_usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot calibrate hsv: " << message << " (see 'vtolpilot calibrate hsv --help')\n";
  return kExitUsage;
}

std::optional<cv::Rect> parse_roi(const std::string& text) {
  int x = 0, y = 0, w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &x, &y, &w, &h, &tail) != 4) return std::nullopt;
  if (x < 0 || y < 0 || w <= 0 || h <= 0) return std::nullopt;
  return cv::Rect(x, y, w, h);
}

}  // namespace

int cmd_calibrate_hsv(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (std::find(argv.begin(), argv.end(), "--help") != argv.end()) {
    out << kUsageCalibrateHsv;
    return kExitOk;
  }
  Expected<CommandArgs> args =
      CommandArgs::parse(argv, {"input", "roi", "profile", "config", "out", "max-frames"}, {});
  if (!args) return hsv_usage_error(err, args.error().message);
  if (!args->has("input")) return hsv_usage_error(err, "--input VIDEO|DIR is required");
  if (!args->has("profile") || args->get("profile").empty())
    return hsv_usage_error(err, "--profile NAME is required");
  std::optional<cv::Rect> roi;
  if (args->has("roi")) {
    roi = parse_roi(args->get("roi"));
    if (!roi) return hsv_usage_error(err, "--roi wants x,y,w,h in pixels");
  }
  Expected<std::uint64_t> max_frames = args->get_count("max-frames", 200);
  if (!max_frames) return hsv_usage_error(err, max_frames.error().message);
  std::optional<Config> config;
  if (args->has("config")) {
    Expected<SimConfig> loaded = load_config(args->get("config"));
    if (!loaded) {
      err << loaded.error().message << "\n";
      return kExitUsage;
    }
    config = std::move(loaded).value();
  }
  // The proposal does not depend on frame times: any rate will do.
  Expected<FrameSource> input = FrameSource::open(args->get("input"), 1.0);
  if (!input) return hsv_usage_error(err, input.error().message);
  std::vector<cv::Mat> frames;
  cv::Mat bgr;
  std::string file;
  TimeUs t_us = 0;
  while (frames.size() < *max_frames) {
    Expected<bool> more = input->next(bgr, file, t_us);
    if (!more) {
      err << "vtolpilot calibrate hsv: " << more.error().message << "\n";
      return kExitFailed;
    }
    if (!*more) break;
    frames.push_back(bgr.clone());
  }
  Expected<HsvProfile> profile = calibrate_hsv(frames, roi, args->get("profile"));
  if (!profile) {
    err << "vtolpilot calibrate hsv: " << profile.error().message << "\n";
    return kExitFailed;
  }
  const std::string element = hsv_profile_xml(*profile);
  if (args->has("out")) {
    std::ofstream file_out(args->get("out"));
    file_out << element << "\n";
    file_out.close();
    if (!file_out) {
      err << "vtolpilot calibrate hsv: cannot write " << args->get("out") << "\n";
      return kExitFailed;
    }
    out << "wrote " << args->get("out") << "\n";
  } else {
    out << element << "\n";
  }
  if (config) {
    DetectorOptions options = config->detector;
    // The proposal replaces a profile of the same name.
    options.hsv_profiles.erase(
        std::remove_if(options.hsv_profiles.begin(), options.hsv_profiles.end(),
                       [&](const HsvProfile& p) { return p.name == profile->name; }),
        options.hsv_profiles.end());
    options.hsv_profiles.push_back(*profile);
    options.hsv_profile = profile->name;
    Expected<PadDetector> detector = PadDetector::create(options, config->lens, config->mount,
                                                         frames.front().cols, frames.front().rows);
    if (!detector) {
      err << "vtolpilot calibrate hsv: " << detector.error().message << "\n";
      return kExitFailed;
    }
    int found = 0;
    for (const cv::Mat& f : frames) {
      detector->reset_tracking();
      found += detector->detect(f, 0, std::nullopt).found;
    }
    out << "pad found with profile '" << profile->name << "' in " << found << " of "
        << frames.size() << " frames\n";
  }
  return kExitOk;
}

}  // namespace vtol
