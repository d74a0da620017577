#include "vtolpilot/link/clock_sync.hpp"

#include <algorithm>
#include <cmath>

namespace vtol {

namespace {

constexpr std::int64_t kNsPerUs = 1000;
constexpr std::size_t kMaxPending = 8;  // requests remembered; older answers are unmatched
// A line fitted over less than this is a constant: two samples close together give no skew.
constexpr TimeUs kMinSkewSpan_us = 2 * kUsPerSecond;
constexpr double kStampResolution_us = 1'000.0;  // time_boot_ms

}  // namespace

void describe(config::Schema& s, ClockSyncOptions& o) {
  s.duration("window", o.window_us, 100'000, 3600 * kUsPerSecond,
             "Sliding window of the minimum-delay estimate of the FC's clock (offset and skew)");
  s.duration(
      "min_delay", o.min_delay_us, 0, kUsPerSecond,
      "Shortest transport delay FC to us, assumed when no TIMESYNC answer bounds the offset");
  s.duration("reset_jump", o.reset_jump_us, 1'000, 3600 * kUsPerSecond,
             "A sample this far above the estimated offset, repeated, means a new FC clock");
  s.duration("max_delay", o.max_delay_us, 10'000, 3600 * kUsPerSecond,
             "A sample this far below it (a longer delay than any link has), repeated, too");
  s.integer("reset_after", o.reset_after, 1, 100, "Disagreeing samples in a row to restart");
  s.number("max_skew", o.max_skew, config::Dimension::kRatio, 0.0, 0.5,
           "Largest believed rate difference of the two clocks (0.01 = 1 %)");
  s.duration("interval", o.interval_us, 0, 60 * kUsPerSecond,
             "One TIMESYNC request this often (0: none)");
  s.duration("max_rtt", o.max_rtt_us, 100, 10 * kUsPerSecond,
             "Round trips longer than this give no upper bound on the offset");
}

const char* to_string(OffsetSource source) {
  switch (source) {
    case OffsetSource::kAssumed:
      return "assumed";
    case OffsetSource::kMinDelay:
      return "min-delay";
    case OffsetSource::kTimesync:
      return "timesync";
  }
  return "unknown";
}

ClockSync::ClockSync(const ClockSyncOptions& options) : options_(options) {}

void ClockSync::on_message(TimeUs fc_us, TimeUs t_rx_us) {
  ++counters_.samples;
  add_lower(t_rx_us, fc_us - t_rx_us);
}

void ClockSync::add_lower(TimeUs t_us, TimeUs y_us) {
  // Arrival stamps only move on; the hull needs them in order.
  if (!lower_.empty()) t_us = std::max(t_us, lower_.back().t_us);
  refit();
  if (line_) {
    const double off = static_cast<double>(y_us) - line_->at(t_us);
    const bool odd = off > static_cast<double>(options_.reset_jump_us) ||
                     off < -static_cast<double>(options_.max_delay_us);
    if (odd) {
      // Only a consistent run is a new clock: the run's samples must agree among themselves.
      if (!odd_.empty() &&
          std::llabs((y_us - odd_.back().y_us)) > options_.reset_jump_us + options_.max_delay_us)
        odd_.clear();
      odd_.push_back(Point{t_us, y_us});
      if (static_cast<int>(odd_.size()) < options_.reset_after) {
        ++counters_.outliers;
        return;
      }
      lower_.assign(odd_.begin(), odd_.end());
      upper_.clear();
      odd_.clear();
      pending_ns_.clear();
      ++counters_.resets;
      dirty_ = true;
      return;
    }
  }
  odd_.clear();
  lower_.push_back(Point{t_us, y_us});
  prune(t_us);
  dirty_ = true;
}

void ClockSync::prune(TimeUs newest_us) {
  while (lower_.size() > 2 && lower_.front().t_us < newest_us - options_.window_us)
    lower_.pop_front();
  while (!upper_.empty() && upper_.front().t_us < newest_us - options_.window_us)
    upper_.pop_front();
}

std::optional<std::int64_t> ClockSync::request(TimeUs now_us) {
  if (options_.interval_us <= 0) return std::nullopt;
  if (next_request_us_ && now_us < *next_request_us_) return std::nullopt;
  next_request_us_ = now_us + options_.interval_us;
  const std::int64_t ts1_ns = now_us * kNsPerUs;
  pending_ns_.push_back(ts1_ns);
  if (pending_ns_.size() > kMaxPending) pending_ns_.pop_front();
  ++counters_.requests;
  return ts1_ns;
}

void ClockSync::on_timesync(std::int64_t tc1_ns, std::int64_t ts1_ns, TimeUs t_rx_us) {
  // Only our own requests: another component's exchange (or an echo) carries another clock.
  const auto it = std::find(pending_ns_.begin(), pending_ns_.end(), ts1_ns);
  if (it == pending_ns_.end()) {
    ++counters_.unmatched;
    return;
  }
  pending_ns_.erase(it);
  ++counters_.answers;
  const TimeUs sent_us = ts1_ns / kNsPerUs;
  const TimeUs tc1_us = tc1_ns / kNsPerUs;
  const TimeUs rtt_us = t_rx_us - sent_us;
  last_rtt_us_ = rtt_us;
  // The answer is a message stamped tc1: its lower bound counts like any other.
  const std::uint64_t resets = counters_.resets;
  ++counters_.samples;
  add_lower(t_rx_us, tc1_us - t_rx_us);
  if (counters_.resets != resets) return;  // a new clock: its bounds start again
  if (rtt_us < 0 || rtt_us > options_.max_rtt_us) {
    ++counters_.slow_exchanges;
    return;
  }
  // The FC stamped tc1 between ts1 and t_rx; the bound is taken at the middle, where its
  // error from the skew is smallest.
  upper_.push_back(Point{sent_us + rtt_us / 2, tc1_us - sent_us});
  dirty_ = true;
  refit();
  if (gap_us_ &&
      (*gap_us_ < -kStampResolution_us || *gap_us_ > static_cast<double>(options_.max_rtt_us)))
    ++counters_.inconsistent;
}

void ClockSync::refit() const {
  if (!dirty_) return;
  dirty_ = false;
  line_.reset();
  gap_us_.reset();
  if (lower_.empty()) return;
  // Upper hull of the samples (monotone chain), relative to the first so that products stay
  // small and exact enough in double.
  const Point origin = lower_.front();
  std::vector<std::pair<double, double>> hull;
  double t_sum = 0.0;
  for (const Point& p : lower_) {
    const std::pair<double, double> q{static_cast<double>(p.t_us - origin.t_us),
                                      static_cast<double>(p.y_us - origin.y_us)};
    t_sum += q.first;
    while (hull.size() >= 2) {
      const auto& a = hull[hull.size() - 2];
      const auto& b = hull.back();
      // b is on or below the segment a→q: not on the upper hull.
      const double cross =
          (b.first - a.first) * (q.second - a.second) - (b.second - a.second) * (q.first - a.first);
      if (cross < 0.0) break;
      hull.pop_back();
    }
    // Equal times: keep the higher one only.
    if (!hull.empty() && hull.back().first == q.first) {
      hull.back().second = std::max(hull.back().second, q.second);
    } else {
      hull.push_back(q);
    }
  }
  const double t_mean = t_sum / static_cast<double>(lower_.size());
  Line line;
  const double span = hull.back().first - hull.front().first;
  if (hull.size() == 1 || span < static_cast<double>(kMinSkewSpan_us)) {
    // Too short for a skew: the highest sample is the line.
    double best = hull.front().second;
    for (const auto& h : hull) best = std::max(best, h.second);
    line.t_ref_us = origin.t_us;
    line.a_us = static_cast<double>(origin.y_us) + best;
  } else {
    // The hull edge over the mean time minimises the mean distance of the samples below it.
    std::size_t k = 1;
    while (k + 1 < hull.size() && hull[k].first < t_mean) ++k;
    const auto& a = hull[k - 1];
    const auto& b = hull[k];
    const double skew = std::clamp((b.second - a.second) / (b.first - a.first), -options_.max_skew,
                                   options_.max_skew);
    line.t_ref_us = origin.t_us + static_cast<TimeUs>(std::llround(a.first));
    line.a_us = static_cast<double>(origin.y_us) + a.second;
    line.skew = skew;
  }
  line_ = line;
  for (const Point& u : upper_) {
    const double g = static_cast<double>(u.y_us) - line.at(u.t_us);
    gap_us_ = gap_us_ ? std::min(*gap_us_, g) : g;
  }
}

std::optional<ClockEstimate> ClockSync::estimate(TimeUs t_us) const {
  refit();
  if (!line_) return std::nullopt;
  ClockEstimate e;
  e.skew = line_->skew;
  double offset = line_->at(t_us);
  // A gap below zero by more than the jitter of one stamp means the answers are on another clock
  // than the messages: they are not used.
  if (gap_us_ && *gap_us_ >= -kStampResolution_us &&
      *gap_us_ <= static_cast<double>(options_.max_rtt_us)) {
    const double gap = std::max(*gap_us_, 0.0);
    offset += gap / 2.0;
    e.source = OffsetSource::kTimesync;
    e.uncertainty_us = static_cast<TimeUs>(std::llround(gap / 2.0));
  } else {
    offset += static_cast<double>(options_.min_delay_us);
    e.source = OffsetSource::kMinDelay;
    e.uncertainty_us = options_.min_delay_us;
  }
  e.offset_us = static_cast<TimeUs>(std::llround(offset));
  return e;
}

std::optional<TimeUs> ClockSync::to_fc_us(TimeUs t_us) const {
  const std::optional<ClockEstimate> e = estimate(t_us);
  if (!e) return std::nullopt;
  return t_us + e->offset_us;
}

std::optional<TimeUs> ClockSync::to_local_us(TimeUs fc_us) const {
  // fc = t + o(t_ref) + s·(t − t_ref), solved for t.
  refit();
  if (!line_) return std::nullopt;
  const TimeUs t_ref = line_->t_ref_us;
  const ClockEstimate e = *estimate(t_ref);
  const double t = t_ref + static_cast<double>(fc_us - t_ref - e.offset_us) / (1.0 + e.skew);
  return static_cast<TimeUs>(std::llround(t));
}

}  // namespace vtol
