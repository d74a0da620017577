// The flight controller's clock on ours: offset and skew, from every message it stamps and,
// when it answers them, from our TIMESYNC exchanges. Pure: times in, estimate out.
//
// Model: fc_us = t_us + offset(t_us), offset(t) = a + s·(t − t_ref) (constant skew s over the
// window; the FC's crystal runs ±1 % off ours, a SITL lockstep clock 0.8 % slow).
//
// Minimum delay. A message the FC stamped fc_us and we read at t_rx (the bytes' arrival, not the
// loop's tick) left the FC at fc_us − offset ≤ t_rx, so y = fc_us − t_rx ≤ offset(t_rx): every
// sample lies on or below the offset line, by its transport delay. Over a sliding window the
// line is the upper convex hull's edge over the samples' mean time (the line that lies above
// all samples and is closest to them on average: the linear programme of Moon, Skelly and
// Towsley 1999, solved by the hull). Jitter only pushes samples down, so a few fast messages
// fix the line however slow the others are. What it cannot see is the shortest delay itself;
// `min_delay` is added for it (the estimate's uncertainty is that guess).
//
// TIMESYNC. An exchange (our ts1 out, the FC's tc1, read back at t_rx) bounds the offset on
// both sides: tc1 − t_rx ≤ offset ≤ tc1 − ts1. The lower bound is one more sample; the upper
// bounds give the gap g = min(upper − line) over the window, and the offset is taken at the
// middle of [line, line + g] (a symmetric link), ± g/2.
//
// Jumps. A sample above the line by more than `reset_jump` (the FC's clock moved forward) or
// below it by more than `max_delay` (moved back: a reboot), `reset_after` times in a row, means
// a new clock: the window restarts from those samples and the epoch counts up, so that whoever
// keeps FC times (the histories) restarts too. One odd sample is ignored.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {

struct ClockSyncOptions {
  TimeUs window_us = 20 * kUsPerSecond;    // samples kept for the line
  TimeUs min_delay_us = 1'000;             // the shortest transport delay, assumed without TIMESYNC
  TimeUs reset_jump_us = 50'000;           // a sample this far above the line, repeated: new clock
  TimeUs max_delay_us = 1 * kUsPerSecond;  // ... or this far below it (a delay no link has)
  int reset_after = 3;                     // ... this many samples in a row
  double max_skew = 0.05;                  // a fitted skew beyond ±this is not believed (ratio)
  // The TIMESYNC exchange: one request this often (0: never), round trips longer than max_rtt
  // give no upper bound (their lower bound is still a sample), and answers are matched to our
  // requests.
  TimeUs interval_us = 1 * kUsPerSecond;
  TimeUs max_rtt_us = 200'000;
};
void describe(config::Schema& s, ClockSyncOptions& o);

enum class OffsetSource { kAssumed, kMinDelay, kTimesync };
const char* to_string(OffsetSource source);

// The offset at one time, with how it was found.
struct ClockEstimate {
  TimeUs offset_us = 0;  // FC time − ours
  double skew = 0.0;     // d(offset)/dt (ratio; 0.01 = the FC's clock 1 % fast)
  OffsetSource source = OffsetSource::kAssumed;
  TimeUs uncertainty_us = 0;  // half the TIMESYNC gap, else the assumed shortest delay
};

struct ClockSyncCounters {
  std::uint64_t samples = 0;         // FC-stamped messages taken
  std::uint64_t requests = 0;        // TIMESYNC requests sent
  std::uint64_t answers = 0;         // answers to them
  std::uint64_t unmatched = 0;       // answers to no request of ours (or too old to remember)
  std::uint64_t slow_exchanges = 0;  // round trip over max_rtt: no upper bound
  std::uint64_t inconsistent = 0;    // an upper bound below the line (a clock that is not ours)
  std::uint64_t outliers = 0;        // odd samples ignored
  std::uint64_t resets = 0;          // the FC's clock jumped (reboot)
};

class ClockSync {
 public:
  explicit ClockSync(const ClockSyncOptions& options);

  // A message the FC stamped fc_us (its time_boot_ms or time_usec), read at t_rx_us.
  void on_message(TimeUs fc_us, TimeUs t_rx_us);
  // Our timestamp (ns, for ts1) when a TIMESYNC request is due at now_us, else nullopt.
  std::optional<std::int64_t> request(TimeUs now_us);
  // A TIMESYNC answer (tc1 ≠ 0) read at t_rx_us.
  void on_timesync(std::int64_t tc1_ns, std::int64_t ts1_ns, TimeUs t_rx_us);

  // The offset at t_us (our clock); nullopt before the first FC-stamped message.
  std::optional<ClockEstimate> estimate(TimeUs t_us) const;
  std::optional<TimeUs> to_fc_us(TimeUs t_us) const;
  std::optional<TimeUs> to_local_us(TimeUs fc_us) const;
  // Counts the FC clock's restarts: FC times of different epochs are not comparable.
  std::uint64_t epoch() const { return counters_.resets; }
  std::optional<TimeUs> last_rtt_us() const { return last_rtt_us_; }
  const ClockSyncCounters& counters() const { return counters_; }

 private:
  struct Point {
    TimeUs t_us;  // ours
    TimeUs y_us;  // a bound of the offset at t_us
  };
  struct Line {
    TimeUs t_ref_us = 0;
    double a_us = 0.0;  // the envelope at t_ref
    double skew = 0.0;
    double at(TimeUs t_us) const { return a_us + skew * static_cast<double>(t_us - t_ref_us); }
  };
  void add_lower(TimeUs t_us, TimeUs y_us);
  void prune(TimeUs newest_us);
  void refit() const;

  ClockSyncOptions options_;
  std::deque<Point> lower_;  // samples: y ≤ offset
  std::deque<Point> upper_;  // TIMESYNC: y ≥ offset
  std::vector<Point> odd_;   // disagreeing samples in a row, kept for a restart
  std::optional<TimeUs> next_request_us_;
  std::deque<std::int64_t> pending_ns_;
  std::optional<TimeUs> last_rtt_us_;
  mutable bool dirty_ = true;
  mutable std::optional<Line> line_;
  mutable std::optional<double> gap_us_;  // TIMESYNC gap above the line, when consistent
  ClockSyncCounters counters_;
};

}  // namespace vtol
