// libFuzzer target for frames/frames.csv (parse_frames_csv, which the recorded cameras and
// replay read). Properties, for any input (tests/fuzz/csv_round_trip.hpp):
// - it parses or gives an error "frames.csv:<line>: …" naming the line;
// - accepted rows have strictly increasing index and t_us and a file name (replay's promise);
// - they format (format_frames_csv_row, what FrameWriter writes) under the header to a text
//   that parses back to the same rows.
#include <cstddef>
#include <cstdint>

#include "fuzz/csv_round_trip.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using vtol::FrameRecord;
  vtol::fuzz::check_csv(
      vtol::fuzz::text_of(data, size), "frames.csv", vtol::kFramesCsvHeader, vtol::parse_frames_csv,
      vtol::format_frames_csv_row,
      [](const FrameRecord& r, const FrameRecord* before) {
        vtol::fuzz::require(!r.file.empty(), "every row names a file");
        vtol::fuzz::require(!before || (r.index > before->index && r.t_us > before->t_us),
                            "index and t_us increase");
      },
      [](const FrameRecord& a, const FrameRecord& b) {
        return a.index == b.index && a.t_us == b.t_us && a.file == b.file;
      });
  return 0;
}
