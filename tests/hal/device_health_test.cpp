// The health logic every device shares: status from open, successes, failures and time.
#include <gtest/gtest.h>

#include "vtolpilot/hal/device.hpp"

namespace vtol {
namespace {

TEST(DeviceHealth, FromNotOpenedToOkToTimeout) {
  DeviceHealth h(HealthOptions{1'000'000, 3});
  // GIVEN nothing opened THEN not-opened
  EXPECT_EQ(h.status(0), DeviceStatus::kNotOpened);
  // WHEN opened THEN no data until the first success, then ok
  h.on_opened(0);
  EXPECT_EQ(h.status(500'000), DeviceStatus::kNoData);
  h.on_success(600'000);
  EXPECT_EQ(h.status(600'000), DeviceStatus::kOk);
  EXPECT_TRUE(h.healthy(1'600'000));
  // WHEN nothing good arrives for longer than the timeout THEN timeout
  EXPECT_EQ(h.status(1'600'001), DeviceStatus::kTimeout);
  EXPECT_EQ(h.valid_count(), 1u);
}

TEST(DeviceHealth, SilentAfterOpenTimesOut) {
  DeviceHealth h(HealthOptions{1'000'000, 3});
  h.on_opened(0);
  EXPECT_EQ(h.status(1'000'001), DeviceStatus::kTimeout);
}

TEST(DeviceHealth, ConsecutiveFailuresFailAndASuccessClears) {
  DeviceHealth h(HealthOptions{10'000'000, 3});
  h.on_opened(0);
  h.on_success(0);
  h.on_failure(1, make_error(ErrorCode::kIo, "e1"));
  h.on_failure(2, make_error(ErrorCode::kIo, "e2"));
  EXPECT_EQ(h.status(2), DeviceStatus::kOk);  // two of three allowed
  h.on_failure(3, make_error(ErrorCode::kIo, "e3"));
  EXPECT_EQ(h.status(3), DeviceStatus::kFailed);
  EXPECT_EQ(h.last_error(), "e3");
  EXPECT_EQ(h.failure_count(), 3u);
  h.on_success(4);
  EXPECT_EQ(h.status(4), DeviceStatus::kOk);
  EXPECT_EQ(h.consecutive_failures(), 0);
}

TEST(DeviceHealth, OpenFailureIsFailed) {
  DeviceHealth h;
  h.on_open_failed(make_error(ErrorCode::kNotFound, "no device"));
  EXPECT_EQ(h.status(0), DeviceStatus::kFailed);
  EXPECT_EQ(h.last_error(), "no device");
}

class FlakyOpen final : public Device {
 public:
  FlakyOpen() : Device("flaky", HealthOptions{}) {}
  int opens = 0;
  bool fail = true;

 protected:
  Status do_open() override {
    ++opens;
    return fail ? Status(make_error(ErrorCode::kIo, "busy")) : ok_status();
  }
};

TEST(Device, OpenIsIdempotentAfterSuccess) {
  FlakyOpen d;
  EXPECT_FALSE(d.open(0));
  EXPECT_EQ(d.health().status(0), DeviceStatus::kFailed);
  d.fail = false;
  EXPECT_TRUE(d.open(10));
  EXPECT_TRUE(d.open(20));
  EXPECT_EQ(d.opens, 2);
  EXPECT_EQ(d.health().status(20), DeviceStatus::kNoData);
}

}  // namespace
}  // namespace vtol
