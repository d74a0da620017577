// The reader thread of the fd backends (serial, pty, udp, tcp): bytes stamped when they come in.
#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>

#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol::serial_io {

namespace {

// A stamp on another clock than the loop's (a simulated one in a test) is no arrival time.
constexpr TimeUs kMaxStampAge_us = kUsPerSecond;

}  // namespace

StampedReader::StampedReader(int fd, std::string what)
    : StampedReader(fd, what, [fd, what](TimeUs t_us, std::vector<TimedBytes>& out) {
        TimedBytes chunk{t_us, {}};
        Expected<std::size_t> got = read_available(fd, chunk.bytes, what);
        if (!chunk.bytes.empty()) out.push_back(std::move(chunk));
        return got;
      }) {}

StampedReader::StampedReader(int fd, std::string what, ChunkReader read_chunk)
    : fd_(fd), what_(std::move(what)), read_chunk_(std::move(read_chunk)) {}

StampedReader::~StampedReader() {
  stop();
}

Status StampedReader::start() {
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ < 0) return make_error(ErrorCode::kIo, what_ + ": eventfd: " + errno_text(errno));
  thread_ = std::thread([this] { run(); });
  return ok_status();
}

void StampedReader::stop() {
  if (thread_.joinable()) {
    const std::uint64_t one = 1;
    (void)!::write(wake_fd_, &one, sizeof one);
    thread_.join();
  }
  if (wake_fd_ >= 0) ::close(wake_fd_);
  wake_fd_ = -1;
}

void StampedReader::run() {
  bool backoff = false;  // after a hang-up or an error: do not spin on the fd
  while (true) {
    pollfd fds[2] = {{wake_fd_, POLLIN, 0}, {fd_, POLLIN, 0}};
    const int n = ::poll(fds, backoff ? 1 : 2, backoff ? 10 : -1);
    if (n < 0 && errno != EINTR) return;
    if (fds[0].revents != 0) return;
    backoff = false;
    if (n <= 0) continue;
    // The stamp is taken the moment poll says bytes are there, before the read.
    const TimeUs t_us = clock_.now_us();
    std::lock_guard<std::mutex> lock(mutex_);
    Expected<std::size_t> got = read_chunk_(t_us, chunks_);
    if (!got) {
      if (!error_) error_ = got.error();
      backoff = true;
    } else if (*got == 0) {
      backoff = (fds[1].revents & (POLLHUP | POLLERR)) != 0;
    }
  }
}

std::size_t StampedReader::chunks_waiting() {
  std::lock_guard<std::mutex> lock(mutex_);
  return chunks_.size();
}

Expected<std::size_t> StampedReader::take(TimeUs now_us, std::vector<TimedBytes>& out) {
  // Under the reader's lock, so that what it read and what is read here keep their order.
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t total = 0;
  for (TimedBytes& c : chunks_) {
    if (c.t_us > now_us || now_us - c.t_us > kMaxStampAge_us) c.t_us = now_us;
    total += c.bytes.size();
    out.push_back(std::move(c));
  }
  chunks_.clear();
  // What came after the thread's last read, chunk by chunk (a datagram socket holds several).
  Expected<std::size_t> got = std::size_t{0};
  while ((got = read_chunk_(now_us, out)) && *got > 0) total += *got;
  if (total > 0) return total;
  if (!got) return got.error();
  if (error_) {
    Error e = *error_;
    error_.reset();
    return e;
  }
  return total;
}

}  // namespace vtol::serial_io
