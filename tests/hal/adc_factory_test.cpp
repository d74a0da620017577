#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

// Records the attribute names describe() declares and whether each default is in range.
class NameSchema final : public config::Schema {
 public:
  std::vector<std::string> names;
  std::vector<std::string> out_of_range;
  std::map<std::string, int> set_integer;

  void number(const char* attr, double& value, config::Dimension, double min, double max,
              const char*) override {
    visit(attr, value >= min && value <= max);
  }
  void integer(const char* attr, int& value, int min, int max, const char*) override {
    visit(attr, value >= min && value <= max);
    if (set_integer.count(attr)) value = set_integer[attr];
  }
  void duration(const char* attr, TimeUs& value, TimeUs min_us, TimeUs max_us,
                const char*) override {
    visit(attr, value >= min_us && value <= max_us);
  }
  void text(const char* attr, std::string&, const char*) override { visit(attr, true); }
  void choice(const char* attr, std::string& value, const std::vector<std::string>& options,
              const char*) override {
    visit(attr, std::find(options.begin(), options.end(), value) != options.end());
  }
  void path(const char* attr, std::string&, const char*) override { visit(attr, true); }
  void flag(const char* attr, bool&, const char*) override { visit(attr, true); }
  void child(const char*, const char*, const std::function<void(Schema&)>& body) override {
    body(*this);
  }
  void list(const char*, const char*, std::size_t, std::size_t,
            const config::ListAccess&) override {}

 private:
  void visit(const char* attr, bool in_range) {
    names.emplace_back(attr);
    if (!in_range) out_of_range.emplace_back(attr);
  }
};

TEST(AdcOptions, DescribeDeclaresEveryFieldWithDefaultsInRange) {
  // GIVEN default options
  AdcOptions options;
  NameSchema schema;
  schema.set_integer["channel_mask"] = 0x03;
  // WHEN described
  describe(schema, options);
  // THEN every field is declared, the defaults are legal, and values land in their members
  EXPECT_EQ(schema.names,
            (std::vector<std::string>{"type", "bus", "address", "channel_mask", "rate", "path",
                                      "timeout", "max_consecutive_failures"}));
  EXPECT_TRUE(schema.out_of_range.empty());
  EXPECT_EQ(options.channel_mask, 0x03);
}

TEST(MakeAdc, RejectsBadOptions) {
  // GIVEN an unknown type, a csv without a path, and an empty channel mask
  SimClock clock;
  AdcOptions unknown;
  unknown.type = "ads1115";
  AdcOptions no_path;
  no_path.type = "csv";
  AdcOptions no_channels;
  no_channels.channel_mask = 0;
  // WHEN made THEN each is refused
  auto a = make_adc(unknown, clock);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().message.find("ads1115"), std::string::npos);
  EXPECT_FALSE(make_adc(no_path, clock));
  EXPECT_FALSE(make_adc(no_channels, clock));
}

}  // namespace
}  // namespace vtol
