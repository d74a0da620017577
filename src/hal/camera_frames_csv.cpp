// frames.csv parsing and formatting (the format is documented in hal/camera_backends.hpp), and the
// base of the cameras that replay it.
#include <algorithm>

#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

Expected<std::vector<FrameRecord>> parse_frames_csv(const std::string& text,
                                                    const std::string& source) {
  csv::LineReader reader(text, source);
  if (Status header = reader.read_header(kFramesCsvHeader); !header) return header.error();
  std::vector<FrameRecord> records;
  while (const std::optional<std::string_view> row = reader.next_row()) {
    const std::vector<std::string_view> fields = csv::split(*row, 3);
    if (fields.size() != 3) return reader.error("expected 3 fields");
    FrameRecord record;
    if (!csv::parse_int(fields[0], record.index)) {
      return reader.error("index is not a non-negative integer");
    }
    if (!csv::parse_int(fields[1], record.t_us)) return reader.error("t_us is not an integer");
    record.file = std::string(fields[2]);
    if (record.file.empty()) return reader.error("file is empty");
    // A name the writer could not give back (a '\r' before the line end is taken as part of it).
    if (std::any_of(record.file.begin(), record.file.end(),
                    [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })) {
      return reader.error("file has a control character");
    }
    if (!records.empty()) {
      // Replay relies on time moving forward; equal stamps would give dt = 0 downstream.
      if (record.index <= records.back().index) return reader.error("index does not increase");
      if (record.t_us <= records.back().t_us) return reader.error("t_us does not increase");
    }
    records.push_back(std::move(record));
  }
  return records;
}

std::string format_frames_csv_row(const FrameRecord& record) {
  return std::to_string(record.index) + "," + std::to_string(record.t_us) + "," + record.file +
         "\n";
}

std::string frame_size_text(int width_px, int height_px) {
  return std::to_string(width_px) + "x" + std::to_string(height_px);
}

RecordedCamera::RecordedCamera(const CameraOptions& options, const Clock& clock,
                               const std::string& default_csv_path)
    : Camera("camera", HealthOptions{options.timeout_us, options.max_consecutive_failures}),
      options_(options),
      clock_(clock),
      csv_path_(options.timestamps.empty() ? default_csv_path : options.timestamps) {}

Expected<std::vector<FrameRecord>> RecordedCamera::read_records() const {
  const Expected<std::string> text = csv::read_file(csv_path_);
  if (!text) return make_error(text.error().code, name() + ": " + text.error().message);
  return parse_frames_csv(*text, csv_path_);
}

Expected<Frame> RecordedCamera::deliver(const cv::Mat& image, const FrameRecord& record,
                                        const std::string& what) {
  if (image.cols != options_.width_px || image.rows != options_.height_px) {
    return fail(ErrorCode::kInvalidArgument,
                what + " is " + frame_size_text(image.cols, image.rows) + ", expected " +
                    frame_size_text(options_.width_px, options_.height_px));
  }
  Frame frame;
  frame.image = image;
  frame.t_capture_us = record.t_us;
  frame.sequence = sequence_++;
  mutable_health().on_success(frame.t_capture_us);
  return frame;
}

Error RecordedCamera::fail(ErrorCode code, const std::string& message) {
  Error error = make_error(code, name() + ": " + message);
  mutable_health().on_failure(clock_.now_us(), error);
  return error;
}

}  // namespace vtol
