// Sonar legs on the ADC: configuration, the pure conversion from counts to ranges, and the
// per-sensor filter (range window, stuck-value, spike and stale rejection).
// XL-MaxSonar MB1210 analog output is Vcc/1024 per cm; with the ADC referenced to the sonar
// supply, one 10-bit count is one centimetre.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/hal/adc.hpp"

namespace vtol {

struct SonarLegOptions {
  std::string name;
  int channel = 0;   // ADC channel
  double x_m = 0.0;  // sensor position in the body frame (FRD)
  double y_m = 0.0;
  double z_m = 0.0;
};
void describe(config::Schema& s, SonarLegOptions& o);

// Per-sensor rejection rules of SonarFilter.
struct SonarFilterOptions {
  // Stuck: a leg whose counts have not changed for stuck_time while another leg's range varied
  // by at least stuck_variation over the same time; or unchanged for stuck_timeout whatever the
  // others do (0 disables that rule).
  TimeUs stuck_time_us = 1 * kUsPerSecond;
  double stuck_variation_m = 0.03;
  TimeUs stuck_timeout_us = 10 * kUsPerSecond;
  // Spike: a jump from the last accepted range larger than max_vertical_speed·dt + spike_margin
  // is rejected until spike_confirm consecutive readings agree with each other (then accepted).
  double max_vertical_speed_m_s = 3.0;
  double spike_margin_m = 0.15;
  int spike_confirm = 3;
  // Stale: a leg whose last reading is older than this at query time.
  TimeUs stale_timeout_us = 300'000;
};
void describe(config::Schema& s, SonarFilterOptions& o);

// How the valid legs are fused into a ground height and plane (sense/ground_fusion.hpp).
struct GroundFusionOptions {
  double leg_sigma_m = 0.02;  // one leg's range noise (1σ), for the height's uncertainty
  // Slope assumed (1σ) in the directions the legs cannot measure (2 legs: across their line;
  // 1 leg: every direction); it widens the height's uncertainty by slope × lever arm.
  double unmodelled_slope_rad = 5.0 * M_PI / 180.0;
  double max_tilt_rad = 30.0 * M_PI / 180.0;  // beyond: no estimate
};
void describe(config::Schema& s, GroundFusionOptions& o);

struct SonarOptions {
  double min_range_m = 0.20;  // MB1210 minimum reported range
  double max_range_m = 7.00;  // analog full scale at 5 V
  double m_per_count = 0.01;  // 1 cm per count with Vcc-referenced ADC
  // The body origin's height above flat ground standing on the legs: what the height is when the
  // flight controller says it is on the ground and every sonar reads below its minimum range.
  double standing_height_m = 0.30;
  SonarFilterOptions filter;
  GroundFusionOptions fusion;
  // One per leg of the source design's 81 cm frame (legs at ±0.20 m, 0.25 m below the centre).
  std::vector<SonarLegOptions> legs = {
      {"front_right", 0, 0.20, 0.20, 0.25},
      {"rear_right", 1, -0.20, 0.20, 0.25},
      {"rear_left", 2, -0.20, -0.20, 0.25},
      {"front_left", 3, 0.20, -0.20, 0.25},
  };
};
void describe(config::Schema& s, SonarOptions& o);

// kOk .. kAboveRange come from one sample alone (sonar_ranges); kStuck, kSpike and kStale need
// the history SonarFilter keeps.
enum class SonarStatus { kOk, kNoReading, kBelowRange, kAboveRange, kStuck, kSpike, kStale };
const char* to_string(SonarStatus status);

struct SonarRange {
  double range_m = 0.0;  // the reading, also when it is rejected (0 without a reading)
  SonarStatus status = SonarStatus::kNoReading;
  TimeUs t_us = 0;  // time of the sample the reading comes from
  bool valid() const { return status == SonarStatus::kOk; }
};

// Range of each configured leg from one ADC sample, in the order of options.legs: the range
// window only, no history.
std::vector<SonarRange> sonar_ranges(const SonarOptions& options, const AdcSample& sample);

// The per-sensor filter over successive ADC samples. Pure: time comes from the samples and
// from the caller of at().
class SonarFilter {
 public:
  explicit SonarFilter(const SonarOptions& options);

  // Feeds one sample and returns each leg's reading with its status, in the order of the legs.
  // A sample not newer than the last one changes nothing (the ADC fake repeats rows when read
  // faster than recorded).
  const std::vector<SonarRange>& update(const AdcSample& sample);
  // The last readings as of now_us: a leg whose reading is older than stale_timeout is kStale.
  std::vector<SonarRange> at(TimeUs now_us) const;
  const std::vector<SonarRange>& last() const { return last_; }
  // Time of the last sample used; false before the first.
  bool has_sample() const { return has_sample_; }
  TimeUs last_sample_us() const { return last_sample_us_; }

 private:
  struct Leg {
    bool has_counts = false;
    std::uint16_t counts = 0;
    TimeUs unchanged_since_us = 0;
    // Extent of every leg's range since this leg's counts last changed (the stuck rule).
    std::vector<double> others_min_m, others_max_m;
    std::vector<bool> others_seen;
    // Last accepted range (the spike rule) and the run of readings that disagree with it.
    bool has_accepted = false;
    double accepted_m = 0.0;
    TimeUs accepted_us = 0;
    int candidates = 0;
    double candidate_m = 0.0;
    TimeUs candidate_us = 0;
  };
  bool stuck(std::size_t leg, TimeUs t_us) const;
  SonarStatus spike_check(Leg& leg, double range_m, TimeUs t_us) const;

  SonarOptions options_;
  std::vector<Leg> legs_;
  std::vector<SonarRange> last_;
  bool has_sample_ = false;
  TimeUs last_sample_us_ = 0;
};

}  // namespace vtol
