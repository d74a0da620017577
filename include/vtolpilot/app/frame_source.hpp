// The frames of a command's --input VIDEO|DIR: the image files of a directory in name order, or
// the frames of a video file, each with its name and time. One definition for the vision commands
// (detect, flow, calibrate hsv), so they accept the same inputs and time frames the same way:
// from a frames.csv in DIR when it names the image, else index / rate, where the rate is the
// video's own frame rate or the configured camera rate.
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

  std::size_t index() const { return index_; }  // frames returned so far
  bool is_video() const { return video_.has_value(); }

 private:
  std::vector<std::string> files_;       // image paths, in name order
  std::map<std::string, TimeUs> times_;  // frames.csv: file name → time
  std::optional<cv::VideoCapture> video_;
  std::string video_name_;
  double period_us_ = 0;
  std::size_t index_ = 0;
};

}  // namespace vtol
