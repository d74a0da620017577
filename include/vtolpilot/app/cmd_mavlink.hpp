// `vtolpilot mavlink dump FILE.tlog [--json]`: every record of a telemetry log, one line each,
// decoded through the codec's message table (time from the tlog, sender, message, fields).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsageMavlink;
int cmd_mavlink(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vtol
