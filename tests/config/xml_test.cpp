// The XML loader: every malformed input gives an error naming the file, the line and the
// element or attribute; good input loads with units converted to SI.
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_support.hpp"
#include "vtolpilot/config/xml.hpp"
#include "vtolpilot/sim/sim_config.hpp"

namespace vtol {
namespace {

Status load_text(const std::string& xml, SimConfig& config) {
  return config::load_xml_text(xml, "test.xml", "/base", kConfigRoot,
                               [&config](config::Schema& s) { describe(s, config); });
}

std::string error_of(const std::string& xml) {
  SimConfig config;
  Status status = load_text(xml, config);
  return status ? std::string("(no error)") : status.error().message;
}

TEST(ConfigXml, LoadsUnitsIntoSi) {
  // GIVEN lengths, angles, durations and frequencies with their units
  const std::string xml = R"(<vtolpilot>
  <camera type="images" path="frames" rate="15Hz" timeout="250ms">
    <lens k="190px/rad" fov="170deg"/>
    <mount z="5cm"/>
  </camera>
  <sonars min_range="25cm" max_range="6.5m"/>
</vtolpilot>)";
  // WHEN it is loaded
  SimConfig c;
  ASSERT_TRUE(load_text(xml, c));
  // THEN every value is in SI and relative paths resolve against the file's folder
  EXPECT_EQ(c.camera.type, "images");
  EXPECT_EQ(c.camera.path, "/base/frames");
  EXPECT_DOUBLE_EQ(c.camera.rate_hz, 15.0);
  EXPECT_EQ(c.camera.timeout_us, 250'000);
  EXPECT_DOUBLE_EQ(c.lens.k_px_per_rad, 190.0);
  EXPECT_NEAR(c.lens.fov_rad, 170.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.mount.z_m, 0.05);
  EXPECT_DOUBLE_EQ(c.sonars.min_range_m, 0.25);
  EXPECT_DOUBLE_EQ(c.sonars.max_range_m, 6.5);
  // AND what was not given keeps its documented default
  EXPECT_EQ(c.camera.width_px, 640);
  EXPECT_EQ(c.mavlink.component_id, 191);
}

TEST(ConfigXml, MissingFileIsNamed) {
  // GIVEN a path with no file WHEN loaded THEN the error names it
  Expected<SimConfig> c = load_config("/nonexistent/vtolpilot.xml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("/nonexistent/vtolpilot.xml"), std::string::npos);
}

TEST(ConfigXml, MalformedXmlNamesTheLine) {
  // GIVEN an unclosed element on line 3
  const std::string e = error_of("<vtolpilot>\n  <camera type=\"v4l2\">\n  <adc/>\n</vtolpilot>");
  // THEN the error says malformed XML with the file and a line
  EXPECT_NE(e.find("test.xml:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed XML"), std::string::npos) << e;
}

TEST(ConfigXml, WrongRootElement) {
  EXPECT_NE(error_of("<autopilot/>").find("test.xml:1: the root element must be <vtolpilot>"),
            std::string::npos);
}

TEST(ConfigXml, UnknownElementIsAnError) {
  // GIVEN a typo in an element name on line 2
  const std::string e = error_of("<vtolpilot>\n  <camer type=\"v4l2\"/>\n</vtolpilot>");
  // THEN it is reported at line 2 with the known names
  EXPECT_NE(e.find("test.xml:2: unknown element <camer> inside <vtolpilot>"), std::string::npos)
      << e;
  EXPECT_NE(e.find("camera"), std::string::npos) << e;
}

TEST(ConfigXml, UnknownAttributeIsAnError) {
  const std::string e = error_of("<vtolpilot>\n\n  <adc rat=\"20Hz\"/>\n</vtolpilot>");
  EXPECT_NE(e.find("test.xml:3: <adc> has unknown attribute 'rat'"), std::string::npos) << e;
}

TEST(ConfigXml, OutOfRangeValue) {
  const std::string e = error_of("<vtolpilot>\n  <mavlink system_id=\"300\"/>\n</vtolpilot>");
  EXPECT_NE(e.find("test.xml:2: <mavlink> attribute 'system_id': \"300\" is out of range [1, 255]"),
            std::string::npos)
      << e;
}

TEST(ConfigXml, WrongUnitIsAnError) {
  // GIVEN a length given in seconds
  const std::string e = error_of("<vtolpilot>\n  <sonars min_range=\"20s\"/>\n</vtolpilot>");
  EXPECT_NE(e.find("test.xml:2: <sonars> attribute 'min_range': wrong unit 's'"), std::string::npos)
      << e;
}

TEST(ConfigXml, MissingUnitIsAnError) {
  // GIVEN a bare number where a length is expected: 20 could be cm or m, so it is refused
  const std::string e = error_of("<vtolpilot><sonars min_range=\"20\"/></vtolpilot>");
  EXPECT_NE(e.find("needs a unit (m, cm, mm)"), std::string::npos) << e;
}

TEST(ConfigXml, NotANumber) {
  EXPECT_NE(
      error_of("<vtolpilot><mavlink system_id=\"one\"/></vtolpilot>").find("expected an integer"),
      std::string::npos);
  EXPECT_NE(error_of("<vtolpilot><loop clock=\"wall\"/></vtolpilot>")
                .find("is not one of: monotonic, replay"),
            std::string::npos);
  EXPECT_NE(error_of("<vtolpilot><status_light active_low=\"yes\"/></vtolpilot>")
                .find("expected true or false"),
            std::string::npos);
}

TEST(ConfigXml, EveryErrorIsReported) {
  // GIVEN three mistakes on three lines WHEN loaded THEN three lines of errors
  const std::string e = error_of(
      "<vtolpilot>\n  <adc rat=\"1Hz\"/>\n  <mavlink system_id=\"0\"/>\n  <loop "
      "clock=\"x\"/>\n</vtolpilot>");
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 2) << e;
  EXPECT_NE(e.find(":2:"), std::string::npos);
  EXPECT_NE(e.find(":3:"), std::string::npos);
  EXPECT_NE(e.find(":4:"), std::string::npos);
}

TEST(ConfigXml, DuplicateSingleElement) {
  const std::string e = error_of("<vtolpilot>\n  <adc/>\n  <adc/>\n</vtolpilot>");
  EXPECT_NE(e.find("test.xml:3: <adc> may appear only once"), std::string::npos) << e;
}

TEST(ConfigXml, CrossFieldRules) {
  // GIVEN min above max WHEN loaded THEN the rule is reported at the element
  EXPECT_NE(error_of("<vtolpilot>\n<sonars min_range=\"5m\" max_range=\"1m\"/></vtolpilot>")
                .find("test.xml:2: <sonars>: min_range must be below max_range"),
            std::string::npos);
  // GIVEN two sonars on one channel
  EXPECT_NE(
      error_of(
          "<vtolpilot><sonars><sonar name=\"a\" channel=\"1\"/><sonar name=\"b\" channel=\"1\"/>"
          "</sonars></vtolpilot>")
          .find("share ADC channel 1"),
      std::string::npos);
  // GIVEN a sonar on a channel the ADC does not convert
  EXPECT_NE(error_of("<vtolpilot><adc channel_mask=\"0x03\"/></vtolpilot>").find("does not enable"),
            std::string::npos);
}

TEST(ConfigXml, ListReplacesDefaults) {
  // GIVEN two sonar legs WHEN loaded THEN exactly those two replace the four defaults
  SimConfig c;
  ASSERT_TRUE(
      load_text("<vtolpilot><sonars><sonar name=\"l\" channel=\"0\" x=\"10cm\"/>"
                "<sonar name=\"r\" channel=\"2\"/></sonars></vtolpilot>",
                c));
  ASSERT_EQ(c.sonars.legs.size(), 2u);
  EXPECT_EQ(c.sonars.legs[0].name, "l");
  EXPECT_DOUBLE_EQ(c.sonars.legs[0].x_m, 0.1);
  EXPECT_EQ(c.sonars.legs[1].channel, 2);
}

TEST(ConfigXml, PrintedConfigLoadsBackIdentically) {
  // GIVEN a configuration with non-default values
  SimConfig original;
  ASSERT_TRUE(
      load_text("<vtolpilot><camera rate=\"12.5Hz\"><lens fov=\"160deg\"/></camera>"
                "<adc address=\"0x21\"/><mavlink link_timeout=\"1500ms\"/></vtolpilot>",
                original));
  // WHEN printed and loaded again
  const std::string printed = print_config(original);
  SimConfig reloaded;
  ASSERT_TRUE(load_text(printed, reloaded)) << printed;
  // THEN the print is a fixed point: printing the reloaded one gives the same bytes
  EXPECT_EQ(print_config(reloaded), printed);
  EXPECT_EQ(reloaded.adc.address, 0x21);
  EXPECT_EQ(reloaded.mavlink.link_timeout_us, 1'500'000);
  EXPECT_NEAR(reloaded.lens.fov_rad, original.lens.fov_rad, 1e-9);
}

TEST(ConfigXml, QuantityFormats) {
  EXPECT_EQ(config::format_duration(1'500'000), "1500ms");
  EXPECT_EQ(config::format_duration(2'000'000), "2s");
  EXPECT_EQ(config::format_duration(250), "250us");
  EXPECT_EQ(config::format_quantity(M_PI / 2, config::Dimension::kAngle), "90deg");
  EXPECT_DOUBLE_EQ(*config::parse_quantity("150 cm", config::Dimension::kLength), 1.5);
  EXPECT_FALSE(config::parse_quantity("m", config::Dimension::kLength));
}

TEST(ConfigDocs, ReferenceInDocsMatchesTheLoader) {
  // GIVEN docs/configuration.md WHEN compared with what the loader accepts THEN they agree:
  // the generated block must be regenerated whenever an option changes.
  const std::string doc = test::read_file(test::source_dir() + "/docs/configuration.md");
  const std::string begin = "<!-- BEGIN REFERENCE (vtolpilot config --reference) -->\n";
  const std::string end = "<!-- END REFERENCE -->";
  const auto b = doc.find(begin);
  const auto e = doc.find(end);
  ASSERT_NE(b, std::string::npos) << "docs/configuration.md lacks the reference markers";
  ASSERT_NE(e, std::string::npos);
  EXPECT_EQ(doc.substr(b + begin.size(), e - b - begin.size()), config_reference_markdown())
      << "run: build/vtolpilot config --reference, and paste it into docs/configuration.md";
}

TEST(ConfigFiles, ShippedConfigsLoad) {
  // GIVEN every configuration in config/ WHEN loaded THEN none has an error
  for (const char* name :
       {"pandaboard.xml", "px4-sitl.xml", "replay.xml", "synth.xml", "sim.xml"}) {
    Expected<SimConfig> c = load_config(test::source_dir() + "/config/" + name);
    EXPECT_TRUE(c) << name << ": " << (c ? "" : c.error().message);
  }
}

TEST(ConfigFiles, PandaboardDescribesTheSourceCamera) {
  Expected<SimConfig> c = load_config(test::source_dir() + "/config/pandaboard.xml");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->camera.type, "v4l2");
  EXPECT_EQ(c->camera.width_px, 640);
  EXPECT_EQ(c->camera.height_px, 480);
  EXPECT_EQ(c->lens.model, "equidistant");
  EXPECT_DOUBLE_EQ(c->lens.k_px_per_rad, 203.0);
  EXPECT_DOUBLE_EQ(c->lens.cx_px, 320.0);
  EXPECT_DOUBLE_EQ(c->lens.cy_px, 240.0);
  EXPECT_EQ(c->adc.type, "ad7997");
  EXPECT_EQ(c->serial.type, "serial");
}

TEST(ConfigFiles, Px4SitlTalksToTheOffboardLinkOfInstanceZero) {
  // GIVEN the PX4 SITL config WHEN loaded THEN its link is PX4's offboard UDP pair
  Expected<SimConfig> c = load_config(test::source_dir() + "/config/px4-sitl.xml");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->serial.type, "udp");
  EXPECT_EQ(c->serial.local_port, 14540);
  EXPECT_EQ(c->serial.remote_address, "127.0.0.1");
  EXPECT_EQ(c->serial.remote_port, 14580);
  EXPECT_EQ(c->mavlink.fc_system_id, 1);
}

}  // namespace
}  // namespace vtol
