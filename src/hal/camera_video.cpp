// "video" camera: a video file OpenCV can decode, with a frames.csv giving each frame's capture
// time (row i belongs to frame i).
#include <filesystem>
#include <opencv2/videoio.hpp>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

namespace {

class VideoCamera final : public RecordedCamera {
 public:
  VideoCamera(const CameraOptions& options, const Clock& clock)
      : RecordedCamera(
            options, clock,
            (std::filesystem::path(options.path).parent_path() / kFramesCsvName).string()) {}

  Expected<Frame> grab() override {
    if (!capture_.isOpened()) return make_error(ErrorCode::kIo, name() + ": not opened");
    if (finished_) return end_of_stream();
    cv::Mat image;
    bool decoded = false;
    try {
      decoded = capture_.read(image) && !image.empty();
    } catch (const cv::Exception& e) {
      finished_ = true;
      return fail(ErrorCode::kProtocol, "cannot decode " + options().path + ": " + e.what());
    }
    if (next_ >= records_.size()) {
      // The CSV is exhausted: the video must be too, or the two do not belong together.
      finished_ = true;
      if (decoded) {
        return fail(ErrorCode::kInvalidArgument, options().path + " has more frames than the " +
                                                     std::to_string(records_.size()) + " rows of " +
                                                     csv_path());
      }
      return end_of_stream();
    }
    if (!decoded) {
      finished_ = true;
      return fail(ErrorCode::kInvalidArgument,
                  options().path + " ended after " + std::to_string(next_) + " frames but " +
                      csv_path() + " has " + std::to_string(records_.size()) + " rows");
    }
    const std::size_t index = next_++;
    return deliver(image, records_[index], options().path + " frame " + std::to_string(index));
  }

 protected:
  Status do_open() override {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(options().path, ec)) {
      return make_error(ErrorCode::kNotFound, name() + ": no video file " + options().path);
    }
    auto records = read_records();
    if (!records) return records.error();
    const std::string video_name = std::filesystem::path(options().path).filename().string();
    for (const FrameRecord& record : records.value()) {
      if (record.file != video_name) {
        return make_error(ErrorCode::kInvalidArgument,
                          name() + ": " + csv_path() + " row of frame " +
                              std::to_string(record.index) + " names '" + record.file +
                              "', not the video '" + video_name + "'");
      }
    }
    try {
      // FFmpeg only: decoding is then the same on every machine, and OpenCV does not probe
      // GStreamer (which loads plugins and leaks in them) or read "video.avi" as an image sequence.
      capture_.open(options().path, cv::CAP_FFMPEG);
    } catch (const cv::Exception& e) {
      return make_error(ErrorCode::kProtocol,
                        name() + ": cannot open video " + options().path + ": " + e.what());
    }
    if (!capture_.isOpened()) {
      return make_error(ErrorCode::kProtocol, name() + ": cannot open video " + options().path);
    }
    records_ = std::move(records.value());
    return ok_status();
  }

 private:
  Error end_of_stream() const {
    return make_error(ErrorCode::kEndOfStream, name() + ": end of " + options().path);
  }

  std::vector<FrameRecord> records_;
  cv::VideoCapture capture_;
  std::size_t next_ = 0;
  bool finished_ = false;
};

}  // namespace

std::unique_ptr<Camera> make_video_camera(const CameraOptions& options, const Clock& clock) {
  return std::make_unique<VideoCamera>(options, clock);
}

}  // namespace vtol
