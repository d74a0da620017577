// libFuzzer target for the XML configuration loader (config::load_xml_text, which load_config
// and every command read the configuration file through), on the whole schema the binary reads
// (SimConfig: the daemon's Config and <sim>). Properties, for any input:
// - it loads or gives an error whose message names the file ("fuzz.xml:…");
// - a loaded configuration prints (print_config) as XML that loads again, and prints the same
//   the second time: print → load is a fixed point, so that `vtolpilot config` output can be fed
//   back as a configuration file.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "vtolpilot/config/xml.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace vtol {
namespace {

Status load(const std::string& text, SimConfig& config) {
  return config::load_xml_text(text, "fuzz.xml", "/base", kConfigRoot,
                               [&config](config::Schema& s) { describe(s, config); });
}

void check(const std::string& text) {
  SimConfig config;
  const Status loaded = load(text, config);
  if (!loaded) {
    fuzz::require(loaded.error().message.rfind("fuzz.xml:", 0) == 0,
                  "an error names the file and line");
    return;
  }
  const std::string printed = print_config(config);
  SimConfig again;
  const Status reloaded = load(printed, again);
  if (!reloaded)
    std::fprintf(stderr, "%s\n--- printed:\n%s", reloaded.error().message.c_str(), printed.c_str());
  fuzz::require(reloaded.has_value(), "the printed configuration loads");
  fuzz::require(print_config(again) == printed, "print -> load -> print is a fixed point");
}

}  // namespace
}  // namespace vtol

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vtol::check(vtol::fuzz::text_of(data, size));
  return 0;
}
