// The daemon as systemd runs it: it reports READY=1 on the notify socket, pets the watchdog from
// its loop, and on SIGTERM stops cleanly with its logs flushed and STOPPING=1 said.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "support/test_support.hpp"

extern char** environ;

namespace vtol {
namespace {

// A datagram socket standing in for systemd's notify socket, in a test-private directory.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path.copy(addr.sun_path, sizeof addr.sun_path - 1);
    bound_ = bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~NotifySocket() { close(fd_); }
  bool bound() const { return bound_; }
  // Waits for the next datagram (up to timeout_ms); empty on timeout.
  std::string next(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return "";
    char buf[4096];
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  }
  // Collects datagrams until one contains `what` (or the time is up).
  bool wait_for(const std::string& what, int timeout_ms, std::vector<std::string>& seen) {
    for (int waited = 0; waited < timeout_ms; waited += 100) {
      const std::string m = next(100);
      if (m.empty()) continue;
      seen.push_back(m);
      if (m.find(what) != std::string::npos) return true;
    }
    return false;
  }

 private:
  std::string path_;
  int fd_ = -1;
  bool bound_ = false;
};

TEST(Daemon, NotifiesSystemdAndStopsCleanlyOnSigterm) {
  // GIVEN a configuration whose camera is missing (the loop then runs on its own pacing until
  // told to stop) and a notify socket with a 1 s watchdog
  test::TempDir dir;
  test::write_file(dir.file("daemon.xml"),
                   "<vtolpilot><camera type=\"images\" path=\"missing\" rate=\"20Hz\"/>"
                   "<adc type=\"csv\" path=\"" +
                       test::data_dir() +
                       "/flights/sample/adc.csv\"/>"
                       "<serial type=\"tlog\" path=\"" +
                       test::data_dir() +
                       "/flights/sample/flight.tlog\"/>"
                       "<status_light type=\"memory\"/></vtolpilot>");
  NotifySocket notify(dir.file("notify"));
  ASSERT_TRUE(notify.bound());
  const std::string notify_env = "NOTIFY_SOCKET=" + dir.file("notify");
  std::vector<std::string> env_strings = {notify_env, "WATCHDOG_USEC=1000000"};
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string s = *e;
    if (s.rfind("NOTIFY_SOCKET=", 0) != 0 && s.rfind("WATCHDOG_", 0) != 0) env_strings.push_back(s);
  }
  std::vector<char*> envp;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> arg_strings = test::binary_argv();
  for (const std::string& a : {std::string("run"), std::string("--config"), dir.file("daemon.xml"),
                               std::string("--record"), dir.file("flight")})
    arg_strings.push_back(a);
  std::vector<char*> argv;
  for (auto& s : arg_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, dir.file("stdout").c_str(), O_WRONLY | O_CREAT,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, dir.file("stderr").c_str(), O_WRONLY | O_CREAT,
                                   0644);

  // WHEN the daemon starts
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data()), 0);
  posix_spawn_file_actions_destroy(&actions);
  std::vector<std::string> seen;
  // THEN it says READY=1, then pets the watchdog from its loop
  const bool ready = notify.wait_for("READY=1", 10'000, seen);
  const bool petted = ready && notify.wait_for("WATCHDOG=1", 10'000, seen);
  // WHEN it is sent SIGTERM
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  const bool stopping = notify.wait_for("STOPPING=1", 2'000, seen);
  EXPECT_TRUE(ready);
  EXPECT_TRUE(petted);
  EXPECT_TRUE(stopping);
  // THEN it exits 0 having said why it stopped
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const std::string out = test::read_file(dir.file("stdout"));
  EXPECT_NE(out.find("stopped: stop requested"), std::string::npos) << out;
  EXPECT_NE(out.find("final state: fault"), std::string::npos) << out;
  // AND its decisions log ends with a complete line and the timing was written
  const std::string decisions = test::read_file(dir.file("flight/decisions.jsonl"));
  ASSERT_FALSE(decisions.empty());
  EXPECT_EQ(decisions.back(), '\n');
  EXPECT_NE(test::read_file(dir.file("flight/timing.json")).find("\"stages\""), std::string::npos);
}

}  // namespace
}  // namespace vtol
