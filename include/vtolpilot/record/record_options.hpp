// Options of flight recording.
#pragma once

#include <string>

#include "vtolpilot/config/schema.hpp"

namespace vtol {

struct RecordOptions {
  std::string frames = "jpg";  // jpg (small, lossy) | png (lossless, slower)
  int jpeg_quality = 95;
};
void describe(config::Schema& s, RecordOptions& o);

}  // namespace vtol
