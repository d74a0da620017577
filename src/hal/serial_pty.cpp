// type="pty": a pseudo-terminal standing in for the UART, for SITL simulators and MAVProxy.
#include <fcntl.h>
#include <pty.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>

#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {

namespace {

Status set_nonblocking_cloexec(int fd, const std::string& what) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0 ||
      ::fcntl(fd, F_SETFD, FD_CLOEXEC) != 0) {
    return make_error(ErrorCode::kIo, what + ": fcntl: " + serial_io::errno_text(errno));
  }
  return ok_status();
}

}  // namespace

PtySerialLink::PtySerialLink(const SerialOptions& options)
    : SerialLink("pty:" + options.device, serial_health_options(options)), options_(options) {}

PtySerialLink::~PtySerialLink() {
  reader_.reset();  // before the fd it reads is closed
  if (!link_path_.empty()) {
    // Remove the link only if it is still ours (another instance may have replaced it).
    char target[4096];
    const ssize_t n = ::readlink(link_path_.c_str(), target, sizeof target - 1);
    if (n > 0 && std::string(target, static_cast<std::size_t>(n)) == slave_path_) {
      ::unlink(link_path_.c_str());
    }
  }
  if (master_fd_ >= 0) ::close(master_fd_);
  if (slave_fd_ >= 0) ::close(slave_fd_);
}

Status PtySerialLink::do_open() {
  const std::string what = "pty " + options_.device;
  int master = -1;
  int slave = -1;
  char name[256] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) {
    return make_error(ErrorCode::kIo, what + ": openpty: " + serial_io::errno_text(errno));
  }
  auto fail = [&](Error error) {
    ::close(master);
    ::close(slave);
    return error;
  };
  // Raw on the slave side, where the line discipline sits: MAVLink bytes pass untouched.
  termios tio{};
  if (::tcgetattr(slave, &tio) != 0) {
    return fail(make_error(ErrorCode::kIo, what + ": tcgetattr: " + serial_io::errno_text(errno)));
  }
  ::cfmakeraw(&tio);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::tcsetattr(slave, TCSANOW, &tio) != 0) {
    return fail(make_error(ErrorCode::kIo, what + ": tcsetattr: " + serial_io::errno_text(errno)));
  }
  if (Status s = set_nonblocking_cloexec(master, what); !s) return fail(s.error());
  if (Status s = set_nonblocking_cloexec(slave, what); !s) return fail(s.error());

  if (!options_.device.empty()) {
    struct stat st {};
    if (::lstat(options_.device.c_str(), &st) == 0) {
      if (!S_ISLNK(st.st_mode)) {
        return fail(make_error(ErrorCode::kInvalidArgument,
                               what + ": exists and is not a symlink; not replacing it"));
      }
      if (::unlink(options_.device.c_str()) != 0) {
        return fail(make_error(ErrorCode::kIo, what + ": cannot remove the old symlink: " +
                                                   serial_io::errno_text(errno)));
      }
    }
    if (::symlink(name, options_.device.c_str()) != 0) {
      const int err = errno;
      return fail(make_error(err == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                             what + ": cannot link " + name + ": " + serial_io::errno_text(err)));
    }
    link_path_ = options_.device;
  }
  master_fd_ = master;
  slave_fd_ = slave;
  slave_path_ = name;
  reader_ = std::make_unique<serial_io::StampedReader>(master_fd_, this->name());
  // Without the thread the link still works, stamped at each read.
  if (!reader_->start()) reader_.reset();
  return ok_status();
}

Expected<std::size_t> PtySerialLink::read(TimeUs now_us, std::vector<std::uint8_t>& out) {
  return read_joined(now_us, out);
}

Expected<std::size_t> PtySerialLink::read_timed(TimeUs now_us, std::vector<TimedBytes>& out) {
  if (master_fd_ < 0) {
    Error error = make_error(ErrorCode::kIo, name() + ": not open");
    mutable_health().on_failure(now_us, error);
    return error;
  }
  Expected<std::size_t> n = std::size_t{0};
  if (reader_) {
    n = reader_->take(now_us, out);
  } else {
    TimedBytes chunk{now_us, {}};
    n = serial_io::read_available(master_fd_, chunk.bytes, name());
    if (!chunk.bytes.empty()) out.push_back(std::move(chunk));
  }
  return reported(now_us, std::move(n));
}

Status PtySerialLink::write(TimeUs now_us, const std::uint8_t* data, std::size_t size) {
  if (master_fd_ < 0) {
    Error error = make_error(ErrorCode::kIo, name() + ": not open");
    mutable_health().on_failure(now_us, error);
    return error;
  }
  std::size_t written = 0;
  Status status = serial_io::write_all(master_fd_, data, size, 0, name(), &written);
  if (!status && status.error().code == ErrorCode::kTimeout) {
    // Nobody is reading the slave end: drop what waits there and send the rest once more.
    ::tcflush(slave_fd_, TCIFLUSH);
    status = serial_io::write_all(master_fd_, data + written, size - written, 0, name());
  }
  if (!status) mutable_health().on_failure(now_us, status.error());
  return status;
}

}  // namespace vtol
