// Loading, printing and documenting anything that has a `describe(Schema&, T&)`.
#pragma once

#include <functional>
#include <string>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/expected.hpp"

namespace vtol::config {

using DescribeRoot = std::function<void(Schema&)>;

// Reads <root_element> from the XML file into whatever describe_root binds. Every problem is
// reported, one per line, as "FILE:LINE: <element> attribute 'name': what is wrong".
Status load_xml_file(const std::string& path, const char* root_element,
                     const DescribeRoot& describe_root);
// The same from text; display_name stands for the file in messages, base_dir resolves paths.
Status load_xml_text(const std::string& text, const std::string& display_name,
                     const std::string& base_dir, const char* root_element,
                     const DescribeRoot& describe_root);

// The effective configuration: every element and attribute, defaults filled in, as XML that
// load_xml_text reads back to the same values.
std::string print_xml(const char* root_element, const DescribeRoot& describe_root);

// A Markdown table of every element and attribute: type, unit, range, default, meaning.
std::string reference_markdown(const char* root_element, const DescribeRoot& describe_root);

// Number with a unit suffix ("1.5 m", "150cm", "30Hz") → SI; the error says what was expected.
Expected<double> parse_quantity(const std::string& text, Dimension dim);
Expected<TimeUs> parse_duration(const std::string& text);
std::string format_quantity(double value_si, Dimension dim);
std::string format_duration(TimeUs value_us);

}  // namespace vtol::config
