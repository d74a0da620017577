#include "vtolpilot/sense/sonar.hpp"

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, SonarLegOptions& o) {
  s.text("name", o.name, "Leg name, used in logs");
  s.integer("channel", o.channel, 0, kAdcMaxChannels - 1, "ADC channel the sonar is wired to");
  s.number("x", o.x_m, Dimension::kLength, -5, 5, "Sensor position, body x (forward)");
  s.number("y", o.y_m, Dimension::kLength, -5, 5, "Sensor position, body y (right)");
  s.number("z", o.z_m, Dimension::kLength, -5, 5, "Sensor position, body z (down)");
}

void describe(config::Schema& s, SonarOptions& o) {
  s.number("min_range", o.min_range_m, Dimension::kLength, 0, 10, "Shortest valid range");
  s.number("max_range", o.max_range_m, Dimension::kLength, 0.1, 10, "Longest valid range");
  s.number("per_count", o.m_per_count, Dimension::kLength, 0.0001, 1, "Range per ADC count");
  s.list("sonar", "One sonar leg", 1, kAdcMaxChannels,
         config::list_of(o.legs,
                         [](config::Schema& item, SonarLegOptions& leg) { describe(item, leg); }));
  s.require(o.min_range_m < o.max_range_m, "min_range must be below max_range");
  for (std::size_t i = 0; i < o.legs.size(); ++i) {
    for (std::size_t j = i + 1; j < o.legs.size(); ++j) {
      s.require(o.legs[i].channel != o.legs[j].channel,
                "sonars '" + o.legs[i].name + "' and '" + o.legs[j].name + "' share ADC channel " +
                    std::to_string(o.legs[i].channel));
    }
  }
}

const char* to_string(SonarStatus status) {
  switch (status) {
    case SonarStatus::kOk:
      return "ok";
    case SonarStatus::kNoReading:
      return "no-reading";
    case SonarStatus::kBelowRange:
      return "below-range";
    case SonarStatus::kAboveRange:
      return "above-range";
  }
  return "unknown";
}

std::vector<SonarRange> sonar_ranges(const SonarOptions& options, const AdcSample& sample) {
  std::vector<SonarRange> ranges;
  ranges.reserve(options.legs.size());
  for (const SonarLegOptions& leg : options.legs) {
    SonarRange r;
    if (sample.valid(leg.channel)) {
      r.range_m = sample.counts[static_cast<std::size_t>(leg.channel)] * options.m_per_count;
      r.status = r.range_m < options.min_range_m   ? SonarStatus::kBelowRange
                 : r.range_m > options.max_range_m ? SonarStatus::kAboveRange
                                                   : SonarStatus::kOk;
    }
    ranges.push_back(r);
  }
  return ranges;
}

}  // namespace vtol
