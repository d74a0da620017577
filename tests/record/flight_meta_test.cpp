// flight.xml: the metadata written by the recorder reads back; malformed files are refused with
// the file named; names the writer could not give back are refused (found by flight_meta_fuzz).
#include <gtest/gtest.h>

#include "support/test_support.hpp"
#include "vtolpilot/record/flight_dir.hpp"

namespace vtol {
namespace {

using test::TempDir;

TEST(FlightMeta, WrittenMetadataReadsBack) {
  // GIVEN metadata with a negative clock offset and an '&' in the producer
  TempDir dir;
  FlightMeta meta;
  meta.epoch_offset_us = -1'700'000'000'000'000;
  meta.producer = "vtolpilot 0.1.0 & co";
  meta.source = "sim";
  // WHEN written to a flight directory and read again
  ASSERT_TRUE(write_flight_meta(dir.path(), meta));
  const Expected<FlightMeta> back = read_flight_meta(dir.path());
  // THEN every field comes back
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->format_version, kFlightFormatVersion);
  EXPECT_EQ(back->epoch_offset_us, meta.epoch_offset_us);
  EXPECT_EQ(back->producer, meta.producer);
  EXPECT_EQ(back->source, meta.source);
  // AND the file is the formatter's text
  EXPECT_EQ(test::read_file(dir.file("flight.xml")), format_flight_meta(meta));
}

TEST(FlightMeta, MalformedOrMissingIsRefusedNamingTheFile) {
  // GIVEN texts that are no flight.xml WHEN parsed THEN the error names the file
  for (const char* text :
       {"", "<flight", "<other format_version=\"1\" epoch_offset_us=\"0\"/>",
        "<flight format_version=\"1\"/>", "<flight format_version=\"2\" epoch_offset_us=\"0\"/>"}) {
    const Expected<FlightMeta> meta = parse_flight_meta(text, "f/flight.xml");
    ASSERT_FALSE(meta) << text;
    EXPECT_EQ(meta.error().message.rfind("f/flight.xml: ", 0), 0U) << meta.error().message;
  }
  // AND a directory without one is "not a flight directory"
  TempDir dir;
  const Expected<FlightMeta> missing = read_flight_meta(dir.path());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("not a flight directory"), std::string::npos);
}

TEST(FlightMeta, AControlCharacterInANameIsRefused) {
  // GIVEN a producer with a carriage return as an entity (found by flight_meta_fuzz: it parsed,
  // but the writer's raw '\r' reads back as '\n', so the metadata did not survive a rewrite)
  const Expected<FlightMeta> meta = parse_flight_meta(
      "<flight format_version=\"1\" epoch_offset_us=\"0\" producer=\"a&#13;b\" source=\"sim\"/>",
      "flight.xml");
  // WHEN parsed THEN it is refused, saying why
  ASSERT_FALSE(meta);
  EXPECT_EQ(meta.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(meta.error().message.find("control characters"), std::string::npos);
}

}  // namespace
}  // namespace vtol
