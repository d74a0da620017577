// The PLY reader of terrain_map.hpp, after the format's description (Greg Turk's "The PLY
// Polygon File Format"): a text header from "ply" to "end_header" declaring the format and the
// elements in file order, each with a count and typed properties (scalars, or lists with a count
// type and an item type); then every instance of every element, in that order, as whitespace-
// separated numbers (ascii) or packed binary values of the declared sizes. An ascii value of an
// integer type must be whole and within the type. The work is bounded by the file's size, never
// by the counts the header claims: every instance read consumes bytes (instances of an element
// without properties hold nothing and are skipped), and a list's items must be there.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "vtolpilot/terrain/terrain_map.hpp"

namespace vtol {
namespace {

enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };
enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool parse_type(const std::string& name, PlyType& type) {
  struct Name {
    const char* name;
    PlyType type;
  };
  static const Name kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const Name& n : kNames) {
    if (name == n.name) {
      type = n.type;
      return true;
    }
  }
  return false;
}

std::size_t size_of(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool is_integer(PlyType type) {
  return type != PlyType::kFloat32 && type != PlyType::kFloat64;
}

struct Property {
  std::string name;
  bool is_list = false;
  PlyType type = PlyType::kFloat32;      // of the value, or of a list's items
  PlyType count_type = PlyType::kUint8;  // of a list's count
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  int header_line = 0;
  std::vector<Property> properties;
};

Error error_at(const std::string& path, int line, const std::string& reason) {
  return make_error(ErrorCode::kInvalidArgument, path + ":" + std::to_string(line) + ": " + reason);
}

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

bool parse_count(const std::string& text, std::uint64_t& count) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v > (1ULL << 32)) return false;
  count = v;
  return true;
}

// Reads a binary value of the type at data[offset] (the caller checked the size).
double binary_value(const char* data, PlyType type, bool swap) {
  unsigned char b[8];
  const std::size_t n = size_of(type);
  std::memcpy(b, data, n);
  if (swap) {
    for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
  }
  switch (type) {
    case PlyType::kInt8: {
      std::int8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case PlyType::kUint8:
      return b[0];
    case PlyType::kInt16: {
      std::int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case PlyType::kUint16: {
      std::uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case PlyType::kInt32: {
      std::int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kUint32: {
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kFloat32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kFloat64: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
  return 0.0;
}

// The ascii body, token by token, with the line of each.
class Tokens {
 public:
  Tokens(const std::string& text, std::size_t offset, int line)
      : text_(text), pos_(offset), line_(line) {}
  // False at the end of the text (line() then stays at the last token's).
  bool next(std::string& token) {
    int line = line_;
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line;
      ++pos_;
    }
    if (pos_ >= text_.size()) return false;
    line_ = line;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    token.assign(text_, start, pos_ - start);
    return true;
  }
  int line() const { return line_; }

 private:
  const std::string& text_;
  std::size_t pos_;
  int line_;
};

// Whether an integer type holds v (true for the float types).
bool fits(PlyType type, double v) {
  switch (type) {
    case PlyType::kInt8:
      return v >= -128.0 && v <= 127.0;
    case PlyType::kUint8:
      return v >= 0.0 && v <= 255.0;
    case PlyType::kInt16:
      return v >= -32768.0 && v <= 32767.0;
    case PlyType::kUint16:
      return v >= 0.0 && v <= 65535.0;
    case PlyType::kInt32:
      return v >= -2147483648.0 && v <= 2147483647.0;
    case PlyType::kUint32:
      return v >= 0.0 && v <= 4294967295.0;
    case PlyType::kFloat32:
    case PlyType::kFloat64:
      return true;
  }
  return true;
}

// An ascii value of the type: an integer type's must be a whole number it holds (a list count
// of 1e308 or inf is no count, and would not convert to one).
bool parse_number(const std::string& token, PlyType type, double& value) {
  errno = 0;
  char* end = nullptr;
  value = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE) return false;
  if (is_integer(type) && (value != std::floor(value) || !fits(type, value))) return false;
  return true;
}

}  // namespace

Expected<std::vector<TerrainPoint>> load_ply(const std::string& path, double sigma_m, TimeUs t_us) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return make_error(ErrorCode::kNotFound, path + ": cannot open");
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) return make_error(ErrorCode::kIo, path + ": read failed");
  return parse_ply(text, path, sigma_m, t_us);
}

Expected<std::vector<TerrainPoint>> parse_ply(const std::string& text, const std::string& path,
                                              double sigma_m, TimeUs t_us) {
  // The header, line by line.
  std::size_t pos = 0;
  int line_no = 0;
  auto next_line = [&](std::string& line) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    line.assign(text, pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = end < text.size() ? end + 1 : end;
    ++line_no;
    return true;
  };
  std::string line;
  if (!next_line(line) || line != "ply") return error_at(path, 1, "not a PLY file (no 'ply' line)");
  bool have_format = false, ended = false;
  PlyFormat format = PlyFormat::kAscii;
  std::vector<Element> elements;
  while (next_line(line)) {
    const std::vector<std::string> w = words_of(line);
    if (w.empty()) continue;
    const std::string& key = w[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      if (w.size() != 3) return error_at(path, line_no, "format needs a type and a version");
      if (w[1] == "ascii") {
        format = PlyFormat::kAscii;
      } else if (w[1] == "binary_little_endian") {
        format = PlyFormat::kBinaryLittle;
      } else if (w[1] == "binary_big_endian") {
        format = PlyFormat::kBinaryBig;
      } else {
        return error_at(path, line_no, "unknown format '" + w[1] + "'");
      }
      if (w[2] != "1.0") return error_at(path, line_no, "unsupported version '" + w[2] + "'");
      have_format = true;
    } else if (key == "element") {
      Element e;
      if (w.size() != 3 || !parse_count(w[2], e.count))
        return error_at(path, line_no, "element needs a name and a count");
      e.name = w[1];
      e.header_line = line_no;
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) return error_at(path, line_no, "property before any element");
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        p.is_list = true;
        if (!parse_type(w[2], p.count_type) || !is_integer(p.count_type))
          return error_at(path, line_no, "bad list count type '" + w[2] + "'");
        if (!parse_type(w[3], p.type))
          return error_at(path, line_no, "unknown property type '" + w[3] + "'");
        p.name = w[4];
      } else if (w.size() == 3 && w[1] != "list") {
        if (!parse_type(w[1], p.type))
          return error_at(path, line_no, "unknown property type '" + w[1] + "'");
        p.name = w[2];
      } else {
        return error_at(path, line_no, "malformed property line");
      }
      elements.back().properties.push_back(p);
    } else {
      return error_at(path, line_no, "unknown header keyword '" + key + "'");
    }
  }
  if (!ended) return error_at(path, line_no, "the header has no end_header");
  if (!have_format) return error_at(path, line_no, "the header has no format line");

  // The vertex element and where x, y, z are among its properties.
  const Element* vertex = nullptr;
  int xyz[3] = {-1, -1, -1};
  for (const Element& e : elements) {
    if (e.name != "vertex") continue;
    if (vertex) return error_at(path, e.header_line, "a second vertex element");
    vertex = &e;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const Property& p = e.properties[i];
      const int axis = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
      if (axis < 0) continue;
      if (p.is_list)
        return error_at(path, e.header_line, "vertex property " + p.name + " is a list");
      if (xyz[axis] >= 0)
        return error_at(path, e.header_line, "vertex property " + p.name + " twice");
      xyz[axis] = static_cast<int>(i);
    }
  }
  if (!vertex) return error_at(path, line_no, "no vertex element");
  for (int axis = 0; axis < 3; ++axis)
    if (xyz[axis] < 0)
      return error_at(path, vertex->header_line,
                      std::string("the vertex element has no ") + "xyz"[axis] + " property");

  std::vector<TerrainPoint> points;
  const std::size_t body_bytes = text.size() - pos;
  points.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(
      vertex->count, format == PlyFormat::kAscii ? body_bytes / 6 + 1 : body_bytes / 3 + 1)));
  std::vector<double> values;
  auto take_vertex = [&](std::uint64_t k) -> Expected<bool> {
    TerrainPoint p;
    p.p_ned_m = Eigen::Vector3d(values[static_cast<std::size_t>(xyz[0])],
                                values[static_cast<std::size_t>(xyz[1])],
                                values[static_cast<std::size_t>(xyz[2])]);
    if (!p.p_ned_m.allFinite())
      return make_error(ErrorCode::kInvalidArgument,
                        path + ": vertex " + std::to_string(k) + ": a coordinate is not finite");
    p.sigma_m = sigma_m;
    p.t_us = t_us;
    points.push_back(p);
    return true;
  };

  if (format == PlyFormat::kAscii) {
    Tokens tokens(text, pos, line_no + 1);
    std::string token;
    for (const Element& e : elements) {
      // Instances without properties hold nothing: skip them, not count to 2^32 through them.
      if (e.properties.empty()) continue;
      const bool is_vertex = &e == vertex;
      for (std::uint64_t k = 0; k < e.count; ++k) {
        values.clear();
        for (const Property& p : e.properties) {
          auto read = [&](PlyType type, const char* what, double& v) -> Expected<bool> {
            if (!tokens.next(token))
              return error_at(path, tokens.line(),
                              "the file ends in " + e.name + " " + std::to_string(k) + " of " +
                                  std::to_string(e.count) + " (" + what + " " + p.name + ")");
            if (!parse_number(token, type, v))
              return error_at(path, tokens.line(),
                              "'" + token + "' is not a valid " + what + " " + p.name + " of " +
                                  e.name + " " + std::to_string(k));
            return true;
          };
          double v = 0;
          if (p.is_list) {
            auto c = read(p.count_type, "list count of", v);
            if (!c) return c.error();
            if (v < 0) return error_at(path, tokens.line(), "negative list count");
            const auto n = static_cast<std::uint64_t>(v);
            for (std::uint64_t j = 0; j < n; ++j) {
              double item = 0;
              auto r = read(p.type, "list item of", item);
              if (!r) return r.error();
            }
          } else {
            auto r = read(p.type, "property", v);
            if (!r) return r.error();
          }
          values.push_back(v);
        }
        if (is_vertex) {
          auto r = take_vertex(k);
          if (!r) return r.error();
        }
      }
    }
    return points;
  }

  const bool host_big = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;
  const bool swap = (format == PlyFormat::kBinaryBig) != host_big;
  const char* data = text.data();
  std::size_t at = pos;
  for (const Element& e : elements) {
    if (e.properties.empty()) continue;  // as in ascii: nothing to read
    const bool is_vertex = &e == vertex;
    for (std::uint64_t k = 0; k < e.count; ++k) {
      values.clear();
      for (const Property& p : e.properties) {
        auto truncated = [&] {
          return make_error(ErrorCode::kInvalidArgument,
                            path + ": the file ends at byte " + std::to_string(text.size()) +
                                " in " + e.name + " " + std::to_string(k) + " of " +
                                std::to_string(e.count) + " (property " + p.name + ")");
        };
        if (p.is_list) {
          const std::size_t cn = size_of(p.count_type);
          if (text.size() - at < cn) return truncated();
          const double c = binary_value(data + at, p.count_type, swap);
          at += cn;
          if (c < 0)
            return make_error(ErrorCode::kInvalidArgument, path + ": negative list count in " +
                                                               e.name + " " + std::to_string(k));
          const std::uint64_t bytes = static_cast<std::uint64_t>(c) * size_of(p.type);
          if (text.size() - at < bytes) return truncated();
          at += static_cast<std::size_t>(bytes);
          values.push_back(c);
        } else {
          const std::size_t n = size_of(p.type);
          if (text.size() - at < n) return truncated();
          values.push_back(binary_value(data + at, p.type, swap));
          at += n;
        }
      }
      if (is_vertex) {
        auto r = take_vertex(k);
        if (!r) return r.error();
      }
    }
  }
  return points;
}

}  // namespace vtol
