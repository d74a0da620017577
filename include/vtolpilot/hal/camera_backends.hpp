// Camera backends behind make_camera(), the frames.csv format the file fakes read and
// FrameWriter writes, the base the two file fakes share, and the pure capture-timestamp choice of
// the V4L2 backend.
//
// frames.csv (UTF-8 text, '\n' line ends; '\r\n' is accepted on reading):
//   index,t_us,file            <- header, exactly this
//   0,1500000,000000.png       <- one row per frame, in delivery order
// index: the frame's sequence number as the recorded camera delivered it (strictly increasing;
//        gaps mean frames that were not recorded). t_us: capture time in microseconds on the
//        recording's clock (strictly increasing). file: the image file, relative to the images
//        directory unless absolute ("images"), or the video file's name ("video"); everything
//        after the second comma, so it may contain commas.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/camera.hpp"

namespace vtol {

inline constexpr const char* kFramesCsvName = "frames.csv";
inline constexpr const char* kFramesCsvHeader = "index,t_us,file";

struct FrameRecord {
  std::uint64_t index = 0;
  TimeUs t_us = 0;
  std::string file;
};

// Parses a whole frames.csv; source names the file in error messages.
Expected<std::vector<FrameRecord>> parse_frames_csv(const std::string& text,
                                                    const std::string& source);
// One row with its trailing '\n'.
std::string format_frames_csv_row(const FrameRecord& record);

// "640x480", for messages about frame sizes.
std::string frame_size_text(int width_px, int height_px);

// Base of the "images" and "video" cameras, which replay frames.csv rows: what their grabs
// share (the size check, the frame stamped with its recorded time, the failure count).
class RecordedCamera : public Camera {
 protected:
  // default_csv_path: where frames.csv is when options.timestamps does not say.
  RecordedCamera(const CameraOptions& options, const Clock& clock,
                 const std::string& default_csv_path);

  // Reads and parses csv_path(); a failure is returned with the camera's name.
  Expected<std::vector<FrameRecord>> read_records() const;
  // Delivers image as the frame of record, or fails when its size is not the configured one
  // ("<what> is WxH, expected WxH"). A success is stamped with the frame's own time: on replayed
  // time the clock only moves after the grab.
  Expected<Frame> deliver(const cv::Mat& image, const FrameRecord& record, const std::string& what);
  // A failed grab: counted by the health record, returned with the camera's name.
  Error fail(ErrorCode code, const std::string& message);

  const CameraOptions& options() const { return options_; }
  const std::string& csv_path() const { return csv_path_; }

 private:
  CameraOptions options_;
  const Clock& clock_;
  std::string csv_path_;
  std::uint64_t sequence_ = 0;
};

// The capture time the V4L2 backend stamps on a frame.
struct CaptureTime {
  TimeUs t_us = 0;
  bool from_driver = false;  // true: the driver's buffer timestamp was used
};
// A driver timestamp is trusted when it lies within this window before the grab returned.
inline constexpr TimeUs kDriverTimestampWindowUs = 1 * kUsPerSecond;
// buffer_timestamp_ms: OpenCV's CAP_PROP_POS_MSEC after the read (the V4L2 buffer timestamp,
// normally CLOCK_MONOTONIC, 0 when unknown); after_grab_us: the injected clock right after the
// read returned; frame_rate_hz: the granted frame rate.
CaptureTime choose_capture_time(double buffer_timestamp_ms, TimeUs after_grab_us,
                                double frame_rate_hz);

std::unique_ptr<Camera> make_v4l2_camera(const CameraOptions& options, const Clock& clock);
std::unique_ptr<Camera> make_images_camera(const CameraOptions& options, const Clock& clock);
std::unique_ptr<Camera> make_video_camera(const CameraOptions& options, const Clock& clock);

}  // namespace vtol
