// libFuzzer target for flight.xml (parse_flight_meta, which read_flight_meta runs on the file
// that replay, `dump` and `evaluate` open first). Properties, for any input:
// - it parses or gives an error with a message naming the file;
// - an accepted one has this build's format version, and formats (format_flight_meta, what the
//   recorder writes) to a text that parses back to the same metadata.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "vtolpilot/record/flight_dir.hpp"

namespace vtol {
namespace {

void check(const std::string& text) {
  const Expected<FlightMeta> meta = parse_flight_meta(text, "flight.xml");
  if (!meta) {
    fuzz::require(meta.error().message.rfind("flight.xml: ", 0) == 0, "an error names the file");
    return;
  }
  fuzz::require(meta->format_version == kFlightFormatVersion, "only this format version");
  const Expected<FlightMeta> again = parse_flight_meta(format_flight_meta(*meta), "again.xml");
  fuzz::require(again.has_value(), "the formatted metadata parses");
  fuzz::require(again->format_version == meta->format_version &&
                    again->epoch_offset_us == meta->epoch_offset_us &&
                    again->producer == meta->producer && again->source == meta->source,
                "format -> parse gives the same metadata");
}

}  // namespace
}  // namespace vtol

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vtol::check(vtol::fuzz::text_of(data, size));
  return 0;
}
