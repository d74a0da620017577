// Motion-JPEG in an AVI 1.0 (RIFF) file, each frame a JPEG from OpenCV's encoder (libjpeg-turbo
// here: 0.9 ms a 640×480 frame, where the FFmpeg and OpenCV MJPEG video writers take 5 ms):
//   RIFF 'AVI ' { LIST 'hdrl' { avih, LIST 'strl' { strh, strf } }, LIST 'movi' { 00dc ... },
//                 idx1 }
// The sizes and frame counts in the headers are written at close; until then the file is not
// playable. Stops with an error before the RIFF's 1 GiB (AVI 1.0 players' limit).
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "vtolpilot/core/expected.hpp"

namespace vtol {

class MjpegAviWriter {
 public:
  Status open(const std::string& path, cv::Size size, double fps, int jpeg_quality);
  // An 8-bit BGR frame of the opened size.
  Status write(const cv::Mat& bgr);
  Status close();
  bool is_open() const { return file_.is_open(); }

 private:
  struct IndexEntry {
    std::uint32_t offset, size;
  };
  std::ofstream file_;
  std::string path_;
  cv::Size size_;
  int quality_ = 90;
  std::vector<IndexEntry> index_;
  std::uint32_t largest_frame_ = 0;
  double fps_ = 30.0;
  std::vector<unsigned char> jpeg_;
};

}  // namespace vtol
