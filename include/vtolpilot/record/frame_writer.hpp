// Records camera frames in the layout the "images" camera replays: a flight directory's camera
// is then `type=images path=<dir>/frames`.
//   <dir>/frames/000000.png ...   one image per frame, named by the frame's sequence (%06d)
//   <dir>/frames/frames.csv       index,t_us,file (see hal/camera_backends.hpp)
//
// Encoding runs off the loop (core/ordered_workers.hpp): write() checks the frame, copies its
// pixels (a camera may reuse its buffer) and queues it for `encoders` threads; it waits only
// when kQueuedPerEncoder frames per encoder are queued or being encoded (a disk or CPU slower
// than the camera then paces the loop, as a synchronous writer did; no frame is dropped). Each
// frame's CSV row is appended only after its file is complete, in sequence order, so a killed
// process leaves a frames.csv whose every row names a whole image. A failed encode or write
// is kept and returned by the next call (write, flush or wait_written).
#pragma once

#include <cstdint>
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
  static constexpr int kQueuedPerEncoder = 3;
  // Creates <dir>/frames/ and its frames.csv; fails if that frames.csv already exists.
  // jpeg_quality (1..100) is used for kJpeg only; encoders (1..8) threads encode in parallel.
  static Expected<FrameWriter> open(const std::string& dir, FrameFormat format,
                                    int jpeg_quality = 90, int encoders = 1);

  FrameWriter(FrameWriter&&) noexcept;
  FrameWriter& operator=(FrameWriter&&) noexcept;
  ~FrameWriter();  // writes what is queued, flushes, stops the encoders

  // Queues the image; its CSV row follows its file. Frames must come with strictly increasing
  // sequence and t_capture_us, 8-bit, 1 or 3 channels (BGR); a grey frame replays as BGR. The
  // CSV is flushed with its first row and at least once per second of frame time.
  Status write(const Frame& frame);
  // Hands the CSV rows written so far to the OS (no fsync), and those of queued frames as they
  // land; does not wait for the encoders.
  Status flush();
  // Waits until every queued frame is on disk with its row (rows flushed as flush() says).
  Status wait_written();

  const std::string& frames_dir() const { return frames_dir_; }
  // Frames accepted by write(), written or queued.
  std::uint64_t frames_written() const { return frames_accepted_; }

 private:
  struct Shared;
  explicit FrameWriter(std::unique_ptr<Shared> shared);

  std::unique_ptr<Shared> shared_;  // null once moved from
  std::string frames_dir_;
  std::uint64_t frames_accepted_ = 0;
  std::uint64_t last_sequence_ = 0;
  TimeUs last_t_us_ = 0;
};

}  // namespace vtol
