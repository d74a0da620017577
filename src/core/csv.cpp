#include "vtolpilot/core/csv.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace vtol::csv {

bool parse_double(std::string_view field, double& out) {
  const std::string text(field);
  if (text.empty()) return false;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(out);
}

Expected<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, "cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string_view> split(std::string_view row, std::size_t max_fields) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (fields.size() + 1 < max_fields) {
    const std::size_t comma = row.find(',', start);
    if (comma == std::string_view::npos) break;
    fields.push_back(row.substr(start, comma - start));
    start = comma + 1;
  }
  fields.push_back(row.substr(start));
  return fields;
}

Status LineReader::read_header(std::string_view header) {
  if (text_.empty()) {
    return make_error(ErrorCode::kInvalidArgument,
                      source_ + ": empty, expected the header '" + std::string(header) + "'");
  }
  const std::string_view line = next_line();
  if (line != header) {
    return error("expected the header '" + std::string(header) + "', found '" + std::string(line) +
                 "'");
  }
  return ok_status();
}

std::optional<std::string_view> LineReader::next_row() {
  while (pos_ < text_.size()) {
    const std::string_view line = next_line();
    if (!line.empty()) return line;  // blank lines (a trailing one, typically) are harmless
  }
  return std::nullopt;
}

Error LineReader::error(const std::string& what) const {
  return make_error(ErrorCode::kInvalidArgument,
                    source_ + ":" + std::to_string(line_no_) + ": " + what);
}

std::string_view LineReader::next_line() {
  std::size_t end = text_.find('\n', pos_);
  if (end == std::string_view::npos) end = text_.size();
  std::string_view line = text_.substr(pos_, end - pos_);
  pos_ = end + 1;
  ++line_no_;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

}  // namespace vtol::csv
