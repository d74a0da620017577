#include "vtolpilot/app/frame_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <set>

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

constexpr std::string_view kReplayHeader = "index,t_us,file";

}  // namespace

Expected<CommandFramesCsv> parse_command_frames_csv(const std::string& text,
                                                    const std::string& source) {
  const std::string_view first = std::string_view(text).substr(0, text.find('\n'));
  const std::string_view header =
      !first.empty() && first.back() == '\r' ? first.substr(0, first.size() - 1) : first;
  CommandFramesCsv csv_out;
  std::vector<FramesCsvRow>& out = csv_out.rows;
  if (header.size() <= kReplayHeader.size() ||
      header.substr(0, kReplayHeader.size() + 1) != std::string(kReplayHeader) + ",") {
    // The replay form (or a wrong header, which the HAL's reader names).
    Expected<std::vector<FrameRecord>> rows = parse_frames_csv(text, source);
    if (!rows) return rows.error();
    for (FrameRecord& r : *rows) out.push_back(FramesCsvRow{r.t_us, std::move(r.file), {}});
    return csv_out;
  }
  csv::LineReader reader(text, source);
  if (Status ok = reader.read_header(header); !ok) return ok.error();
  const std::vector<std::string_view> names = csv::split(header);
  std::set<std::string_view> seen;
  for (std::size_t i = 3; i < names.size(); ++i) {
    const std::string_view n = names[i];
    if (n != "roll" && n != "pitch" && n != "yaw" && n != "height") {
      return reader.error("unknown column '" + std::string(n) +
                          "' (optional columns: roll, pitch, yaw, height)");
    }
    if (!seen.insert(n).second) {
      return reader.error("column '" + std::string(n) + "' given twice");
    }
  }
  csv_out.has_tilt = seen.count("roll") > 0 && seen.count("pitch") > 0;
  csv_out.has_height = seen.count("height") > 0;
  std::uint64_t last_index = 0;
  while (const std::optional<std::string_view> row = reader.next_row()) {
    const std::vector<std::string_view> fields = csv::split(*row);
    if (fields.size() != names.size()) {
      return reader.error("expected " + std::to_string(names.size()) + " fields");
    }
    std::uint64_t index = 0;
    FramesCsvRow r;
    if (!csv::parse_int(fields[0], index)) {
      return reader.error("index is not a non-negative integer");
    }
    if (!csv::parse_int(fields[1], r.t_us)) return reader.error("t_us is not an integer");
    r.file = std::string(fields[2]);
    if (r.file.empty()) return reader.error("file is empty");
    if (!out.empty()) {
      if (index <= last_index) return reader.error("index does not increase");
      if (r.t_us <= out.back().t_us) return reader.error("t_us does not increase");
    }
    last_index = index;
    for (std::size_t i = 3; i < names.size(); ++i) {
      if (fields[i].empty()) continue;  // unknown for this frame
      double v = 0;
      if (!csv::parse_double(fields[i], v)) {
        return reader.error(std::string(names[i]) + " is not a number");
      }
      if (names[i] == "height") {
        if (!(v > 0)) return reader.error("height is not positive");
        r.attitude.height_m = v;
      } else if (std::abs(v) > 2 * M_PI) {
        return reader.error(std::string(names[i]) + " is beyond ±2π (radians wanted)");
      } else {
        (names[i] == "roll"    ? r.attitude.roll_rad
         : names[i] == "pitch" ? r.attitude.pitch_rad
                               : r.attitude.yaw_rad) = v;
      }
    }
    out.push_back(std::move(r));
  }
  return csv_out;
}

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
      Expected<CommandFramesCsv> parsed = parse_command_frames_csv(*text, csv_path.string());
      if (!parsed) return parsed.error();
      s.has_tilt_columns_ = parsed->has_tilt;
      s.has_height_column_ = parsed->has_height;
      for (FramesCsvRow& r : parsed->rows) s.rows_[r.file] = std::move(r);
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
  const auto it = video_ ? rows_.end() : rows_.find(file);
  t_us = it != rows_.end() ? it->second.t_us
                           : static_cast<TimeUs>(static_cast<double>(index_) * period_us_ + 0.5);
  attitude_ = it != rows_.end() ? it->second.attitude : FrameAttitude{};
  ++index_;
  return true;
}

}  // namespace vtol
