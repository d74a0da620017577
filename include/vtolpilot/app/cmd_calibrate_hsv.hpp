// `vtolpilot calibrate hsv`: proposes pad colour thresholds from frames showing the pad and writes
// them as a named <hsv_profile> element.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsageCalibrateHsv;

// args: the words after "calibrate hsv".
int cmd_calibrate_hsv(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vtol
