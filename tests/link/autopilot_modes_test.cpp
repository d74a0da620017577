// The flight modes of PX4 and ArduPilot as HEARTBEAT custom_mode and DO_SET_MODE parameters.
#include <gtest/gtest.h>

#include "vtolpilot/link/autopilot_modes.hpp"

namespace vtol::mavlink {
namespace {

TEST(AutopilotModes, Px4CustomModeCarriesMainAndSubModeInTheHighBytes) {
  // px4_custom_mode.h: OFFBOARD is main mode 6, AUTO.LOITER main 4 sub 3
  EXPECT_EQ(custom_mode_of(Autopilot::kPx4, FlightMode::kGuided), 0x00060000u);
  EXPECT_EQ(custom_mode_of(Autopilot::kPx4, FlightMode::kHold), 0x03040000u);
  EXPECT_EQ(flight_mode_of(Autopilot::kPx4, 0x00060000u), FlightMode::kGuided);
  EXPECT_EQ(flight_mode_of(Autopilot::kPx4, 0x06040000u), FlightMode::kLand);
  EXPECT_EQ(flight_mode_of(Autopilot::kPx4, 0x00020000u), FlightMode::kOther);  // ALTCTL
}

TEST(AutopilotModes, ArduCopterModesAreTheirNumbers) {
  EXPECT_EQ(custom_mode_of(Autopilot::kArduPilot, FlightMode::kGuided), 4u);
  EXPECT_EQ(flight_mode_of(Autopilot::kArduPilot, 5), FlightMode::kPosition);
  EXPECT_EQ(flight_mode_of(Autopilot::kArduPilot, 0), FlightMode::kOther);  // STABILIZE
  // An unknown autopilot names no mode
  EXPECT_EQ(flight_mode_of(Autopilot::kUnknown, 4), FlightMode::kOther);
}

TEST(AutopilotModes, SetModeParametersRoundTripEveryNamedMode) {
  for (Autopilot a : {Autopilot::kPx4, Autopilot::kArduPilot}) {
    for (FlightMode m :
         {FlightMode::kPosition, FlightMode::kHold, FlightMode::kGuided, FlightMode::kLand}) {
      const std::uint32_t custom = custom_mode_of(a, m);
      const std::array<float, 7> p = set_mode_params(a, custom);
      EXPECT_EQ(p[0], 1.0f);  // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
      const std::optional<std::uint32_t> back = custom_mode_of_set_mode(a, p);
      ASSERT_TRUE(back);
      EXPECT_EQ(*back, custom);
      EXPECT_EQ(flight_mode_of(a, *back), m) << to_string(a) << " " << to_string(m);
    }
  }
}

TEST(AutopilotModes, SetModeParametersWithoutTheCustomFlagOrOutsideAByteAskForNoMode) {
  std::array<float, 7> p =
      set_mode_params(Autopilot::kPx4, custom_mode_of(Autopilot::kPx4, FlightMode::kGuided));
  p[0] = 0;  // no MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
  EXPECT_FALSE(custom_mode_of_set_mode(Autopilot::kPx4, p));
  EXPECT_FALSE(custom_mode_of_set_mode(Autopilot::kArduPilot, {1, 256, 0, 0, 0, 0, 0}));
  EXPECT_FALSE(custom_mode_of_set_mode(Autopilot::kPx4, {1, 4, -1, 0, 0, 0, 0}));
  // ArduPilot has no sub mode: param3 is not read
  EXPECT_EQ(custom_mode_of_set_mode(Autopilot::kArduPilot, {1, 4, 999, 0, 0, 0, 0}), 4u);
}

TEST(AutopilotModes, ArmedIsTheSafetyArmedBit) {
  Heartbeat hb;
  hb.base_mode = kMavModeFlagCustomModeEnabled;
  EXPECT_FALSE(armed(hb));
  hb.base_mode |= kMavModeFlagSafetyArmed;
  EXPECT_TRUE(armed(hb));
  hb.autopilot = kMavAutopilotArdupilotmega;
  EXPECT_EQ(autopilot_of(hb), Autopilot::kArduPilot);
}

}  // namespace
}  // namespace vtol::mavlink
