#include "vtolpilot/core/json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace vtol {

std::string json_quote(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string json_number(double value) {
  if (!std::isfinite(value)) return "null";  // JSON has no NaN or infinity
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

void JsonObject::key(const char* k) {
  if (!body_.empty()) body_ += ',';
  body_ += json_quote(k);
  body_ += ':';
}

JsonObject& JsonObject::field(const char* k, const std::string& value) {
  key(k);
  body_ += json_quote(value);
  return *this;
}
JsonObject& JsonObject::field(const char* k, const char* value) {
  return field(k, std::string(value));
}
JsonObject& JsonObject::field(const char* k, double value) {
  key(k);
  body_ += json_number(value);
  return *this;
}
JsonObject& JsonObject::field(const char* k, std::int64_t value) {
  key(k);
  body_ += std::to_string(value);
  return *this;
}
JsonObject& JsonObject::field(const char* k, std::uint64_t value) {
  key(k);
  body_ += std::to_string(value);
  return *this;
}
JsonObject& JsonObject::field(const char* k, bool value) {
  key(k);
  body_ += value ? "true" : "false";
  return *this;
}
JsonObject& JsonObject::field(const char* k, const JsonObject& value) {
  key(k);
  body_ += value.str();
  return *this;
}
JsonObject& JsonObject::field(const char* k, const std::vector<double>& values) {
  key(k);
  body_ += '[';
  for (std::size_t i = 0; i < values.size(); ++i) body_ += (i ? "," : "") + json_number(values[i]);
  body_ += ']';
  return *this;
}
JsonObject& JsonObject::field(const char* k, const std::vector<std::string>& values) {
  key(k);
  body_ += '[';
  for (std::size_t i = 0; i < values.size(); ++i) body_ += (i ? "," : "") + json_quote(values[i]);
  body_ += ']';
  return *this;
}
JsonObject& JsonObject::field(const char* k, const std::vector<JsonObject>& values) {
  key(k);
  body_ += '[';
  for (std::size_t i = 0; i < values.size(); ++i) body_ += (i ? "," : "") + values[i].str();
  body_ += ']';
  return *this;
}
JsonObject& JsonObject::null_field(const char* k) {
  key(k);
  body_ += "null";
  return *this;
}

}  // namespace vtol

namespace vtol {

JsonValue JsonValue::boolean(bool b) {
  JsonValue v;
  v.kind_ = Kind::kBool;
  v.bool_ = b;
  return v;
}

JsonValue JsonValue::number(double x) {
  JsonValue v;
  v.kind_ = Kind::kNumber;
  v.number_ = x;
  return v;
}

JsonValue JsonValue::string(std::string s) {
  JsonValue v;
  v.kind_ = Kind::kString;
  v.string_ = std::move(s);
  return v;
}

JsonValue JsonValue::array(std::vector<JsonValue> items) {
  JsonValue v;
  v.kind_ = Kind::kArray;
  v.items_ = std::move(items);
  return v;
}

JsonValue JsonValue::object(std::map<std::string, JsonValue> members) {
  JsonValue v;
  v.kind_ = Kind::kObject;
  v.members_ = std::make_shared<const std::map<std::string, JsonValue>>(std::move(members));
  return v;
}

const JsonValue* JsonValue::get(const std::string& key) const {
  if (kind_ != Kind::kObject) return nullptr;
  const auto it = members_->find(key);
  return it == members_->end() ? nullptr : &it->second;
}

const JsonValue* JsonValue::path(std::initializer_list<const char*> keys) const {
  const JsonValue* v = this;
  for (const char* k : keys) {
    v = v->get(k);
    if (!v) return nullptr;
  }
  return v;
}

std::optional<double> JsonValue::as_number() const {
  if (kind_ != Kind::kNumber) return std::nullopt;
  return number_;
}

std::optional<bool> JsonValue::as_bool() const {
  if (kind_ != Kind::kBool) return std::nullopt;
  return bool_;
}

std::optional<std::string> JsonValue::as_string() const {
  if (kind_ != Kind::kString) return std::nullopt;
  return string_;
}

const std::vector<JsonValue>& JsonValue::items() const {
  return items_;
}

std::optional<std::vector<double>> JsonValue::as_numbers(std::size_t n) const {
  if (kind_ != Kind::kArray || items_.size() != n) return std::nullopt;
  std::vector<double> out;
  for (const JsonValue& item : items_) {
    const std::optional<double> x = item.as_number();
    if (!x) return std::nullopt;
    out.push_back(*x);
  }
  return out;
}

namespace {

constexpr int kMaxDepth = 64;

// Recursive descent over the text; pos_ is the next byte.
class JsonParser {
 public:
  explicit JsonParser(std::string_view text) : text_(text) {}

  Expected<JsonValue> document() {
    Expected<JsonValue> v = value(0);
    if (!v) return v;
    blanks();
    if (pos_ != text_.size()) return fail("trailing characters");
    return v;
  }

 private:
  Error fail(const std::string& what) const {
    return make_error(ErrorCode::kInvalidArgument,
                      "JSON: " + what + " at byte " + std::to_string(pos_));
  }

  void blanks() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }

  bool literal(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  Expected<JsonValue> value(int depth) {
    if (depth > kMaxDepth) return fail("nesting deeper than 64");
    blanks();
    if (pos_ >= text_.size()) return fail("unexpected end");
    const char c = text_[pos_];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') {
      Expected<std::string> s = string();
      if (!s) return s.error();
      return JsonValue::string(std::move(s).value());
    }
    if (literal("null")) return JsonValue();
    if (literal("true")) return JsonValue::boolean(true);
    if (literal("false")) return JsonValue::boolean(false);
    return number();
  }

  Expected<JsonValue> number() {
    const std::size_t start = pos_;
    if (pos_ < text_.size() && text_[pos_] == '-') ++pos_;
    auto digits = [this] {
      const std::size_t from = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ > from;
    };
    if (!digits()) return fail("not a value");
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      if (!digits()) return fail("digits expected after '.'");
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      if (!digits()) return fail("digits expected in the exponent");
    }
    double x = 0.0;
    const char* first = text_.data() + start;
    const char* last = text_.data() + pos_;
    const auto [ptr, ec] = std::from_chars(first, last, x);
    if (ec != std::errc() || ptr != last) return fail("number out of range");
    return JsonValue::number(x);
  }

  static void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::optional<std::uint32_t> hex4() {
    if (pos_ + 4 > text_.size()) return std::nullopt;
    std::uint32_t v = 0;
    const auto [ptr, ec] = std::from_chars(text_.data() + pos_, text_.data() + pos_ + 4, v, 16);
    if (ec != std::errc() || ptr != text_.data() + pos_ + 4) return std::nullopt;
    pos_ += 4;
    return v;
  }

  Expected<std::string> string() {
    ++pos_;  // the opening quote
    std::string out;
    while (pos_ < text_.size()) {
      const char c = text_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) return fail("control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= text_.size()) break;
      const char e = text_[pos_++];
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          std::optional<std::uint32_t> cp = hex4();
          if (!cp) return fail("bad \\u escape");
          if (*cp >= 0xD800 && *cp < 0xDC00 && literal("\\u")) {
            const std::optional<std::uint32_t> low = hex4();
            if (!low || *low < 0xDC00 || *low >= 0xE000) return fail("bad surrogate pair");
            *cp = 0x10000 + ((*cp - 0xD800) << 10) + (*low - 0xDC00);
          }
          append_utf8(out, *cp);
          break;
        }
        default:
          return fail("bad escape");
      }
    }
    return fail("unterminated string");
  }

  Expected<JsonValue> array(int depth) {
    ++pos_;
    std::vector<JsonValue> items;
    blanks();
    if (literal("]")) return JsonValue::array(std::move(items));
    for (;;) {
      Expected<JsonValue> item = value(depth + 1);
      if (!item) return item;
      items.push_back(std::move(item).value());
      blanks();
      if (literal(",")) continue;
      if (literal("]")) return JsonValue::array(std::move(items));
      return fail("',' or ']' expected");
    }
  }

  Expected<JsonValue> object(int depth) {
    ++pos_;
    std::map<std::string, JsonValue> members;
    blanks();
    if (literal("}")) return JsonValue::object(std::move(members));
    for (;;) {
      blanks();
      if (pos_ >= text_.size() || text_[pos_] != '"') return fail("a member name expected");
      Expected<std::string> key = string();
      if (!key) return key.error();
      blanks();
      if (!literal(":")) return fail("':' expected");
      Expected<JsonValue> item = value(depth + 1);
      if (!item) return item;
      members[std::move(key).value()] = std::move(item).value();
      blanks();
      if (literal(",")) continue;
      if (literal("}")) return JsonValue::object(std::move(members));
      return fail("',' or '}' expected");
    }
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

}  // namespace

Expected<JsonValue> parse_json(std::string_view text) {
  return JsonParser(text).document();
}

}  // namespace vtol
