// Rangefinder backends behind make_rangefinder() and the rangefinder CSV format the "csv" fake
// replays (docs/replay-format.md, "rangefinder.csv").
//
// Rangefinder CSV (UTF-8 text, '\n' line ends; '\r\n' is accepted on reading):
//   t_us,distance_m,valid,signal_strength     <- header, exactly this
//   1500000,3.27,1,112                        <- one row per measurement
// t_us: measurement time in microseconds (strictly increasing). distance_m: the reading in
// metres (a decimal number >= 0, what the part gave even when invalid). valid: 1 or 0.
// signal_strength: 0..255 (0: unknown).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/hal/rangefinder.hpp"

namespace vtol {

struct RangefinderOptions;

inline constexpr const char* kRangefinderCsvHeader = "t_us,distance_m,valid,signal_strength";

// Parses a whole rangefinder CSV; source names the file in error messages ("<source>:<line>:").
Expected<std::vector<RangeSample>> parse_rangefinder_csv(const std::string& text,
                                                         const std::string& source);
// One row with its trailing '\n' (distance in millimetres' precision).
std::string format_rangefinder_csv_row(const RangeSample& sample);

std::unique_ptr<Rangefinder> make_csv_rangefinder(const RangefinderOptions& options);

}  // namespace vtol
