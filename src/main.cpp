// vtolpilot: one binary, subcommands (see `vtolpilot --help`).
#include <iostream>
#include <string>
#include <vector>

#include "vtolpilot/app/cli.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  const int code = vtol::run_cli(args, std::cout, std::cerr);
  std::cout.flush();
  return code;
}
