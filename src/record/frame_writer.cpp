#include "vtolpilot/record/frame_writer.hpp"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

namespace {
// zlib level 1: PNG stays lossless whatever the level; higher levels cost CPU for a few percent.
constexpr int kPngCompressionLevel = 1;
constexpr TimeUs kFlushIntervalUs = 1 * kUsPerSecond;
}  // namespace

FrameWriter::FrameWriter(std::string frames_dir, FrameFormat format, int jpeg_quality,
                         std::unique_ptr<std::ofstream> csv)
    : frames_dir_(std::move(frames_dir)),
      format_(format),
      jpeg_quality_(jpeg_quality),
      csv_(std::move(csv)) {}

FrameWriter::~FrameWriter() {
  if (csv_) (void)flush();
}

Expected<FrameWriter> FrameWriter::open(const std::string& dir, FrameFormat format,
                                        int jpeg_quality) {
  if (format == FrameFormat::kJpeg && (jpeg_quality < 1 || jpeg_quality > 100)) {
    return make_error(
        ErrorCode::kInvalidArgument,
        "frame writer: jpeg quality " + std::to_string(jpeg_quality) + " is not in 1..100");
  }
  const std::filesystem::path frames_dir = std::filesystem::path(dir) / "frames";
  std::error_code ec;
  std::filesystem::create_directories(frames_dir, ec);
  if (ec) {
    return make_error(ErrorCode::kIo,
                      "frame writer: cannot create " + frames_dir.string() + ": " + ec.message());
  }
  const std::filesystem::path csv_path = frames_dir / kFramesCsvName;
  if (std::filesystem::exists(csv_path, ec)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "frame writer: " + csv_path.string() + " exists; not overwriting it");
  }
  auto csv = std::make_unique<std::ofstream>(csv_path, std::ios::binary | std::ios::trunc);
  *csv << kFramesCsvHeader << '\n';
  csv->flush();
  if (!*csv) {
    return make_error(ErrorCode::kIo, "frame writer: cannot write " + csv_path.string());
  }
  return FrameWriter(frames_dir.string(), format, jpeg_quality, std::move(csv));
}

Status FrameWriter::write(const Frame& frame) {
  if (!csv_) return make_error(ErrorCode::kIo, "frame writer: moved from");
  const cv::Mat& image = frame.image;
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return make_error(ErrorCode::kInvalidArgument, "frame writer: frame " +
                                                       std::to_string(frame.sequence) +
                                                       " is not an 8-bit grey or BGR image");
  }
  if (frames_written_ > 0 &&
      (frame.sequence <= last_sequence_ || frame.t_capture_us <= last_t_us_)) {
    // The reader requires both to increase; a restarted camera would also overwrite files.
    return make_error(ErrorCode::kInvalidArgument,
                      "frame writer: frame " + std::to_string(frame.sequence) + " at " +
                          std::to_string(frame.t_capture_us) + " us does not follow frame " +
                          std::to_string(last_sequence_) + " at " + std::to_string(last_t_us_) +
                          " us");
  }
  char name[32];
  std::snprintf(name, sizeof name, "%06llu.%s", static_cast<unsigned long long>(frame.sequence),
                format_ == FrameFormat::kPng ? "png" : "jpg");
  const std::string file = (std::filesystem::path(frames_dir_) / name).string();
  const std::vector<int> params =
      format_ == FrameFormat::kPng
          ? std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, kPngCompressionLevel}
          : std::vector<int>{cv::IMWRITE_JPEG_QUALITY, jpeg_quality_};
  bool written = false;
  try {
    written = cv::imwrite(file, image, params);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kIo, "frame writer: cannot write " + file + ": " + e.what());
  }
  if (!written) return make_error(ErrorCode::kIo, "frame writer: cannot write " + file);

  *csv_ << format_frames_csv_row(FrameRecord{frame.sequence, frame.t_capture_us, name});
  if (!*csv_) return make_error(ErrorCode::kIo, "frame writer: cannot write frames.csv");
  const bool first = frames_written_ == 0;
  ++frames_written_;
  last_sequence_ = frame.sequence;
  last_t_us_ = frame.t_capture_us;
  if (first || frame.t_capture_us - last_flush_t_us_ >= kFlushIntervalUs) return flush();
  return ok_status();
}

Status FrameWriter::flush() {
  if (!csv_) return make_error(ErrorCode::kIo, "frame writer: moved from");
  csv_->flush();
  if (!*csv_) return make_error(ErrorCode::kIo, "frame writer: cannot flush frames.csv");
  last_flush_t_us_ = last_t_us_;
  return ok_status();
}

}  // namespace vtol
