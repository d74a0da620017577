#include "vtolpilot/app/cmd_detect.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <ostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {

const char* const kUsageDetect =
    "usage: vtolpilot detect --config FILE --input VIDEO|DIR [--json] [--annotate OUT]\n"
    "                        [--height M]\n"
    "\n"
    "Runs the landing-pad detector (<detector> settings, active HSV profile, camera lens of\n"
    "FILE) over a video or the images of a directory in name order. Frames are taken as\n"
    "consecutive at the configured camera rate, so tracking works across them.\n"
    "\n"
    "  --json          one JSON object per frame: frame, file, found, u, v, r (px), confidence,\n"
    "                  tracked, ms (detector time measured around the call)\n"
    "  --annotate OUT  write each frame to the directory OUT (created) as PNG with the ROI\n"
    "                  (yellow), the colour mask's outline (cyan), the detected circle (green)\n"
    "                  and its centre (red cross)\n"
    "  --height M      camera height in metres for every frame (narrows the radius search);\n"
    "                  without it the detector searches the whole plausible range\n";

namespace {

int detect_usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot detect: " << message << " (see 'vtolpilot detect --help')\n";
  return kExitUsage;
}

bool is_image_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm"}) {
    if (ext == e) return true;
  }
  return false;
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

Expected<InputFrames> InputFrames::open(const std::string& input) {
  InputFrames s;
  std::error_code ec;
  if (std::filesystem::is_directory(input, ec)) {
    for (const auto& entry : std::filesystem::directory_iterator(input, ec)) {
      if (entry.is_regular_file() && is_image_file(entry.path()))
        s.files_.push_back(entry.path().string());
    }
    std::sort(s.files_.begin(), s.files_.end());
    if (s.files_.empty()) return make_error(ErrorCode::kNotFound, "no images in " + input);
    return s;
  }
  if (std::filesystem::is_regular_file(input, ec)) {
    s.video_ = std::make_shared<cv::VideoCapture>(input);
    if (!s.video_->isOpened()) return make_error(ErrorCode::kIo, "cannot decode video " + input);
    s.video_name_ = std::filesystem::path(input).filename().string();
    return s;
  }
  return make_error(ErrorCode::kNotFound, input + ": no such file or directory");
}

Expected<bool> InputFrames::next(cv::Mat& bgr, std::string& file) {
  if (video_) {
    if (!video_->read(bgr) || bgr.empty()) return false;
    file = video_name_;
  } else {
    if (index_ >= files_.size()) return false;
    bgr = cv::imread(files_[index_], cv::IMREAD_COLOR);
    file = std::filesystem::path(files_[index_]).filename().string();
    if (bgr.empty()) return make_error(ErrorCode::kIo, "cannot read image " + files_[index_]);
  }
  ++index_;
  return true;
}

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
  Expected<Config> config = load_config(args->get("config"));
  if (!config) {
    err << config.error().message << "\n";
    return kExitUsage;
  }
  Expected<InputFrames> frames = InputFrames::open(args->get("input"));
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
  const TimeUs period_us = static_cast<TimeUs>(1e6 / std::max(0.1, config->camera.rate_hz));

  MonotonicClock clock;
  std::optional<PadDetector> detector;
  cv::Mat bgr;
  std::string file;
  for (;;) {
    Expected<bool> more = frames->next(bgr, file);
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
    const TimeUs t_us = static_cast<TimeUs>(n) * period_us;
    const TimeUs start_us = clock.now_us();
    const PadDetection d = detector->detect(bgr, t_us, height_m);
    const double ms = static_cast<double>(clock.now_us() - start_us) * 1e-3;
    if (json) {
      JsonObject o;
      o.field("frame", static_cast<std::uint64_t>(n)).field("file", file).field("found", d.found);
      if (d.found) {
        o.field("u", d.u_px).field("v", d.v_px).field("r", d.r_px);
      } else {
        o.null_field("u").null_field("v").null_field("r");
      }
      o.field("confidence", d.confidence).field("tracked", d.tracked).field("ms", ms);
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
