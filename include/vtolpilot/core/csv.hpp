// Reading the small CSV files of vtolpilot (frames.csv, the ADC CSV): a whole file, its lines
// (one exact header, then rows, '\n' or '\r\n' line ends), comma-separated fields and integers.
// Errors name the file and the line: "<source>:<n>: <what>" (as compilers and the XML loader do).
#pragma once

#include <charconv>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "vtolpilot/core/expected.hpp"

namespace vtol::csv {

// The whole content of the file at path; kNotFound "cannot read <path>" when it cannot be read.
Expected<std::string> read_file(const std::string& path);

// Parses a whole field as a decimal integer of type Int: no blanks, no '+', '-' only for signed
// types, nothing after the digits; empty or out of range is false.
template <class Int>
bool parse_int(std::string_view field, Int& out) {
  if (field.empty()) return false;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, out);
  return ec == std::errc() && ptr == end;
}

// Parses a whole field as a finite number, as strtod reads it (a decimal or exponent form);
// empty, trailing characters, inf or nan is false.
bool parse_double(std::string_view field, double& out);

// Splits a row at its commas into at most max_fields (>= 1) fields; the last one keeps any
// further commas. An empty row is one empty field.
std::vector<std::string_view> split(
    std::string_view row, std::size_t max_fields = std::numeric_limits<std::size_t>::max());

// Walks a CSV text line by line: read_header() first, then next_row() until nullopt. The text
// must outlive the reader.
class LineReader {
 public:
  // source names the text in error messages (normally its path).
  LineReader(std::string_view text, std::string source) : text_(text), source_(std::move(source)) {}

  // Reads the first line, which must be exactly header; an empty text is an error too.
  Status read_header(std::string_view header);
  // The next row that is not blank, without its line end; nullopt at the end of the text.
  std::optional<std::string_view> next_row();
  // kInvalidArgument "<source>:<n>: <what>" (as compilers and the XML loader do) for the line read
  // last.
  Error error(const std::string& what) const;

 private:
  std::string_view next_line();

  std::string_view text_;
  std::string source_;
  std::size_t pos_ = 0;
  int line_no_ = 0;
};

}  // namespace vtol::csv
