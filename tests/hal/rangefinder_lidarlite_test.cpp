#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <vector>

#include "support/hal_test_support.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/devices.hpp"
#include "vtolpilot/hal/lidarlite.hpp"

namespace vtol {
namespace {

using Bytes = std::vector<std::uint8_t>;
using Transfers = std::vector<Bytes>;

// A LIDAR-Lite v3 as the bus sees it: registers with their initial values, a measure command
// that keeps the busy bit set for busy_polls STATUS reads, the distance registers, a bus that can
// stop acknowledging, and a part that can hang busy. The test keeps the model; the driver owns
// only the transport that talks to it.
struct LidarLiteModel {
  std::map<std::uint8_t, std::uint8_t> registers;
  int distance_cm = 312;
  std::uint8_t signal_strength = 90;
  std::uint8_t status_flags = lidarlite::kStatusHealth;  // the bits other than busy
  int busy_polls = 2;
  bool hangs_busy = false;
  bool bus_down = false;

  Transfers writes;                    // every write transfer, in order
  std::vector<std::uint8_t> commands;  // every value written to ACQ_COMMAND
  int resets = 0;
  int status_reads = 0;

  LidarLiteModel() { power_on(); }
  void power_on() {
    registers = {{lidarlite::kSigCountVal, 0x80},
                 {lidarlite::kAcqConfigReg, 0x08},
                 {lidarlite::kThresholdBypass, 0x00}};
    busy_left_ = 0;
  }
  Transfers writes_since(std::size_t from) const {
    return Transfers(writes.begin() + static_cast<std::ptrdiff_t>(from), writes.end());
  }

  Status write(const std::uint8_t* data, std::size_t size) {
    if (bus_down) return make_error(ErrorCode::kIo, "NACK");
    writes.emplace_back(data, data + size);
    if (size == 1) {
      pointer_ = data[0];
      return ok_status();
    }
    if (size != 2) return make_error(ErrorCode::kIo, "the model takes one register at a time");
    const auto reg = static_cast<std::uint8_t>(data[0] & 0x7F);
    if (reg == lidarlite::kAcqCommand) {
      commands.push_back(data[1]);
      if (data[1] == lidarlite::kCommandReset) {
        ++resets;
        power_on();
      } else if (data[1] == lidarlite::kCommandMeasure ||
                 data[1] == lidarlite::kCommandMeasureWithBias) {
        busy_left_ = busy_polls;
      }
      return ok_status();
    }
    registers[reg] = data[1];
    return ok_status();
  }

  Status read(std::uint8_t* data, std::size_t size) {
    if (bus_down) return make_error(ErrorCode::kIo, "NACK");
    const bool increment = (pointer_ & lidarlite::kAutoIncrement) != 0;
    const auto first = static_cast<std::uint8_t>(pointer_ & 0x7F);
    for (std::size_t i = 0; i < size; ++i) {
      data[i] = value(static_cast<std::uint8_t>(increment ? first + i : first));
    }
    return ok_status();
  }

 private:
  std::uint8_t value(std::uint8_t reg) {
    switch (reg) {
      case lidarlite::kStatus: {
        ++status_reads;
        const bool busy = hangs_busy || busy_left_ > 0;
        if (busy_left_ > 0) --busy_left_;
        return static_cast<std::uint8_t>(status_flags | (busy ? lidarlite::kStatusBusy : 0));
      }
      case lidarlite::kFullDelayHigh:
        return static_cast<std::uint8_t>((distance_cm >> 8) & 0xFF);
      case lidarlite::kFullDelayLow:
        return static_cast<std::uint8_t>(distance_cm & 0xFF);
      case lidarlite::kSignalStrength:
        return signal_strength;
      default:
        return registers[reg];
    }
  }

  std::uint8_t pointer_ = 0;
  int busy_left_ = 0;
};

class ModelTransport final : public I2cTransport {
 public:
  explicit ModelTransport(LidarLiteModel& model) : model_(model) {}
  Status write(const std::uint8_t* data, std::size_t size) override {
    return model_.write(data, size);
  }
  Status read(std::uint8_t* data, std::size_t size) override { return model_.read(data, size); }

 private:
  LidarLiteModel& model_;
};

RangefinderOptions lidar_options() {
  RangefinderOptions options;
  options.type = "lidarlite";
  options.bus = "/dev/i2c-test";
  options.rate_hz = 50.0;  // a measurement every 20 ms
  options.measurement_timeout_us = 100'000;
  options.timeout_us = 500'000;
  options.max_consecutive_failures = 3;
  return options;
}

std::unique_ptr<LidarLiteRangefinder> make_lidar(const RangefinderOptions& options,
                                                 LidarLiteModel& model) {
  return std::make_unique<LidarLiteRangefinder>("rangefinder", options, [&model] {
    return Expected<std::unique_ptr<I2cTransport>>(std::make_unique<ModelTransport>(model));
  });
}

const Bytes kStatusPointer{lidarlite::kStatus};
const Bytes kDistancePointer{0x8f};
const Bytes kSignalPointer{lidarlite::kSignalStrength};
const Transfers kConfiguration{{0x02, 0x80}, {0x04, 0x08}, {0x1c, 0x00}};

Transfers concat(std::initializer_list<Transfers> parts) {
  Transfers all;
  for (const Transfers& part : parts) all.insert(all.end(), part.begin(), part.end());
  return all;
}

// Polls every step_us from `from` until a sample comes (or `until`); the sample or nullopt.
std::optional<RangeSample> poll_until_sample(Rangefinder& lidar, TimeUs& now_us, TimeUs step_us,
                                             TimeUs until_us) {
  for (; now_us <= until_us; now_us += step_us) {
    auto got = lidar.poll(now_us);
    if (got && got->has_value()) return got->value();
  }
  return std::nullopt;
}

TEST(LidarLite, RegisterFactsMatchTheManual) {
  // GIVEN the manual's register map and measurement sequence
  // THEN the constants are its numbers
  EXPECT_EQ(lidarlite::kDefaultAddress, 0x62);
  EXPECT_EQ(lidarlite::kDistanceRead, 0x8f);
  EXPECT_EQ(lidarlite::kCommandMeasureWithBias, 0x04);
  EXPECT_EQ(lidarlite::kCommandMeasure, 0x03);
  EXPECT_EQ(lidarlite::distance_cm(0x01, 0x38), 312);
  EXPECT_EQ(lidarlite::distance_cm(0x0F, 0xA0), 4000);
  // AND bias correction falls on the first of every 100 measurements
  EXPECT_EQ(lidarlite::measure_command(0), 0x04);
  EXPECT_EQ(lidarlite::measure_command(1), 0x03);
  EXPECT_EQ(lidarlite::measure_command(99), 0x03);
  EXPECT_EQ(lidarlite::measure_command(100), 0x04);
  EXPECT_EQ(lidarlite::measure_command(250), 0x03);
}

TEST(LidarLiteRangefinder, OpenReadsStatusThenWritesTheDefaultConfigurationInOrder) {
  // GIVEN a part whose acquisition registers someone else changed
  LidarLiteModel model;
  model.registers[lidarlite::kSigCountVal] = 0x1d;
  model.registers[lidarlite::kThresholdBypass] = 0xb0;
  auto lidar = make_lidar(lidar_options(), model);
  // WHEN opened
  const Status opened = lidar->open(0);
  // THEN it read STATUS, wrote the three defaults, started nothing and waits for data
  ASSERT_TRUE(opened) << opened.error().message;
  EXPECT_EQ(model.writes, concat({Transfers{kStatusPointer}, kConfiguration}));
  EXPECT_EQ(model.registers[lidarlite::kSigCountVal], 0x80);
  EXPECT_EQ(model.registers[lidarlite::kThresholdBypass], 0x00);
  EXPECT_TRUE(model.commands.empty());
  EXPECT_EQ(lidar->health().status(0), DeviceStatus::kNoData);
}

TEST(LidarLiteRangefinder, StartsAMeasurementAndReadsItOnALaterPollOnceNotBusy) {
  // GIVEN a part busy for two STATUS reads after a measure command, at 3.12 m
  LidarLiteModel model;
  model.busy_polls = 2;
  auto lidar = make_lidar(lidar_options(), model);
  ASSERT_TRUE(lidar->open(0));
  const std::size_t after_open = model.writes.size();
  // WHEN polled every millisecond from t = 1 s
  auto p0 = lidar->poll(1'000'000);
  auto p1 = lidar->poll(1'001'000);
  auto p2 = lidar->poll(1'002'000);
  auto p3 = lidar->poll(1'003'000);
  // THEN the first poll only wrote the measure command (with bias correction), the next two
  // saw busy, the fourth read the distance and signal strength
  ASSERT_TRUE(p0 && p1 && p2 && p3);
  EXPECT_FALSE(p0->has_value());
  EXPECT_FALSE(p1->has_value());
  EXPECT_FALSE(p2->has_value());
  ASSERT_TRUE(p3->has_value());
  EXPECT_EQ(model.writes_since(after_open), (Transfers{{0x00, 0x04},
                                                       kStatusPointer,
                                                       kStatusPointer,
                                                       kStatusPointer,
                                                       kDistancePointer,
                                                       kSignalPointer}));
  const RangeSample& s = p3->value();
  EXPECT_EQ(s.t_us, 1'000'000);  // stamped when it was started
  EXPECT_DOUBLE_EQ(s.distance_m, 3.12);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.signal_strength, 90);
  EXPECT_EQ(lidar->health().status(1'003'000), DeviceStatus::kOk);
  // AND no further measurement before the 20 ms period is over
  EXPECT_EQ(model.commands.size(), 1U);
}

TEST(LidarLiteRangefinder, StartsTheNextMeasurementInThePollThatCollectsOneWhenDue) {
  // GIVEN a part that finishes before the next poll, polled at the 50 Hz rate
  LidarLiteModel model;
  model.busy_polls = 0;
  auto lidar = make_lidar(lidar_options(), model);
  ASSERT_TRUE(lidar->open(0));
  // WHEN polled ten times 20 ms apart
  int samples = 0;
  for (int i = 0; i < 10; ++i) {
    auto got = lidar->poll(i * 20'000);
    ASSERT_TRUE(got);
    samples += got->has_value() ? 1 : 0;
  }
  // THEN every poll started one and every poll but the first collected one
  EXPECT_EQ(model.commands.size(), 10U);
  EXPECT_EQ(samples, 9);
}

TEST(LidarLiteRangefinder, StartsNoMoreThanTheRateAllows) {
  // GIVEN a fast part polled every 5 ms for 100 ms at 50 Hz
  LidarLiteModel model;
  model.busy_polls = 0;
  auto lidar = make_lidar(lidar_options(), model);
  ASSERT_TRUE(lidar->open(0));
  for (TimeUs t = 0; t < 100'000; t += 5'000) ASSERT_TRUE(lidar->poll(t));
  // THEN a measurement started at 0, 20, 40, 60 and 80 ms only
  EXPECT_EQ(model.commands.size(), 5U);
}

TEST(LidarLiteRangefinder, CorrectsReceiverBiasOnTheFirstOfEveryHundredMeasurements) {
  // GIVEN a fast part
  LidarLiteModel model;
  model.busy_polls = 0;
  auto lidar = make_lidar(lidar_options(), model);
  ASSERT_TRUE(lidar->open(0));
  // WHEN 201 measurements are started
  for (int i = 0; i < 201; ++i) ASSERT_TRUE(lidar->poll(i * 20'000));
  // THEN measurements 0, 100 and 200 used 0x04 and the others 0x03
  ASSERT_EQ(model.commands.size(), 201U);
  for (std::size_t i = 0; i < model.commands.size(); ++i) {
    EXPECT_EQ(model.commands[i], i % 100 == 0 ? 0x04 : 0x03) << "measurement " << i;
  }
  EXPECT_EQ(lidar->measurements_started(), 201U);
}

TEST(LidarLiteRangefinder, ReadingsOutsideTheRangeOrZeroOrWithoutSignalAreInvalid) {
  // GIVEN the v3 range 0.05..40 m and readings on and beyond its ends
  struct Case {
    int cm;
    std::uint8_t flags;
    bool valid;
  };
  const std::vector<Case> cases = {
      {0, lidarlite::kStatusHealth, false},     // zero: nothing measured
      {4, lidarlite::kStatusHealth, false},     // 0.04 m, below min_range
      {5, lidarlite::kStatusHealth, true},      // 0.05 m, the minimum
      {4000, lidarlite::kStatusHealth, true},   // 40 m, the maximum
      {4001, lidarlite::kStatusHealth, false},  // beyond 40 m
      {65535, lidarlite::kStatusHealth, false},
      {500, lidarlite::kStatusHealth | lidarlite::kStatusInvalidSignal, false},  // no peak
  };
  for (const Case& c : cases) {
    LidarLiteModel model;
    model.busy_polls = 0;
    model.distance_cm = c.cm;
    model.status_flags = c.flags;
    RangefinderOptions options = lidar_options();
    options.min_range_m = 0.05;
    options.max_range_m = 40.0;
    auto lidar = make_lidar(options, model);
    ASSERT_TRUE(lidar->open(0));
    ASSERT_TRUE(lidar->poll(0));
    // WHEN collected
    auto got = lidar->poll(1000);
    // THEN the sample says so, and the part itself is healthy
    ASSERT_TRUE(got && got->has_value()) << c.cm;
    EXPECT_EQ(got->value().valid, c.valid) << c.cm << " cm";
    EXPECT_DOUBLE_EQ(got->value().distance_m, c.cm / 100.0);
    EXPECT_EQ(lidar->health().status(1000), DeviceStatus::kOk) << c.cm;
  }
}

TEST(LidarLiteRangefinder, APartReportingAnErrorGivesInvalidSamplesAndFails) {
  // GIVEN a part whose health flag is clear, then one with the process-error flag
  for (const std::uint8_t flags :
       {std::uint8_t{0},
        static_cast<std::uint8_t>(lidarlite::kStatusHealth | lidarlite::kStatusProcessError)}) {
    LidarLiteModel model;
    model.busy_polls = 0;
    model.status_flags = flags;
    auto lidar = make_lidar(lidar_options(), model);
    ASSERT_TRUE(lidar->open(0));
    // WHEN three measurements are collected (max_consecutive_failures = 3)
    std::vector<RangeSample> samples;
    for (int i = 0; i <= 3; ++i) {
      auto got = lidar->poll(i * 20'000);
      ASSERT_TRUE(got);
      if (got->has_value()) samples.push_back(got->value());
    }
    // THEN each is invalid, and the device has failed naming the status byte
    ASSERT_EQ(samples.size(), 3U);
    for (const RangeSample& s : samples) EXPECT_FALSE(s.valid);
    EXPECT_EQ(lidar->health().valid_count(), 0U);
    EXPECT_EQ(lidar->health().status(60'000), DeviceStatus::kFailed);
    EXPECT_NE(lidar->health().last_error().find("status 0x"), std::string::npos);
  }
}

TEST(LidarLiteRangefinder, BusErrorFailsThePollAndTheDeviceRecoversWhenTheBusIsBack) {
  // GIVEN an open part whose bus stops acknowledging
  LidarLiteModel model;
  model.busy_polls = 0;
  auto lidar = make_lidar(lidar_options(), model);
  ASSERT_TRUE(lidar->open(0));
  ASSERT_TRUE(lidar->poll(0));
  ASSERT_TRUE(lidar->poll(20'000));
  model.bus_down = true;
  // WHEN polled three times (max_consecutive_failures = 3)
  auto first = lidar->poll(40'000);
  auto second = lidar->poll(60'000);
  auto third = lidar->poll(80'000);
  // THEN each poll fails with the bus error and the device has failed
  ASSERT_FALSE(first);
  EXPECT_EQ(first.error().code, ErrorCode::kIo);
  EXPECT_NE(first.error().message.find("NACK"), std::string::npos);
  EXPECT_FALSE(second);
  EXPECT_FALSE(third);
  EXPECT_EQ(lidar->health().status(80'000), DeviceStatus::kFailed);
  // AND WHEN the bus is back, the next measurements succeed and the device is ok again
  model.bus_down = false;
  TimeUs now = 100'000;
  ASSERT_TRUE(poll_until_sample(*lidar, now, 20'000, 200'000));
  EXPECT_EQ(lidar->health().status(now), DeviceStatus::kOk);
}

TEST(LidarLiteRangefinder, APartThatStaysBusyTimesOutIsResetAndRecovers) {
  // GIVEN a working part that hangs busy after its first measurement, with a measurement timeout
  // of 100 ms, a health timeout of 500 ms and failures that never reach kFailed
  LidarLiteModel model;
  model.busy_polls = 0;
  RangefinderOptions options = lidar_options();
  options.max_consecutive_failures = 1000;
  auto lidar = make_lidar(options, model);
  ASSERT_TRUE(lidar->open(0));
  ASSERT_TRUE(lidar->poll(0));
  auto good = lidar->poll(10'000);
  ASSERT_TRUE(good && good->has_value());
  model.hangs_busy = true;
  // WHEN polled every 10 ms for a second (the poll at 10 ms started nothing; 20 ms starts one)
  std::vector<TimeUs> timeouts;
  std::size_t reset_at = 0;
  for (TimeUs t = 20'000; t <= 1'000'000; t += 10'000) {
    const std::size_t before = model.writes.size();
    auto got = lidar->poll(t);
    if (!got) {
      EXPECT_EQ(got.error().code, ErrorCode::kTimeout);
      timeouts.push_back(t);
      if (reset_at == 0) reset_at = before;
    } else {
      EXPECT_FALSE(got->has_value());
    }
  }
  // THEN the first measurement timed out 100 ms after it started (more than 100 ms busy)
  ASSERT_FALSE(timeouts.empty());
  EXPECT_EQ(timeouts.front(), 130'000);
  // AND the part was reset, configured again 50 ms later, then measured with bias correction
  ASSERT_GE(model.writes.size(), reset_at + 6);
  const Transfers after(model.writes.begin() + static_cast<std::ptrdiff_t>(reset_at),
                        model.writes.begin() + static_cast<std::ptrdiff_t>(reset_at) + 6);
  EXPECT_EQ(after, concat({Transfers{kStatusPointer, Bytes{0x00, 0x00}}, kConfiguration,
                           Transfers{Bytes{0x00, 0x04}}}));
  EXPECT_GE(model.resets, 2);
  // AND with no good measurement for over 500 ms the device is unhealthy
  EXPECT_EQ(lidar->health().status(1'000'000), DeviceStatus::kTimeout);
  EXPECT_FALSE(lidar->health().healthy(1'000'000));
  // AND WHEN the part works again, measuring resumes and the device is ok
  model.hangs_busy = false;
  TimeUs now = 1'010'000;
  const auto sample = poll_until_sample(*lidar, now, 10'000, 1'400'000);
  ASSERT_TRUE(sample);
  EXPECT_TRUE(sample->valid);
  EXPECT_EQ(lidar->health().status(now), DeviceStatus::kOk);
}

TEST(LidarLiteRangefinder, OpenFailsWhenNothingAnswersAndSaysWhereItLooked) {
  // GIVEN a bus where nothing acknowledges
  LidarLiteModel model;
  model.bus_down = true;
  auto lidar = make_lidar(lidar_options(), model);
  // WHEN opened
  const Status opened = lidar->open(0);
  // THEN it fails naming the address and the bus, the device is failed and polls refuse
  ASSERT_FALSE(opened);
  EXPECT_NE(opened.error().message.find("0x62"), std::string::npos);
  EXPECT_NE(opened.error().message.find("/dev/i2c-test"), std::string::npos);
  EXPECT_EQ(lidar->health().status(0), DeviceStatus::kFailed);
  EXPECT_FALSE(lidar->poll(0));
}

TEST(LidarLiteRangefinder, RejectsAnImpossibleAddressWithoutTouchingTheBus) {
  // GIVEN an 8-bit address (the 0xC4 write address some documents give)
  LidarLiteModel model;
  RangefinderOptions options = lidar_options();
  options.address = 0xC4;
  auto lidar = make_lidar(options, model);
  // WHEN opened THEN it fails and nothing was written
  const Status opened = lidar->open(0);
  ASSERT_FALSE(opened);
  EXPECT_EQ(opened.error().code, ErrorCode::kInvalidArgument);
  EXPECT_TRUE(model.writes.empty());
}

TEST(RangefinderOptions, DescribeDeclaresEveryFieldWithDefaultsInRange) {
  // GIVEN default options
  RangefinderOptions options;
  test::RecordingSchema schema;
  schema.set_text["type"] = "csv";
  // WHEN described
  describe(schema, options);
  // THEN every field is declared, the defaults are legal and no rangefinder is the default
  EXPECT_EQ(schema.names,
            (std::vector<std::string>{"type", "bus", "address", "rate", "min_range", "max_range",
                                      "orientation", "path", "measurement_timeout", "timeout",
                                      "max_consecutive_failures"}));
  EXPECT_TRUE(schema.out_of_range.empty());
  EXPECT_EQ(schema.choices["type"], (std::vector<std::string>{"none", "lidarlite", "csv", "sim"}));
  EXPECT_EQ(RangefinderOptions{}.type, "none");
  EXPECT_EQ(RangefinderOptions{}.address, 0x62);
  EXPECT_DOUBLE_EQ(RangefinderOptions{}.min_range_m, 0.05);
  EXPECT_DOUBLE_EQ(RangefinderOptions{}.max_range_m, 40.0);
  EXPECT_EQ(options.type, "csv");
}

TEST(MakeRangefinder, PicksTheBackendByType) {
  // GIVEN none, lidarlite on a bus that is not there, and a csv
  SimClock clock;
  RangefinderOptions none;
  RangefinderOptions lidar = lidar_options();
  lidar.bus = "/dev/i2c-vtolpilot-missing";
  RangefinderOptions csv;
  csv.type = "csv";
  csv.path = "/nonexistent/rangefinder.csv";
  // WHEN made
  auto n = make_rangefinder(none, clock);
  auto l = make_rangefinder(lidar, clock);
  auto c = make_rangefinder(csv, clock);
  // THEN none is no device, and the others exist and fail to open saying what is missing
  ASSERT_TRUE(n);
  EXPECT_EQ(n.value(), nullptr);
  ASSERT_TRUE(l && l.value());
  const Status lo = l.value()->open(0);
  ASSERT_FALSE(lo);
  EXPECT_NE(lo.error().message.find("/dev/i2c-vtolpilot-missing"), std::string::npos);
  ASSERT_TRUE(c && c.value());
  const Status co = c.value()->open(0);
  ASSERT_FALSE(co);
  EXPECT_NE(co.error().message.find("/nonexistent/rangefinder.csv"), std::string::npos);
}

TEST(MakeRangefinder, RejectsBadOptionsAndTheSimulatorsType) {
  // GIVEN an unknown type, csv without a path, an empty range, and type sim
  SimClock clock;
  RangefinderOptions unknown;
  unknown.type = "tfmini";
  RangefinderOptions no_path;
  no_path.type = "csv";
  RangefinderOptions empty_range = lidar_options();
  empty_range.min_range_m = 10.0;
  empty_range.max_range_m = 5.0;
  RangefinderOptions sim;
  sim.type = "sim";
  // WHEN made THEN each is refused; sim points at `vtolpilot sim`
  auto u = make_rangefinder(unknown, clock);
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("tfmini"), std::string::npos);
  EXPECT_FALSE(make_rangefinder(no_path, clock));
  EXPECT_FALSE(make_rangefinder(empty_range, clock));
  auto s = make_rangefinder(sim, clock);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("vtolpilot sim"), std::string::npos);
}

// A rangefinder as the simulator would register one.
class RegisteredRangefinder final : public Rangefinder {
 public:
  RegisteredRangefinder() : Rangefinder("rangefinder", HealthOptions{}) {}
  Expected<std::optional<RangeSample>> poll(TimeUs) override {
    return std::optional<RangeSample>{};
  }

 protected:
  Status do_open() override { return ok_status(); }
};

TEST(MakeDevices, RangefinderIsNoneByDefaultAndSimComesFromTheRegistry) {
  // GIVEN fake devices for the rest, and the rangefinder by default, and as "sim"
  SimClock clock;
  CameraOptions camera;
  camera.type = "sim";
  AdcOptions adc;
  adc.type = "sim";
  SerialOptions serial;
  serial.type = "sim";
  StatusLightOptions light;
  RangefinderOptions by_default;
  RangefinderOptions sim;
  sim.type = "sim";
  BackendRegistry registry;
  registry.cameras["sim"] = [] { return std::unique_ptr<Camera>(); };
  registry.adcs["sim"] = [] { return std::unique_ptr<Adc>(); };
  registry.serial_links["sim"] = [] { return std::unique_ptr<SerialLink>(); };
  BackendRegistry with_rangefinder = registry;
  with_rangefinder.rangefinders["sim"] = [] {
    return std::unique_ptr<Rangefinder>(std::make_unique<RegisteredRangefinder>());
  };
  // WHEN the devices are made
  auto none = make_devices({camera, adc, serial, light, by_default}, clock, registry);
  auto unregistered = make_devices({camera, adc, serial, light, sim}, clock, registry);
  auto registered = make_devices({camera, adc, serial, light, sim}, clock, with_rangefinder);
  // THEN no rangefinder by default, sim refused without a registration, and used with one
  ASSERT_TRUE(none) << none.error().message;
  EXPECT_EQ(none->rangefinder, nullptr);
  ASSERT_FALSE(unregistered);
  EXPECT_NE(unregistered.error().message.find("vtolpilot sim"), std::string::npos);
  ASSERT_TRUE(registered) << registered.error().message;
  ASSERT_NE(registered->rangefinder, nullptr);
  EXPECT_TRUE(registered->rangefinder->open(0));
}

}  // namespace
}  // namespace vtol
