#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/camera_backends.hpp"

namespace vtol {
namespace {

constexpr TimeUs kAfterGrabUs = 5'000'000'000;  // 5000 s after boot

TEST(ChooseCaptureTime, UsesAPlausibleDriverTimestamp) {
  // GIVEN a buffer stamped 12.345 ms before the read returned
  const double buffer_ms = (kAfterGrabUs - 12'345) / 1000.0;
  // WHEN the capture time is chosen
  const CaptureTime t = choose_capture_time(buffer_ms, kAfterGrabUs, 30.0);
  // THEN it is the driver's, to the microsecond
  EXPECT_TRUE(t.from_driver);
  EXPECT_EQ(t.t_us, kAfterGrabUs - 12'345);
}

TEST(ChooseCaptureTime, AcceptsAStampExactlyAtTheWindowEdges) {
  // GIVEN stamps exactly 1 s before, and exactly at, the read's return
  const CaptureTime oldest =
      choose_capture_time((kAfterGrabUs - kDriverTimestampWindowUs) / 1000.0, kAfterGrabUs, 30.0);
  const CaptureTime newest = choose_capture_time(kAfterGrabUs / 1000.0, kAfterGrabUs, 30.0);
  // THEN both are trusted
  EXPECT_TRUE(oldest.from_driver);
  EXPECT_EQ(oldest.t_us, kAfterGrabUs - kDriverTimestampWindowUs);
  EXPECT_TRUE(newest.from_driver);
}

TEST(ChooseCaptureTime, FallsBackToHalfAFramePeriodBeforeTheGrab) {
  // GIVEN stamps that cannot be on our clock: unset, too old (another clock's epoch), in the
  // future, or not a number
  const double too_old_ms = (kAfterGrabUs - kDriverTimestampWindowUs - 1) / 1000.0;
  const double future_ms = (kAfterGrabUs + 1000) / 1000.0;
  const double wall_clock_ms = 1.7e12;  // Unix epoch milliseconds
  for (double buffer_ms : {0.0, -5.0, too_old_ms, future_ms, wall_clock_ms,
                           std::numeric_limits<double>::quiet_NaN()}) {
    // WHEN the capture time is chosen at 30 Hz
    const CaptureTime t = choose_capture_time(buffer_ms, kAfterGrabUs, 30.0);
    // THEN it is the grab time minus half of 1/30 s
    EXPECT_FALSE(t.from_driver) << buffer_ms;
    EXPECT_EQ(t.t_us, kAfterGrabUs - 16'667) << buffer_ms;
  }
}

TEST(ChooseCaptureTime, UnknownRateFallsBackToTheGrabTime) {
  // GIVEN no driver stamp and no known frame rate
  const CaptureTime t = choose_capture_time(0.0, kAfterGrabUs, 0.0);
  // THEN the grab time itself is the best there is
  EXPECT_FALSE(t.from_driver);
  EXPECT_EQ(t.t_us, kAfterGrabUs);
}

TEST(V4l2Camera, MissingDeviceFailsToOpenNamingIt) {
  // GIVEN a device node that does not exist
  CameraOptions options;
  options.type = "v4l2";
  options.device = "/dev/video-vtolpilot-missing";
  SimClock clock;
  auto camera = make_camera(options, clock);
  ASSERT_TRUE(camera);
  // WHEN opened
  const Status opened = camera.value()->open(0);
  // THEN it fails naming the device, and the camera is failed and grabs refuse
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("/dev/video-vtolpilot-missing"), std::string::npos);
  EXPECT_EQ(camera.value()->health().status(0), DeviceStatus::kFailed);
  EXPECT_FALSE(camera.value()->grab());
}

TEST(V4l2Camera, FourccMustBeFourCharacters) {
  // GIVEN a 3-character pixel format
  CameraOptions options;
  options.type = "v4l2";
  options.fourcc = "MJP";
  SimClock clock;
  auto camera = make_camera(options, clock);
  ASSERT_TRUE(camera);
  // WHEN opened THEN it is rejected before touching any device
  const Status opened = camera.value()->open(0);
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(opened.error().message.find("MJP"), std::string::npos);
}

}  // namespace
}  // namespace vtol
