// ADC backends behind make_adc() and the ADC CSV format the "csv" fake reads and AdcWriter
// writes.
//
// ADC CSV (UTF-8 text, '\n' line ends; '\r\n' is accepted on reading):
//   t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7     <- header, exactly this
//   1500000,412,398,,,,,,                    <- one row per sample
// t_us: sample time in microseconds (strictly increasing). chN: the 10-bit count (0..1023) of
// channel N, or empty when that channel was not read or was invalid.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/hal/adc.hpp"

namespace vtol {

struct AdcOptions;

inline constexpr const char* kAdcCsvHeader = "t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7";
inline constexpr int kAdcMaxCounts = 1023;  // 10 bits

// Parses a whole ADC CSV; source names the file in error messages.
Expected<std::vector<AdcSample>> parse_adc_csv(const std::string& text, const std::string& source);
// One row with its trailing '\n'; channels without their valid bit are left empty.
std::string format_adc_csv_row(const AdcSample& sample);

std::unique_ptr<Adc> make_csv_adc(const AdcOptions& options);

}  // namespace vtol
