// .tlog telemetry logs as QGroundControl and MAVProxy write them: each MAVLink frame, exactly as
// on the wire, preceded by a big-endian uint64 of microseconds since the Unix epoch. No file
// header, no padding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/link/mavlink.hpp"

namespace vtol::mavlink {

namespace detail {
struct FileCloser {
  void operator()(std::FILE* f) const;
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;
}  // namespace detail

class TlogWriter {
 public:
  // Creates (truncates) the file.
  static Expected<TlogWriter> open(const std::string& path);

  // Appends one record. Buffered: call flush() for the bytes to reach the OS.
  Status write(TimeUs t_epoch_us, const std::uint8_t* frame, std::size_t n);
  Status write(TimeUs t_epoch_us, const std::vector<std::uint8_t>& frame) {
    return write(t_epoch_us, frame.data(), frame.size());
  }
  // Hands the buffered bytes to the OS (fflush; a killed process loses nothing flushed).
  Status flush();
  // Flushes and closes; further writes fail. The destructor does the same, ignoring errors.
  Status close();

  const std::string& path() const { return path_; }
  std::uint64_t records_written() const { return records_written_; }

 private:
  TlogWriter(std::string path, detail::FilePtr file)
      : path_(std::move(path)), file_(std::move(file)) {}
  std::string path_;
  detail::FilePtr file_;
  std::uint64_t records_written_ = 0;
};

struct TlogRecord {
  TimeUs t_epoch_us = 0;
  Frame frame;
};

// One well-framed record, usable or not (for tools that show everything, e.g. a dump).
struct TlogEntry {
  TimeUs t_epoch_us = 0;
  // kOk, or why the frame is unusable: kUnknownId, kRejectedIncompat, kCrcError, kBadLength
  // (then frame has the header fields only, see decode_frame).
  DecodeResult result = DecodeResult::kOk;
  Frame frame;
  std::vector<std::uint8_t> bytes;  // the record's frame bytes exactly as in the file
};

struct TlogReaderStats {
  std::uint64_t records = 0;  // usable frames returned
  std::uint64_t skipped = 0;  // well-framed records we cannot use: unknown id, bad CRC, signed
  bool truncated = false;     // the file ends inside a record (a killed writer)
};

class TlogReader {
 public:
  static Expected<TlogReader> open(const std::string& path);

  // The next usable record, or nullopt at the end of the file, at a truncated last record, or
  // at data that is not a record (then error() says where).
  std::optional<TlogRecord> next();
  // The next record whatever its frame holds (same ends as next(), same counts in stats()).
  std::optional<TlogEntry> next_entry();

  const TlogReaderStats& stats() const { return stats_; }
  const std::optional<Error>& error() const { return error_; }
  const std::string& path() const { return path_; }

 private:
  TlogReader(std::string path, detail::FilePtr file)
      : path_(std::move(path)), file_(std::move(file)) {}
  // Reads n bytes; false (and marks the file truncated) when the file ends first.
  bool read_exact(std::uint8_t* data, std::size_t n);

  std::string path_;
  detail::FilePtr file_;
  std::uint64_t offset_ = 0;  // byte offset in the file, for error messages
  bool done_ = false;
  TlogReaderStats stats_;
  std::optional<Error> error_;
};

}  // namespace vtol::mavlink
