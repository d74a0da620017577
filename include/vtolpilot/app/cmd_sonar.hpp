// `vtolpilot sonar`: the sonar chain (per-sensor filter, ground fusion, height filter) over the
// configured ADC live or over a recorded ADC CSV, one line per sample (text, or JSON).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsageSonar;

int cmd_sonar(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vtol
