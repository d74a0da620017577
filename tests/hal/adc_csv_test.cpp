#include <gtest/gtest.h>

#include "support/test_support.hpp"
#include "vtolpilot/hal/adc_backends.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

using test::TempDir;
using test::write_file;

AdcOptions csv_options(const std::string& path, int channel_mask = 0xFF) {
  AdcOptions options;
  options.type = "csv";
  options.path = path;
  options.channel_mask = channel_mask;
  options.timeout_us = 500'000;
  return options;
}

std::unique_ptr<Adc> open_adc(const AdcOptions& options, const Clock& clock) {
  auto adc = make_adc(options, clock);
  EXPECT_TRUE(adc.has_value());
  if (!adc) return nullptr;
  const Status opened = adc.value()->open(0);
  EXPECT_TRUE(opened.has_value()) << (opened ? "" : opened.error().message);
  return opened ? std::move(adc.value()) : nullptr;
}

const char* kRecording =
    "t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n"
    "100000,410,399,,,,,,\n"
    "200000,411,,12,,,,,1023\n"
    "300000,0,1,2,3,4,5,6,7\n";

TEST(CsvAdc, ReturnsTheLatestRowAtOrBeforeNow) {
  // GIVEN a recording with rows at 0.1, 0.2 and 0.3 s
  TempDir dir;
  write_file(dir.file("adc.csv"), kRecording);
  SimClock clock;
  auto adc = open_adc(csv_options(dir.file("adc.csv")), clock);
  ASSERT_NE(adc, nullptr);
  // WHEN read before, exactly at, between and after the rows
  auto before = adc->read(99'999);
  auto at_first = adc->read(100'000);
  auto between = adc->read(250'000);
  auto after = adc->read(10'000'000);
  // THEN before the first row there is nothing; otherwise the row at or before now
  ASSERT_FALSE(before);
  EXPECT_EQ(before.error().code, ErrorCode::kEndOfStream);
  ASSERT_TRUE(at_first && between && after);
  EXPECT_EQ(at_first->t_us, 100'000);
  EXPECT_EQ(at_first->counts[0], 410);
  EXPECT_EQ(at_first->counts[1], 399);
  EXPECT_EQ(at_first->valid_mask, 0x03);
  EXPECT_EQ(between->t_us, 200'000);
  EXPECT_EQ(between->valid_mask, 0x85);
  EXPECT_EQ(between->counts[7], 1023);
  EXPECT_EQ(after->t_us, 300'000);
  EXPECT_EQ(after->valid_mask, 0xFF);
  for (int c = 0; c < 8; ++c) EXPECT_EQ(after->counts[static_cast<std::size_t>(c)], c);
}

TEST(CsvAdc, ReportsOnlyEnabledChannels) {
  // GIVEN a full row and only channels 0 and 2 enabled
  TempDir dir;
  write_file(dir.file("adc.csv"), kRecording);
  SimClock clock;
  auto adc = open_adc(csv_options(dir.file("adc.csv"), 0x05), clock);
  ASSERT_NE(adc, nullptr);
  // WHEN read
  auto sample = adc->read(300'000);
  // THEN the other channels are invalid and zero, as the real part would leave them
  ASSERT_TRUE(sample);
  EXPECT_EQ(sample->valid_mask, 0x05);
  EXPECT_EQ(sample->counts[2], 2);
  EXPECT_EQ(sample->counts[1], 0);
}

TEST(CsvAdc, HealthFollowsNewRowsAndTimesOutWhenTheRecordingEnds) {
  // GIVEN channels 0 and 1 enabled (the first row has both, the second lacks channel 1)
  TempDir dir;
  write_file(dir.file("adc.csv"), kRecording);
  SimClock clock;
  auto adc = open_adc(csv_options(dir.file("adc.csv"), 0x03), clock);
  ASSERT_NE(adc, nullptr);
  // WHEN the first row is read three times
  ASSERT_TRUE(adc->read(100'000));
  ASSERT_TRUE(adc->read(120'000));
  ASSERT_TRUE(adc->read(140'000));
  // THEN it counts as one success
  EXPECT_EQ(adc->health().valid_count(), 1U);
  EXPECT_EQ(adc->health().status(140'000), DeviceStatus::kOk);
  // WHEN the row lacking channel 1 is reached
  auto partial = adc->read(200'000);
  // THEN it is delivered but counts as a failure
  ASSERT_TRUE(partial);
  EXPECT_EQ(partial->valid_mask, 0x01);
  EXPECT_EQ(adc->health().failure_count(), 1U);
  // WHEN the last row is reached and then time runs on past the timeout
  ASSERT_TRUE(adc->read(300'000));
  ASSERT_TRUE(adc->read(900'000));
  // THEN the stale recording is reported as a timeout, like a silent device
  EXPECT_EQ(adc->health().valid_count(), 2U);
  EXPECT_EQ(adc->health().status(900'000), DeviceStatus::kTimeout);
}

TEST(CsvAdc, AcceptsCrLfLineEnds) {
  // GIVEN a CSV with Windows line ends
  TempDir dir;
  write_file(dir.file("adc.csv"), "t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\r\n5,1,,,,,,,9\r\n");
  SimClock clock;
  auto adc = open_adc(csv_options(dir.file("adc.csv")), clock);
  ASSERT_NE(adc, nullptr);
  // WHEN read THEN the last field is parsed without the '\r'
  auto sample = adc->read(5);
  ASSERT_TRUE(sample);
  EXPECT_EQ(sample->counts[7], 9);
  EXPECT_EQ(sample->valid_mask, 0x81);
}

struct BadCsvCase {
  const char* csv;
  const char* expected_in_message;
};

class CsvAdcBadFile : public ::testing::TestWithParam<BadCsvCase> {};

TEST_P(CsvAdcBadFile, FailsToOpenSayingWhere) {
  // GIVEN a malformed recording
  TempDir dir;
  write_file(dir.file("adc.csv"), GetParam().csv);
  SimClock clock;
  auto adc = make_adc(csv_options(dir.file("adc.csv")), clock);
  ASSERT_TRUE(adc);
  // WHEN opened
  const Status opened = adc.value()->open(0);
  // THEN it fails naming the file and the problem
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(opened.error().message.find("adc.csv"), std::string::npos);
  EXPECT_NE(opened.error().message.find(GetParam().expected_in_message), std::string::npos)
      << opened.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CsvAdcBadFile,
    ::testing::Values(BadCsvCase{"", "empty"},
                      BadCsvCase{"t_us,ch0,ch1,ch2,ch3\n1,2,3,4,5\n", ":1: "},
                      BadCsvCase{"t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n1,2,3\n", ":2: expected 9"},
                      BadCsvCase{"t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n1,1024,,,,,,,\n", "ch0"},
                      BadCsvCase{"t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n1,,-1,,,,,,\n", "ch1"},
                      BadCsvCase{"t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n1,,,x,,,,,\n", "ch2"},
                      BadCsvCase{"t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n1.5,,,,,,,,\n", "t_us"},
                      BadCsvCase{"t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n2,,,,,,,,\n2,,,,,,,,\n",
                                 ":3: "}));

TEST(CsvAdc, MissingFileFailsToOpen) {
  // GIVEN a path with no file
  TempDir dir;
  SimClock clock;
  auto adc = make_adc(csv_options(dir.file("none.csv")), clock);
  ASSERT_TRUE(adc);
  // WHEN opened THEN kNotFound naming it
  const Status opened = adc.value()->open(0);
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kNotFound);
  EXPECT_NE(opened.error().message.find("none.csv"), std::string::npos);
}

TEST(AdcCsvFormat, RowsFormatAsTheReaderParsesThem) {
  // GIVEN a sample with channels 0, 3 and 7 valid
  AdcSample sample;
  sample.t_us = 1'500'000;
  sample.counts = {410, 99, 0, 1023, 0, 0, 0, 7};
  sample.valid_mask = 0x89;
  // WHEN formatted
  const std::string row = format_adc_csv_row(sample);
  // THEN invalid channels are empty fields, and parsing gives the sample back
  EXPECT_EQ(row, "1500000,410,,,1023,,,,7\n");
  auto parsed = parse_adc_csv(std::string(kAdcCsvHeader) + "\n" + row, "mem");
  ASSERT_TRUE(parsed);
  ASSERT_EQ(parsed->size(), 1U);
  EXPECT_EQ(parsed->front().valid_mask, 0x89);
  EXPECT_EQ(parsed->front().counts[3], 1023);
  EXPECT_EQ(parsed->front().counts[1], 0);
}

}  // namespace
}  // namespace vtol
