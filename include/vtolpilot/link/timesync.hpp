// Clock offset to the flight controller from the MAVLink TIMESYNC exchange: we send a request
// carrying our time (ts1, tc1 = 0), the flight controller answers with its own time in tc1 and
// ours mirrored in ts1. Each answer gives the round trip and an offset sample
//   offset = tc1 − (ts1 + t_received) / 2        (flight controller time − ours)
// which is only as good as the link was symmetric: samples whose round trip is long (a busy
// link, a queued frame) are rejected, and the estimate is the median of the recent good ones.
// A flight controller that reboots changes the offset at once: when several good samples in a
// row disagree with the estimate, it starts over. Pure: times in, offset out.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

struct TimesyncOptions {
  TimeUs interval_us = 1 * kUsPerSecond;  // one request this often
  TimeUs max_rtt_us = 50'000;             // longer round trips carry no usable offset
  double rtt_outlier_factor = 3.0;        // ... nor those this many times the median round trip
  int window = 15;                        // good samples the estimate is the median of
  int min_samples = 3;                    // before the estimate is valid
  TimeUs reset_jump_us = 10'000;          // disagreement that, repeated, means a new clock
  int reset_after = 3;                    // ... this many good samples in a row
  TimeUs max_age_us = 10 * kUsPerSecond;  // without a good sample for this long: invalid
};
void describe(config::Schema& s, TimesyncOptions& o);

struct TimesyncCounters {
  std::uint64_t requests = 0;
  std::uint64_t responses = 0;
  std::uint64_t unmatched = 0;  // answers to no request of ours (or too old to remember)
  std::uint64_t rejected = 0;   // round trip too long
  std::uint64_t resets = 0;     // the flight controller's clock jumped (reboot)
};

class TimesyncEstimator {
 public:
  explicit TimesyncEstimator(const TimesyncOptions& options);

  // Our timestamp (ns, for ts1) when a request is due at now_us, else nullopt.
  std::optional<std::int64_t> request(TimeUs now_us);
  // A TIMESYNC response (tc1 ≠ 0) received at now_us.
  void on_response(std::int64_t tc1_ns, std::int64_t ts1_ns, TimeUs now_us);

  // Flight-controller time − our time, µs, while valid.
  std::optional<TimeUs> offset_us(TimeUs now_us) const;
  // A flight-controller timestamp on our clock, while the offset is valid.
  std::optional<TimeUs> to_local_us(TimeUs fc_us, TimeUs now_us) const;
  std::optional<TimeUs> last_rtt_us() const { return last_rtt_us_; }
  const TimesyncCounters& counters() const { return counters_; }

 private:
  struct Sample {
    TimeUs rtt_us;
    TimeUs offset_us;
  };
  TimeUs median_rtt_us() const;
  void update_estimate();

  TimesyncOptions options_;
  std::optional<TimeUs> next_request_us_;
  std::deque<std::int64_t> pending_ns_;  // ts1 of requests not answered yet (most recent last)
  std::deque<Sample> samples_;
  std::optional<TimeUs> estimate_us_;
  std::optional<TimeUs> last_good_us_;
  std::optional<TimeUs> last_rtt_us_;
  int disagreeing_ = 0;
  TimesyncCounters counters_;
};

}  // namespace vtol
