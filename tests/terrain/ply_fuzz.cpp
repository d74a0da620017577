// libFuzzer target for the PLY prior map (parse_ply, which load_ply runs on the file that
// <terrain prior_map> names). Properties, for any input:
// - it parses or gives an error with a message naming the file ("map.ply…");
// - every accepted point is finite and carries the sigma and time it was read with;
// - it ends in time: the work is bounded by the input's size, not by the counts the header
//   claims (libFuzzer's -timeout reports it otherwise).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "vtolpilot/terrain/terrain_map.hpp"

namespace vtol {
namespace {

void check(const std::string& text) {
  constexpr double kSigma_m = 0.05;
  constexpr TimeUs kT_us = 123;
  const Expected<std::vector<TerrainPoint>> points = parse_ply(text, "map.ply", kSigma_m, kT_us);
  if (!points) {
    fuzz::require(points.error().message.rfind("map.ply", 0) == 0, "an error names the file");
    return;
  }
  // A vertex takes at least three bytes (binary uchar x, y, z): more points than that is
  // reading what is not there.
  fuzz::require(points->size() <= text.size() / 3, "no more points than the bytes hold");
  for (const TerrainPoint& p : *points) {
    fuzz::require(p.p_ned_m.allFinite(), "a point is finite");
    fuzz::require(p.sigma_m == kSigma_m && p.t_us == kT_us, "a point has the sigma and time");
  }
}

}  // namespace
}  // namespace vtol

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vtol::check(vtol::fuzz::text_of(data, size));
  return 0;
}
