#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

void describe(config::Schema& s, CameraOptions& o) {
  s.choice("type", o.type, {"v4l2", "video", "images", "sim"},
           "Camera backend: a live V4L2 camera, a recorded video file, a directory of images, or "
           "the simulator's rendered view (vtolpilot sim only)");
  s.path("device", o.device, "v4l2: the video device node");
  s.integer("width", o.width_px, 16, 8192, "Frame width in pixels; every frame must have it");
  s.integer("height", o.height_px, 16, 8192, "Frame height in pixels; every frame must have it");
  s.number("rate", o.rate_hz, config::Dimension::kFrequency, 0.1, 1000.0,
           "v4l2: frame rate requested from the driver");
  s.text("fourcc", o.fourcc, "v4l2: pixel format requested from the driver (4 characters)");
  s.path("path", o.path, "video: the video file; images: the directory of images");
  s.path("timestamps", o.timestamps,
         "video, images: the frames CSV (index,t_us,file); empty means frames.csv in the images "
         "directory or beside the video file");
  s.duration("timeout", o.timeout_us, 1000, 60 * kUsPerSecond,
             "No frame for this long: the camera is unhealthy");
  s.integer("max_consecutive_failures", o.max_consecutive_failures, 1, 1000,
            "This many failed grabs in a row: the camera has failed");
}

Expected<std::unique_ptr<Camera>> make_camera(const CameraOptions& options, const Clock& clock) {
  if (options.width_px <= 0 || options.height_px <= 0) {
    return make_error(ErrorCode::kInvalidArgument, "camera: width and height must be positive");
  }
  if (options.type == "v4l2") {
    if (options.device.empty()) {
      return make_error(ErrorCode::kInvalidArgument, "camera: v4l2 needs a device");
    }
    if (!(options.rate_hz > 0.0)) {
      return make_error(ErrorCode::kInvalidArgument, "camera: rate must be positive");
    }
    return make_v4l2_camera(options, clock);
  }
  if (options.type == "video" || options.type == "images") {
    if (options.path.empty()) {
      return make_error(ErrorCode::kInvalidArgument, "camera: " + options.type + " needs a path");
    }
    if (options.type == "video") return make_video_camera(options, clock);
    return make_images_camera(options, clock);
  }
  if (options.type == "sim") return make_error(ErrorCode::kInvalidArgument, kSimOnly);
  return make_error(ErrorCode::kInvalidArgument,
                    "camera: unknown type '" + options.type + "' (v4l2, video, images)");
}

}  // namespace vtol
