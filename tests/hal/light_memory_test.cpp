#include <gtest/gtest.h>

#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/light_backends.hpp"

namespace vtol {
namespace {

constexpr TimeUs kMs = 1000;

// Shows the pattern every 5 ms from 0 to end_us (inclusive) and returns the recorded switches.
std::vector<LightTransition> run(MemoryStatusLight& light, LightPattern pattern, TimeUs end_us) {
  for (TimeUs t = 0; t <= end_us; t += 5 * kMs) EXPECT_TRUE(light.show(pattern, t));
  return light.transitions();
}

TEST(MemoryStatusLight, RecordsTheBootingSlowBlink) {
  // GIVEN a fresh light
  MemoryStatusLight light;
  ASSERT_TRUE(light.open(0));
  // WHEN booting is shown for 2 s
  const auto transitions = run(light, LightPattern::kBooting, 2000 * kMs);
  // THEN it switches at 1 Hz, half on
  EXPECT_EQ(transitions, (std::vector<LightTransition>{{0, true},
                                                       {500 * kMs, false},
                                                       {1000 * kMs, true},
                                                       {1500 * kMs, false},
                                                       {2000 * kMs, true}}));
  EXPECT_EQ(light.pattern(), LightPattern::kBooting);
}

TEST(MemoryStatusLight, RecordsTheEngagedFastBlink) {
  MemoryStatusLight light;
  ASSERT_TRUE(light.open(0));
  // WHEN engaged is shown for half a second
  const auto transitions = run(light, LightPattern::kEngaged, 500 * kMs);
  // THEN it switches every 125 ms
  EXPECT_EQ(transitions, (std::vector<LightTransition>{{0, true},
                                                       {125 * kMs, false},
                                                       {250 * kMs, true},
                                                       {375 * kMs, false},
                                                       {500 * kMs, true}}));
}

TEST(MemoryStatusLight, RecordsTheFaultDoubleFlash) {
  MemoryStatusLight light;
  ASSERT_TRUE(light.open(0));
  // WHEN fault is shown for just over a second
  const auto transitions = run(light, LightPattern::kFault, 1000 * kMs);
  // THEN two 100 ms flashes, then dark until the next second
  EXPECT_EQ(transitions, (std::vector<LightTransition>{{0, true},
                                                       {100 * kMs, false},
                                                       {200 * kMs, true},
                                                       {300 * kMs, false},
                                                       {1000 * kMs, true}}));
}

TEST(MemoryStatusLight, SteadyReadyStaysHealthyForHours) {
  // GIVEN ready shown once, then repeatedly for three hours without a switch
  MemoryStatusLight light;
  ASSERT_TRUE(light.open(0));
  ASSERT_TRUE(light.show(LightPattern::kReady, 0));
  const TimeUs three_hours_us = 3LL * 3600 * kUsPerSecond;
  ASSERT_TRUE(light.show(LightPattern::kReady, three_hours_us));
  // THEN it switched on once and is still healthy (lights never time out)
  EXPECT_EQ(light.transitions(), (std::vector<LightTransition>{{0, true}}));
  EXPECT_TRUE(light.is_on());
  EXPECT_EQ(light.health().status(three_hours_us), DeviceStatus::kOk);
}

TEST(MemoryStatusLight, PatternChangeSwitchesOnlyWhenTheLightMustChange) {
  // GIVEN ready (on), then booting at a time booting is also on, then off
  MemoryStatusLight light;
  ASSERT_TRUE(light.open(0));
  ASSERT_TRUE(light.show(LightPattern::kReady, 0));
  ASSERT_TRUE(light.show(LightPattern::kBooting, 100 * kMs));
  ASSERT_TRUE(light.show(LightPattern::kOff, 200 * kMs));
  // THEN the booting step needed no switch; the pattern accessor follows the last call
  EXPECT_EQ(light.transitions(), (std::vector<LightTransition>{{0, true}, {200 * kMs, false}}));
  EXPECT_EQ(light.pattern(), LightPattern::kOff);
  EXPECT_FALSE(light.is_on());
}

TEST(MakeStatusLight, MakesEachBackendAndRejectsUnknownOnes) {
  // GIVEN each type
  StatusLightOptions memory;
  memory.type = "memory";
  StatusLightOptions none;
  none.type = "none";
  StatusLightOptions sysfs_without_path;
  sysfs_without_path.type = "sysfs";
  StatusLightOptions unknown;
  unknown.type = "neopixel";
  // WHEN made
  auto m = make_status_light(memory);
  auto n = make_status_light(none);
  // THEN memory is the recording fake, none works silently, bad options are refused
  ASSERT_TRUE(m && n);
  EXPECT_NE(dynamic_cast<MemoryStatusLight*>(m.value().get()), nullptr);
  ASSERT_TRUE(n.value()->open(0));
  EXPECT_TRUE(n.value()->show(LightPattern::kEngaged, 0));
  EXPECT_EQ(n.value()->health().status(0), DeviceStatus::kOk);
  EXPECT_FALSE(make_status_light(sysfs_without_path));
  auto u = make_status_light(unknown);
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("neopixel"), std::string::npos);
}

}  // namespace
}  // namespace vtol
