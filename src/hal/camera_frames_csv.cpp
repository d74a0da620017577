// frames.csv parsing and formatting (the format is documented in hal/camera_backends.hpp).
#include <charconv>
#include <string_view>

#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {

namespace {

template <class Int>
bool parse_int(std::string_view field, Int& out) {
  if (field.empty()) return false;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, out);
  return ec == std::errc() && ptr == end;
}

Error row_error(const std::string& source, int line_no, const std::string& what) {
  return make_error(ErrorCode::kInvalidArgument,
                    source + ": line " + std::to_string(line_no) + ": " + what);
}

}  // namespace

Expected<std::vector<FrameRecord>> parse_frames_csv(const std::string& text,
                                                    const std::string& source) {
  std::vector<FrameRecord> records;
  bool header_seen = false;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!header_seen) {
      if (line != kFramesCsvHeader) {
        return row_error(source, line_no,
                         "expected the header '" + std::string(kFramesCsvHeader) + "', found '" +
                             std::string(line) + "'");
      }
      header_seen = true;
      continue;
    }
    if (line.empty()) continue;  // a trailing blank line is harmless
    const std::size_t comma1 = line.find(',');
    const std::size_t comma2 =
        comma1 == std::string_view::npos ? comma1 : line.find(',', comma1 + 1);
    if (comma2 == std::string_view::npos) return row_error(source, line_no, "expected 3 fields");
    FrameRecord record;
    if (!parse_int(line.substr(0, comma1), record.index)) {
      return row_error(source, line_no, "index is not a non-negative integer");
    }
    if (!parse_int(line.substr(comma1 + 1, comma2 - comma1 - 1), record.t_us)) {
      return row_error(source, line_no, "t_us is not an integer");
    }
    record.file = std::string(line.substr(comma2 + 1));
    if (record.file.empty()) return row_error(source, line_no, "file is empty");
    if (!records.empty()) {
      // Replay relies on time moving forward; equal stamps would give dt = 0 downstream.
      if (record.index <= records.back().index) {
        return row_error(source, line_no, "index does not increase");
      }
      if (record.t_us <= records.back().t_us) {
        return row_error(source, line_no, "t_us does not increase");
      }
    }
    records.push_back(std::move(record));
  }
  if (!header_seen) {
    return make_error(ErrorCode::kInvalidArgument,
                      source + ": empty, expected the header '" + kFramesCsvHeader + "'");
  }
  return records;
}

std::string format_frames_csv_row(const FrameRecord& record) {
  return std::to_string(record.index) + "," + std::to_string(record.t_us) + "," + record.file +
         "\n";
}

}  // namespace vtol
