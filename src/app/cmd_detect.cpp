#include "vtolpilot/app/cmd_detect.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <ostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/app/frame_source.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/loop/decision_log.hpp"
#include "vtolpilot/vision/camera_model.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {

const char* const kUsageDetect =
    "usage: vtolpilot detect --config FILE --input VIDEO|DIR [--json] [--annotate OUT]\n"
    "                        [--height M]\n"
    "\n"
    "Runs the landing-pad detector (<detector> settings, active HSV profile, camera lens of\n"
    "FILE) over a video or the images of a directory in name order, as consecutive frames so\n"
    "tracking works across them. Frame times come from a frames.csv in DIR when there is one,\n"
    "else from the video's frame rate or the configured camera rate. frames.csv's optional\n"
    "columns roll, pitch (rad) and height (m) give each frame's attitude and camera height\n"
    "(docs/replay-format.md); without them the camera is taken as level within\n"
    "<detector level_prior_tilt> and the whole plausible height range is searched.\n"
    "\n"
    "  --json          one JSON object per frame: frame, file, found, u, v, r (px), confidence,\n"
    "                  tracked, ms (detector time measured around the call)\n"
    "  --annotate OUT  write each frame to the directory OUT (created) as PNG with the ROI\n"
    "                  (yellow), the colour mask's outline (cyan), the detected circle (green)\n"
    "                  and its centre (red cross)\n"
    "  --height M      camera height in metres for every frame (narrows the size search),\n"
    "                  in place of frames.csv's height column\n";

namespace {

int detect_usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot detect: " << message << " (see 'vtolpilot detect --help')\n";
  return kExitUsage;
}

void annotate(cv::Mat& image, const PadDetector& detector, const PadDetection& d) {
  const cv::Point pp(static_cast<int>(std::lround(detector.camera().lens().cx_px)),
                     static_cast<int>(std::lround(detector.camera().lens().cy_px)));
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(detector.mask(image), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::circle(image, pp, static_cast<int>(std::lround(detector.options().roi_radius_px)),
             cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  cv::drawContours(image, outline, -1, cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
  if (!d.found) return;
  constexpr int kShift = 4;  // sub-pixel drawing
  const cv::Point c(static_cast<int>(std::lround(d.u_px * (1 << kShift))),
                    static_cast<int>(std::lround(d.v_px * (1 << kShift))));
  cv::circle(image, c, static_cast<int>(std::lround(d.r_px * (1 << kShift))), cv::Scalar(0, 255, 0),
             2, cv::LINE_AA, kShift);
  const int arm = 6 << kShift;
  cv::line(image, c - cv::Point(arm, 0), c + cv::Point(arm, 0), cv::Scalar(0, 0, 255), 1,
           cv::LINE_AA, kShift);
  cv::line(image, c - cv::Point(0, arm), c + cv::Point(0, arm), cv::Scalar(0, 0, 255), 1,
           cv::LINE_AA, kShift);
}

}  // namespace

int cmd_detect(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (std::find(argv.begin(), argv.end(), "--help") != argv.end()) {
    out << kUsageDetect;
    return kExitOk;
  }
  Expected<CommandArgs> args =
      CommandArgs::parse(argv, {"config", "input", "annotate", "height"}, {"json"});
  if (!args) return detect_usage_error(err, args.error().message);
  if (!args->has("config")) return detect_usage_error(err, "--config FILE is required");
  if (!args->has("input")) return detect_usage_error(err, "--input VIDEO|DIR is required");
  std::optional<double> height_m;
  if (args->has("height")) {
    char* end = nullptr;
    const std::string text = args->get("height");
    const double h = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(h > 0)) {
      return detect_usage_error(err, "--height wants a positive number of metres");
    }
    height_m = h;
  }
  Expected<SimConfig> config = load_config(args->get("config"));
  if (!config) {
    err << config.error().message << "\n";
    return kExitUsage;
  }
  Expected<FrameSource> frames = FrameSource::open(args->get("input"), config->camera.rate_hz);
  if (!frames) return detect_usage_error(err, frames.error().message);
  const std::string annotate_dir = args->get("annotate");
  if (!annotate_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(annotate_dir, ec);
    if (ec) {
      err << "vtolpilot detect: cannot create " << annotate_dir << ": " << ec.message() << "\n";
      return kExitFailed;
    }
  }
  const bool json = args->has("json");

  MonotonicClock clock;
  std::optional<PadDetector> detector;
  cv::Mat bgr;
  std::string file;
  TimeUs t_us = 0;
  for (;;) {
    Expected<bool> more = frames->next(bgr, file, t_us);
    if (!more) {
      err << "vtolpilot detect: " << more.error().message << "\n";
      return kExitFailed;
    }
    if (!*more) break;
    const std::size_t n = frames->index() - 1;
    if (!detector || detector->camera().width_px() != bgr.cols ||
        detector->camera().height_px() != bgr.rows) {
      Expected<PadDetector> made =
          PadDetector::create(config->detector, config->lens, config->mount, bgr.cols, bgr.rows);
      if (!made) {
        err << "vtolpilot detect: " << made.error().message << "\n";
        return kExitUsage;
      }
      detector.emplace(std::move(made).value());
    }
    // frames.csv's attitude and height, when it has them (--height wins over the column).
    const FrameAttitude& a = frames->attitude();
    const std::optional<double> frame_height_m = height_m ? height_m : a.height_m;
    std::optional<Eigen::Vector3d> down_camera;
    if (a.has_tilt()) {
      const Eigen::Matrix3d R_ned_camera =
          CameraModel::rotation_ned_body(*a.roll_rad, *a.pitch_rad, 0.0) *
          detector->camera().R_body_camera();
      down_camera = R_ned_camera.transpose() * Eigen::Vector3d::UnitZ();
    }
    const TimeUs start_us = clock.now_us();
    const PadDetection d = detector->detect(bgr, t_us, frame_height_m, down_camera);
    const double ms = static_cast<double>(clock.now_us() - start_us) * 1e-3;
    if (json) {
      JsonObject o;
      o.field("frame", static_cast<std::uint64_t>(n)).field("file", file);
      add_pad_fields(o, d);
      o.field("ms", ms);
      out << o.str() << "\n";
    } else {
      char line[256];
      if (d.found) {
        std::snprintf(line, sizeof line,
                      "%zu %s: pad at (%.2f, %.2f) r %.2f px, confidence %.2f, %.2f ms\n", n,
                      file.c_str(), d.u_px, d.v_px, d.r_px, d.confidence, ms);
      } else {
        std::snprintf(line, sizeof line, "%zu %s: no pad, %.2f ms\n", n, file.c_str(), ms);
      }
      out << line;
    }
    if (!annotate_dir.empty()) {
      cv::Mat drawn = bgr.clone();
      annotate(drawn, *detector, d);
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06zu.png", n);
      const std::string path = annotate_dir + "/" + name;
      if (!cv::imwrite(path, drawn)) {
        err << "vtolpilot detect: cannot write " << path << "\n";
        return kExitFailed;
      }
    }
  }
  return kExitOk;
}

}  // namespace vtol
