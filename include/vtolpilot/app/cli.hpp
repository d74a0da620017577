// The vtolpilot command line: one binary, subcommands. Exit codes: 0 success, 1 the command ran
// and failed (a self-test that did not pass, a recording that could not be written), 2 bad
// arguments or a bad configuration (nothing was touched).
#pragma once

#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/hal/devices.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace vtol {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// "vtolpilot COMMAND: MESSAGE (see 'vtolpilot COMMAND --help')" on err; returns kExitUsage.
int usage_error(std::ostream& err, const std::string& command, const std::string& message);
// Sleeps until the monotonic clock reads t_us.
void sleep_until_monotonic(TimeUs t_us);

// Parsed "--name value" options and "--flag" switches of one subcommand.
class CommandArgs {
 public:
  // value_options take a value, flags do not; anything else is an error naming it.
  static Expected<CommandArgs> parse(const std::vector<std::string>& args,
                                     const std::vector<std::string>& value_options,
                                     const std::vector<std::string>& flags);
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  Expected<std::uint64_t> get_count(const std::string& name, std::uint64_t fallback) const;
  Expected<double> get_seconds(const std::string& name, double fallback) const;
  // A decimal number in [lo, hi].
  Expected<double> get_number(const std::string& name, double fallback, double lo, double hi) const;

 private:
  std::map<std::string, std::string> values_;
};

class CommandArgs;
// Loads --config or prints every error it has (nothing is touched on failure).
Expected<SimConfig> load_or_report(const CommandArgs& args, const std::string& command,
                                   std::ostream& err);

// The configuration for replaying a flight directory: its devices become the flight's fakes
// (frames, ADC CSV, tlog), its clock replayed time; every algorithm parameter stays.
Expected<SimConfig> replay_config(const SimConfig& base, const std::string& flight_dir);

}  // namespace vtol
