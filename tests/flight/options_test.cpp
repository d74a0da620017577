// The <flight> block: loads with units, prints back to itself, rejects inconsistent values; and
// the decision-log form of a flight output.
#include <gtest/gtest.h>

#include "flight_world.hpp"
#include "vtolpilot/config/xml.hpp"
#include "vtolpilot/loop/decision_log.hpp"

namespace vtol {
namespace {

Status load(const std::string& xml, FlightOptions& o) {
  return config::load_xml_text(xml, "flight.xml", "/base", "flight",
                               [&o](config::Schema& s) { describe(s, o); });
}

TEST(FlightOptions, LoadsEveryBlockWithUnits) {
  // GIVEN a <flight> block touching each child
  const std::string xml = R"(<flight>
  <pad_filter los_sigma="0.3deg" coast_timeout="1500ms" gate="9.2"/>
  <controller gain_forward="0.6" gain_right="0.7" max_tilt="8deg" fc_bandwidth="1.2"
              max_step="20cm" max_speed="0.8m/s" feedforward="0.4s" disturbance_reserve="0.1"/>
  <landing h1="6m" h2="2.5m" align_dwell="3s" descent_rate="40cm/s">
    <search leg_length="4m" speed="0.7m/s" legs="12"/>
  </landing>
  <takeoff ascent_rate="0.6m/s" track_height="1.2m"/>
  <failsafe lost_timeout="5s" max_retries="2" camera_timeout="800ms"/>
</flight>)";
  FlightOptions o;
  ASSERT_TRUE(load(xml, o));
  // THEN SI values arrive where they belong
  EXPECT_NEAR(o.pad_filter.los_sigma_rad, 0.3 * M_PI / 180, 1e-12);
  EXPECT_EQ(o.pad_filter.coast_timeout_us, 1'500'000);
  EXPECT_DOUBLE_EQ(o.controller.gain_right, 0.7);
  EXPECT_NEAR(o.controller.max_tilt_rad, 8 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(o.controller.disturbance_reserve_m_s2, 0.1);
  EXPECT_DOUBLE_EQ(o.controller.max_step_m, 0.2);
  EXPECT_EQ(o.controller.feedforward_us, 400'000);
  EXPECT_DOUBLE_EQ(o.landing.h2_m, 2.5);
  EXPECT_DOUBLE_EQ(o.landing.descent_rate_m_s, 0.4);
  EXPECT_EQ(o.landing.search.legs, 12);
  EXPECT_DOUBLE_EQ(o.takeoff.track_height_m, 1.2);
  EXPECT_EQ(o.failsafe.max_retries, 2);
  EXPECT_EQ(o.failsafe.camera_timeout_us, 800'000);
}

TEST(FlightOptions, PrintLoadsBackToTheSame) {
  FlightOptions defaults;
  const std::string printed =
      config::print_xml("flight", [&defaults](config::Schema& s) { describe(s, defaults); });
  FlightOptions loaded;
  loaded.landing.h1_m = 99;  // overwritten by the load
  ASSERT_TRUE(load(printed, loaded));
  EXPECT_EQ(config::print_xml("flight", [&loaded](config::Schema& s) { describe(s, loaded); }),
            printed);
  EXPECT_DOUBLE_EQ(loaded.landing.h1_m, 5.0);
}

TEST(FlightOptions, InconsistentValuesAreRejected) {
  struct Case {
    const char* xml;
    const char* message;
  };
  const std::vector<Case> cases = {
      {R"(<flight><landing h1="2m" h2="3m"/></flight>)", "h2 must be below h1"},
      {R"(<flight><landing landed_height="1.5m" h2="1m" blind_height="0.5m"/></flight>)",
       "landed_height must be below h2"},
      {R"(<flight><controller max_step="5cm" max_speed="2m/s"/></flight>)",
       "max_speed must not exceed"},
      {R"(<flight><landing descent_rate="1.5m/s"/></flight>)",
       "must not exceed controller max_descent_rate"},
      {R"(<flight><takeoff ascent_rate="2m/s"/></flight>)", "must not exceed controller max_climb"},
      {R"(<flight><landing><search speed="3m/s"/></landing></flight>)",
       "search speed must not exceed"},
      {R"(<flight><controller max_tilt="10"/></flight>)", "unit"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.xml);
    FlightOptions o;
    const Status s = load(c.xml, o);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find(c.message), std::string::npos) << s.error().message;
    EXPECT_NE(s.error().message.find("flight.xml:1"), std::string::npos);
  }
}

TEST(FlightOptions, DecisionLogLine) {
  // GIVEN a landing just engaged, and its next tick (the pad is looked for anew from the
  // request: the engaging tick has none)
  FlightLogic logic{FlightOptions{}};
  test::World w;
  const FlightOutput engaged = test::engage_landing(logic, w);
  const FlightOutput out = test::run_ticks(logic, w, 1);
  // THEN its decision lines have the state, the setpoint, the pad and the height
  const std::string first = to_json(engaged).str();
  EXPECT_NE(first.find(R"("state":"search")"), std::string::npos) << first;
  EXPECT_NE(first.find(R"("engaged":true)"), std::string::npos);
  EXPECT_NE(first.find(R"("sp":[0,0,-5])"), std::string::npos) << first;
  EXPECT_NE(first.find(R"("pad":{"valid":false)"), std::string::npos) << first;
  const std::string line = to_json(out).str();
  EXPECT_NE(line.find(R"("pad":{"valid":true,"ne":[0,0])"), std::string::npos) << line;
  EXPECT_NE(line.find(R"("h":5)"), std::string::npos) << line;
  // AND in standby there is no setpoint
  FlightLogic idle{FlightOptions{}};
  const std::string standby = to_json(idle.step(w.input())).str();
  EXPECT_NE(standby.find(R"("state":"standby")"), std::string::npos);
  EXPECT_NE(standby.find(R"("sp":null)"), std::string::npos) << standby;
}

}  // namespace
}  // namespace vtol
