// libFuzzer target for the MAVLink parser: the same checks as the deterministic corpus test.
// Built only with -DVTOL_FUZZ=ON by a compiler that supports -fsanitize=fuzzer (clang); see
// README "MAVLink" for how to run it.
#include <cstdio>
#include <string>

#include "link/parser_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string failure = vtol::mavlink::fuzz::check_parser(data, size);
  if (!failure.empty()) {
    std::fprintf(stderr, "mavlink parser property failed: %s\n", failure.c_str());
    __builtin_trap();
  }
  return 0;
}
