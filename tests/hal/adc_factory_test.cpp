#include <gtest/gtest.h>

#include "support/hal_test_support.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

using test::RecordingSchema;

TEST(AdcOptions, DescribeDeclaresEveryFieldWithDefaultsInRange) {
  // GIVEN default options
  AdcOptions options;
  RecordingSchema schema;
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
