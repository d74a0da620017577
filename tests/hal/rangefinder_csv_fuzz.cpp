// libFuzzer target for the rangefinder CSV (parse_rangefinder_csv, which the "csv" rangefinder
// replays). Properties, for any input (tests/fuzz/csv_round_trip.hpp):
// - it parses or gives an error "rangefinder.csv:<line>: …" naming the line;
// - accepted samples have strictly increasing t_us and a finite distance >= 0;
// - they format (format_rangefinder_csv_row: %.3f) under the header to a text that parses back
//   to the same samples, distances to the millimetre.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz/csv_round_trip.hpp"
#include "vtolpilot/hal/rangefinder_backends.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using vtol::RangeSample;
  vtol::fuzz::check_csv(
      vtol::fuzz::text_of(data, size), "rangefinder.csv", vtol::kRangefinderCsvHeader,
      vtol::parse_rangefinder_csv, vtol::format_rangefinder_csv_row,
      [](const RangeSample& s, const RangeSample* before) {
        vtol::fuzz::require(!before || s.t_us > before->t_us, "t_us increases");
        vtol::fuzz::require(std::isfinite(s.distance_m) && s.distance_m >= 0.0,
                            "a finite distance >= 0");
      },
      [](const RangeSample& a, const RangeSample& b) {
        // %.3f rounds to the millimetre: half of one, and a relative bit for large values.
        const double tolerance = 0.0005 + 1e-15 * a.distance_m;
        return a.t_us == b.t_us && a.valid == b.valid && a.signal_strength == b.signal_strength &&
               std::abs(a.distance_m - b.distance_m) <= tolerance;
      });
  return 0;
}
