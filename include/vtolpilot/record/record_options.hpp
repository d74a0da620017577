// Options of flight recording.
#pragma once

#include <string>

#include "vtolpilot/config/schema.hpp"

namespace vtol {

struct RecordOptions {
  std::string frames = "jpg";  // jpg (small, lossy) | png (lossless, slower)
  int jpeg_quality = 95;
  // Threads encoding frames off the loop (PNG at 640×480 costs ~15 ms a frame here).
  int encoders = 1;
};
void describe(config::Schema& s, RecordOptions& o);

}  // namespace vtol
