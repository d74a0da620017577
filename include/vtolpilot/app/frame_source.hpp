// The frames of a command's --input VIDEO|DIR: the image files of a directory in name order, or
// the frames of a video file, each with its name and time. One definition for the vision commands
// (detect, flow, calibrate hsv), so they accept the same inputs and time frames the same way:
// from a frames.csv in DIR when it names the image, else index / rate, where the rate is the
// video's own frame rate or the configured camera rate. frames.csv may carry, after `file`, any
// of the optional columns roll, pitch, yaw (rad) and height (m) (docs/replay-format.md): each
// frame's attitude and camera height, which detect and flow use when present.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

// What frames.csv's optional columns say about one frame (nullopt: column absent or empty).
struct FrameAttitude {
  std::optional<double> roll_rad, pitch_rad, yaw_rad;
  std::optional<double> height_m;  // camera height above the ground
  bool has_tilt() const { return roll_rad.has_value() && pitch_rad.has_value(); }
};

struct FramesCsvRow {
  TimeUs t_us = 0;
  std::string file;
  FrameAttitude attitude;
};

struct CommandFramesCsv {
  std::vector<FramesCsvRow> rows;
  bool has_tilt = false;    // roll and pitch columns
  bool has_height = false;  // height column
};

// Parses a frames.csv for the vision commands: the replay form `index,t_us,file` (parsed by
// the HAL's reader, where `file` is everything after the second comma) or that header followed
// by any of roll, pitch, yaw, height, each at most once (then `file` holds no comma). Errors
// name source and line.
Expected<CommandFramesCsv> parse_command_frames_csv(const std::string& text,
                                                    const std::string& source);

class FrameSource {
 public:
  // input: a directory (its .png .jpg .jpeg .bmp .tif .tiff .pgm .ppm files, any case) or a
  // video file. rate_hz: the frame rate when neither frames.csv nor the video gives one.
  // kNotFound when input does not exist or a directory holds no image; kIo when a video does not
  // decode or frames.csv cannot be read; frames.csv's own errors when it is malformed.
  static Expected<FrameSource> open(const std::string& input, double rate_hz);

  // The next frame as BGR; false at the end. file: the image's name, or the video's name for each
  // of its frames. kIo when an image does not decode.
  Expected<bool> next(cv::Mat& bgr, std::string& file, TimeUs& t_us);

  // frames.csv's optional columns for the frame next() returned last (all empty without them).
  const FrameAttitude& attitude() const { return attitude_; }
  // frames.csv has the roll and pitch columns / the height column.
  bool has_attitude_columns() const { return has_tilt_columns_; }
  bool has_height_column() const { return has_height_column_; }

  std::size_t index() const { return index_; }  // frames returned so far
  bool is_video() const { return video_.has_value(); }

 private:
  std::vector<std::string> files_;            // image paths, in name order
  std::map<std::string, FramesCsvRow> rows_;  // frames.csv: file name → its row
  FrameAttitude attitude_;
  bool has_tilt_columns_ = false;
  bool has_height_column_ = false;
  std::optional<cv::VideoCapture> video_;
  std::string video_name_;
  double period_us_ = 0;
  std::size_t index_ = 0;
};

}  // namespace vtol
