#include "vtolpilot/record/record_options.hpp"

namespace vtol {

void describe(config::Schema& s, RecordOptions& o) {
  s.choice("frames", o.frames, {"jpg", "png"},
           "Recorded frame format: jpg (small) or png (lossless)");
  s.integer("jpeg_quality", o.jpeg_quality, 50, 100, "JPEG quality of recorded frames");
  s.integer("encoders", o.encoders, 1, 8,
            "Threads encoding recorded frames off the loop, in parallel; the loop waits only "
            "when 3 frames per encoder are queued");
}

}  // namespace vtol
