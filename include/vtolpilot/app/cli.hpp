// The vtolpilot command line: one binary, subcommands. Exit codes: 0 success, 1 the command ran
// and failed (a self-test that did not pass, a recording that could not be written), 2 bad
// arguments or a bad configuration (nothing was touched).
#pragma once

#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vtolpilot/app/config.hpp"
#include "vtolpilot/core/expected.hpp"

namespace vtol {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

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

 private:
  std::map<std::string, std::string> values_;
};

// Devices built from a configuration, owned together.
struct OwnedDevices {
  std::unique_ptr<Camera> camera;
  std::unique_ptr<Adc> adc;
  std::unique_ptr<SerialLink> serial;
  std::unique_ptr<StatusLight> light;
};
class SimWorld;
// The configured backends; devices of type "sim" need the simulated world they live in.
Expected<OwnedDevices> make_devices(const Config& config, const Clock& clock,
                                    SimWorld* world = nullptr);

// The configuration for replaying a flight directory: its devices become the flight's fakes
// (frames, ADC CSV, tlog), its clock replayed time; every algorithm parameter stays.
Expected<Config> replay_config(const Config& base, const std::string& flight_dir);

}  // namespace vtol
