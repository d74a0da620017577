// The supervisor's state machine: every transition, with scripted health inputs.
#include <gtest/gtest.h>

#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/loop/supervisor.hpp"

namespace vtol {
namespace {

SupervisorInput healthy(TimeUs now_us) {
  SupervisorInput in;
  in.now_us = now_us;
  in.devices_opened = true;
  in.camera = in.adc = in.serial = DeviceStatus::kOk;
  in.fc_link_alive = true;
  return in;
}

TEST(Supervisor, BecomesReadyWhenAllHealthy) {
  // GIVEN a fresh supervisor WHEN devices are not yet delivering THEN it is initialising
  Supervisor s;
  SupervisorInput in = healthy(0);
  in.camera = DeviceStatus::kNoData;
  SupervisorOutput out = s.step(in);
  EXPECT_EQ(out.state, SupervisorState::kInitialising);
  EXPECT_EQ(out.light, LightPattern::kBooting);
  EXPECT_EQ(out.mav_state, mavlink::kMavStateBoot);
  // WHEN everything is healthy THEN standby, ready light, one "ready" message
  out = s.step(healthy(100'000));
  EXPECT_EQ(out.state, SupervisorState::kStandby);
  EXPECT_TRUE(out.changed);
  EXPECT_EQ(out.light, LightPattern::kReady);
  ASSERT_EQ(out.messages.size(), 1u);
  EXPECT_EQ(out.messages[0].text, "vtolpilot ready");
  // AND nothing more is said while it stays so (state changes are logged, not every tick)
  EXPECT_TRUE(s.step(healthy(200'000)).messages.empty());
}

TEST(Supervisor, OpenFailureIsAStickyFault) {
  // GIVEN a device that did not open
  Supervisor s;
  SupervisorInput in = healthy(0);
  in.devices_opened = false;
  in.open_failure = "camera: /dev/video0: No such file";
  // WHEN stepped THEN fault, fault light, a critical STATUSTEXT saying why
  SupervisorOutput out = s.step(in);
  EXPECT_EQ(out.state, SupervisorState::kFault);
  EXPECT_EQ(out.light, LightPattern::kFault);
  ASSERT_EQ(out.messages.size(), 1u);
  EXPECT_EQ(out.messages[0].severity, mavlink::kMavSeverityCritical);
  EXPECT_NE(out.messages[0].text.find("/dev/video0"), std::string::npos);
  // AND it never engages even when all looks healthy later
  EXPECT_EQ(s.step(healthy(1'000'000)).state, SupervisorState::kFault);
}

TEST(Supervisor, DeviceSilentPastInitTimeoutIsAFault) {
  SupervisorOptions options;
  options.init_timeout_us = 2 * kUsPerSecond;
  Supervisor s(options);
  SupervisorInput in = healthy(0);
  in.adc = DeviceStatus::kNoData;
  EXPECT_EQ(s.step(in).state, SupervisorState::kInitialising);
  in.now_us = 1'900'000;
  EXPECT_EQ(s.step(in).state, SupervisorState::kInitialising);
  // WHEN the ADC has still delivered nothing after the timeout THEN fault naming the ADC
  in.now_us = 2'100'000;
  SupervisorOutput out = s.step(in);
  EXPECT_EQ(out.state, SupervisorState::kFault);
  EXPECT_NE(out.messages.at(0).text.find("adc no-data"), std::string::npos);
}

TEST(Supervisor, LateFlightControllerIsNotAFault) {
  // GIVEN our devices healthy but no FC heartbeat for longer than the init timeout
  Supervisor s;
  SupervisorInput in = healthy(0);
  in.fc_link_alive = false;
  in.now_us = 60 * kUsPerSecond;
  // THEN we wait for it (it may boot after us) WHEN it appears THEN standby
  EXPECT_EQ(s.step(in).state, SupervisorState::kInitialising);
  EXPECT_EQ(s.step(healthy(61 * kUsPerSecond)).state, SupervisorState::kStandby);
}

TEST(Supervisor, DegradesAndRecovers) {
  Supervisor s;
  s.step(healthy(0));
  // WHEN the link is lost THEN degraded with a warning naming it
  SupervisorInput in = healthy(1'000'000);
  in.fc_link_alive = false;
  SupervisorOutput out = s.step(in);
  EXPECT_EQ(out.state, SupervisorState::kDegraded);
  EXPECT_EQ(out.light, LightPattern::kFault);
  ASSERT_EQ(out.messages.size(), 1u);
  EXPECT_EQ(out.messages[0].severity, mavlink::kMavSeverityWarning);
  EXPECT_NE(out.messages[0].text.find("no flight controller heartbeat"), std::string::npos);
  // WHEN the camera also stalls THEN a new warning with both problems
  in.camera = DeviceStatus::kTimeout;
  out = s.step(in);
  ASSERT_EQ(out.messages.size(), 1u);
  EXPECT_NE(out.messages[0].text.find("camera timeout"), std::string::npos);
  // WHEN all is well again THEN standby
  out = s.step(healthy(2'000'000));
  EXPECT_EQ(out.state, SupervisorState::kStandby);
  EXPECT_TRUE(out.changed);
}

TEST(Supervisor, FaultIsRepeatedForLateListeners) {
  SupervisorOptions options;
  options.fault_repeat_us = 10 * kUsPerSecond;
  Supervisor s(options);
  SupervisorInput in = healthy(0);
  in.devices_opened = false;
  EXPECT_EQ(s.step(in).messages.size(), 1u);
  in.now_us = 5 * kUsPerSecond;
  EXPECT_TRUE(s.step(in).messages.empty());
  in.now_us = 10 * kUsPerSecond;
  EXPECT_EQ(s.step(in).messages.size(), 1u);
}

}  // namespace
}  // namespace vtol
