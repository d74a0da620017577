// `vtolpilot selftest`: opens and exercises every configured device (a frame, each enabled ADC
// channel, a flight-controller HEARTBEAT, the light) and prints a table; exit 0 only if all pass.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsageSelftest;

int cmd_selftest(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vtol
