#include <gtest/gtest.h>

#include <map>

#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

// Records what describe() declares, checks each default lies in its range, and can assign
// values by attribute name (as the XML loader would) to show the binding to the member.
class RecordingSchema final : public config::Schema {
 public:
  std::vector<std::string> names;
  std::vector<std::string> out_of_range;
  std::map<std::string, std::vector<std::string>> choices;
  std::map<std::string, int> set_integer;
  std::map<std::string, double> set_number;
  std::map<std::string, std::string> set_text;

  void number(const char* attr, double& value, config::Dimension, double min, double max,
              const char*) override {
    visit(attr, value >= min && value <= max);
    if (set_number.count(attr)) value = set_number[attr];
  }
  void integer(const char* attr, int& value, int min, int max, const char*) override {
    visit(attr, value >= min && value <= max);
    if (set_integer.count(attr)) value = set_integer[attr];
  }
  void duration(const char* attr, TimeUs& value, TimeUs min_us, TimeUs max_us,
                const char*) override {
    visit(attr, value >= min_us && value <= max_us);
  }
  void text(const char* attr, std::string& value, const char*) override { assign(attr, value); }
  void choice(const char* attr, std::string& value, const std::vector<std::string>& options,
              const char*) override {
    visit(attr, std::find(options.begin(), options.end(), value) != options.end());
    choices[attr] = options;
    if (set_text.count(attr)) value = set_text[attr];
  }
  void path(const char* attr, std::string& value, const char*) override { assign(attr, value); }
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
  void assign(const char* attr, std::string& value) {
    visit(attr, true);
    if (set_text.count(attr)) value = set_text[attr];
  }
};

TEST(CameraOptions, DescribeDeclaresEveryFieldWithDefaultsInRange) {
  // GIVEN default options and values the loader would assign
  CameraOptions options;
  RecordingSchema schema;
  schema.set_integer["width"] = 320;
  schema.set_number["rate"] = 15.0;
  schema.set_text["type"] = "images";
  schema.set_text["path"] = "/data/frames";
  // WHEN described
  describe(schema, options);
  // THEN every field is declared once, defaults are legal, and values land in their members
  EXPECT_EQ(schema.names, (std::vector<std::string>{"type", "device", "width", "height",
                                                    "rate", "fourcc", "path", "timestamps",
                                                    "timeout", "max_consecutive_failures"}));
  EXPECT_TRUE(schema.out_of_range.empty());
  EXPECT_EQ(schema.choices["type"], (std::vector<std::string>{"v4l2", "video", "images"}));
  EXPECT_EQ(options.width_px, 320);
  EXPECT_EQ(options.rate_hz, 15.0);
  EXPECT_EQ(options.type, "images");
  EXPECT_EQ(options.path, "/data/frames");
}

TEST(MakeCamera, RejectsBadOptionsBeforeOpening) {
  // GIVEN options with an unknown type, a fake without a path, and a zero size
  SimClock clock;
  CameraOptions unknown;
  unknown.type = "usb";
  CameraOptions no_path;
  no_path.type = "images";
  CameraOptions no_size;
  no_size.width_px = 0;
  // WHEN made
  auto a = make_camera(unknown, clock);
  auto b = make_camera(no_path, clock);
  auto c = make_camera(no_size, clock);
  // THEN each is refused with kInvalidArgument
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(a.error().message.find("usb"), std::string::npos);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().code, ErrorCode::kInvalidArgument);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace vtol
