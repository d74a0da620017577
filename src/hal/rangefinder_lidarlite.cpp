// The "lidarlite" rangefinder backend: a Garmin LIDAR-Lite v3 over the shared I2C transport (see
// hal/lidarlite.hpp for the manual's facts it relies on).
#include "vtolpilot/hal/lidarlite.hpp"

#include "vtolpilot/hal/backends.hpp"

namespace vtol {

LidarLiteRangefinder::LidarLiteRangefinder(std::string name, const RangefinderOptions& options,
                                           I2cOpener open_transport)
    : Rangefinder(std::move(name),
                  HealthOptions{options.timeout_us, options.max_consecutive_failures}),
      bus_(options.bus),
      address_(options.address),
      period_us_(options.rate_hz > 0 ? s_to_us(1.0 / options.rate_hz) : 0),
      min_range_m_(options.min_range_m),
      max_range_m_(options.max_range_m),
      measurement_timeout_us_(options.measurement_timeout_us),
      open_transport_(std::move(open_transport)) {}

std::string LidarLiteRangefinder::where() const {
  return name() + ": LIDAR-Lite at " + hex_byte(address_) + " on " + bus_;
}

Status LidarLiteRangefinder::configure() {
  // "Control Register List": the initial values of the acquisition registers.
  for (const lidarlite::RegisterWrite& w : lidarlite::kDefaultConfiguration) {
    Status status = write_register(*transport_, w.reg, w.value);
    if (!status) return status;
  }
  return ok_status();
}

Status LidarLiteRangefinder::do_open() {
  if (address_ < kI2cMinAddress || address_ > kI2cMaxAddress) {
    return make_error(ErrorCode::kInvalidArgument,
                      name() + ": address " + hex_byte(address_) + " is not a 7-bit I2C address");
  }
  if (period_us_ <= 0)
    return make_error(ErrorCode::kInvalidArgument, name() + ": rate must be > 0");
  if (!(min_range_m_ >= 0.0 && min_range_m_ < max_range_m_)) {
    return make_error(ErrorCode::kInvalidArgument,
                      name() + ": min_range must be at least 0 and below max_range");
  }
  auto transport = open_transport_();
  if (!transport) return transport.error();
  transport_ = std::move(transport.value());
  // Read STATUS once so that a missing part fails at open, not in flight.
  std::uint8_t status = 0;
  Status probe = read_registers(*transport_, lidarlite::kStatus, &status, 1);
  if (probe) probe = configure();
  if (!probe) {
    transport_.reset();
    return make_error(probe.error().code, where() + ": " + probe.error().message);
  }
  state_ = State::kIdle;
  started_any_ = false;
  since_reset_ = 0;
  return ok_status();
}

Error LidarLiteRangefinder::fail(TimeUs now_us, ErrorCode code, const std::string& what) {
  Error error = make_error(code, name() + ": " + what);
  mutable_health().on_failure(now_us, error);
  return error;
}

Status LidarLiteRangefinder::start_measurement(TimeUs now_us) {
  const std::uint8_t command = lidarlite::measure_command(since_reset_);
  Status status = write_register(*transport_, lidarlite::kAcqCommand, command);
  if (!status) return fail(now_us, status.error().code, "measure: " + status.error().message);
  state_ = State::kMeasuring;
  started_any_ = true;
  last_start_us_ = now_us;
  ++since_reset_;
  ++started_total_;
  return ok_status();
}

void LidarLiteRangefinder::begin_reset(TimeUs now_us) {
  // ACQ_COMMAND 0x00: the FPGA reloads, every register returns to its default. A failed write
  // is tried again on the next poll after the settle time, as a reset that was not heard.
  (void)write_register(*transport_, lidarlite::kAcqCommand, lidarlite::kCommandReset);
  state_ = State::kResetting;
  reset_us_ = now_us;
  since_reset_ = 0;
}

Expected<std::optional<RangeSample>> LidarLiteRangefinder::collect(TimeUs now_us) {
  // "Obtaining Measurements from the I2C Interface", step 2: STATUS until bit 0 is low.
  std::uint8_t status = 0;
  Status read = read_registers(*transport_, lidarlite::kStatus, &status, 1);
  if (!read) {
    // The measurement is lost with the bus; the next poll starts another.
    state_ = State::kIdle;
    return fail(now_us, read.error().code, "status: " + read.error().message);
  }
  if ((status & lidarlite::kStatusBusy) != 0) {
    const TimeUs busy_us = now_us - last_start_us_;
    if (busy_us <= measurement_timeout_us_) return std::optional<RangeSample>{};
    Error error = fail(now_us, ErrorCode::kTimeout,
                       "busy for " + std::to_string(busy_us / 1000) + " ms after a measure " +
                           "command: resetting the part");
    begin_reset(now_us);
    return error;
  }
  // Step 3: the distance, FULL_DELAY_HIGH and FULL_DELAY_LOW in one auto-incrementing read.
  std::uint8_t distance[2] = {0, 0};
  read = read_registers(*transport_, lidarlite::kDistanceRead, distance, sizeof distance);
  std::uint8_t strength = 0;
  if (read) read = read_registers(*transport_, lidarlite::kSignalStrength, &strength, 1);
  state_ = State::kIdle;
  if (!read) return fail(now_us, read.error().code, "distance: " + read.error().message);

  RangeSample sample;
  sample.t_us = last_start_us_;
  const int cm = lidarlite::distance_cm(distance[0], distance[1]);
  sample.distance_m = cm / 100.0;
  sample.signal_strength = strength;
  const bool part_ok =
      (status & lidarlite::kStatusHealth) != 0 && (status & lidarlite::kStatusProcessError) == 0;
  sample.valid = part_ok && cm != 0 && (status & lidarlite::kStatusInvalidSignal) == 0 &&
                 sample.distance_m >= min_range_m_ && sample.distance_m <= max_range_m_;
  if (part_ok) {
    mutable_health().on_success(now_us);
  } else {
    (void)fail(now_us, ErrorCode::kProtocol,
               "status " + hex_byte(status) + ": the part reports an error (health flag clear " +
                   "or process error set)");
  }
  return std::optional<RangeSample>{sample};
}

Expected<std::optional<RangeSample>> LidarLiteRangefinder::poll(TimeUs now_us) {
  if (!transport_) return make_error(ErrorCode::kIo, name() + ": not opened");
  std::optional<RangeSample> result;
  switch (state_) {
    case State::kResetting: {
      if (now_us - reset_us_ < kResetSettleUs) return result;
      Status configured = configure();
      if (!configured) {
        Error error = fail(now_us, configured.error().code,
                           "configure after reset: " + configured.error().message);
        begin_reset(now_us);
        return error;
      }
      state_ = State::kIdle;
      break;
    }
    case State::kMeasuring: {
      auto collected = collect(now_us);
      if (!collected) return collected.error();
      result = std::move(collected).value();
      if (state_ != State::kIdle) return result;  // still busy
      break;
    }
    case State::kIdle:
      break;
  }
  // Idle: start the next measurement when it is due.
  if (!started_any_ || now_us - last_start_us_ >= period_us_) {
    Status started = start_measurement(now_us);
    if (!started) {
      // A sample read in this poll is still good; the failure is in the health record.
      if (result) return result;
      return started.error();
    }
  }
  return result;
}

}  // namespace vtol
