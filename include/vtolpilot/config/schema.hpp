// One description of every configurable value, used three ways: to load XML (with type, range
// and unit checks), to print the effective configuration, and to write docs/configuration.md.
// Each component declares `void describe(config::Schema&, XOptions&)` beside its Options struct.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "vtolpilot/core/time.hpp"

namespace vtol::config {

// Physical dimension of a number. Values are stored in SI (angles in radians); the XML must
// carry a unit suffix so that "5" can never silently mean 5 cm.
enum class Dimension {
  kLength,           // m, cm, mm
  kAngle,            // deg, rad
  kFrequency,        // Hz
  kSpeed,            // m/s, cm/s
  kAngularRate,      // deg/s, rad/s
  kPixels,           // px
  kPixelsPerRadian,  // px/rad
  kRatio,            // a plain number (gains, fractions)
};

// Accessor for a repeated child element (a list of legs, profiles...).
struct ListAccess {
  std::function<std::size_t()> size;
  std::function<void(std::size_t)> resize;
  std::function<void(std::size_t, class Schema&)> describe_item;
};

class Schema {
 public:
  virtual ~Schema() = default;

  virtual void number(const char* attr, double& value, Dimension dim, double min, double max,
                      const char* doc) = 0;
  virtual void integer(const char* attr, int& value, int min, int max, const char* doc) = 0;
  virtual void duration(const char* attr, TimeUs& value, TimeUs min_us, TimeUs max_us,
                        const char* doc) = 0;
  virtual void text(const char* attr, std::string& value, const char* doc) = 0;
  virtual void choice(const char* attr, std::string& value, const std::vector<std::string>& options,
                      const char* doc) = 0;
  // A file or device path; relative paths resolve against the config file's folder.
  virtual void path(const char* attr, std::string& value, const char* doc) = 0;
  virtual void flag(const char* attr, bool& value, const char* doc) = 0;

  // A single optional child element <element>: absent means every default.
  virtual void child(const char* element, const char* doc,
                     const std::function<void(Schema&)>& body) = 0;
  // Repeated <element> children, between min_count and max_count of them.
  virtual void list(const char* element, const char* doc, std::size_t min_count,
                    std::size_t max_count, const ListAccess& access) = 0;

  // A rule across values of this element (min below max, a path the backend needs...). Call it
  // after the values it checks; the loader reports a false condition at the element's line.
  virtual void require(bool condition, const std::string& what) {
    (void)condition;
    (void)what;
  }
};

template <class T, class DescribeFn>
ListAccess list_of(std::vector<T>& items, DescribeFn describe_item) {
  return ListAccess{
      [&items] { return items.size(); }, [&items](std::size_t n) { items.resize(n); },
      [&items, describe_item](std::size_t i, Schema& s) { describe_item(s, items[i]); }};
}

}  // namespace vtol::config
