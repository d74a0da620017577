// `vtolpilot calibrate camera`: a Kannala–Brandt fisheye calibration from chessboard images,
// written as the <camera><lens .../></camera> block of the configuration.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsageCalibrateCamera;
// args: what follows "calibrate camera" on the command line.
int cmd_calibrate_camera(const std::vector<std::string>& args, std::ostream& out,
                         std::ostream& err);

}  // namespace vtol
