// libFuzzer target for adc.csv (parse_adc_csv, which the "csv" ADC and replay read).
// Properties, for any input (tests/fuzz/csv_round_trip.hpp):
// - it parses or gives an error "adc.csv:<line>: …" naming the line;
// - accepted samples have strictly increasing t_us, counts in 0..1023 and 0 on channels not
//   read;
// - they format (format_adc_csv_row, what AdcWriter writes) under the header to a text that
//   parses back to the same samples.
#include <cstddef>
#include <cstdint>

#include "fuzz/csv_round_trip.hpp"
#include "vtolpilot/hal/adc_backends.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using vtol::AdcSample;
  vtol::fuzz::check_csv(
      vtol::fuzz::text_of(data, size), "adc.csv", vtol::kAdcCsvHeader, vtol::parse_adc_csv,
      vtol::format_adc_csv_row,
      [](const AdcSample& s, const AdcSample* before) {
        vtol::fuzz::require(!before || s.t_us > before->t_us, "t_us increases");
        for (int c = 0; c < vtol::kAdcMaxChannels; ++c) {
          const std::uint16_t counts = s.counts[static_cast<std::size_t>(c)];
          vtol::fuzz::require(counts <= vtol::kAdcMaxCounts, "counts fit in 10 bits");
          vtol::fuzz::require(s.valid(c) || counts == 0, "a channel not read has no counts");
        }
      },
      [](const AdcSample& a, const AdcSample& b) {
        return a.t_us == b.t_us && a.counts == b.counts && a.valid_mask == b.valid_mask;
      });
  return 0;
}
