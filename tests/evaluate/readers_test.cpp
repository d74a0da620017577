// Every input format, written here from its documentation: TUM, EuRoC, a mapped CSV, tlogs with
// each pose message, a flight directory's decisions, the simulator's truth CSV; and the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "support/test_support.hpp"
#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/evaluate/trajectory.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace vtol::evaluate {
namespace {

TrajectorySource src(const std::string& path, const std::string& format,
                     const std::string& select = "") {
  return {path, format, select, 0, "record"};
}

TEST(Readers, EurocIsInNanosecondsWithTheQuaternionScalarFirst) {
  // GIVEN two EuRoC ground-truth rows (header as the dataset's)
  test::TempDir dir;
  test::write_file(dir.file("data.csv"),
                   "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
                   "q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1]\n"
                   "1403636579758555392,4.688319,-1.786938,0.783338,0.534108,-0.153029,"
                   "-0.827383,-0.082152,-0.027876\n"
                   "1403636579763555584,4.688177,-1.786770,0.787350,0.534640,-0.152990,"
                   "-0.826976,-0.082863,-0.029811\n");
  // WHEN read THEN times in seconds, positions, and w first
  const Expected<Trajectory> t = read_trajectory(src(dir.file("data.csv"), "euroc"));
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->poses.size(), 2u);
  EXPECT_NEAR(t->poses[1].t_s - t->poses[0].t_s, 0.005000192, 1e-6);
  EXPECT_DOUBLE_EQ(t->poses[0].p_m.x(), 4.688319);
  EXPECT_NEAR(t->poses[0].q.w(), 0.534108, 1e-5);
  EXPECT_NEAR(t->poses[0].q.z(), -0.082152, 1e-5);
  EXPECT_TRUE(t->has_orientation);
}

TEST(Readers, ACsvIsReadThroughItsColumnMapping) {
  // GIVEN a CSV in milliseconds with its columns in another order and an Euler attitude
  test::TempDir dir;
  test::write_file(dir.file("mocap.csv"),
                   "frame,time_ms,Y,X,yaw_deg\n1,1000,2.0,1.0,90\n2,1100,2.5,1.5,90\n"
                   "3,1200,,1.75,90\n");
  // WHEN read with the mapping
  const Expected<Trajectory> t = read_trajectory(
      src(dir.file("mocap.csv"), "csv", "t=time_ms,x=X,y=Y,yaw=yaw_deg,t_scale=0.001"));
  // THEN the rows with numbers, in seconds, with z 0 and the heading as a rotation
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->poses.size(), 2u);  // the third row has no y
  EXPECT_DOUBLE_EQ(t->poses[1].t_s, 1.1);
  EXPECT_EQ(t->poses[1].p_m, Eigen::Vector3d(1.5, 2.5, 0.0));
  EXPECT_NEAR(Eigen::AngleAxisd(t->poses[0].q).angle(), M_PI / 2, 1e-12);
  // AND a column that is not there is named
  const Expected<Trajectory> bad =
      read_trajectory(src(dir.file("mocap.csv"), "csv", "t=time_ms,x=X,y=Z"));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("no column 'Z'"), std::string::npos);
}

TEST(Readers, ATlogGivesEachPoseMessageOnEitherClock) {
  // GIVEN a tlog of LOCAL_POSITION_NED, ODOMETRY, ATT_POS_MOCAP and HIL_STATE_QUATERNION from
  // system 1 and a LOCAL_POSITION_NED from system 2
  test::TempDir dir;
  {
    Expected<mavlink::TlogWriter> w = mavlink::TlogWriter::open(dir.file("f.tlog"));
    ASSERT_TRUE(w);
    mavlink::Encoder one(1, 1), two(2, 1);
    for (int i = 0; i < 3; ++i) {
      const TimeUs t_epoch = 1'700'000'000'000'000 + i * 20'000;
      mavlink::LocalPositionNed lp;
      lp.time_boot_ms = 5000 + 20 * i;
      lp.x_m = 1.0f + i;
      ASSERT_TRUE(w->write(t_epoch, one.encode(lp)));
      mavlink::Odometry od;
      od.time_usec = 5'000'000 + 20'000 * i;
      od.y_m = 2.0f;
      od.q = {0.0f, 0.0f, 0.0f, 1.0f};  // 180° about z
      ASSERT_TRUE(w->write(t_epoch + 1, one.encode(od)));
      mavlink::AttPosMocap mc;
      mc.time_usec = 7'000'000 + 20'000 * i;
      mc.z_m = -3.0f;
      ASSERT_TRUE(w->write(t_epoch + 2, one.encode(mc)));
      mavlink::HilStateQuaternion hs;
      hs.time_usec = 5'000'000 + 20'000 * i;
      hs.lat_1e7deg = 473977420 + 100 * i;  // 1e-5° of latitude a step: 1.113 m north
      hs.lon_1e7deg = 85455940;
      hs.alt_mm = 489400 + 1000 * i;
      ASSERT_TRUE(w->write(t_epoch + 3, one.encode(hs)));
      lp.x_m = 100.0f;
      ASSERT_TRUE(w->write(t_epoch + 4, two.encode(lp)));
    }
  }
  // WHEN each message is read
  auto read = [&](const std::string& message, int sysid, const std::string& time) {
    TrajectorySource s = src(dir.file("f.tlog"), "", message);
    s.sysid = sysid;
    s.time = time;
    return read_trajectory(s);
  };
  const Expected<Trajectory> lp = read("LOCAL_POSITION_NED", 1, "message");
  const Expected<Trajectory> od = read("ODOMETRY", 0, "record");
  const Expected<Trajectory> mc = read("ATT_POS_MOCAP", 0, "message");
  const Expected<Trajectory> hs = read("HIL_STATE_QUATERNION", 0, "record");
  const Expected<Trajectory> both = read("LOCAL_POSITION_NED", 0, "record");
  // THEN each has its positions on the clock asked for
  ASSERT_TRUE(lp && od && mc && hs && both);
  ASSERT_EQ(lp->poses.size(), 3u);
  EXPECT_DOUBLE_EQ(lp->poses[2].t_s, 5.04);
  EXPECT_EQ(lp->poses[2].p_m.x(), 3.0);
  EXPECT_FALSE(lp->has_orientation);
  EXPECT_NEAR(od->poses[0].t_s, 1'700'000'000.000001, 1e-6);
  EXPECT_NEAR(Eigen::AngleAxisd(od->poses[0].q).angle(), M_PI, 1e-6);
  EXPECT_DOUBLE_EQ(mc->poses[1].t_s, 7.02);
  EXPECT_EQ(mc->poses[1].p_m.z(), -3.0);
  // AND the truth is projected about its first sample: 1.113 m north and 1 m up per step
  EXPECT_NEAR(hs->poses[2].p_m.x(), 2 * 1.11319, 1e-3);
  EXPECT_NEAR(hs->poses[2].p_m.y(), 0.0, 1e-9);
  EXPECT_NEAR(hs->poses[2].p_m.z(), -2.0, 1e-9);
  EXPECT_EQ(both->poses.size(), 6u);  // both senders
  // AND a message it cannot take is named
  EXPECT_FALSE(read("GPS_RAW_INT", 0, "record"));
}

// Two decision lines in the documented form (docs/replay-format.md), one without a pad estimate.
const char* kDecisions =
    R"({"tick":0,"t_us":10000000,"state":"standby","flight":{"state":"descend","pos":[1.5,-2.0,-4.0],"att_deg":[0,0,90],"pad":{"valid":true,"ne":[1.0,-1.0],"sigma":0.1,"update":"fused"},"h":4.1,"h_valid":true}})"
    "\n"
    R"({"tick":1,"t_us":10033333,"state":"standby","flight":{"state":"search","pos":[1.6,-2.0,-4.0],"att_deg":[0,0,90],"pad":{"valid":false,"update":"none"},"h":4.0,"h_valid":false}})"
    "\n";

TEST(Readers, DecisionsGiveThePadRelativeEstimateTheHeightAndThePose) {
  // GIVEN a flight directory with those decisions
  test::TempDir dir;
  test::write_file(dir.file("decisions.jsonl"), kDecisions);
  // WHEN each estimate is read from the directory
  const Expected<Trajectory> pad = read_trajectory(src(dir.path(), "", "pad"));
  const Expected<Trajectory> height = read_trajectory(src(dir.path(), "decisions", "height"));
  const Expected<Trajectory> pose = read_trajectory(src(dir.path(), "decisions", "pose"));
  // THEN pad is the vehicle minus the pad estimate where there is one, height where valid, and
  // the pose on every line
  ASSERT_TRUE(pad && height && pose);
  ASSERT_EQ(pad->poses.size(), 1u);
  EXPECT_DOUBLE_EQ(pad->poses[0].t_s, 10.0);
  EXPECT_EQ(pad->poses[0].p_m, Eigen::Vector3d(0.5, -1.0, 0.0));
  ASSERT_EQ(height->poses.size(), 1u);
  EXPECT_EQ(height->poses[0].p_m.z(), 4.1);
  ASSERT_EQ(pose->poses.size(), 2u);
  EXPECT_NEAR(pose->poses[1].t_s, 10.033333, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(pose->poses[0].q).angle(), M_PI / 2, 1e-9);
}

TEST(Readers, TheSimulatorCsvGivesTruthAndEstimateOnTheLoopClock) {
  // GIVEN two rows of a run CSV (header as the simulator writes it, a quoted state)
  test::TempDir dir;
  const std::string header =
      "t_s,north_m,east_m,down_m,vn_m_s,ve_m_s,vd_m_s,roll_deg,pitch_deg,yaw_deg,height_m,"
      "height_est_m,state,pad_seen,sp_north_m,sp_east_m,sp_down_m,wind_n_m_s,wind_e_m_s,"
      "wind_d_m_s,t_loop_us,pad_north_m,pad_east_m,rel_est_north_m,rel_est_east_m\n";
  test::write_file(
      dir.file("run_000.csv"),
      header +
          "0.5,2,1,-5,0,0,0,0,0,0,5,4.9,\"a,b\",1,,,,0,0,0,10500000,1.5,0.5,0.45,0.55\n"
          "0.6,2,1,-5,0,0,0,0,0,0,5,,search,0,,,,0,0,0,10600000,1.5,0.5,,\n");
  // WHEN read
  const Expected<Trajectory> pad = read_trajectory(src(dir.file("run_000.csv"), "", "pad"));
  const Expected<Trajectory> est = read_trajectory(src(dir.file("run_000.csv"), "", "pad-est"));
  const Expected<Trajectory> h = read_trajectory(src(dir.file("run_000.csv"), "sim", "height-est"));
  // THEN the truth relative to the pad on both rows, the estimates where there are some, on the
  // loop's clock
  ASSERT_TRUE(pad && est && h);
  ASSERT_EQ(pad->poses.size(), 2u);
  EXPECT_DOUBLE_EQ(pad->poses[0].t_s, 10.5);
  EXPECT_EQ(pad->poses[0].p_m, Eigen::Vector3d(0.5, 0.5, 0.0));
  ASSERT_EQ(est->poses.size(), 1u);
  EXPECT_EQ(est->poses[0].p_m, Eigen::Vector3d(0.45, 0.55, 0.0));
  ASSERT_EQ(h->poses.size(), 1u);
  EXPECT_EQ(h->poses[0].p_m.z(), 4.9);
}

TEST(Readers, TheSimulatorCsvGivesTheTerrainFollowersHeightWhereItFollows) {
  // GIVEN three rows of a run CSV with the terrain-following columns: following on the vision
  // map, following with no source, and not following
  test::TempDir dir;
  const std::string header =
      "t_s,north_m,east_m,down_m,vn_m_s,ve_m_s,vd_m_s,roll_deg,pitch_deg,yaw_deg,height_m,"
      "height_est_m,state,pad_seen,sp_north_m,sp_east_m,sp_down_m,wind_n_m_s,wind_e_m_s,"
      "wind_d_m_s,t_loop_us,pad_north_m,pad_east_m,rel_est_north_m,rel_est_east_m,"
      "height_source,terrain_est_m,height_target_m\n";
  test::write_file(dir.file("run_000.csv"),
                   header +
                       "1.0,2,1,-5,0,0,0,0,0,0,3.1,4.9,follow,0,,,,0,0,0,11000000,0,0,,,vision,"
                       "3.05,3\n"
                       "1.1,2,1,-5,0,0,0,0,0,0,3.2,4.9,follow,0,,,,0,0,0,11100000,0,0,,,none,,3\n"
                       "1.2,2,1,-5,0,0,0,0,0,0,3.3,4.9,hand-back,0,,,,0,0,0,11200000,0,0,,,,,\n");
  // WHEN the terrain follower's height and the true height are read
  const Expected<Trajectory> est =
      read_trajectory(src(dir.file("run_000.csv"), "sim", "terrain-est"));
  const Expected<Trajectory> truth = read_trajectory(src(dir.file("run_000.csv"), "", "terrain"));
  // THEN both sit at the true north/east with the height as z; the estimate only where the
  // follower had one, the truth on every row
  ASSERT_TRUE(est && truth);
  ASSERT_EQ(est->poses.size(), 1u);
  EXPECT_DOUBLE_EQ(est->poses[0].t_s, 11.0);
  EXPECT_EQ(est->poses[0].p_m, Eigen::Vector3d(2, 1, 3.05));
  ASSERT_EQ(truth->poses.size(), 3u);
  EXPECT_EQ(truth->poses[2].p_m, Eigen::Vector3d(2, 1, 3.3));
}

TEST(EvaluateCommand, ComparesTwoFilesAndExportsADecisionLog) {
  // GIVEN decisions and a TUM reference one centimetre off the pad estimate
  test::TempDir dir;
  test::write_file(dir.file("decisions.jsonl"), kDecisions);
  test::write_file(dir.file("ref.txt"), "10.0 0.51 -1.0 0 0 0 0 1\n10.0333 0.6 -1.0 0 0 0 0 1\n");
  std::ostringstream out, err;
  // WHEN the pad estimate is exported and then evaluated against the reference
  ASSERT_EQ(
      run_cli({"export", "--flight", dir.path(), "--what", "pad", "--out", dir.file("pad.txt")},
              out, err),
      kExitOk)
      << err.str();
  out.str("");
  const int code = run_cli({"evaluate", "--ref", dir.file("ref.txt"), "--est", dir.file("pad.txt"),
                            "--json", "--out", dir.file("report")},
                           out, err);
  // THEN one pair, 1 cm of error, and the report and plots are in --out
  ASSERT_EQ(code, kExitOk) << err.str();
  const Expected<JsonValue> j = parse_json(out.str());
  ASSERT_TRUE(j) << out.str();
  EXPECT_EQ(j->get("pairs")->as_number(), 1.0);
  EXPECT_NEAR(*j->path({"ape", "trans_m", "rmse"})->as_number(), 0.01, 1e-6);
  EXPECT_FALSE(test::read_file(dir.file("report/error_map.png")).empty());
  // AND bad arguments are a usage error, an impossible alignment a failure
  EXPECT_EQ(run_cli({"evaluate", "--ref", dir.file("ref.txt")}, out, err), kExitUsage);
  EXPECT_EQ(run_cli({"evaluate", "--ref", dir.file("ref.txt"), "--est", dir.file("pad.txt"),
                     "--align", "sim3"},
                    out, err),
            kExitFailed);
}

}  // namespace
}  // namespace vtol::evaluate
