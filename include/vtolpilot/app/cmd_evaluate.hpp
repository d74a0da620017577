// `vtolpilot evaluate`: an estimate against a reference trajectory (APE, RPE, error against
// speed, acceleration and area; src/evaluate), and `vtolpilot export`: a flight directory's own
// estimates as a TUM trajectory for other tools.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vtol {

extern const char* const kUsageEvaluate;
extern const char* const kUsageExport;
int cmd_evaluate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int cmd_export(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vtol
