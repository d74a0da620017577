#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

using test::read_file;
using test::TempDir;
using test::write_file;

std::unique_ptr<StatusLight> make_sysfs(const std::string& path, bool active_low,
                                        int max_brightness) {
  StatusLightOptions options;
  options.type = "sysfs";
  options.path = path;
  options.active_low = active_low;
  options.max_brightness = max_brightness;
  auto light = make_status_light(options);
  EXPECT_TRUE(light.has_value());
  return light ? std::move(light.value()) : nullptr;
}

TEST(SysfsStatusLight, WritesMaxBrightnessForOnAndZeroForOff) {
  // GIVEN a LED brightness file holding 0 and max_brightness 255
  TempDir dir;
  write_file(dir.file("brightness"), "0\n");
  auto light = make_sysfs(dir.file("brightness"), false, 255);
  ASSERT_NE(light, nullptr);
  ASSERT_TRUE(light->open(0));
  // WHEN ready (on) then off are shown
  ASSERT_TRUE(light->show(LightPattern::kReady, 0));
  const std::string on = read_file(dir.file("brightness"));
  ASSERT_TRUE(light->show(LightPattern::kOff, 1000));
  const std::string off = read_file(dir.file("brightness"));
  // THEN the file holds exactly the last value each time
  EXPECT_EQ(on, "255\n");
  EXPECT_EQ(off, "0\n");
}

TEST(SysfsStatusLight, ActiveLowInverts) {
  // GIVEN a GPIO value file wired active low
  TempDir dir;
  write_file(dir.file("value"), "1\n");
  auto light = make_sysfs(dir.file("value"), true, 1);
  ASSERT_NE(light, nullptr);
  ASSERT_TRUE(light->open(0));
  // WHEN booting blinks on at 0 ms and off at 500 ms
  ASSERT_TRUE(light->show(LightPattern::kBooting, 0));
  const std::string lit = read_file(dir.file("value"));
  ASSERT_TRUE(light->show(LightPattern::kBooting, 500'000));
  const std::string dark = read_file(dir.file("value"));
  // THEN lit is 0 and dark is 1
  EXPECT_EQ(lit, "0\n");
  EXPECT_EQ(dark, "1\n");
}

TEST(SysfsStatusLight, OpenFailsOnAMissingOrUnwritablePath) {
  // GIVEN a path that does not exist (it must not be created) and a directory
  TempDir dir;
  std::filesystem::create_directories(dir.file("leds"));
  auto missing = make_sysfs(dir.file("brightness"), false, 1);
  auto directory = make_sysfs(dir.file("leds"), false, 1);
  ASSERT_TRUE(missing && directory);
  // WHEN opened
  const Status a = missing->open(0);
  const Status b = directory->open(0);
  // THEN both fail naming the path, and nothing was created
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().code, ErrorCode::kNotFound);
  EXPECT_NE(a.error().message.find(dir.file("brightness")), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("brightness")));
  ASSERT_FALSE(b);
  EXPECT_EQ(missing->health().status(0), DeviceStatus::kFailed);
}

TEST(SysfsStatusLight, FileRemovedAfterOpenIsAWriteFailure) {
  // GIVEN an opened light whose file then disappears (LED driver unloaded)
  TempDir dir;
  write_file(dir.file("brightness"), "0\n");
  auto light = make_sysfs(dir.file("brightness"), false, 1);
  ASSERT_NE(light, nullptr);
  ASSERT_TRUE(light->open(0));
  std::filesystem::remove(dir.file("brightness"));
  // WHEN a switch is needed
  const Status shown = light->show(LightPattern::kReady, 0);
  // THEN it fails, is counted, and the file is not recreated
  ASSERT_FALSE(shown);
  EXPECT_EQ(light->health().failure_count(), 1U);
  EXPECT_FALSE(std::filesystem::exists(dir.file("brightness")));
}

}  // namespace
}  // namespace vtol
