#include "vtolpilot/record/record_options.hpp"

namespace vtol {

void describe(config::Schema& s, RecordOptions& o) {
  s.choice("frames", o.frames, {"jpg", "png"},
           "Recorded frame format: jpg (small) or png (lossless)");
  s.integer("jpeg_quality", o.jpeg_quality, 50, 100, "JPEG quality of recorded frames");
}

}  // namespace vtol
