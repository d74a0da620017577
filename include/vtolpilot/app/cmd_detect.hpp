// `vtolpilot detect`: the pad detector over a video or a directory of images, one result line per
// frame (text, or JSON with --json), optionally writing annotated frames.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>

#include "vtolpilot/core/expected.hpp"

namespace vtol {

extern const char* const kUsageDetect;

int cmd_detect(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// Frames of a directory (image files in name order) or of a video file; shared by the vision
// commands that take --input VIDEO|DIR.
class InputFrames {
 public:
  static Expected<InputFrames> open(const std::string& input);
  // False at the end. `file`: the image's name, or the video's name for each of its frames.
  Expected<bool> next(cv::Mat& bgr, std::string& file);
  std::size_t index() const { return index_; }  // frames returned so far

 private:
  std::vector<std::string> files_;
  std::shared_ptr<cv::VideoCapture> video_;
  std::string video_name_;
  std::size_t index_ = 0;
};

}  // namespace vtol
