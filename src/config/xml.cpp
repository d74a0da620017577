#include "vtolpilot/config/xml.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>

namespace vtol::config {

namespace {

struct UnitEntry {
  const char* suffix;
  double to_si;
};

// The first entry of each dimension is the one printed.
std::vector<UnitEntry> units_of(Dimension dim) {
  constexpr double kDeg = M_PI / 180.0;
  switch (dim) {
    case Dimension::kLength:
      return {{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}};
    case Dimension::kAngle:
      return {{"deg", kDeg}, {"rad", 1.0}};
    case Dimension::kFrequency:
      return {{"Hz", 1.0}, {"kHz", 1000.0}};
    case Dimension::kSpeed:
      return {{"m/s", 1.0}, {"cm/s", 0.01}};
    case Dimension::kAngularRate:
      return {{"deg/s", kDeg}, {"rad/s", 1.0}};
    case Dimension::kPixels:
      return {{"px", 1.0}};
    case Dimension::kPixelsPerRadian:
      return {{"px/rad", 1.0}};
    case Dimension::kRatio:
      return {{"", 1.0}};
  }
  return {};
}

const std::vector<UnitEntry> kDurationUnits = {{"s", 1e6}, {"ms", 1e3}, {"us", 1.0}, {"min", 60e6}};

std::string unit_list(const std::vector<UnitEntry>& units) {
  std::string out;
  for (const auto& u : units) out += (out.empty() ? "" : ", ") + std::string(u.suffix);
  return out;
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

// Splits "12.5 cm" into 12.5 and "cm"; false when no number leads the text.
bool split_number(const std::string& text, double& number, std::string& suffix) {
  const std::string t = trim(text);
  const char* begin = t.c_str();
  char* end = nullptr;
  number = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(number)) return false;
  suffix = trim(std::string(end));
  return true;
}

Expected<double> parse_with_units(const std::string& text, const std::vector<UnitEntry>& units,
                                  const char* what) {
  double number = 0;
  std::string suffix;
  if (!split_number(text, number, suffix)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "expected " + std::string(what) + ", got \"" + text + "\"");
  }
  for (const auto& u : units) {
    if (suffix == u.suffix) return number * u.to_si;
  }
  if (suffix.empty()) {
    return make_error(ErrorCode::kInvalidArgument,
                      "\"" + text + "\" needs a unit (" + unit_list(units) + ")");
  }
  const std::string allowed =
      units.size() == 1 && units[0].suffix[0] == '\0' ? "a plain number" : unit_list(units);
  return make_error(ErrorCode::kInvalidArgument,
                    "wrong unit '" + suffix + "' in \"" + text + "\" (expected " + allowed + ")");
}

// 12 significant digits: unit conversions (rad → deg) print as 175deg, not 174.99999999999997deg.
std::string shortest(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  std::string s(buf);
  return s == "-0" ? "0" : s;
}

std::string dimension_name(Dimension dim) {
  switch (dim) {
    case Dimension::kLength:
      return "length";
    case Dimension::kAngle:
      return "angle";
    case Dimension::kFrequency:
      return "frequency";
    case Dimension::kSpeed:
      return "speed";
    case Dimension::kAngularRate:
      return "angular rate";
    case Dimension::kPixels:
      return "pixels";
    case Dimension::kPixelsPerRadian:
      return "pixels per radian";
    case Dimension::kRatio:
      return "number";
  }
  return "number";
}

std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : sep) + item;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Loader: binds one XML element at a time, remembers which attributes and children it used.
class Loader final : public Schema {
 public:
  Loader(const std::string& file, const std::string& base_dir, const tinyxml2::XMLElement* element,
         std::vector<std::string>& errors)
      : file_(file), base_dir_(base_dir), element_(element), errors_(errors) {}

  void number(const char* attr, double& value, Dimension dim, double min, double max,
              const char* /*doc*/) override {
    const char* raw = take(attr);
    if (raw == nullptr) return;
    Expected<double> parsed = parse_quantity(raw, dim);
    if (!parsed) return fail(attr, parsed.error().message);
    if (*parsed < min || *parsed > max) {
      return fail(attr, "\"" + std::string(raw) + "\" is out of range [" +
                            format_quantity(min, dim) + ", " + format_quantity(max, dim) + "]");
    }
    value = *parsed;
  }

  void integer(const char* attr, int& value, int min, int max, const char* /*doc*/) override {
    const char* raw = take(attr);
    if (raw == nullptr) return;
    const std::string t = trim(raw);
    char* end = nullptr;
    errno = 0;
    const long parsed = std::strtol(t.c_str(), &end, 0);  // base 0: decimal or 0x hex
    if (t.empty() || *end != '\0' || errno != 0) {
      return fail(attr, "expected an integer, got \"" + std::string(raw) + "\"");
    }
    if (parsed < min || parsed > max) {
      return fail(attr, "\"" + std::string(raw) + "\" is out of range [" + std::to_string(min) +
                            ", " + std::to_string(max) + "]");
    }
    value = static_cast<int>(parsed);
  }

  void duration(const char* attr, TimeUs& value, TimeUs min_us, TimeUs max_us,
                const char* /*doc*/) override {
    const char* raw = take(attr);
    if (raw == nullptr) return;
    Expected<TimeUs> parsed = parse_duration(raw);
    if (!parsed) return fail(attr, parsed.error().message);
    if (*parsed < min_us || *parsed > max_us) {
      return fail(attr, "\"" + std::string(raw) + "\" is out of range [" + format_duration(min_us) +
                            ", " + format_duration(max_us) + "]");
    }
    value = *parsed;
  }

  void text(const char* attr, std::string& value, const char* /*doc*/) override {
    if (const char* raw = take(attr)) value = raw;
  }

  void choice(const char* attr, std::string& value, const std::vector<std::string>& options,
              const char* /*doc*/) override {
    const char* raw = take(attr);
    if (raw == nullptr) return;
    if (std::find(options.begin(), options.end(), raw) == options.end()) {
      return fail(attr, "\"" + std::string(raw) + "\" is not one of: " + join(options, ", "));
    }
    value = raw;
  }

  void path(const char* attr, std::string& value, const char* /*doc*/) override {
    const char* raw = take(attr);
    if (raw == nullptr) return;
    std::filesystem::path p(raw);
    if (!p.empty() && p.is_relative()) p = std::filesystem::path(base_dir_) / p;
    value = p.lexically_normal().string();
  }

  void flag(const char* attr, bool& value, const char* /*doc*/) override {
    const char* raw = take(attr);
    if (raw == nullptr) return;
    const std::string t = trim(raw);
    if (t == "true") {
      value = true;
    } else if (t == "false") {
      value = false;
    } else {
      fail(attr, "expected true or false, got \"" + std::string(raw) + "\"");
    }
  }

  void child(const char* element, const char* /*doc*/,
             const std::function<void(Schema&)>& body) override {
    known_children_.insert(element);
    const tinyxml2::XMLElement* found = element_->FirstChildElement(element);
    if (found == nullptr) return;
    if (found->NextSiblingElement(element) != nullptr) {
      error_at(
          found->NextSiblingElement(element)->GetLineNum(),
          "<" + std::string(element) + "> may appear only once inside <" + element_->Name() + ">");
    }
    visit(found, body);
  }

  void list(const char* element, const char* /*doc*/, std::size_t min_count, std::size_t max_count,
            const ListAccess& access) override {
    known_children_.insert(element);
    std::vector<const tinyxml2::XMLElement*> found;
    for (auto* e = element_->FirstChildElement(element); e != nullptr;
         e = e->NextSiblingElement(element)) {
      found.push_back(e);
    }
    if (!found.empty()) {
      access.resize(found.size());
      for (std::size_t i = 0; i < found.size(); ++i) {
        visit(found[i], [&](Schema& s) { access.describe_item(i, s); });
      }
    }
    const std::size_t n = access.size();
    if (n < min_count || n > max_count) {
      error_at(element_->GetLineNum(), "<" + std::string(element_->Name()) + "> needs between " +
                                           std::to_string(min_count) + " and " +
                                           std::to_string(max_count) + " <" + element +
                                           "> elements, has " + std::to_string(n));
    }
  }

  void require(bool condition, const std::string& what) override {
    if (!condition)
      error_at(element_->GetLineNum(), "<" + std::string(element_->Name()) + ">: " + what);
  }

  // Reports attributes and child elements that nothing asked for: typos are errors.
  void check_unknown() {
    std::vector<std::string> known(known_attrs_.begin(), known_attrs_.end());
    for (const auto* a = element_->FirstAttribute(); a != nullptr; a = a->Next()) {
      if (known_attrs_.count(a->Name()) == 0) {
        error_at(a->GetLineNum(),
                 "<" + std::string(element_->Name()) + "> has unknown attribute '" + a->Name() +
                     "' (known: " + (known.empty() ? "none" : join(known, ", ")) + ")");
      }
    }
    std::vector<std::string> known_elements(known_children_.begin(), known_children_.end());
    for (const auto* e = element_->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      if (known_children_.count(e->Name()) == 0) {
        error_at(e->GetLineNum(),
                 "unknown element <" + std::string(e->Name()) + "> inside <" + element_->Name() +
                     "> (known: " + (known_elements.empty() ? "none" : join(known_elements, ", ")) +
                     ")");
      }
    }
  }

  void visit(const tinyxml2::XMLElement* element, const std::function<void(Schema&)>& body) {
    Loader nested(file_, base_dir_, element, errors_);
    body(nested);
    nested.check_unknown();
  }

 private:
  const char* take(const char* attr) {
    known_attrs_.insert(attr);
    return element_->Attribute(attr);
  }

  void fail(const char* attr, const std::string& what) {
    const tinyxml2::XMLAttribute* a = element_->FindAttribute(attr);
    error_at(a != nullptr ? a->GetLineNum() : element_->GetLineNum(),
             "<" + std::string(element_->Name()) + "> attribute '" + attr + "': " + what);
  }

  void error_at(int line, const std::string& what) {
    errors_.push_back(file_ + ":" + std::to_string(line) + ": " + what);
  }

  const std::string& file_;
  const std::string& base_dir_;
  const tinyxml2::XMLElement* element_;
  std::vector<std::string>& errors_;
  std::set<std::string> known_attrs_;
  std::set<std::string> known_children_;
};

// ---------------------------------------------------------------------------------------------
// Printer: writes every value, defaults included.
class Printer final : public Schema {
 public:
  Printer(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* element)
      : doc_(doc), element_(element) {}

  void number(const char* attr, double& value, Dimension dim, double, double,
              const char*) override {
    element_->SetAttribute(attr, format_quantity(value, dim).c_str());
  }
  void integer(const char* attr, int& value, int, int, const char*) override {
    element_->SetAttribute(attr, value);
  }
  void duration(const char* attr, TimeUs& value, TimeUs, TimeUs, const char*) override {
    element_->SetAttribute(attr, format_duration(value).c_str());
  }
  void text(const char* attr, std::string& value, const char*) override {
    element_->SetAttribute(attr, value.c_str());
  }
  void choice(const char* attr, std::string& value, const std::vector<std::string>&,
              const char*) override {
    element_->SetAttribute(attr, value.c_str());
  }
  void path(const char* attr, std::string& value, const char*) override {
    element_->SetAttribute(attr, value.c_str());
  }
  void flag(const char* attr, bool& value, const char*) override {
    element_->SetAttribute(attr, value ? "true" : "false");
  }
  void child(const char* element, const char*, const std::function<void(Schema&)>& body) override {
    tinyxml2::XMLElement* e = element_->InsertNewChildElement(element);
    Printer nested(doc_, e);
    body(nested);
  }
  void list(const char* element, const char*, std::size_t, std::size_t,
            const ListAccess& access) override {
    for (std::size_t i = 0; i < access.size(); ++i) {
      tinyxml2::XMLElement* e = element_->InsertNewChildElement(element);
      Printer nested(doc_, e);
      access.describe_item(i, nested);
    }
  }

 private:
  tinyxml2::XMLDocument& doc_;
  tinyxml2::XMLElement* element_;
};

// ---------------------------------------------------------------------------------------------
// Documenter: one Markdown row per attribute, grouped by element path.
class Documenter final : public Schema {
 public:
  Documenter(std::string element_path, std::ostringstream& out)
      : path_(std::move(element_path)), out_(out) {}

  void number(const char* attr, double& value, Dimension dim, double min, double max,
              const char* doc) override {
    const auto units = units_of(dim);
    const std::string type =
        dim == Dimension::kRatio ? "number" : dimension_name(dim) + " (" + unit_list(units) + ")";
    row(attr, type, format_quantity(min, dim) + " … " + format_quantity(max, dim),
        format_quantity(value, dim), doc);
  }
  void integer(const char* attr, int& value, int min, int max, const char* doc) override {
    row(attr, "integer", std::to_string(min) + " … " + std::to_string(max), std::to_string(value),
        doc);
  }
  void duration(const char* attr, TimeUs& value, TimeUs min_us, TimeUs max_us,
                const char* doc) override {
    row(attr, "duration (" + unit_list(kDurationUnits) + ")",
        format_duration(min_us) + " … " + format_duration(max_us), format_duration(value), doc);
  }
  void text(const char* attr, std::string& value, const char* doc) override {
    row(attr, "text", "", value, doc);
  }
  void choice(const char* attr, std::string& value, const std::vector<std::string>& options,
              const char* doc) override {
    row(attr, "one of", join(options, ", "), value, doc);
  }
  void path(const char* attr, std::string& value, const char* doc) override {
    row(attr, "path", "relative to the config file", value, doc);
  }
  void flag(const char* attr, bool& value, const char* doc) override {
    row(attr, "true/false", "", value ? "true" : "false", doc);
  }
  void child(const char* element, const char* doc,
             const std::function<void(Schema&)>& body) override {
    const std::string nested_path = path_ + "/" + element;
    out_ << "| `" << nested_path << "` | | element | optional, once | | " << doc << " |\n";
    Documenter nested(nested_path, out_);
    body(nested);
  }
  void list(const char* element, const char* doc, std::size_t min_count, std::size_t max_count,
            const ListAccess& access) override {
    const std::string nested_path = path_ + "/" + element;
    out_ << "| `" << nested_path << "` | | element | " << min_count << " … " << max_count
         << " times | " << access.size() << " | " << doc << " |\n";
    if (access.size() == 0) access.resize(1);  // documents a default item; this runs on a copy
    Documenter nested(nested_path, out_);
    access.describe_item(0, nested);
  }

 private:
  void row(const char* attr, const std::string& type, const std::string& range,
           const std::string& def, const char* doc) {
    out_ << "| `" << path_ << "` | `" << attr << "` | " << type << " | " << range << " | "
         << (def.empty() ? "" : "`" + def + "`") << " | " << doc << " |\n";
  }

  std::string path_;
  std::ostringstream& out_;
};

}  // namespace

Expected<double> parse_quantity(const std::string& text, Dimension dim) {
  return parse_with_units(
      text, units_of(dim),
      dimension_name(dim) == "number" ? "a number" : ("a " + dimension_name(dim)).c_str());
}

Expected<TimeUs> parse_duration(const std::string& text) {
  Expected<double> us = parse_with_units(text, kDurationUnits, "a duration");
  if (!us) return us.error();
  return static_cast<TimeUs>(std::llround(*us));
}

std::string format_quantity(double value_si, Dimension dim) {
  const UnitEntry unit = units_of(dim).front();
  const std::string number = shortest(value_si / unit.to_si);
  return unit.suffix[0] == '\0' ? number : number + unit.suffix;
}

std::string format_duration(TimeUs value_us) {
  if (value_us % 1000 != 0) return std::to_string(value_us) + "us";
  if (value_us % kUsPerSecond != 0 || value_us == 0) {
    return value_us == 0 ? "0s" : std::to_string(value_us / 1000) + "ms";
  }
  return std::to_string(value_us / kUsPerSecond) + "s";
}

Status load_xml_text(const std::string& text, const std::string& display_name,
                     const std::string& base_dir, const char* root_element,
                     const DescribeRoot& describe_root) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    return make_error(ErrorCode::kInvalidArgument, display_name + ":" +
                                                       std::to_string(doc.ErrorLineNum()) +
                                                       ": malformed XML: " + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Name()) != root_element) {
    return make_error(ErrorCode::kInvalidArgument,
                      display_name + ":" + std::to_string(root ? root->GetLineNum() : 1) +
                          ": the root element must be <" + root_element + ">" +
                          (root ? std::string(", not <") + root->Name() + ">" : std::string()));
  }
  std::vector<std::string> errors;
  Loader loader(display_name, base_dir, root, errors);
  loader.visit(root, describe_root);
  if (!errors.empty()) return make_error(ErrorCode::kInvalidArgument, join(errors, "\n"));
  return ok_status();
}

Status load_xml_file(const std::string& path, const char* root_element,
                     const DescribeRoot& describe_root) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open the configuration file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string base_dir =
      std::filesystem::absolute(path).parent_path().lexically_normal().string();
  return load_xml_text(buffer.str(), path, base_dir, root_element, describe_root);
}

std::string print_xml(const char* root_element, const DescribeRoot& describe_root) {
  tinyxml2::XMLDocument doc;
  tinyxml2::XMLElement* root = doc.NewElement(root_element);
  doc.InsertFirstChild(root);
  Printer printer(doc, root);
  describe_root(printer);
  tinyxml2::XMLPrinter out;
  doc.Print(&out);
  return out.CStr();
}

std::string reference_markdown(const char* root_element, const DescribeRoot& describe_root) {
  std::ostringstream out;
  out << "| element | attribute | type | range | default | meaning |\n";
  out << "|---|---|---|---|---|---|\n";
  Documenter doc(root_element, out);
  describe_root(doc);
  return out.str();
}

}  // namespace vtol::config
