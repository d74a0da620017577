// "images" camera: a directory of image files replayed in the order of its frames.csv.
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

namespace {

std::string size_text(int width_px, int height_px) {
  return std::to_string(width_px) + "x" + std::to_string(height_px);
}

class ImagesCamera final : public Camera {
 public:
  ImagesCamera(const CameraOptions& options, const Clock& clock)
      : Camera("camera", HealthOptions{options.timeout_us, options.max_consecutive_failures}),
        options_(options),
        clock_(clock) {
    csv_path_ = options.timestamps.empty()
                    ? (std::filesystem::path(options.path) / kFramesCsvName).string()
                    : options.timestamps;
  }

  Expected<Frame> grab() override {
    if (!opened_) return make_error(ErrorCode::kIo, name() + ": not opened");
    if (next_ >= records_.size()) {
      return make_error(ErrorCode::kEndOfStream, name() + ": end of " + csv_path_);
    }
    const FrameRecord& record = records_[next_++];  // a bad file is skipped, not retried
    std::filesystem::path file(record.file);
    if (file.is_relative()) file = std::filesystem::path(options_.path) / file;
    cv::Mat image;
    try {
      image = cv::imread(file.string(), cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      return fail(ErrorCode::kProtocol, "cannot decode " + file.string() + ": " + e.what());
    }
    if (image.empty()) {
      std::error_code ec;
      if (!std::filesystem::exists(file, ec)) {
        return fail(ErrorCode::kNotFound, "missing image " + file.string());
      }
      return fail(ErrorCode::kProtocol, "cannot decode image " + file.string());
    }
    if (image.cols != options_.width_px || image.rows != options_.height_px) {
      return fail(ErrorCode::kInvalidArgument,
                  "image " + file.string() + " is " + size_text(image.cols, image.rows) +
                      ", expected " + size_text(options_.width_px, options_.height_px));
    }
    Frame frame;
    frame.image = image;
    frame.t_capture_us = record.t_us;
    frame.sequence = sequence_++;
    // Stamped with the frame's own time: on replayed time the clock only moves after the grab.
    mutable_health().on_success(frame.t_capture_us);
    return frame;
  }

 protected:
  Status do_open() override {
    std::error_code ec;
    if (!std::filesystem::is_directory(options_.path, ec)) {
      return make_error(ErrorCode::kNotFound, name() + ": no image directory " + options_.path);
    }
    std::ifstream in(csv_path_, std::ios::binary);
    if (!in) return make_error(ErrorCode::kNotFound, name() + ": cannot read " + csv_path_);
    std::ostringstream text;
    text << in.rdbuf();
    auto records = parse_frames_csv(text.str(), csv_path_);
    if (!records) return records.error();
    records_ = std::move(records.value());
    opened_ = true;
    return ok_status();
  }

 private:
  Error fail(ErrorCode code, const std::string& message) {
    Error error = make_error(code, name() + ": " + message);
    mutable_health().on_failure(clock_.now_us(), error);
    return error;
  }

  CameraOptions options_;
  const Clock& clock_;
  std::string csv_path_;
  std::vector<FrameRecord> records_;
  std::size_t next_ = 0;
  std::uint64_t sequence_ = 0;
  bool opened_ = false;
};

}  // namespace

std::unique_ptr<Camera> make_images_camera(const CameraOptions& options, const Clock& clock) {
  return std::make_unique<ImagesCamera>(options, clock);
}

}  // namespace vtol
