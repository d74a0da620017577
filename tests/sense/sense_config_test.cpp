// The sonar filter, fusion and height filter blocks of the XML configuration.
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_support.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace vtol {
namespace {

Expected<SimConfig> load_text(const std::string& xml) {
  test::TempDir tmp;
  test::write_file(tmp.file("c.xml"), xml);
  return load_config(tmp.file("c.xml"));
}

TEST(SenseConfig, FilterFusionAndHeightFilterBlocksLoadInSi) {
  // GIVEN every new block with non-default values in mixed units
  const Expected<SimConfig> c = load_text(
      "<vtolpilot>\n"
      "  <sonars>\n"
      "    <filter stuck_time=\"1500ms\" stuck_variation=\"2cm\" stuck_timeout=\"0s\"\n"
      "            max_vertical_speed=\"250cm/s\" spike_margin=\"10cm\" spike_confirm=\"4\"\n"
      "            stale_timeout=\"250ms\"/>\n"
      "    <fusion leg_sigma=\"1cm\" unmodelled_slope=\"10deg\" max_tilt=\"25deg\"/>\n"
      "  </sonars>\n"
      "  <height_filter rate_walk=\"0.8m/s\" fc_bias_walk=\"2cm\" fc_altitude_sigma=\"20cm\"\n"
      "                 inverse_tau_sigma=\"0.04Hz\" gate=\"3.5\" reset_after=\"7\"\n"
      "                 max_delay=\"100ms\" sonar_timeout=\"1s\" max_height_sigma=\"15cm\"/>\n"
      "</vtolpilot>\n");
  // WHEN loaded THEN every value is in SI, the legs are still the defaults
  ASSERT_TRUE(c) << c.error().message;
  const SonarFilterOptions& f = c->sonars.filter;
  EXPECT_EQ(f.stuck_time_us, 1'500'000);
  EXPECT_DOUBLE_EQ(f.stuck_variation_m, 0.02);
  EXPECT_EQ(f.stuck_timeout_us, 0);
  EXPECT_DOUBLE_EQ(f.max_vertical_speed_m_s, 2.5);
  EXPECT_DOUBLE_EQ(f.spike_margin_m, 0.1);
  EXPECT_EQ(f.spike_confirm, 4);
  EXPECT_EQ(f.stale_timeout_us, 250'000);
  EXPECT_DOUBLE_EQ(c->sonars.fusion.leg_sigma_m, 0.01);
  EXPECT_NEAR(c->sonars.fusion.unmodelled_slope_rad, 10 * M_PI / 180, 1e-12);
  EXPECT_NEAR(c->sonars.fusion.max_tilt_rad, 25 * M_PI / 180, 1e-12);
  EXPECT_EQ(c->sonars.legs.size(), 4u);
  const HeightFilterOptions& h = c->height_filter;
  EXPECT_DOUBLE_EQ(h.rate_walk_m_s, 0.8);
  EXPECT_DOUBLE_EQ(h.fc_bias_walk_m, 0.02);
  EXPECT_DOUBLE_EQ(h.fc_altitude_sigma_m, 0.2);
  EXPECT_DOUBLE_EQ(h.inverse_tau_sigma_hz, 0.04);
  EXPECT_DOUBLE_EQ(h.gate_sigma, 3.5);
  EXPECT_EQ(h.reset_after, 7);
  EXPECT_EQ(h.max_delay_us, 100'000);
  EXPECT_EQ(h.sonar_timeout_us, 1'000'000);
  EXPECT_DOUBLE_EQ(h.max_height_sigma_m, 0.15);
  // ... and the printed configuration loads back to the same
  const Expected<SimConfig> again = load_text(print_config(*c));
  ASSERT_TRUE(again);
  EXPECT_EQ(print_config(*again), print_config(*c));
}

TEST(SenseConfig, AStuckTimeoutShorterThanStuckTimeIsAnError) {
  // GIVEN stuck_timeout 500 ms below stuck_time 1 s WHEN loaded THEN the rule names the line
  const Expected<SimConfig> c =
      load_text("<vtolpilot>\n<sonars>\n<filter stuck_timeout=\"500ms\"/></sonars></vtolpilot>");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find(":3: <filter>: stuck_timeout must be 0 or at least stuck_time"),
            std::string::npos)
      << c.error().message;
}

}  // namespace
}  // namespace vtol
