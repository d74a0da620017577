// The daemon as a child process for the tests that need a real one (systemd's notify socket, a
// kill -9, a full disk): spawned with its own environment, stdout and stderr into files of a
// test directory; a fake notify socket beside it. Killed on destruction if still running.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "support/test_support.hpp"

extern char** environ;

namespace vtol::test {

// A datagram socket standing in for systemd's notify socket, in a test-private directory.
class NotifySocket {
 public:
  explicit NotifySocket(const std::string& path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    path.copy(addr.sun_path, sizeof addr.sun_path - 1);
    bound_ = bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~NotifySocket() { close(fd_); }
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;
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
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      const std::string m = next(50);
      if (m.empty()) continue;
      seen.push_back(m);
      if (m.find(what) != std::string::npos) return true;
    }
    return false;
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

// The sample flight's recorded ADC and FC link, and a camera over `frames` (a frames.csv dir);
// `extra` elements before the end (a <loop>, a <record>).
inline std::string sample_config(const std::string& frames, const std::string& extra = "") {
  return "<vtolpilot><camera type=\"images\" path=\"" + frames +
         "\" rate=\"20Hz\"/><adc type=\"csv\" path=\"" + data_dir() +
         "/flights/sample/adc.csv\"/><serial type=\"tlog\" path=\"" + data_dir() +
         "/flights/sample/flight.tlog\"/><status_light type=\"memory\"/>" + extra + "</vtolpilot>";
}

// frames.csv rows 0..n-1 (20 Hz stamps) cycling the sample flight's 40 images by absolute path,
// then `last_file` as row n when not empty; returns the csv text.
inline std::string cycled_frames_csv(int n, const std::string& last_file = "") {
  std::string csv = "index,t_us,file\n";
  auto row = [&csv](int i, const std::string& file) {
    csv += std::to_string(i) + "," + std::to_string(100'000'000 + i * 50'000) + "," + file + "\n";
  };
  for (int i = 0; i < n; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.jpg", i % 40);
    row(i, data_dir() + "/flights/sample/frames/" + name);
  }
  if (!last_file.empty()) row(n, last_file);
  return csv;
}

class DaemonProcess {
 public:
  // `argv` after the binary (e.g. {"run", "--config", …}), or with `wrapped` the whole command
  // (e.g. unshare … sh -c "… exec vtolpilot …"); `env` added to this process's environment,
  // replacing the variables of the same names.
  DaemonProcess(const TempDir& dir, const std::vector<std::string>& argv,
                const std::vector<std::string>& env = {}, bool wrapped = false)
      : stdout_(dir.file("stdout")), stderr_(dir.file("stderr")) {
    std::vector<std::string> env_strings = env;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string s = *e;
      bool replaced = false;
      for (const std::string& mine : env)
        replaced = replaced || s.compare(0, mine.find('=') + 1, mine, 0, mine.find('=') + 1) == 0;
      if (!replaced) env_strings.push_back(s);
    }
    std::vector<std::string> arg_strings = wrapped ? argv : binary_argv();
    if (!wrapped) arg_strings.insert(arg_strings.end(), argv.begin(), argv.end());
    std::vector<char*> envp, args;
    for (std::string& s : env_strings) envp.push_back(s.data());
    envp.push_back(nullptr);
    for (std::string& s : arg_strings) args.push_back(s.data());
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, stdout_.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_addopen(&actions, 2, stderr_.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    spawned_ = posix_spawnp(&pid_, args[0], &actions, nullptr, args.data(), envp.data()) == 0;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~DaemonProcess() {
    if (running()) {
      kill(pid_, SIGKILL);
      (void)wait();
    }
  }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  bool spawned() const { return spawned_; }
  bool running() const { return spawned_ && !waited_; }
  // Not exited yet (an exit is reaped here, its status kept for wait()).
  bool alive() {
    if (!running()) return false;
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      waited_ = true;
      status_ = status;
      return false;
    }
    return true;
  }
  void signal(int sig) const {
    if (spawned_ && !waited_) kill(pid_, sig);
  }
  // The wait status (waitpid's), once it has exited.
  int wait() {
    if (spawned_ && !waited_) {
      waitpid(pid_, &status_, 0);
      waited_ = true;
    }
    return status_;
  }
  // Its exit code, or -1 when a signal ended it.
  int exit_code() {
    const int s = wait();
    return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  }
  std::string out() const { return read_file(stdout_); }
  std::string err() const { return read_file(stderr_); }

 private:
  std::string stdout_, stderr_;
  pid_t pid_ = 0;
  bool spawned_ = false, waited_ = false;
  int status_ = 0;
};

}  // namespace vtol::test
