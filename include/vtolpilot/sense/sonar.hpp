// Sonar legs on the ADC: configuration and the pure conversion from counts to ranges.
// XL-MaxSonar MB1210 analog output is Vcc/1024 per cm; with the ADC referenced to the sonar
// supply, one 10-bit count is one centimetre.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/hal/adc.hpp"

namespace vtol {

struct SonarLegOptions {
  std::string name;
  int channel = 0;   // ADC channel
  double x_m = 0.0;  // sensor position in the body frame (FRD)
  double y_m = 0.0;
  double z_m = 0.0;
};
void describe(config::Schema& s, SonarLegOptions& o);

struct SonarOptions {
  double min_range_m = 0.20;  // MB1210 minimum reported range
  double max_range_m = 7.00;  // analog full scale at 5 V
  double m_per_count = 0.01;  // 1 cm per count with Vcc-referenced ADC
  // One per leg of the source design's 81 cm frame (legs at ±0.20 m, 0.25 m below the centre).
  std::vector<SonarLegOptions> legs = {
      {"front_right", 0, 0.20, 0.20, 0.25},
      {"rear_right", 1, -0.20, 0.20, 0.25},
      {"rear_left", 2, -0.20, -0.20, 0.25},
      {"front_left", 3, 0.20, -0.20, 0.25},
  };
};
void describe(config::Schema& s, SonarOptions& o);

enum class SonarStatus { kOk, kNoReading, kBelowRange, kAboveRange };
const char* to_string(SonarStatus status);

struct SonarRange {
  double range_m = 0.0;
  SonarStatus status = SonarStatus::kNoReading;
  bool valid() const { return status == SonarStatus::kOk; }
};

// Range of each configured leg from one ADC sample, in the order of options.legs.
std::vector<SonarRange> sonar_ranges(const SonarOptions& options, const AdcSample& sample);

}  // namespace vtol
