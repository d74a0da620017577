// "video" camera: a video file OpenCV can decode, with a frames.csv giving each frame's capture
// time (row i belongs to frame i).
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

namespace {

std::string size_text(int width_px, int height_px) {
  return std::to_string(width_px) + "x" + std::to_string(height_px);
}

class VideoCamera final : public Camera {
 public:
  VideoCamera(const CameraOptions& options, const Clock& clock)
      : Camera("camera", HealthOptions{options.timeout_us, options.max_consecutive_failures}),
        options_(options),
        clock_(clock) {
    csv_path_ = options.timestamps.empty()
                    ? (std::filesystem::path(options.path).parent_path() / kFramesCsvName).string()
                    : options.timestamps;
  }

  Expected<Frame> grab() override {
    if (!capture_.isOpened()) return make_error(ErrorCode::kIo, name() + ": not opened");
    if (finished_) return end_of_stream();
    cv::Mat image;
    bool decoded = false;
    try {
      decoded = capture_.read(image) && !image.empty();
    } catch (const cv::Exception& e) {
      finished_ = true;
      return fail(ErrorCode::kProtocol, "cannot decode " + options_.path + ": " + e.what());
    }
    if (next_ >= records_.size()) {
      // The CSV is exhausted: the video must be too, or the two do not belong together.
      finished_ = true;
      if (decoded) {
        return fail(ErrorCode::kInvalidArgument, options_.path + " has more frames than the " +
                                                     std::to_string(records_.size()) + " rows of " +
                                                     csv_path_);
      }
      return end_of_stream();
    }
    if (!decoded) {
      finished_ = true;
      return fail(ErrorCode::kInvalidArgument,
                  options_.path + " ended after " + std::to_string(next_) + " frames but " +
                      csv_path_ + " has " + std::to_string(records_.size()) + " rows");
    }
    const FrameRecord& record = records_[next_++];
    if (image.cols != options_.width_px || image.rows != options_.height_px) {
      return fail(ErrorCode::kInvalidArgument,
                  options_.path + " frame " + std::to_string(next_ - 1) + " is " +
                      size_text(image.cols, image.rows) + ", expected " +
                      size_text(options_.width_px, options_.height_px));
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
    if (!std::filesystem::is_regular_file(options_.path, ec)) {
      return make_error(ErrorCode::kNotFound, name() + ": no video file " + options_.path);
    }
    std::ifstream in(csv_path_, std::ios::binary);
    if (!in) return make_error(ErrorCode::kNotFound, name() + ": cannot read " + csv_path_);
    std::ostringstream text;
    text << in.rdbuf();
    auto records = parse_frames_csv(text.str(), csv_path_);
    if (!records) return records.error();
    const std::string video_name = std::filesystem::path(options_.path).filename().string();
    for (const FrameRecord& record : records.value()) {
      if (record.file != video_name) {
        return make_error(ErrorCode::kInvalidArgument,
                          name() + ": " + csv_path_ + " row of frame " +
                              std::to_string(record.index) + " names '" + record.file +
                              "', not the video '" + video_name + "'");
      }
    }
    try {
      capture_.open(options_.path, cv::CAP_ANY);
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kProtocol,
                        name() + ": cannot open video " + options_.path + ": " + e.what());
    }
    if (!capture_.isOpened()) {
      return make_error(ErrorCode::kProtocol, name() + ": cannot open video " + options_.path);
    }
    records_ = std::move(records.value());
    return ok_status();
  }

 private:
  Error end_of_stream() const {
    return make_error(ErrorCode::kEndOfStream, name() + ": end of " + options_.path);
  }

  Error fail(ErrorCode code, const std::string& message) {
    Error error = make_error(code, name() + ": " + message);
    mutable_health().on_failure(clock_.now_us(), error);
    return error;
  }

  CameraOptions options_;
  const Clock& clock_;
  std::string csv_path_;
  std::vector<FrameRecord> records_;
  cv::VideoCapture capture_;
  std::size_t next_ = 0;
  std::uint64_t sequence_ = 0;
  bool finished_ = false;
};

}  // namespace

std::unique_ptr<Camera> make_video_camera(const CameraOptions& options, const Clock& clock) {
  return std::make_unique<VideoCamera>(options, clock);
}

}  // namespace vtol
