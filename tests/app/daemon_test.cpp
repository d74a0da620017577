// The daemon as systemd runs it: it reports READY=1 and STATUS= on the notify socket, pets the
// watchdog from its loop (and stops when the loop stalls), on SIGTERM stops cleanly with its
// logs flushed and STOPPING=1 said, and flies on when its recording's disk is full.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "app/daemon_process.hpp"

namespace vtol {
namespace {

TEST(Daemon, NotifiesSystemdAndStopsCleanlyOnSigterm) {
  // GIVEN a configuration whose camera is missing (the loop then runs on its own pacing until
  // told to stop) and a notify socket with a 1 s watchdog
  test::TempDir dir;
  test::write_file(dir.file("daemon.xml"), test::sample_config("missing"));
  test::NotifySocket notify(dir.file("notify"));
  ASSERT_TRUE(notify.bound());

  // WHEN the daemon starts
  test::DaemonProcess daemon(
      dir, {"run", "--config", dir.file("daemon.xml"), "--record", dir.file("flight")},
      {"NOTIFY_SOCKET=" + dir.file("notify"), "WATCHDOG_USEC=1000000"});
  ASSERT_TRUE(daemon.spawned());
  std::vector<std::string> seen;
  // THEN it says READY=1, then pets the watchdog from its loop
  const bool ready = notify.wait_for("READY=1", 10'000, seen);
  const bool petted = ready && notify.wait_for("WATCHDOG=1", 10'000, seen);
  // WHEN it is sent SIGTERM
  daemon.signal(SIGTERM);
  const int code = daemon.exit_code();
  const bool stopping = notify.wait_for("STOPPING=1", 2'000, seen);
  EXPECT_TRUE(ready);
  EXPECT_TRUE(petted);
  EXPECT_TRUE(stopping);
  // AND it said why it will not engage as its status (systemctl status shows it)
  bool fault_status = false;
  for (const std::string& m : seen)
    fault_status = fault_status || m.find("STATUS=fault: camera") != std::string::npos;
  EXPECT_TRUE(fault_status);
  // THEN it exits 0 having said why it stopped
  EXPECT_EQ(code, 0);
  const std::string out = daemon.out();
  EXPECT_NE(out.find("stopped: stop requested"), std::string::npos) << out;
  EXPECT_NE(out.find("final state: fault"), std::string::npos) << out;
  // AND its decisions log ends with a complete line and the timing was written
  const std::string decisions = test::read_file(dir.file("flight/decisions.jsonl"));
  ASSERT_FALSE(decisions.empty());
  EXPECT_EQ(decisions.back(), '\n');
  EXPECT_NE(test::read_file(dir.file("flight/timing.json")).find("\"stages\""), std::string::npos);
}

using test::sample_config;

TEST(Daemon, AStalledLoopStopsPettingTheWatchdogAndResumesWhenItMovesAgain) {
  // GIVEN a camera whose 150 frames are the sample flight's, and whose 151st is a FIFO: reading
  // it blocks the loop thread (a hung device read) while the process lives on
  test::TempDir dir;
  std::filesystem::create_directories(dir.file("frames"));
  test::write_file(dir.file("frames/frames.csv"), test::cycled_frames_csv(150, "stall.jpg"));
  ASSERT_EQ(mkfifo(dir.file("frames/stall.jpg").c_str(), 0600), 0);
  test::write_file(dir.file("daemon.xml"), sample_config(dir.file("frames")));
  test::NotifySocket notify(dir.file("notify"));
  ASSERT_TRUE(notify.bound());
  // WHEN the daemon runs with a 0.4 s watchdog (a pet at most every 0.1 s)
  test::DaemonProcess daemon(dir, {"run", "--config", dir.file("daemon.xml")},
                             {"NOTIFY_SOCKET=" + dir.file("notify"), "WATCHDOG_USEC=400000"});
  ASSERT_TRUE(daemon.spawned());
  std::vector<std::string> seen;
  ASSERT_TRUE(notify.wait_for("READY=1", 10'000, seen));
  // THEN it pets while the frames come, then falls silent for longer than the interval while
  // the process is still alive: systemd would kill and restart it
  using Clock = std::chrono::steady_clock;
  int pets = 0;
  Clock::time_point last_pet = Clock::now();
  const Clock::time_point give_up = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < give_up && Clock::now() - last_pet < std::chrono::milliseconds(1500)) {
    if (notify.next(50).find("WATCHDOG=1") != std::string::npos) {
      ++pets;
      last_pet = Clock::now();
    }
  }
  EXPECT_GE(pets, 2);
  EXPECT_GE(Clock::now() - last_pet, std::chrono::milliseconds(1500)) << "never stalled";
  EXPECT_TRUE(daemon.alive()) << daemon.err();
  // WHEN the hung read returns (the FIFO opened and closed: an undecodable frame)
  {
    const int fd = open(dir.file("frames/stall.jpg").c_str(), O_WRONLY | O_NONBLOCK);
    ASSERT_GE(fd, 0);
    close(fd);
  }
  // THEN the loop moves again and so do the pets; SIGTERM still ends it cleanly
  EXPECT_TRUE(notify.wait_for("WATCHDOG=1", 5'000, seen)) << daemon.err();
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.exit_code(), 0) << daemon.err();
}

// unshare's flag that gives this process a mount namespace where it may mount a tmpfs on `dir`
// ("-m" as root, "-rm" through a user namespace), or "" when neither works here.
std::string mount_namespace_flag(const std::string& dir) {
  for (const char* flag : {"-m", "-rm"}) {
    const std::string probe = std::string("unshare ") + flag + " sh -c \"mount -t tmpfs tmpfs '" +
                              dir + "'\" 2>/dev/null";
    if (std::system(probe.c_str()) == 0) return flag;
  }
  return "";
}

TEST(Daemon, AFullDiskStopsTheRecordingSaysSoAndTheLoopFliesOn) {
  // GIVEN a recording onto a 1 MB tmpfs (its own mount namespace: root or user namespaces) of
  // lossless frames of about 0.6 MB each
  test::TempDir dir;
  std::filesystem::create_directories(dir.file("small"));
  test::write_file(
      dir.file("daemon.xml"),
      sample_config(test::data_dir() + "/flights/sample/frames", "<record frames=\"png\"/>"));
  const std::string inner = "mount -t tmpfs -o size=1m tmpfs '" + dir.file("small") + "' && exec " +
                            test::binary_command() + " run --config '" + dir.file("daemon.xml") +
                            "' --record '" + dir.file("small/flight") + "'";
  const std::string flag = mount_namespace_flag(dir.file("small"));
  if (flag.empty()) GTEST_SKIP() << "no mount namespace here (neither root nor user namespaces)";
  // WHEN the daemon runs over the sample flight's 41 frames
  test::DaemonProcess daemon(dir, {"unshare", flag, "sh", "-c", inner}, {}, true);
  ASSERT_TRUE(daemon.spawned());
  const int code = daemon.exit_code();
  // THEN every frame was still flown (the loop ran to the camera's end), the recording stopped
  // at the first write that did not fit, the journal says so once, and the exit says it failed
  const std::string out = daemon.out(), err = daemon.err();
  EXPECT_NE(out.find("41 ticks, 41 frames"), std::string::npos) << out << err;
  EXPECT_NE(err.find("] recording stopped: frame writer: cannot write"), std::string::npos) << err;
  EXPECT_EQ(code, 1) << out << err;
}

TEST(Daemon, RealTimeSettingsItMayNotHaveAreSaidAndItRunsWithout) {
  // GIVEN SCHED_FIFO asked for, and a user namespace (no CAP_SYS_NICE that counts,
  // RLIMIT_RTPRIO 0): what a unit without LimitRTPRIO gives. (Not lock_memory: the sanitizers
  // intercept mlockall and report success without locking.)
  test::TempDir dir;
  test::write_file(dir.file("daemon.xml"),
                   sample_config(test::data_dir() + "/flights/sample/frames",
                                 "<loop realtime_priority=\"10\"/>"));
  if (std::system("unshare -r true 2>/dev/null") != 0)
    GTEST_SKIP() << "no user namespaces here (unshare -r)";
  // WHEN it runs over the sample flight
  test::DaemonProcess daemon(dir,
                             {"unshare", "-r", "sh", "-c",
                              "ulimit -r 0 2>/dev/null; exec " + test::binary_command() +
                                  " run --config '" + dir.file("daemon.xml") + "'"},
                             {}, true);
  ASSERT_TRUE(daemon.spawned());
  // THEN it says which setting it could not have, and why, and flies every frame anyway
  EXPECT_EQ(daemon.exit_code(), 0) << daemon.err();
  EXPECT_NE(daemon.err().find("realtime: SCHED_FIFO 10 not permitted"), std::string::npos)
      << daemon.err();
  EXPECT_NE(daemon.out().find("41 ticks, 41 frames"), std::string::npos) << daemon.out();
}

}  // namespace
}  // namespace vtol
