#include "vtolpilot/link/tlog.hpp"

#include <cerrno>
#include <cstring>

namespace vtol::mavlink {

namespace detail {
void FileCloser::operator()(std::FILE* f) const {
  if (f != nullptr) std::fclose(f);
}
}  // namespace detail

namespace {
std::string errno_text(int err) {
  return std::strerror(err);
}
}  // namespace

// ---- Writer ----------------------------------------------------------------------------------

Expected<TlogWriter> TlogWriter::open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    const int err = errno;
    return make_error(err == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                      "cannot create tlog " + path + ": " + errno_text(err));
  }
  return TlogWriter(path, detail::FilePtr(f));
}

Status TlogWriter::write(TimeUs t_epoch_us, const std::uint8_t* frame, std::size_t n) {
  if (!file_) return make_error(ErrorCode::kIo, "tlog " + path_ + " is closed");
  std::uint8_t stamp[8];
  const auto t = static_cast<std::uint64_t>(t_epoch_us);
  for (int i = 0; i < 8; ++i) stamp[i] = static_cast<std::uint8_t>(t >> (56 - 8 * i));
  if (std::fwrite(stamp, 1, sizeof stamp, file_.get()) != sizeof stamp ||
      (n > 0 && std::fwrite(frame, 1, n, file_.get()) != n)) {
    return make_error(ErrorCode::kIo, "cannot write tlog " + path_ + ": " + errno_text(errno));
  }
  ++records_written_;
  return ok_status();
}

Status TlogWriter::flush() {
  if (!file_) return make_error(ErrorCode::kIo, "tlog " + path_ + " is closed");
  if (std::fflush(file_.get()) != 0) {
    return make_error(ErrorCode::kIo, "cannot flush tlog " + path_ + ": " + errno_text(errno));
  }
  return ok_status();
}

Status TlogWriter::close() {
  if (!file_) return ok_status();
  std::FILE* f = file_.release();
  const bool flushed = std::fflush(f) == 0;
  const int flush_err = errno;
  const bool closed = std::fclose(f) == 0;
  if (!flushed || !closed) {
    return make_error(ErrorCode::kIo, "cannot close tlog " + path_ + ": " +
                                          errno_text(flushed ? errno : flush_err));
  }
  return ok_status();
}

// ---- Reader ----------------------------------------------------------------------------------

Expected<TlogReader> TlogReader::open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    const int err = errno;
    return make_error(err == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                      "cannot open tlog " + path + ": " + errno_text(err));
  }
  return TlogReader(path, detail::FilePtr(f));
}

bool TlogReader::read_exact(std::uint8_t* data, std::size_t n) {
  const std::size_t got = std::fread(data, 1, n, file_.get());
  offset_ += got;
  if (got == n) return true;
  if (std::ferror(file_.get()) != 0) {
    error_ = make_error(ErrorCode::kIo, "cannot read tlog " + path_ + ": " + errno_text(errno));
  } else {
    stats_.truncated = true;
  }
  done_ = true;
  return false;
}

std::optional<TlogEntry> TlogReader::next_entry() {
  if (done_ || !file_) return std::nullopt;
  const std::uint64_t record_offset = offset_;
  std::uint8_t stamp[8];
  const std::size_t got = std::fread(stamp, 1, sizeof stamp, file_.get());
  offset_ += got;
  if (got == 0 && std::feof(file_.get()) != 0) {  // clean end between records
    done_ = true;
    return std::nullopt;
  }
  if (got != sizeof stamp) {
    if (std::ferror(file_.get()) != 0) {
      error_ = make_error(ErrorCode::kIo, "cannot read tlog " + path_ + ": " + errno_text(errno));
    } else {
      stats_.truncated = true;
    }
    done_ = true;
    return std::nullopt;
  }
  std::uint64_t t = 0;
  for (std::uint8_t b : stamp) t = (t << 8) | b;

  // Framing comes from the MAVLink header itself: read it, then the length it claims.
  std::uint8_t buf[kMaxFrameLen];
  if (!read_exact(buf, 1)) return std::nullopt;
  if (buf[0] != kMagicV2 && buf[0] != kMagicV1) {
    error_ = make_error(ErrorCode::kProtocol, "tlog " + path_ + ": no MAVLink frame at offset " +
                                                  std::to_string(record_offset + 8));
    done_ = true;
    return std::nullopt;
  }
  const std::size_t header_len = buf[0] == kMagicV2 ? kHeaderLenV2 : kHeaderLenV1;
  if (!read_exact(buf + 1, header_len - 1)) return std::nullopt;
  const std::size_t total = *claimed_frame_length(buf, header_len);
  if (!read_exact(buf + header_len, total - header_len)) return std::nullopt;

  TlogEntry entry;
  entry.t_epoch_us = static_cast<TimeUs>(t);
  entry.bytes.assign(buf, buf + total);
  std::size_t consumed = 0;
  entry.result = decode_frame(buf, total, entry.frame, consumed);
  if (entry.result == DecodeResult::kOk) {
    ++stats_.records;
  } else {
    ++stats_.skipped;  // unknown id, damaged or signed: framing is still sound, go on
  }
  return entry;
}

std::optional<TlogRecord> TlogReader::next() {
  while (std::optional<TlogEntry> entry = next_entry()) {
    if (entry->result != DecodeResult::kOk) continue;
    TlogRecord record;
    record.t_epoch_us = entry->t_epoch_us;
    record.frame = std::move(entry->frame);
    return record;
  }
  return std::nullopt;
}

}  // namespace vtol::mavlink
