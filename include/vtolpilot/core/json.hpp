// A small writer for one-line JSON objects (decisions log, --json outputs). Numbers are printed
// in their shortest round-trip form so that equal values always give equal bytes.
// And a small reader (JsonValue, parse_json) for the tools that read those logs back: RFC 8259
// values, numbers as double, \uXXXX escapes to UTF-8, nesting at most 64 deep.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vtolpilot/core/expected.hpp"

namespace vtol {

class JsonObject {
 public:
  JsonObject& field(const char* key, const std::string& value);
  JsonObject& field(const char* key, const char* value);
  JsonObject& field(const char* key, double value);
  JsonObject& field(const char* key, std::int64_t value);
  JsonObject& field(const char* key, std::uint64_t value);
  JsonObject& field(const char* key, int value) {
    return field(key, static_cast<std::int64_t>(value));
  }
  JsonObject& field(const char* key, bool value);
  JsonObject& field(const char* key, const JsonObject& value);
  JsonObject& field(const char* key, const std::vector<double>& values);
  JsonObject& field(const char* key, const std::vector<std::string>& values);
  JsonObject& field(const char* key, const std::vector<JsonObject>& values);
  JsonObject& null_field(const char* key);
  std::string str() const { return "{" + body_ + "}"; }

 private:
  void key(const char* k);
  std::string body_;
};

std::string json_quote(const std::string& text);
std::string json_number(double value);

class JsonValue {
 public:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  JsonValue() = default;
  static JsonValue boolean(bool b);
  static JsonValue number(double x);
  static JsonValue string(std::string s);
  static JsonValue array(std::vector<JsonValue> items);
  static JsonValue object(std::map<std::string, JsonValue> members);

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::kNull; }
  // The member `key` of an object, nullptr when this is not an object or has no such member.
  const JsonValue* get(const std::string& key) const;
  // get() along a path of keys ("flight", "pad", "ne"); nullptr if any step is missing.
  const JsonValue* path(std::initializer_list<const char*> keys) const;
  std::optional<double> as_number() const;
  std::optional<bool> as_bool() const;
  std::optional<std::string> as_string() const;
  // The array's items (empty when this is not an array).
  const std::vector<JsonValue>& items() const;
  // An array of n numbers, else nullopt.
  std::optional<std::vector<double>> as_numbers(std::size_t n) const;

 private:
  Kind kind_ = Kind::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<JsonValue> items_;
  std::shared_ptr<const std::map<std::string, JsonValue>> members_;
};

// One JSON text (surrounding blanks allowed); kInvalidArgument "<what> at byte N" otherwise.
Expected<JsonValue> parse_json(std::string_view text);

}  // namespace vtol
