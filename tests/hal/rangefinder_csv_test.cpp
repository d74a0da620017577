#include <gtest/gtest.h>

#include "support/test_support.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/rangefinder_backends.hpp"

namespace vtol {
namespace {

using test::TempDir;
using test::write_file;

RangefinderOptions csv_options(const std::string& path) {
  RangefinderOptions options;
  options.type = "csv";
  options.path = path;
  options.rate_hz = 50.0;
  options.timeout_us = 500'000;
  return options;
}

std::unique_ptr<Rangefinder> open_rangefinder(const RangefinderOptions& options) {
  SimClock clock;
  auto made = make_rangefinder(options, clock);
  EXPECT_TRUE(made.has_value());
  if (!made || !made.value()) return nullptr;
  const Status opened = made.value()->open(0);
  EXPECT_TRUE(opened.has_value()) << (opened ? "" : opened.error().message);
  return opened ? std::move(made.value()) : nullptr;
}

const char* kRecording =
    "t_us,distance_m,valid,signal_strength\n"
    "100000,3.120,1,90\n"
    "120000,0.000,0,0\n"
    "140000,3.080,1,87\n"
    "160000,41.500,1,12\n";

TEST(RangefinderCsv, ParsesEveryRowInOrder) {
  // GIVEN a recording of four measurements
  // WHEN parsed
  auto rows = parse_rangefinder_csv(kRecording, "rangefinder.csv");
  // THEN each row's fields land in a sample, in file order
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->size(), 4U);
  EXPECT_EQ((*rows)[0].t_us, 100'000);
  EXPECT_DOUBLE_EQ((*rows)[0].distance_m, 3.12);
  EXPECT_TRUE((*rows)[0].valid);
  EXPECT_EQ((*rows)[0].signal_strength, 90);
  EXPECT_FALSE((*rows)[1].valid);
  EXPECT_EQ((*rows)[3].t_us, 160'000);
}

TEST(RangefinderCsv, FormattedRowsParseBack) {
  // GIVEN samples, valid and not
  RangeSample a;
  a.t_us = 5'000'000;
  a.distance_m = 12.345;
  a.valid = true;
  a.signal_strength = 255;
  RangeSample b;
  b.t_us = 5'020'000;
  // WHEN formatted under the header and parsed
  const std::string text = std::string(kRangefinderCsvHeader) + "\n" +
                           format_rangefinder_csv_row(a) + format_rangefinder_csv_row(b);
  auto rows = parse_rangefinder_csv(text, "x.csv");
  // THEN the same samples come back
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->size(), 2U);
  EXPECT_EQ(format_rangefinder_csv_row(a), "5000000,12.345,1,255\n");
  EXPECT_DOUBLE_EQ((*rows)[0].distance_m, 12.345);
  EXPECT_TRUE((*rows)[0].valid);
  EXPECT_EQ((*rows)[0].signal_strength, 255);
  EXPECT_EQ((*rows)[1].t_us, 5'020'000);
  EXPECT_FALSE((*rows)[1].valid);
}

TEST(RangefinderCsv, AHugeDistanceIsWrittenWhole) {
  // GIVEN a sample at a distance the parser accepts with 39 digits (found by
  // rangefinder_csv_fuzz: the row's 32-byte buffer cut it, and it read back as another number)
  auto rows = parse_rangefinder_csv(
      std::string(kRangefinderCsvHeader) + "\n1,300092233720368547758073720368547758070,1,12\n",
      "rf.csv");
  ASSERT_TRUE(rows) << rows.error().message;
  // WHEN formatted and parsed again
  const std::string row = format_rangefinder_csv_row((*rows)[0]);
  auto again = parse_rangefinder_csv(std::string(kRangefinderCsvHeader) + "\n" + row, "rf.csv");
  // THEN the whole number is written, and the same distance comes back
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(row.size(), std::string("1,300092233720368547758073720368547758070.000,1,12\n").size());
  EXPECT_DOUBLE_EQ((*again)[0].distance_m, (*rows)[0].distance_m);
  // AND the largest double too (309 digits before the point)
  RangeSample largest;
  largest.distance_m = 1.7976931348623157e308;
  auto back = parse_rangefinder_csv(
      std::string(kRangefinderCsvHeader) + "\n" + format_rangefinder_csv_row(largest), "rf.csv");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_DOUBLE_EQ((*back)[0].distance_m, largest.distance_m);
}

TEST(RangefinderCsv, MalformedRowsAreRejectedWithTheirLine) {
  // GIVEN files that each break one rule on line 3
  const std::string head = "t_us,distance_m,valid,signal_strength\n100000,3.1,1,90\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"200000,3.1,1\n", "expected 4 fields"}, {"2e5,3.1,1,90\n", "t_us"},
      {"200000,abc,1,90\n", "distance_m"},     {"200000,-0.5,1,90\n", "distance_m"},
      {"200000,nan,1,90\n", "distance_m"},     {"200000,3.1,yes,90\n", "valid"},
      {"200000,3.1,2,90\n", "valid"},          {"200000,3.1,1,256\n", "signal_strength"},
      {"200000,3.1,1,\n", "signal_strength"},  {"100000,3.1,1,90\n", "does not increase"},
  };
  for (const auto& [row, what] : cases) {
    // WHEN parsed
    auto rows = parse_rangefinder_csv(head + row, "rf.csv");
    // THEN the error names the file, line 3 and the field
    ASSERT_FALSE(rows) << row;
    EXPECT_EQ(rows.error().code, ErrorCode::kInvalidArgument);
    EXPECT_NE(rows.error().message.find("rf.csv:3:"), std::string::npos) << rows.error().message;
    EXPECT_NE(rows.error().message.find(what), std::string::npos) << rows.error().message;
  }
  // AND a wrong header is line 1
  auto bad_header = parse_rangefinder_csv("t_us,distance\n1,2\n", "rf.csv");
  ASSERT_FALSE(bad_header);
  EXPECT_NE(bad_header.error().message.find("rf.csv:1:"), std::string::npos);
}

TEST(CsvRangefinder, ReplaysEachRowOnceInOrder) {
  // GIVEN the recording replayed
  TempDir dir;
  write_file(dir.file("rangefinder.csv"), kRecording);
  auto rf = open_rangefinder(csv_options(dir.file("rangefinder.csv")));
  ASSERT_NE(rf, nullptr);
  // WHEN polled before, at, just after and between the rows
  auto before = rf->poll(99'999);
  auto first = rf->poll(100'000);
  auto again = rf->poll(110'000);
  auto second = rf->poll(120'000);
  auto third = rf->poll(145'000);
  // THEN nothing before the first row, each row once, in order
  ASSERT_TRUE(before && first && again && second && third);
  EXPECT_FALSE(before->has_value());
  ASSERT_TRUE(first->has_value());
  EXPECT_EQ(first->value().t_us, 100'000);
  EXPECT_DOUBLE_EQ(first->value().distance_m, 3.12);
  EXPECT_TRUE(first->value().valid);
  EXPECT_FALSE(again->has_value());
  ASSERT_TRUE(second->has_value());
  EXPECT_EQ(second->value().t_us, 120'000);
  EXPECT_FALSE(second->value().valid);
  ASSERT_TRUE(third->has_value());
  EXPECT_EQ(third->value().t_us, 140'000);
  EXPECT_EQ(rf->health().status(145'000), DeviceStatus::kOk);
}

TEST(CsvRangefinder, APollAfterSeveralRowsGivesTheLatest) {
  // GIVEN the recording, polled once after three rows have passed
  TempDir dir;
  write_file(dir.file("rangefinder.csv"), kRecording);
  auto rf = open_rangefinder(csv_options(dir.file("rangefinder.csv")));
  ASSERT_NE(rf, nullptr);
  // WHEN polled at 0.15 s
  auto got = rf->poll(150'000);
  // THEN the row at 0.14 s comes, the older ones are passed over
  ASSERT_TRUE(got && got->has_value());
  EXPECT_EQ(got->value().t_us, 140'000);
  EXPECT_EQ(rf->health().valid_count(), 1U);
}

TEST(CsvRangefinder, AppliesTheConfiguredRangeToRecordedValidRows) {
  // GIVEN the row at 41.5 m recorded valid, replayed with the 40 m maximum
  TempDir dir;
  write_file(dir.file("rangefinder.csv"), kRecording);
  RangefinderOptions options = csv_options(dir.file("rangefinder.csv"));
  options.max_range_m = 40.0;
  auto rf = open_rangefinder(options);
  ASSERT_NE(rf, nullptr);
  // WHEN reached
  auto got = rf->poll(160'000);
  // THEN it is invalid with its recorded distance
  ASSERT_TRUE(got && got->has_value());
  EXPECT_FALSE(got->value().valid);
  EXPECT_DOUBLE_EQ(got->value().distance_m, 41.5);
}

TEST(CsvRangefinder, EndsOnePeriodAfterTheLastRowAndThenTimesOut) {
  // GIVEN the recording at 50 Hz (20 ms period), read to its end
  TempDir dir;
  write_file(dir.file("rangefinder.csv"), kRecording);
  auto rf = open_rangefinder(csv_options(dir.file("rangefinder.csv")));
  ASSERT_NE(rf, nullptr);
  ASSERT_TRUE(rf->poll(160'000));
  // THEN it has ended after 0.18 s, not before, and nothing new comes
  EXPECT_FALSE(rf->recording_ended(180'000));
  EXPECT_TRUE(rf->recording_ended(180'001));
  auto later = rf->poll(200'000);
  ASSERT_TRUE(later);
  EXPECT_FALSE(later->has_value());
  // AND with no row for longer than the timeout the device is unhealthy
  EXPECT_EQ(rf->health().status(660'001), DeviceStatus::kTimeout);
}

TEST(CsvRangefinder, OpenFailsOnAMissingOrMalformedFile) {
  // GIVEN no file, and a file with a bad row
  TempDir dir;
  write_file(dir.file("bad.csv"), "t_us,distance_m,valid,signal_strength\n1,x,1,0\n");
  SimClock clock;
  auto missing = make_rangefinder(csv_options(dir.file("missing.csv")), clock);
  auto bad = make_rangefinder(csv_options(dir.file("bad.csv")), clock);
  ASSERT_TRUE(missing && bad);
  // WHEN opened
  const Status m = missing.value()->open(0);
  const Status b = bad.value()->open(0);
  // THEN both fail, the malformed one at its line, and polls refuse
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::kNotFound);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("bad.csv:2:"), std::string::npos) << b.error().message;
  EXPECT_EQ(bad.value()->health().status(0), DeviceStatus::kFailed);
  EXPECT_FALSE(bad.value()->poll(0));
}

}  // namespace
}  // namespace vtol
