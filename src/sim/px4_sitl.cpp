#include "vtolpilot/sim/px4_sitl.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/eventfd.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "vtolpilot/link/mavlink_messages.hpp"

namespace vtol {

namespace fs = std::filesystem;

void describe(config::Schema& s, Px4SitlOptions& o) {
  s.text("dir", o.dir,
         "The PX4 SITL package (bin/px4 and etc/ with the SIH airframe), as in "
         "../shared/px4-sitl; relative to the working directory");
  s.duration("boot_timeout", o.boot_timeout_us, kUsPerSecond, 600 * kUsPerSecond,
             "PX4 must say \"Ready for takeoff\" within this long of its start");
  s.duration("setup_timeout", o.setup_timeout_us, kUsPerSecond, 600 * kUsPerSecond,
             "Landing: PX4 must have climbed to the start height and settled within this long");
  s.text("params", o.params,
         "Extra PX4 parameters at boot, \"NAME=VALUE NAME=VALUE\" (as PX4_PARAM_NAME=VALUE)");
  s.flag("keep_workdir", o.keep_workdir,
         "Keep PX4's working directory (console log, parameters) after the run");
}

namespace {

TimeUs monotonic_us() {
  return MonotonicClock().now_us();
}

void sleep_ms(int ms) {
  ::poll(nullptr, 0, ms);
}

// A UDP socket bound to 127.0.0.1:port (0: any free one), non-blocking; -1 when the port is taken.
int bind_udp(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

int bound_port(int fd) {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

// The ports PX4 instance n binds (px4-rc.mavlink, the SIH display link).
bool instance_ports_free(int n) {
  for (int base : {14580, 18570, 14280, 13030, 19450}) {
    const int fd = bind_udp(base + n);
    if (fd < 0) return false;
    ::close(fd);
  }
  return true;
}

Status copy_file(const fs::path& from, const fs::path& to, fs::perms perms) {
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (!ec) fs::permissions(to, perms, ec);
  if (ec) return make_error(ErrorCode::kIo, "copying " + from.string() + ": " + ec.message());
  return ok_status();
}

}  // namespace

Expected<std::unique_ptr<Px4Process>> Px4Process::start(const Px4SitlOptions& options,
                                                        const std::vector<std::string>& params) {
  std::error_code ec;
  const fs::path pkg = fs::absolute(options.dir, ec);
  if (!fs::is_regular_file(pkg / "bin" / "px4") ||
      !fs::is_regular_file(pkg / "etc" / "init.d-posix" / "rcS")) {
    return make_error(ErrorCode::kNotFound,
                      "PX4 SITL not found at " + pkg.string() +
                          " (expected bin/px4 and etc/init.d-posix/rcS): set <sim><px4_sitl "
                          "dir=\"...\"/> or --px4-dir to the package (../shared/px4-sitl)");
  }
  std::unique_ptr<Px4Process> p(new Px4Process());
  p->keep_workdir_ = options.keep_workdir;
  for (int n = 1; n <= 9 && p->instance_ < 0; ++n) {
    const std::string lock = "/tmp/vtolpilot-px4-" + std::to_string(n) + ".lock";
    const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0 || !instance_ports_free(n)) {
      ::close(fd);
      continue;
    }
    p->instance_ = n;
    p->lock_fd_ = fd;
  }
  if (p->instance_ < 0) {
    return make_error(ErrorCode::kIo,
                      "no free PX4 instance among 1-9 (each needs /tmp/vtolpilot-px4-N.lock and "
                      "udp ports 14580+N, 18570+N, 14280+N, 13030+N, 19450+N)");
  }
  const int n = p->instance_;
  std::string tmpl = "/tmp/vtolpilot-px4-" + std::to_string(n) + ".XXXXXX";
  if (::mkdtemp(tmpl.data()) == nullptr) {
    return make_error(ErrorCode::kIo, "mkdtemp: " + std::string(std::strerror(errno)));
  }
  p->workdir_ = tmpl;
  // A private bin/ with real links: rcS runs px4-param & co. by name.
  const fs::path bin = fs::path(p->workdir_) / "pkg" / "bin";
  fs::create_directories(bin, ec);
  const fs::perms exec = fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                         fs::perms::others_read | fs::perms::others_exec;
  if (Status s = copy_file(pkg / "bin" / "px4", bin / "px4", exec); !s) return s.error();
  for (const fs::directory_entry& e : fs::directory_iterator(pkg / "bin", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("px4-", 0) != 0) continue;
    if (name == "px4-alias.sh") {
      if (Status s = copy_file(e.path(), bin / name, exec); !s) return s.error();
    } else {
      fs::create_symlink("px4", bin / name, ec);
    }
  }
  fs::create_directory_symlink(pkg / "etc", fs::path(p->workdir_) / "pkg" / "etc", ec);
  std::string attempts;
  for (int attempt = 1; attempt <= 2; ++attempt) {
    const Status booted = p->boot(options, params);
    if (booted) return p;
    attempts += "attempt " + std::to_string(attempt) + ": " + booted.error().message;
    if (booted.error().code != ErrorCode::kEndOfStream) break;  // only an early exit is retried
    p->stop_process();
  }
  return make_error(ErrorCode::kIo, attempts);
}

Status Px4Process::boot(const Px4SitlOptions& options, const std::vector<std::string>& params) {
  const int n = instance_;
  std::error_code ec;
  const fs::path bin = fs::path(workdir_) / "pkg" / "bin";
  const std::string run_dir = workdir_ + "/run";
  fs::create_directories(run_dir, ec);
  const std::string console = workdir_ + "/px4.log";

  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) return make_error(ErrorCode::kIo, "fork: " + std::string(std::strerror(errno)));
  if (pid == 0) {
    ::setpgid(0, 0);
    // Killed with us: a `vtolpilot sim` stopped by a signal left PX4 instances running for an
    // hour, each taking a fifth of a core from the next campaign. (The signal comes when the
    // forking thread ends; the run's thread stops PX4 itself before it does.)
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(125);
    if (::chdir(run_dir.c_str()) != 0) ::_exit(126);
    const int out = ::open(console.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
    const int in = ::open("/dev/null", O_RDONLY);
    if (out < 0 || in < 0) ::_exit(126);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::setenv("PX4_SIM_MODEL", "sihsim_quadx", 1);
    ::setenv("PX4_SIMULATOR", "sihsim", 1);
    ::setenv("PX4_PARAM_SDLOG_BACKEND", "0", 0);  // no 30 MB ULog per flight
    for (const std::string& kv : params) {
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) continue;
      ::setenv(("PX4_PARAM_" + kv.substr(0, eq)).c_str(), kv.substr(eq + 1).c_str(), 1);
    }
    const std::string px4 = bin.string() + "/px4";
    const std::string inst = std::to_string(n);
    const std::string etc = workdir_ + "/pkg/etc";
    // argv[0] the full path: PX4 puts its directory on the PATH for rcS (px4-alias.sh, px4-*).
    ::execl(px4.c_str(), px4.c_str(), "-d", "-i", inst.c_str(), "-w", run_dir.c_str(), "-s",
            "etc/init.d-posix/rcS", etc.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  pid_ = pid;
  wait_status_.reset();
  ::setpgid(pid, pid);
  const TimeUs deadline_us = monotonic_us() + options.boot_timeout_us;
  while (true) {
    std::ifstream log(console);
    std::stringstream text;
    text << log.rdbuf();
    if (text.str().find("Ready for takeoff") != std::string::npos) return {};
    if (!running()) {
      return make_error(ErrorCode::kEndOfStream,
                        "PX4 exited during boot (" + how_it_ended() + "):\n" + console_tail(15));
    }
    if (monotonic_us() > deadline_us) {
      return make_error(ErrorCode::kTimeout, "PX4 not ready for take-off within " +
                                                 std::to_string(options.boot_timeout_us / 1000000) +
                                                 " s:\n" + console_tail(15));
    }
    sleep_ms(100);
  }
}

std::string Px4Process::how_it_ended() const {
  if (!wait_status_) return "running";
  const int st = *wait_status_;
  if (WIFEXITED(st)) return "exit code " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return "killed by signal " + std::to_string(WTERMSIG(st));
  return "status " + std::to_string(st);
}

bool Px4Process::running() {
  if (pid_ <= 0 || wait_status_) return false;
  int status = 0;
  pid_t r = 0;
  do {
    r = ::waitpid(pid_, &status, WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == 0) return true;
  if (r == pid_) {
    wait_status_ = status;
    return false;
  }
  return ::kill(pid_, 0) == 0;  // waitpid failed (not our child to reap): alive if signallable
}

std::string Px4Process::console_tail(int lines) const {
  std::ifstream log(workdir_ + "/px4.log");
  std::deque<std::string> tail;
  std::string line;
  while (std::getline(log, line)) {
    tail.push_back(line);
    if (static_cast<int>(tail.size()) > lines) tail.pop_front();
  }
  std::string out;
  for (const std::string& l : tail) out += "  " + l + "\n";
  return out;
}

void Px4Process::stop_process() {
  if (pid_ <= 0) return;
  ::kill(-pid_, SIGTERM);
  bool clean = false;
  for (int i = 0; i < 200 && running(); ++i) sleep_ms(50);  // PX4 exits within a second or two
  if (running()) {
    ::kill(-pid_, SIGKILL);
    int status = 0;
    if (::waitpid(pid_, &status, 0) == pid_) wait_status_ = status;
  } else {
    clean = wait_status_ && WIFEXITED(*wait_status_) && WEXITSTATUS(*wait_status_) == 0;
  }
  if (!clean) {
    // Stale after a kill or a crash: the next PX4 on this instance would refuse to start.
    std::error_code ec;
    fs::remove("/tmp/px4_lock-" + std::to_string(instance_), ec);
    fs::remove("/tmp/px4-sock-" + std::to_string(instance_), ec);
  }
  pid_ = -1;
}

void Px4Process::stop() {
  stop_process();
  if (!workdir_.empty() && !keep_workdir_) {
    std::error_code ec;
    fs::remove_all(workdir_, ec);
  }
  workdir_.clear();
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
  lock_fd_ = -1;
}

Px4Process::~Px4Process() {
  stop();
}

// ---- The relay --------------------------------------------------------------------------------

Expected<std::unique_ptr<Px4Relay>> Px4Relay::open(int px4_port, int px4_system_id) {
  std::unique_ptr<Px4Relay> r(new Px4Relay());
  r->px4_port_ = px4_port;
  r->px4_system_id_ = px4_system_id;
  r->px4_fd_ = bind_udp(0);
  r->daemon_fd_ = bind_udp(0);
  r->wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (r->px4_fd_ < 0 || r->daemon_fd_ < 0 || r->wake_fd_ < 0) {
    return make_error(ErrorCode::kIo, "relay sockets: " + std::string(std::strerror(errno)));
  }
  r->daemon_port_ = bound_port(r->daemon_fd_);
  r->thread_ = std::thread([raw = r.get()] { raw->run(); });
  return r;
}

Px4Relay::~Px4Relay() {
  stop_ = true;
  if (wake_fd_ >= 0) {
    const std::uint64_t one = 1;
    (void)!::write(wake_fd_, &one, sizeof one);
  }
  if (thread_.joinable()) thread_.join();
  for (int fd : {px4_fd_, daemon_fd_, wake_fd_}) {
    if (fd >= 0) ::close(fd);
  }
}

void Px4Relay::send_to_px4(const std::vector<std::uint8_t>& bytes) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(px4_port_));
  (void)::sendto(px4_fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
}

void Px4Relay::send_to_daemon(const std::vector<std::uint8_t>& bytes) {
  std::vector<std::uint8_t> addr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!daemon_addr_) return;  // the daemon has not spoken yet: nowhere to send
    addr = *daemon_addr_;
  }
  (void)::sendto(daemon_fd_, bytes.data(), bytes.size(), 0,
                 reinterpret_cast<const sockaddr*>(addr.data()),
                 static_cast<socklen_t>(addr.size()));
}

void Px4Relay::run() {
  std::uint8_t buf[65536];
  TimeUs next_heartbeat_us = 0;
  while (!stop_) {
    const TimeUs now_us = monotonic_us();
    if (now_us >= next_heartbeat_us) {
      mavlink::Heartbeat hb;
      hb.type = mavlink::kMavTypeGcs;
      hb.autopilot = 8;  // MAV_AUTOPILOT_INVALID: not a flight controller
      hb.system_status = mavlink::kMavStateActive;
      std::vector<std::uint8_t> frame;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        frame = gcs_.encode(hb);
      }
      send_to_px4(frame);
      next_heartbeat_us = now_us + kUsPerSecond;
    }
    pollfd fds[3] = {{px4_fd_, POLLIN, 0}, {daemon_fd_, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    if (::poll(fds, 3, 100) <= 0) continue;
    if (fds[0].revents & POLLIN) {
      while (true) {
        const ssize_t n = ::recv(px4_fd_, buf, sizeof buf, 0);
        if (n <= 0) break;
        const TimeUs t_rx_us = monotonic_us();
        if (link_down_) {
          std::lock_guard<std::mutex> lock(mutex_);
          ++status_.datagrams_dropped;
          continue;
        }
        send_to_daemon(std::vector<std::uint8_t>(buf, buf + n));
        from_px4(buf, static_cast<std::size_t>(n), t_rx_us);
      }
    }
    if (fds[1].revents & POLLIN) {
      while (true) {
        sockaddr_storage from{};
        socklen_t len = sizeof from;
        const ssize_t n =
            ::recvfrom(daemon_fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
        if (n <= 0) break;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          const auto* a = reinterpret_cast<const std::uint8_t*>(&from);
          daemon_addr_ = std::vector<std::uint8_t>(a, a + len);
          if (link_down_) {
            ++status_.datagrams_dropped;
            continue;
          }
          ++status_.frames_from_daemon;
        }
        send_to_px4(std::vector<std::uint8_t>(buf, buf + n));
      }
    }
  }
}

void Px4Relay::from_px4(const std::uint8_t* data, std::size_t n, TimeUs t_rx_us) {
  std::vector<mavlink::Frame> frames;
  std::lock_guard<std::mutex> lock(mutex_);
  parser_.push(data, n, frames);
  for (const mavlink::Frame& f : frames) {
    if (f.system_id != px4_system_id_) continue;
    ++status_.frames_from_px4;
    if (auto t = mavlink::unpack<mavlink::HilStateQuaternion>(f)) {
      truth_.push_back(Px4Truth{t_rx_us, *t});
      status_.last_truth = truth_.back();
      while (!truth_.empty() && truth_.front().t_rx_us < t_rx_us - 4 * kUsPerSecond) {
        truth_.pop_front();
      }
    } else if (auto hb = mavlink::unpack<mavlink::Heartbeat>(f)) {
      if (f.component_id == 1) status_.heartbeat = *hb;
    } else if (auto lp = mavlink::unpack<mavlink::LocalPositionNed>(f)) {
      status_.local_position = *lp;
    } else if (auto e = mavlink::unpack<mavlink::ExtendedSysState>(f)) {
      status_.landed_state = e->landed_state;
    } else if (auto ack = mavlink::unpack<mavlink::CommandAck>(f)) {
      if (ack->target_system == 255) acks_.push_back(*ack);
    } else if (auto text = mavlink::unpack<mavlink::Statustext>(f)) {
      texts_.push_back(text->text);
    }
  }
}

std::deque<Px4Truth> Px4Relay::truth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return truth_;
}

Px4Status Px4Relay::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

std::vector<mavlink::CommandAck> Px4Relay::take_gcs_acks() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(acks_, {});
}

std::vector<std::string> Px4Relay::take_statustexts() {
  std::lock_guard<std::mutex> lock(mutex_);
  return std::exchange(texts_, {});
}

void Px4Relay::command_px4(std::uint16_t command, const std::array<float, 7>& params) {
  std::vector<std::uint8_t> frame;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame = gcs_.encode(
        mavlink::command_long(static_cast<std::uint8_t>(px4_system_id_), 1, command, params));
  }
  send_to_px4(frame);
}

void Px4Relay::command_daemon(std::uint8_t system_id, std::uint8_t component_id,
                              std::uint16_t command, const std::array<float, 7>& params) {
  std::vector<std::uint8_t> frame;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame = gcs_.encode(mavlink::command_long(system_id, component_id, command, params));
  }
  send_to_daemon(frame);
}

}  // namespace vtol
