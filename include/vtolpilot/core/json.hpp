// A small writer for one-line JSON objects (decisions log, --json outputs). Numbers are printed
// in their shortest round-trip form so that equal values always give equal bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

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
  JsonObject& null_field(const char* key);
  std::string str() const { return "{" + body_ + "}"; }

 private:
  void key(const char* k);
  std::string body_;
};

std::string json_quote(const std::string& text);
std::string json_number(double value);

}  // namespace vtol
