// Records camera frames in the layout the "images" camera replays: a flight directory's camera
// is then `type=images path=<dir>/frames`.
//   <dir>/frames/000000.png ...   one image per frame, named by the frame's sequence (%06d)
//   <dir>/frames/frames.csv       index,t_us,file (see hal/camera_backends.hpp)
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/hal/camera.hpp"

namespace vtol {

enum class FrameFormat {
  kPng,   // lossless: replays bit-exact
  kJpeg,  // smaller and faster to write; lossy
};

class FrameWriter {
 public:
  // Creates <dir>/frames/ and its frames.csv; fails if that frames.csv already exists.
  // jpeg_quality (1..100) is used for kJpeg only.
  static Expected<FrameWriter> open(const std::string& dir, FrameFormat format,
                                    int jpeg_quality = 90);

  FrameWriter(FrameWriter&&) noexcept = default;
  FrameWriter& operator=(FrameWriter&&) noexcept = default;
  ~FrameWriter();  // flushes

  // Writes the image, then its CSV row (so that a row never names a missing file). Frames must
  // come with strictly increasing sequence and t_capture_us, 8-bit, 1 or 3 channels (BGR);
  // a grey frame replays as BGR. The CSV is flushed at least once per second of frame time.
  Status write(const Frame& frame);
  // Hands the buffered CSV rows to the OS (no fsync).
  Status flush();

  const std::string& frames_dir() const { return frames_dir_; }
  std::uint64_t frames_written() const { return frames_written_; }

 private:
  FrameWriter(std::string frames_dir, FrameFormat format, int jpeg_quality,
              std::unique_ptr<std::ofstream> csv);

  std::string frames_dir_;
  FrameFormat format_;
  int jpeg_quality_;
  std::unique_ptr<std::ofstream> csv_;  // null once moved from
  std::uint64_t frames_written_ = 0;
  std::uint64_t last_sequence_ = 0;
  TimeUs last_t_us_ = 0;
  TimeUs last_flush_t_us_ = 0;
};

}  // namespace vtol
