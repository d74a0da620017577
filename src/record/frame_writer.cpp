#include "vtolpilot/record/frame_writer.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <vector>

#include "vtolpilot/core/ordered_workers.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

namespace {
constexpr TimeUs kFlushIntervalUs = 1 * kUsPerSecond;

// PNG: Huffman coding only, and OpenCV's fast path (the SUB filter, zlib level 1) that it takes
// when no compression level is named. Lossless whatever the setting; on camera frames (sensor
// noise everywhere) string matching and filter search find little. 640×480 rendered frame,
// this machine: 10.1 ms and 605 KB, against 21.6 ms and 596 KB for an explicit level 1.
std::vector<int> encoder_params(FrameFormat format, int jpeg_quality) {
  if (format == FrameFormat::kPng)
    return {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
  return {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
}
}  // namespace

struct FrameWriter::Shared {
  std::string frames_dir;
  FrameFormat format = FrameFormat::kPng;
  std::vector<int> params;

  std::mutex mutex;  // the CSV and the state below: finish steps and the loop's thread
  std::ofstream csv;
  bool any_row = false;
  bool flush_requested = false;
  TimeUs last_flush_t_us = 0;
  std::optional<Error> error;

  std::optional<OrderedWorkers> workers;  // last: stopped before the CSV closes

  // With the mutex held.
  void flush_csv(TimeUs t_us) {
    csv.flush();
    if (!csv && !error) error = Error{ErrorCode::kIo, "frame writer: cannot write frames.csv"};
    last_flush_t_us = t_us;
    flush_requested = false;
  }
  // A finished file's row (or a failure), in sequence order.
  void finish(const FrameRecord& record, const std::optional<std::string>& failure) {
    std::lock_guard<std::mutex> lock(mutex);
    if (failure) {
      if (!error) error = Error{ErrorCode::kIo, "frame writer: " + *failure};
      return;
    }
    csv << format_frames_csv_row(record);
    if (!any_row || flush_requested || record.t_us - last_flush_t_us >= kFlushIntervalUs)
      flush_csv(record.t_us);
    any_row = true;
  }
  Status status() {
    std::lock_guard<std::mutex> lock(mutex);
    return error ? Status(*error) : ok_status();
  }
};

FrameWriter::FrameWriter(std::unique_ptr<Shared> shared)
    : shared_(std::move(shared)), frames_dir_(shared_->frames_dir) {}
FrameWriter::FrameWriter(FrameWriter&&) noexcept = default;
FrameWriter& FrameWriter::operator=(FrameWriter&&) noexcept = default;

FrameWriter::~FrameWriter() {
  if (!shared_) return;
  shared_->workers.reset();  // every queued frame written
  std::lock_guard<std::mutex> lock(shared_->mutex);
  shared_->flush_csv(shared_->last_flush_t_us);
}

Expected<FrameWriter> FrameWriter::open(const std::string& dir, FrameFormat format,
                                        int jpeg_quality, int encoders) {
  if (format == FrameFormat::kJpeg && (jpeg_quality < 1 || jpeg_quality > 100)) {
    return make_error(
        ErrorCode::kInvalidArgument,
        "frame writer: jpeg quality " + std::to_string(jpeg_quality) + " is not in 1..100");
  }
  if (encoders < 1 || encoders > 8) {
    return make_error(ErrorCode::kInvalidArgument,
                      "frame writer: " + std::to_string(encoders) + " encoders is not in 1..8");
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
  auto shared = std::make_unique<Shared>();
  shared->csv.open(csv_path, std::ios::binary | std::ios::trunc);
  shared->csv << kFramesCsvHeader << '\n';
  shared->csv.flush();
  if (!shared->csv) {
    return make_error(ErrorCode::kIo, "frame writer: cannot write " + csv_path.string());
  }
  shared->frames_dir = frames_dir.string();
  shared->format = format;
  shared->params = encoder_params(format, jpeg_quality);
  shared->workers.emplace(encoders, static_cast<std::size_t>(kQueuedPerEncoder) * encoders);
  return FrameWriter(std::move(shared));
}

Status FrameWriter::write(const Frame& frame) {
  if (!shared_) return make_error(ErrorCode::kIo, "frame writer: moved from");
  const cv::Mat& image = frame.image;
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    return make_error(ErrorCode::kInvalidArgument, "frame writer: frame " +
                                                       std::to_string(frame.sequence) +
                                                       " is not an 8-bit grey or BGR image");
  }
  if (frames_accepted_ > 0 &&
      (frame.sequence <= last_sequence_ || frame.t_capture_us <= last_t_us_)) {
    // The reader requires both to increase; a restarted camera would also overwrite files.
    return make_error(ErrorCode::kInvalidArgument,
                      "frame writer: frame " + std::to_string(frame.sequence) + " at " +
                          std::to_string(frame.t_capture_us) + " us does not follow frame " +
                          std::to_string(last_sequence_) + " at " + std::to_string(last_t_us_) +
                          " us");
  }
  if (Status s = shared_->status(); !s) return s;
  char name[32];
  std::snprintf(name, sizeof name, "%06llu.%s", static_cast<unsigned long long>(frame.sequence),
                shared_->format == FrameFormat::kPng ? "png" : "jpg");
  const FrameRecord record{frame.sequence, frame.t_capture_us, name};
  // Shared between the work and the finish step of this frame (the finish runs after it).
  auto failure = std::make_shared<std::optional<std::string>>();
  Shared* s = shared_.get();
  s->workers->submit(
      [s, failure, record, pixels = image.clone()] {
        const std::string file = (std::filesystem::path(s->frames_dir) / record.file).string();
        try {
          if (!cv::imwrite(file, pixels, s->params)) *failure = "cannot write " + file;
        } catch (const cv::Exception& e) {
          *failure = "cannot write " + file + ": " + e.what();
        }
      },
      [s, failure, record] { s->finish(record, *failure); });
  ++frames_accepted_;
  last_sequence_ = frame.sequence;
  last_t_us_ = frame.t_capture_us;
  return ok_status();
}

Status FrameWriter::flush() {
  if (!shared_) return make_error(ErrorCode::kIo, "frame writer: moved from");
  {
    std::lock_guard<std::mutex> lock(shared_->mutex);
    shared_->flush_csv(shared_->last_flush_t_us);
    shared_->flush_requested = true;  // the rows of frames still being encoded, as they land
  }
  return shared_->status();
}

Status FrameWriter::wait_written() {
  if (!shared_) return make_error(ErrorCode::kIo, "frame writer: moved from");
  shared_->workers->wait_idle();
  return shared_->status();
}

}  // namespace vtol
