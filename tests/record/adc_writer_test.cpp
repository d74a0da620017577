#include <gtest/gtest.h>

#include "support/test_support.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/record/adc_writer.hpp"

namespace vtol {
namespace {

using test::read_file;
using test::TempDir;

AdcSample sample_at(TimeUs t_us, std::uint8_t valid_mask, std::uint16_t base) {
  AdcSample sample;
  sample.t_us = t_us;
  sample.valid_mask = valid_mask;
  for (int c = 0; c < kAdcMaxChannels; ++c) {
    if (sample.valid(c)) sample.counts[static_cast<std::size_t>(c)] = base + c;
  }
  return sample;
}

TEST(AdcWriter, RoundTripsThroughTheCsvAdc) {
  // GIVEN samples with different valid channels written to flight/adc.csv
  TempDir dir;
  const std::vector<AdcSample> samples = {sample_at(50'000, 0x0F, 400), sample_at(100'000, 0x0B, 0),
                                          sample_at(150'000, 0xFF, 1015)};
  {
    auto writer = AdcWriter::open(dir.file("flight/adc.csv"));
    ASSERT_TRUE(writer) << writer.error().message;
    for (const AdcSample& s : samples) ASSERT_TRUE(writer->write(s));
  }
  // WHEN replayed with every channel enabled
  AdcOptions options;
  options.type = "csv";
  options.path = dir.file("flight/adc.csv");
  options.channel_mask = 0xFF;
  SimClock clock;
  auto adc = make_adc(options, clock);
  ASSERT_TRUE(adc);
  ASSERT_TRUE(adc.value()->open(0));
  // THEN each sample comes back exactly at its time
  for (const AdcSample& original : samples) {
    auto back = adc.value()->read(original.t_us);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->t_us, original.t_us);
    EXPECT_EQ(back->valid_mask, original.valid_mask);
    EXPECT_EQ(back->counts, original.counts);
  }
}

TEST(AdcWriter, WritesTheDocumentedFormat) {
  // GIVEN two samples
  TempDir dir;
  {
    auto writer = AdcWriter::open(dir.file("adc.csv"));
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->write(sample_at(1'000, 0x03, 410)));
    ASSERT_TRUE(writer->write(sample_at(2'000, 0x80, 0)));
  }
  // THEN the file is the header and one row per sample, invalid channels empty
  EXPECT_EQ(read_file(dir.file("adc.csv")),
            "t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n"
            "1000,410,411,,,,,,\n"
            "2000,,,,,,,,7\n");
}

TEST(AdcWriter, RowsReachTheDiskAtLeastOncePerSecondOfSampleTime) {
  // GIVEN samples at 0, 0.5 and 1.0 s, without an explicit flush
  TempDir dir;
  auto writer = AdcWriter::open(dir.file("adc.csv"));
  ASSERT_TRUE(writer);
  ASSERT_TRUE(writer->write(sample_at(0, 0x01, 1)));
  ASSERT_TRUE(writer->write(sample_at(500'000, 0x01, 2)));
  ASSERT_TRUE(writer->write(sample_at(1'000'000, 0x01, 3)));
  // WHEN the file is read while the writer is still open
  const std::string text = read_file(dir.file("adc.csv"));
  // THEN all three rows are there
  EXPECT_EQ(text,
            "t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n0,1,,,,,,,\n500000,2,,,,,,,\n"
            "1000000,3,,,,,,,\n");
}

TEST(AdcWriter, RefusesSamplesThatWouldNotReplay) {
  // GIVEN a writer with a sample at 1 s
  TempDir dir;
  auto writer = AdcWriter::open(dir.file("adc.csv"));
  ASSERT_TRUE(writer);
  ASSERT_TRUE(writer->write(sample_at(1'000'000, 0x01, 5)));
  AdcSample too_big = sample_at(3'000'000, 0x01, 0);
  too_big.counts[0] = 1024;
  // WHEN the same time again, or an 11-bit count, is written
  // THEN both are refused
  EXPECT_FALSE(writer->write(sample_at(1'000'000, 0x01, 6)));
  EXPECT_FALSE(writer->write(too_big));
  ASSERT_TRUE(writer->flush());
  EXPECT_EQ(read_file(dir.file("adc.csv")),
            "t_us,ch0,ch1,ch2,ch3,ch4,ch5,ch6,ch7\n1000000,5,,,,,,,\n");
}

TEST(AdcWriter, DoesNotOverwriteAFile) {
  // GIVEN an existing file
  TempDir dir;
  test::write_file(dir.file("adc.csv"), "precious");
  // WHEN a writer is opened on it THEN it is refused and the file kept
  auto writer = AdcWriter::open(dir.file("adc.csv"));
  ASSERT_FALSE(writer);
  EXPECT_EQ(read_file(dir.file("adc.csv")), "precious");
}

}  // namespace
}  // namespace vtol
