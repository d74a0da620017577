// `vtolpilot padsize`: the landing pad's apparent size through the configured camera at given
// heights and lateral offsets, and an image of its reprojected outline (the source design's
// appendix D on pad sizing).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsagePadsize;
int cmd_padsize(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vtol
