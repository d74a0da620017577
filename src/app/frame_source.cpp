#include "vtolpilot/app/frame_source.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iterator>

#include <opencv2/imgcodecs.hpp>

#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

namespace {

constexpr double kMinRateHz = 0.1;  // the lowest camera rate a configuration may give

bool is_image_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const char* const kExtensions[] = {".png", ".jpg",  ".jpeg", ".bmp",
                                            ".tif", ".tiff", ".pgm",  ".ppm"};
  return std::any_of(std::begin(kExtensions), std::end(kExtensions),
                     [&ext](const char* e) { return ext == e; });
}

}  // namespace

Expected<FrameSource> FrameSource::open(const std::string& input, double rate_hz) {
  FrameSource s;
  std::error_code ec;
  if (std::filesystem::is_directory(input, ec)) {
    for (const auto& entry : std::filesystem::directory_iterator(input, ec)) {
      if (entry.is_regular_file() && is_image_file(entry.path()))
        s.files_.push_back(entry.path().string());
    }
    std::sort(s.files_.begin(), s.files_.end());
    if (s.files_.empty()) return make_error(ErrorCode::kNotFound, "no images in " + input);
    const std::filesystem::path csv_path = std::filesystem::path(input) / "frames.csv";
    if (std::filesystem::exists(csv_path, ec)) {
      Expected<std::string> text = csv::read_file(csv_path.string());
      if (!text) return make_error(ErrorCode::kIo, text.error().message);
      Expected<std::vector<FrameRecord>> rows = parse_frames_csv(*text, csv_path.string());
      if (!rows) return rows.error();
      for (const FrameRecord& r : *rows) s.times_[r.file] = r.t_us;
    }
  } else if (std::filesystem::is_regular_file(input, ec)) {
    s.video_.emplace();
    try {
      // FFmpeg only, as the video camera fake: OpenCV then neither probes GStreamer (which loads
      // plugins and leaks in them) nor reads "x.avi" as an image sequence.
      s.video_->open(input, cv::CAP_FFMPEG);
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kIo, "cannot decode video " + input + ": " + e.what());
    }
    if (!s.video_->isOpened()) return make_error(ErrorCode::kIo, "cannot decode video " + input);
    const double fps = s.video_->get(cv::CAP_PROP_FPS);
    if (fps > 0 && fps < 1000) rate_hz = fps;
    s.video_name_ = std::filesystem::path(input).filename().string();
  } else {
    return make_error(ErrorCode::kNotFound, input + ": no such file or directory");
  }
  s.period_us_ = static_cast<double>(kUsPerSecond) / std::max(kMinRateHz, rate_hz);
  return s;
}

Expected<bool> FrameSource::next(cv::Mat& bgr, std::string& file, TimeUs& t_us) {
  if (video_) {
    if (!video_->read(bgr) || bgr.empty()) return false;
    file = video_name_;
  } else {
    if (index_ >= files_.size()) return false;
    bgr = cv::imread(files_[index_], cv::IMREAD_COLOR);
    file = std::filesystem::path(files_[index_]).filename().string();
    if (bgr.empty()) return make_error(ErrorCode::kIo, "cannot read image " + files_[index_]);
  }
  const auto it = video_ ? times_.end() : times_.find(file);
  t_us = it != times_.end() ? it->second
                            : static_cast<TimeUs>(static_cast<double>(index_) * period_us_ + 0.5);
  ++index_;
  return true;
}

}  // namespace vtol
