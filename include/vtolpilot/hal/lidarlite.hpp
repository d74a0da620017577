// Garmin LIDAR-Lite v3 on I2C, written from Garmin's "LIDAR Lite v3 Operation Manual and
// Technical Specifications" (the sections are named beside each fact):
// - "Specifications": 7-bit I2C address 0x62 by default; range 0 to 40 m (70 % reflective
//   target), resolution 1 cm.
// - "I2C Protocol Operation": a register is written as [register, value] in one transfer; a read
//   writes the register byte, stops, then reads in a new transfer (no repeated start). Bit 7 of
//   the register byte set makes successive bytes auto-increment the register.
// - "Obtaining Measurements from the I2C Interface": write 0x04 to register 0x00, read register
//   0x01 until bit 0 goes low, then read two bytes from 0x8f (0x0f high byte, 0x10 low byte):
//   the distance in centimetres.
// - "Control Register List" / "Detailed Control Register Definitions": ACQ_COMMAND 0x00 (0x00
//   resets the FPGA, every register back to its default; 0x03 measures without and 0x04 with
//   receiver bias correction), STATUS 0x01 (below), SIG_COUNT_VAL 0x02 (maximum acquisition
//   count, initial 0x80), ACQ_CONFIG_REG 0x04 (acquisition mode, initial 0x08), SIGNAL_STRENGTH
//   0x0e, FULL_DELAY_HIGH 0x0f / FULL_DELAY_LOW 0x10 (distance, cm), THRESHOLD_BYPASS 0x1c
//   (initial 0x00: the default detection threshold).
// - Receiver bias correction is recommended once at the start of every 100 measurements; the
//   others skip it and are faster.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/hal/i2c.hpp"
#include "vtolpilot/hal/rangefinder.hpp"

namespace vtol {

struct RangefinderOptions;

namespace lidarlite {

inline constexpr int kDefaultAddress = 0x62;
inline constexpr double kMaxRangeM = 40.0;

// Registers.
inline constexpr std::uint8_t kAcqCommand = 0x00;
inline constexpr std::uint8_t kStatus = 0x01;
inline constexpr std::uint8_t kSigCountVal = 0x02;
inline constexpr std::uint8_t kAcqConfigReg = 0x04;
inline constexpr std::uint8_t kSignalStrength = 0x0e;
inline constexpr std::uint8_t kFullDelayHigh = 0x0f;
inline constexpr std::uint8_t kFullDelayLow = 0x10;
inline constexpr std::uint8_t kThresholdBypass = 0x1c;
inline constexpr std::uint8_t kAutoIncrement = 0x80;  // register byte bit 7
// FULL_DELAY_HIGH then FULL_DELAY_LOW in one two-byte read.
inline constexpr std::uint8_t kDistanceRead = kAutoIncrement | kFullDelayHigh;  // 0x8f

// ACQ_COMMAND values.
inline constexpr std::uint8_t kCommandReset = 0x00;
inline constexpr std::uint8_t kCommandMeasure = 0x03;          // without bias correction
inline constexpr std::uint8_t kCommandMeasureWithBias = 0x04;  // with receiver bias correction

// STATUS bits.
inline constexpr std::uint8_t kStatusBusy = 0x01;            // 1: measuring
inline constexpr std::uint8_t kStatusRefOverflow = 0x02;     // reference overflow
inline constexpr std::uint8_t kStatusSignalOverflow = 0x04;  // signal overflow
inline constexpr std::uint8_t kStatusInvalidSignal = 0x08;   // no peak found: no measurement
inline constexpr std::uint8_t kStatusSecondReturn = 0x10;    // a secondary return was seen
inline constexpr std::uint8_t kStatusHealth = 0x20;          // 1: reference and receiver bias ok
inline constexpr std::uint8_t kStatusProcessError = 0x40;    // 1: system error in measurement

inline constexpr int kBiasCorrectionEvery = 100;

struct RegisterWrite {
  std::uint8_t reg = 0;
  std::uint8_t value = 0;
};

// The default ("balanced") configuration: the registers' initial values, written at open and
// after a reset so that the part runs it whatever was written before.
inline constexpr std::array<RegisterWrite, 3> kDefaultConfiguration{{
    {kSigCountVal, 0x80},
    {kAcqConfigReg, 0x08},
    {kThresholdBypass, 0x00},
}};

// The distance in centimetres from FULL_DELAY_HIGH, FULL_DELAY_LOW.
constexpr int distance_cm(std::uint8_t high, std::uint8_t low) {
  return (static_cast<int>(high) << 8) | static_cast<int>(low);
}

// The ACQ_COMMAND value of the n-th measurement since open or reset (0-based): bias correction
// on the first of every kBiasCorrectionEvery.
constexpr std::uint8_t measure_command(std::uint64_t n) {
  return n % kBiasCorrectionEvery == 0 ? kCommandMeasureWithBias : kCommandMeasure;
}

}  // namespace lidarlite

// The "lidarlite" rangefinder backend. Never sleeps: each poll does at most a few register
// transfers and returns.
// - open(): opens the transport, reads STATUS once (the part answers at the address) and writes
//   the default configuration.
// - poll(now): when no measurement is in flight and one is due (rate), writes ACQ_COMMAND; on a
//   later poll reads STATUS, and once the busy bit is clear reads the distance (0x8f) and
//   SIGNAL_STRENGTH. Measurements are stamped with the poll that started them (the acquisition
//   follows the command within milliseconds; the poll that collects it may be a tick later).
//   A finished measurement starts the next one in the same poll when it is due.
// - A distance of 0, outside min_range..max_range, or with the invalid-signal flag is an invalid
//   sample but a working part (a health success). A clear health flag or a set process-error
//   flag is a health failure and an invalid sample.
// - Busy for longer than measurement_timeout (on the polls' clock): a kTimeout failure, then
//   ACQ_COMMAND 0x00 (reset), kResetSettleUs later the default configuration again, then
//   measuring resumes (with bias correction first).
class LidarLiteRangefinder final : public Rangefinder {
 public:
  // Time the part is left alone after a reset command before it is configured again. The manual
  // gives no figure for the FPGA reload; this is a margin.
  static constexpr TimeUs kResetSettleUs = 50'000;

  LidarLiteRangefinder(std::string name, const RangefinderOptions& options,
                       I2cOpener open_transport);
  Expected<std::optional<RangeSample>> poll(TimeUs now_us) override;

  // Measurements started since open (for tests and the health line).
  std::uint64_t measurements_started() const { return started_total_; }

 protected:
  Status do_open() override;

 private:
  enum class State { kIdle, kMeasuring, kResetting };

  Status start_measurement(TimeUs now_us);
  Expected<std::optional<RangeSample>> collect(TimeUs now_us);
  Error fail(TimeUs now_us, ErrorCode code, const std::string& what);
  Status configure();
  void begin_reset(TimeUs now_us);
  std::string where() const;

  std::string bus_;
  int address_;
  TimeUs period_us_;
  double min_range_m_;
  double max_range_m_;
  TimeUs measurement_timeout_us_;
  I2cOpener open_transport_;
  std::unique_ptr<I2cTransport> transport_;

  State state_ = State::kIdle;
  bool started_any_ = false;
  TimeUs last_start_us_ = 0;       // when the latest measurement was started
  TimeUs reset_us_ = 0;            // when the reset command was written
  std::uint64_t since_reset_ = 0;  // measurements started since open or the last reset
  std::uint64_t started_total_ = 0;
};

}  // namespace vtol
