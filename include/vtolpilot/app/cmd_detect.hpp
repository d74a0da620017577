// `vtolpilot detect`: the pad detector over a video or a directory of images, one result line per
// frame (text, or JSON with --json), optionally writing annotated frames.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsageDetect;

int cmd_detect(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vtol
