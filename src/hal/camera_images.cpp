// "images" camera: a directory of image files replayed in the order of its frames.csv.
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

namespace {

class ImagesCamera final : public RecordedCamera {
 public:
  ImagesCamera(const CameraOptions& options, const Clock& clock)
      : RecordedCamera(options, clock,
                       (std::filesystem::path(options.path) / kFramesCsvName).string()) {}

  Expected<Frame> grab() override {
    if (!opened_) return make_error(ErrorCode::kIo, name() + ": not opened");
    if (next_ >= records_.size()) {
      return make_error(ErrorCode::kEndOfStream, name() + ": end of " + csv_path());
    }
    const FrameRecord& record = records_[next_++];  // a bad file is skipped, not retried
    std::filesystem::path file(record.file);
    if (file.is_relative()) file = std::filesystem::path(options().path) / file;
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
    return deliver(image, record, "image " + file.string());
  }

 protected:
  Status do_open() override {
    std::error_code ec;
    if (!std::filesystem::is_directory(options().path, ec)) {
      return make_error(ErrorCode::kNotFound, name() + ": no image directory " + options().path);
    }
    auto records = read_records();
    if (!records) return records.error();
    records_ = std::move(records.value());
    opened_ = true;
    return ok_status();
  }

 private:
  std::vector<FrameRecord> records_;
  std::size_t next_ = 0;
  bool opened_ = false;
};

}  // namespace

std::unique_ptr<Camera> make_images_camera(const CameraOptions& options, const Clock& clock) {
  return std::make_unique<ImagesCamera>(options, clock);
}

}  // namespace vtol
