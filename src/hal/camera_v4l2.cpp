// "v4l2" camera: a live camera through OpenCV's V4L2 backend.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <opencv2/videoio.hpp>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

// Why this choice: OpenCV's V4L2 backend reports the dequeued buffer's v4l2_buffer.timestamp as
// CAP_PROP_POS_MSEC. Drivers stamp it when the frame arrives (uvcvideo: at the start of the
// frame), normally on CLOCK_MONOTONIC, the clock the loop runs on, so it is the best capture time
// available and free of the queueing delay between arrival and our read. Some drivers leave it 0
// or use another clock; a stamp that is not within the second before the read returned cannot be
// on our clock (a frame is never delivered before it is captured) and is ignored. Without it, all
// we know is that the frame finished arriving during the frame period before the read returned
// (when we keep up with the camera), so the middle of that period, after - period/2, is the
// estimate with the smallest worst-case error (±period/2).
CaptureTime choose_capture_time(double buffer_timestamp_ms, TimeUs after_grab_us,
                                double frame_rate_hz) {
  if (std::isfinite(buffer_timestamp_ms) && buffer_timestamp_ms > 0.0) {
    const double buffer_us = buffer_timestamp_ms * 1000.0;
    const auto after_us = static_cast<double>(after_grab_us);
    if (buffer_us <= after_us && buffer_us >= after_us - kDriverTimestampWindowUs) {
      return CaptureTime{static_cast<TimeUs>(std::llround(buffer_us)), true};
    }
  }
  const TimeUs half_period_us = frame_rate_hz > 0.0 ? s_to_us(0.5 / frame_rate_hz) : 0;
  return CaptureTime{after_grab_us - half_period_us, false};
}

namespace {

class V4l2Camera final : public Camera {
 public:
  V4l2Camera(const CameraOptions& options, const Clock& clock)
      : Camera("camera", HealthOptions{options.timeout_us, options.max_consecutive_failures}),
        options_(options),
        clock_(clock) {}

  // Blocks in OpenCV until a buffer is ready; OpenCV gives up after its select() timeout,
  // which do_open() sets from the camera timeout (whole seconds).
  Expected<Frame> grab() override {
    if (!capture_.isOpened()) return make_error(ErrorCode::kIo, name() + ": not opened");
    cv::Mat image;
    const TimeUs before_us = clock_.now_us();
    bool ok = false;
    try {
      ok = capture_.read(image) && !image.empty();
    } catch (const cv::Exception&) {
      ok = false;  // reported below like any failed read
    }
    const TimeUs after_us = clock_.now_us();
    if (!ok) {
      const bool stalled = after_us - before_us >= options_.timeout_us;
      return fail(after_us, stalled ? ErrorCode::kTimeout : ErrorCode::kIo,
                  std::string(stalled ? "no frame from " : "read failed on ") + options_.device);
    }
    if (image.cols != options_.width_px || image.rows != options_.height_px) {
      return fail(after_us, ErrorCode::kProtocol,
                  options_.device + " delivered " + frame_size_text(image.cols, image.rows) +
                      ", expected " + frame_size_text(options_.width_px, options_.height_px));
    }
    const CaptureTime capture =
        choose_capture_time(capture_.get(cv::CAP_PROP_POS_MSEC), after_us, rate_hz_);
    Frame frame;
    frame.image = image;
    frame.t_capture_us = capture.t_us;
    frame.sequence = sequence_++;
    mutable_health().on_success(after_us);
    return frame;
  }

 protected:
  Status do_open() override {
    const std::string& fourcc = options_.fourcc;
    if (fourcc.size() != 4) {
      return make_error(ErrorCode::kInvalidArgument,
                        name() + ": fourcc '" + fourcc + "' is not 4 characters");
    }
    // OpenCV's V4L2 backend waits 10 s for a frame of a stalled camera unless this variable
    // says otherwise; it is read at the first capture, and there is no per-capture setting.
    // Whole seconds, at least 1; a value the operator set is kept.
    const long select_timeout_s =
        std::max(1L, static_cast<long>(std::ceil(us_to_s(options_.timeout_us))));
    setenv("OPENCV_VIDEOIO_V4L_SELECT_TIMEOUT", std::to_string(select_timeout_s).c_str(), 0);
    try {
      if (!capture_.open(options_.device, cv::CAP_V4L2)) {
        return make_error(ErrorCode::kNotFound,
                          name() + ": cannot open V4L2 device " + options_.device);
      }
      capture_.set(cv::CAP_PROP_FOURCC,
                   cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]));
      capture_.set(cv::CAP_PROP_FRAME_WIDTH, options_.width_px);
      capture_.set(cv::CAP_PROP_FRAME_HEIGHT, options_.height_px);
      capture_.set(cv::CAP_PROP_FPS, options_.rate_hz);
      // Drivers silently round to a mode they have: check what was granted.
      const int width_px = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
      const int height_px = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
      if (width_px != options_.width_px || height_px != options_.height_px) {
        capture_.release();
        return make_error(ErrorCode::kUnsupported,
                          name() + ": " + options_.device + ": requested " +
                              frame_size_text(options_.width_px, options_.height_px) +
                              ", driver granted " + frame_size_text(width_px, height_px));
      }
      const double granted_hz = capture_.get(cv::CAP_PROP_FPS);
      rate_hz_ = granted_hz > 0.0 ? granted_hz : options_.rate_hz;
    } catch (const cv::Exception& e) {
      capture_.release();
      return make_error(ErrorCode::kIo, name() + ": " + options_.device + ": " + e.what());
    }
    return ok_status();
  }

 private:
  Error fail(TimeUs now_us, ErrorCode code, const std::string& message) {
    Error error = make_error(code, name() + ": " + message);
    mutable_health().on_failure(now_us, error);
    return error;
  }

  CameraOptions options_;
  const Clock& clock_;
  cv::VideoCapture capture_;
  double rate_hz_ = 0.0;
  std::uint64_t sequence_ = 0;
};

}  // namespace

std::unique_ptr<Camera> make_v4l2_camera(const CameraOptions& options, const Clock& clock) {
  return std::make_unique<V4l2Camera>(options, clock);
}

}  // namespace vtol
