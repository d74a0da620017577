// What the libFuzzer targets (tests/<module>/*_fuzz.cpp, built by tests/fuzz/fuzz.cmake) share:
// a failed property names itself on stderr and traps, so that libFuzzer keeps the input as
// crash-*; and an in-memory file for the readers that only take a path.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace vtol::fuzz {

// Traps with the property's name when it does not hold.
inline void require(bool holds, const char* property) {
  if (holds) return;
  std::fprintf(stderr, "fuzz property failed: %s\n", property);
  __builtin_trap();
}

// The input as bytes in a text (the parsers take std::string; embedded NULs stay).
inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// An anonymous in-memory file (memfd) holding the bytes, opened by path through /proc: no disk,
// nothing left behind. Traps when the kernel refuses one (that is the harness failing).
class MemFile {
 public:
  MemFile(const std::uint8_t* data, std::size_t size) : fd_(memfd_create("fuzz-input", 0)) {
    require(fd_ >= 0, "memfd_create");
    std::size_t at = 0;
    while (at < size) {
      const ssize_t n = ::write(fd_, data + at, size - at);
      require(n > 0, "write to the memfd");
      at += static_cast<std::size_t>(n);
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemFile() { ::close(fd_); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;

  const std::string& path() const { return path_; }
  // What the file holds now (after a writer opened it by path and closed it).
  std::string contents() const {
    std::string out;
    char buf[4096];
    for (off_t at = 0;;) {
      const ssize_t n = ::pread(fd_, buf, sizeof buf, at);
      require(n >= 0, "read from the memfd");
      if (n == 0) return out;
      out.append(buf, static_cast<std::size_t>(n));
      at += n;
    }
  }

 private:
  int fd_;
  std::string path_;
};

}  // namespace vtol::fuzz
