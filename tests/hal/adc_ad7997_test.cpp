#include <gtest/gtest.h>

#include <deque>
#include <vector>

#include "support/test_support.hpp"
#include "vtolpilot/hal/ad7997.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {
namespace {

using ad7997::command_byte;
using ad7997::decode_conversion;
using ad7997::encode_conversion;

TEST(Ad7997, CommandByteSelectsTheChannelInCommandMode) {
  // GIVEN the datasheet layout: C4 = 1, C3..C1 = channel, pointer P3..P0 = 0 (conversion result)
  // WHEN / THEN
  EXPECT_EQ(command_byte(0), 0x80);  // VIN1
  EXPECT_EQ(command_byte(1), 0x90);
  EXPECT_EQ(command_byte(3), 0xB0);
  EXPECT_EQ(command_byte(7), 0xF0);  // VIN8
}

TEST(Ad7997, DecodesResultBytesLaidOutAsInTheDatasheet) {
  // GIVEN hand-made result bytes: D15 alert, D14..D12 channel id, D11..D2 result, D1..D0 zero
  // 0x2A 0x94 = 0 010 1010100101 00: channel 2, 0x2A5 = 677 counts
  const auto mid = decode_conversion(0x2A, 0x94, 2);
  // 0x7F 0xFC = 0 111 1111111111 00: channel 7, full scale
  const auto full = decode_conversion(0x7F, 0xFC, 7);
  // 0x00 0x00: channel 0, zero
  const auto zero = decode_conversion(0x00, 0x00, 0);
  // 0x90 0x14 = 1 001 0000000101 00: alert, channel 1, 5 counts
  const auto alert = decode_conversion(0x90, 0x14, 1);
  // THEN
  ASSERT_TRUE(mid && full && zero && alert);
  EXPECT_EQ(mid->counts, 677);
  EXPECT_EQ(mid->channel, 2);
  EXPECT_FALSE(mid->alert);
  EXPECT_EQ(full->counts, 1023);
  EXPECT_EQ(full->channel, 7);
  EXPECT_EQ(zero->counts, 0);
  EXPECT_TRUE(alert->alert);
  EXPECT_EQ(alert->counts, 5);
}

TEST(Ad7997, IgnoresTheTwoLowBits) {
  // GIVEN the 677-count result with D1..D0 set (an AD7998's LSBs, or noise)
  const auto result = decode_conversion(0x2A, 0x97, 2);
  // THEN the 10-bit value is unchanged
  ASSERT_TRUE(result);
  EXPECT_EQ(result->counts, 677);
}

TEST(Ad7997, RejectsAResultForAnotherChannel) {
  // GIVEN channel 2's bytes
  // WHEN decoded as channel 3, or with an impossible channel
  // THEN nothing is returned
  EXPECT_FALSE(decode_conversion(0x2A, 0x94, 3));
  EXPECT_FALSE(decode_conversion(0x2A, 0x94, -1));
  EXPECT_FALSE(decode_conversion(0x2A, 0x94, 8));
}

TEST(Ad7997, EncodeMatchesTheHandMadeBytesAndRoundTrips) {
  // GIVEN the hand-made bytes above
  EXPECT_EQ(encode_conversion(677, 2, false), (std::array<std::uint8_t, 2>{0x2A, 0x94}));
  EXPECT_EQ(encode_conversion(5, 1, true), (std::array<std::uint8_t, 2>{0x90, 0x14}));
  // WHEN every channel and a spread of counts are encoded and decoded
  for (int channel = 0; channel < 8; ++channel) {
    for (int counts : {0, 1, 511, 512, 1022, 1023}) {
      const auto bytes = encode_conversion(static_cast<std::uint16_t>(counts), channel, false);
      const auto result = decode_conversion(bytes[0], bytes[1], channel);
      // THEN the value and channel come back
      ASSERT_TRUE(result);
      EXPECT_EQ(result->counts, counts);
      EXPECT_EQ(result->channel, channel);
      EXPECT_FALSE(result->alert);
    }
  }
}

// Plays back recorded register bytes and records what the driver wrote.
class ScriptedTransport final : public I2cTransport {
 public:
  struct Log {
    std::vector<std::vector<std::uint8_t>> writes;
    std::deque<std::vector<std::uint8_t>> reads;  // each entry answers one read
    int fail_after_writes = -1;                   // write number that fails, -1: never
  };
  explicit ScriptedTransport(Log& log) : log_(log) {}

  Status write(const std::uint8_t* data, std::size_t size) override {
    if (log_.fail_after_writes == static_cast<int>(log_.writes.size())) {
      return make_error(ErrorCode::kIo, "NACK");
    }
    log_.writes.emplace_back(data, data + size);
    return ok_status();
  }
  Status read(std::uint8_t* data, std::size_t size) override {
    if (log_.reads.empty()) return make_error(ErrorCode::kIo, "script exhausted");
    const std::vector<std::uint8_t> bytes = log_.reads.front();
    log_.reads.pop_front();
    if (bytes.size() != size) return make_error(ErrorCode::kIo, "script size mismatch");
    std::copy(bytes.begin(), bytes.end(), data);
    return ok_status();
  }

 private:
  Log& log_;
};

AdcOptions ad7997_options(int channel_mask) {
  AdcOptions options;
  options.type = "ad7997";
  options.bus = "/dev/i2c-test";
  options.address = 0x23;
  options.channel_mask = channel_mask;
  options.max_consecutive_failures = 2;
  return options;
}

std::unique_ptr<Ad7997Adc> make_scripted(const AdcOptions& options, ScriptedTransport::Log& log) {
  return std::make_unique<Ad7997Adc>("adc", options, [&log] {
    return Expected<std::unique_ptr<I2cTransport>>(std::make_unique<ScriptedTransport>(log));
  });
}

std::vector<std::uint8_t> bytes(std::uint8_t hi, std::uint8_t lo) {
  return {hi, lo};
}

TEST(Ad7997Adc, OpenProbesTheLowestEnabledChannel) {
  // GIVEN channels 1 and 3 enabled and a part that answers for channel 1
  ScriptedTransport::Log log;
  log.reads.push_back(bytes(0x10, 0x04));  // channel 1, 1 count
  auto adc = make_scripted(ad7997_options(0x0A), log);
  // WHEN opened
  const Status opened = adc->open(0);
  // THEN it converted channel 1 once and is open, waiting for data
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_EQ(log.writes, (std::vector<std::vector<std::uint8_t>>{{0x90}}));
  EXPECT_EQ(adc->health().status(0), DeviceStatus::kNoData);
}

TEST(Ad7997Adc, ReadConvertsEveryEnabledChannelInOrder) {
  // GIVEN channels 0, 1 and 3 enabled, and the recorded answers of a working part
  ScriptedTransport::Log log;
  log.reads.push_back(bytes(0x00, 0x00));  // probe, channel 0
  log.reads.push_back(bytes(0x06, 0x68));  // channel 0: 0x19A = 410
  log.reads.push_back(bytes(0x16, 0x3C));  // channel 1: 0x18F = 399
  log.reads.push_back(bytes(0x3F, 0xFC));  // channel 3: 1023
  auto adc = make_scripted(ad7997_options(0x0B), log);
  ASSERT_TRUE(adc->open(0));
  // WHEN read at t = 2 s
  auto sample = adc->read(2'000'000);
  // THEN it wrote one command byte per channel and decoded each answer
  ASSERT_TRUE(sample) << sample.error().message;
  EXPECT_EQ(log.writes, (std::vector<std::vector<std::uint8_t>>{{0x80}, {0x80}, {0x90}, {0xB0}}));
  EXPECT_EQ(sample->t_us, 2'000'000);
  EXPECT_EQ(sample->valid_mask, 0x0B);
  EXPECT_EQ(sample->counts[0], 410);
  EXPECT_EQ(sample->counts[1], 399);
  EXPECT_EQ(sample->counts[3], 1023);
  EXPECT_FALSE(sample->valid(2));
  EXPECT_EQ(adc->health().status(2'000'000), DeviceStatus::kOk);
}

TEST(Ad7997Adc, ChannelIdMismatchOrAlertInvalidatesOnlyThatChannel) {
  // GIVEN channels 0..2, where channel 1's answer carries channel id 2 and channel 2's the alert
  ScriptedTransport::Log log;
  log.reads.push_back(bytes(0x00, 0x00));  // probe
  log.reads.push_back(bytes(0x06, 0x68));  // channel 0: 410
  log.reads.push_back(bytes(0x26, 0x68));  // id 2 where channel 1 was asked
  log.reads.push_back(bytes(0xA6, 0x68));  // channel 2 with Alert_Flag
  auto adc = make_scripted(ad7997_options(0x07), log);
  ASSERT_TRUE(adc->open(0));
  // WHEN read
  auto sample = adc->read(1000);
  // THEN the sample keeps channel 0 only, and health records a failure naming both channels
  ASSERT_TRUE(sample);
  EXPECT_EQ(sample->valid_mask, 0x01);
  EXPECT_EQ(sample->counts[0], 410);
  EXPECT_EQ(sample->counts[1], 0);
  EXPECT_EQ(adc->health().valid_count(), 0U);
  EXPECT_EQ(adc->health().failure_count(), 1U);
  EXPECT_NE(adc->health().last_error().find("channel 1"), std::string::npos);
  EXPECT_NE(adc->health().last_error().find("channel 2: alert"), std::string::npos);
}

TEST(Ad7997Adc, BusErrorFailsTheReadAndRepeatedErrorsFailTheDevice) {
  // GIVEN a part that answers the probe, then stops acknowledging
  ScriptedTransport::Log log;
  log.reads.push_back(bytes(0x00, 0x00));
  log.fail_after_writes = 1;
  auto adc = make_scripted(ad7997_options(0x01), log);
  ASSERT_TRUE(adc->open(0));
  // WHEN read twice (max_consecutive_failures = 2)
  auto first = adc->read(1000);
  auto second = adc->read(2000);
  // THEN both reads fail with the bus error and the device is failed
  ASSERT_FALSE(first);
  EXPECT_EQ(first.error().code, ErrorCode::kIo);
  EXPECT_NE(first.error().message.find("NACK"), std::string::npos);
  ASSERT_FALSE(second);
  EXPECT_EQ(adc->health().status(2000), DeviceStatus::kFailed);
}

TEST(Ad7997Adc, OpenFailsWhenNothingAnswersOrTheWrongPartAnswers) {
  // GIVEN a bus where the probe is not acknowledged, and one answering with the wrong id
  ScriptedTransport::Log silent;
  silent.fail_after_writes = 0;
  ScriptedTransport::Log wrong;
  wrong.reads.push_back(bytes(0x50, 0x00));  // id 5 for channel 0
  auto a = make_scripted(ad7997_options(0x01), silent);
  auto b = make_scripted(ad7997_options(0x01), wrong);
  // WHEN opened
  const Status sa = a->open(0);
  const Status sb = b->open(0);
  // THEN both fail saying where they looked, and further reads refuse
  ASSERT_FALSE(sa);
  EXPECT_NE(sa.error().message.find("0x23"), std::string::npos);
  EXPECT_NE(sa.error().message.find("/dev/i2c-test"), std::string::npos);
  ASSERT_FALSE(sb);
  EXPECT_EQ(sb.error().code, ErrorCode::kProtocol);
  EXPECT_EQ(b->health().status(0), DeviceStatus::kFailed);
  EXPECT_FALSE(b->read(0));
}

TEST(Ad7997Adc, RejectsImpossibleMaskOrAddress) {
  // GIVEN no channel enabled, and an address no AD7997 has
  ScriptedTransport::Log log;
  AdcOptions bad_address = ad7997_options(0x01);
  bad_address.address = 0x48;
  auto a = make_scripted(ad7997_options(0), log);
  auto b = make_scripted(bad_address, log);
  // WHEN opened THEN both fail without touching the bus
  EXPECT_FALSE(a->open(0));
  const Status sb = b->open(0);
  ASSERT_FALSE(sb);
  EXPECT_NE(sb.error().message.find("0x48"), std::string::npos);
  EXPECT_TRUE(log.writes.empty());
}

TEST(LinuxI2c, MissingBusIsNotFound) {
  // GIVEN a bus device that does not exist
  // WHEN opened THEN the error names it
  auto transport = open_linux_i2c("/dev/i2c-vtolpilot-missing", 0x23);
  ASSERT_FALSE(transport);
  EXPECT_EQ(transport.error().code, ErrorCode::kNotFound);
  EXPECT_NE(transport.error().message.find("/dev/i2c-vtolpilot-missing"), std::string::npos);
}

TEST(LinuxI2c, RegularFileIsNotAnI2cBus) {
  // GIVEN a plain file
  test::TempDir dir;
  test::write_file(dir.file("i2c-0"), "");
  // WHEN opened as a bus THEN the i2c-dev ioctl is refused
  auto transport = open_linux_i2c(dir.file("i2c-0"), 0x23);
  ASSERT_FALSE(transport);
  EXPECT_EQ(transport.error().code, ErrorCode::kIo);
  EXPECT_NE(transport.error().message.find("not an I2C bus"), std::string::npos);
}

TEST(MakeAdc, Ad7997OnAMissingBusFailsToOpen) {
  // GIVEN the real backend configured on a bus that is not there
  AdcOptions options = ad7997_options(0x0F);
  options.bus = "/dev/i2c-vtolpilot-missing";
  SimClock clock;
  auto adc = make_adc(options, clock);
  ASSERT_TRUE(adc);
  // WHEN opened THEN it fails naming the bus and the device is failed
  const Status opened = adc.value()->open(0);
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("/dev/i2c-vtolpilot-missing"), std::string::npos);
  EXPECT_EQ(adc.value()->health().status(0), DeviceStatus::kFailed);
}

}  // namespace
}  // namespace vtol
