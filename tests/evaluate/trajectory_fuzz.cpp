// libFuzzer target for the evaluation's trajectory readers (parse_trajectory for the text
// formats, read_trajectory on an in-memory file for the tlog). The input's first byte picks the
// format and selection (every one `vtolpilot evaluate` takes), the rest is the file. Properties,
// for any input:
// - it reads or gives an error with a message;
// - an accepted trajectory has poses, in strictly increasing time, all finite (time, position
//   and, when it has one, orientation), and is named after the file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "vtolpilot/evaluate/trajectory.hpp"

namespace vtol::evaluate {
namespace {

struct Choice {
  const char* format;
  const char* select;
  const char* time;
};

// Each format with each of its selections (and the tlog's two clocks).
constexpr Choice kChoices[] = {
    {"tum", "", "record"},
    {"euroc", "", "record"},
    {"csv", "t=t,x=x,y=y", "record"},
    {"csv", "t=t,x=x,y=y,z=z,qw=qw,qx=qx,qy=qy,qz=qz", "record"},
    {"csv", "t=t,x=x,y=y,z=z,roll=r,pitch=p,yaw=w,t_scale=1e-6", "record"},
    {"decisions", "pad", "record"},
    {"decisions", "height", "record"},
    {"decisions", "pose", "record"},
    {"sim", "pose", "record"},
    {"sim", "pad", "record"},
    {"sim", "pad-est", "record"},
    {"sim", "height", "record"},
    {"sim", "height-est", "record"},
    {"sim", "terrain", "record"},
    {"sim", "terrain-est", "record"},
    {"tlog", "LOCAL_POSITION_NED", "record"},
    {"tlog", "ODOMETRY", "message"},
    {"tlog", "VISION_POSITION_ESTIMATE", "record"},
    {"tlog", "ATT_POS_MOCAP", "message"},
    {"tlog", "HIL_STATE_QUATERNION", "record"},
};
constexpr std::size_t kChoiceCount = sizeof kChoices / sizeof kChoices[0];

void check(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const Choice& c = kChoices[data[0] % kChoiceCount];
  const std::string format = c.format;
  TrajectorySource source{"fuzz-input", format, c.select, 0, c.time};
  Expected<Trajectory> t = make_error(ErrorCode::kInvalidArgument, "");
  if (format == "tlog") {
    const fuzz::MemFile file(data + 1, size - 1);
    source.path = file.path();
    t = read_trajectory(source);
  } else {
    t = parse_trajectory(source, fuzz::text_of(data + 1, size - 1));
  }
  if (!t) {
    fuzz::require(!t.error().message.empty(), "an error has a message");
    return;
  }
  fuzz::require(!t->poses.empty(), "an accepted trajectory has poses");
  fuzz::require(t->name.rfind(source.path, 0) == 0, "it is named after the file");
  for (std::size_t i = 0; i < t->poses.size(); ++i) {
    const PoseSample& p = t->poses[i];
    fuzz::require(std::isfinite(p.t_s), "a finite time");
    if (i > 0) fuzz::require(p.t_s > t->poses[i - 1].t_s, "time strictly increases");
    fuzz::require(p.p_m.allFinite(), "a finite position");
    if (t->has_orientation) fuzz::require(p.q.coeffs().allFinite(), "a finite orientation");
  }
}

}  // namespace
}  // namespace vtol::evaluate

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vtol::evaluate::check(data, size);
  return 0;
}
