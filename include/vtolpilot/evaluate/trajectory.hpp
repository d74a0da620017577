// A trajectory to evaluate: timestamped positions, with orientations when the source has them.
// Readers for every format the evaluation takes (TUM, EuRoC, CSV with a column mapping, tlogs,
// a flight directory's decisions, the simulator's truth CSV) and the TUM writer.
//
// Time is in seconds on the source's own clock; the evaluation associates two trajectories by
// time (align.hpp), so both must be on one clock up to a constant offset.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vtolpilot/core/expected.hpp"

namespace vtol::evaluate {

struct PoseSample {
  double t_s = 0.0;
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // world ← body (when has_orientation)
};

struct Trajectory {
  std::string name;               // for reports: the file and what was read from it
  std::vector<PoseSample> poses;  // sorted by time, no two at the same time
  bool has_orientation = false;
};

// Where a trajectory comes from and what to take from it.
//   format "tum"       t x y z qx qy qz qw per line, '#' comments (select unused)
//          "euroc"     EuRoC ground truth: t_ns, p_x, p_y, p_z, q_w, q_x, q_y, q_z[, ...]
//          "csv"       a CSV with a header; select maps columns: "t=time,x=px,y=py,z=pz" plus
//                      optionally qw,qx,qy,qz (a quaternion) or roll,pitch,yaw (degrees, Z-Y-X)
//                      and t_scale=1e-6 (seconds per unit of the time column); z may be left out
//          "tlog"      a telemetry log; select is the message: LOCAL_POSITION_NED, ODOMETRY,
//                      VISION_POSITION_ESTIMATE, ATT_POS_MOCAP, HIL_STATE_QUATERNION (projected
//                      to local NED about its first sample); sysid filters the sender (0 any)
//          "decisions" a flight directory's decisions.jsonl (or the directory): select pad (the
//                      vehicle relative to the pad estimate, north/east, z 0), height (z = the
//                      height above the ground used), pose (the FC's local position and attitude)
//          "sim"       the simulator's runs/run_NNN.csv: select pose (true position and
//                      attitude), pad (true vehicle − pad), pad-est (the autopilot's estimate of
//                      it), height (true height as z), height-est (the autopilot's estimate)
//          ""          from the file name: *.tlog tlog, decisions.jsonl or a directory decisions,
//                      run_*.csv sim, *.txt/*.tum tum, else an error asking for --format
struct TrajectorySource {
  std::string path;
  std::string format;
  std::string select;
  int sysid = 0;
  // tlog: "record" (default) the tlog's arrival stamps; "message" the message's own time
  // (time_boot_ms / time_usec), as the sender stamped it.
  std::string time = "record";
};

Expected<Trajectory> read_trajectory(const TrajectorySource& source);
// The same for a text format (tum, euroc, csv, decisions, sim) from the file's text, which
// read_trajectory reads and hands to the same parser; source.path only names it (and gives the
// format when source.format is empty). A tlog is refused: it is read from its file.
Expected<Trajectory> parse_trajectory(const TrajectorySource& source, const std::string& text);

// TUM format, one pose per line after a '#' line naming it, nanosecond time resolution.
std::string to_tum(const Trajectory& trajectory);
Status write_tum(const std::string& path, const Trajectory& trajectory);

// Sorts by time and drops later duplicates of a time (a reader's last step).
void sort_by_time(Trajectory& trajectory);

}  // namespace vtol::evaluate
