#include <gtest/gtest.h>

#include "support/hal_test_support.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

using test::RecordingSchema;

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
  EXPECT_EQ(schema.names,
            (std::vector<std::string>{"type", "device", "width", "height", "rate", "fourcc", "path",
                                      "timestamps", "timeout", "max_consecutive_failures"}));
  EXPECT_TRUE(schema.out_of_range.empty());
  EXPECT_EQ(schema.choices["type"], (std::vector<std::string>{"v4l2", "video", "images", "sim"}));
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

namespace vtol {
namespace {

TEST(SimDevices, OutsideTheSimulatorTypeSimIsAnErrorThatSaysWhereItBelongs) {
  // GIVEN a configuration naming the simulator's devices, used by `run`
  MonotonicClock clock;
  CameraOptions camera;
  camera.type = "sim";
  AdcOptions adc;
  adc.type = "sim";
  SerialOptions serial;
  serial.type = "sim";
  // THEN every factory refuses, pointing at `vtolpilot sim`
  auto c = make_camera(camera, clock);
  auto a = make_adc(adc, clock);
  auto s = make_serial_link(serial);
  ASSERT_FALSE(c);
  ASSERT_FALSE(a);
  ASSERT_FALSE(s);
  for (const std::string& m : {c.error().message, a.error().message, s.error().message})
    EXPECT_NE(m.find("vtolpilot sim"), std::string::npos) << m;
}

}  // namespace
}  // namespace vtol
