#include "vtolpilot/link/timesync.hpp"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace vtol {

namespace {

constexpr std::int64_t kNsPerUs = 1000;
constexpr std::size_t kMaxPending = 8;  // requests remembered; older answers are unmatched

TimeUs median(std::vector<TimeUs> v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  if (v.size() % 2 == 1) return v[mid];
  const TimeUs upper = v[mid];
  const TimeUs lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return lower + (upper - lower) / 2;
}

}  // namespace

void describe(config::Schema& s, TimesyncOptions& o) {
  s.duration("interval", o.interval_us, 10'000, 60 * kUsPerSecond,
             "One TIMESYNC request this often");
  s.duration("max_rtt", o.max_rtt_us, 100, 10 * kUsPerSecond,
             "Round trips longer than this give no offset sample");
  s.number("rtt_outlier_factor", o.rtt_outlier_factor, config::Dimension::kRatio, 1.0, 100.0,
           "Round trips longer than this times the median are rejected too");
  s.integer("window", o.window, 1, 1000, "Good samples the offset is the median of");
  s.integer("min_samples", o.min_samples, 1, 1000, "Good samples before the offset is valid");
  s.duration("reset_jump", o.reset_jump_us, 100, 3600 * kUsPerSecond,
             "A disagreement with the estimate this large, repeated, restarts it (FC reboot)");
  s.integer("reset_after", o.reset_after, 1, 100, "Disagreeing good samples in a row to restart");
  s.duration("max_age", o.max_age_us, 10'000, 3600 * kUsPerSecond,
             "Without a good sample for this long the offset is not valid");
  s.require(o.min_samples <= o.window, "min_samples must not exceed window");
}

TimesyncEstimator::TimesyncEstimator(const TimesyncOptions& options) : options_(options) {}

std::optional<std::int64_t> TimesyncEstimator::request(TimeUs now_us) {
  if (next_request_us_ && now_us < *next_request_us_) return std::nullopt;
  next_request_us_ = now_us + options_.interval_us;
  const std::int64_t ts1_ns = now_us * kNsPerUs;
  pending_ns_.push_back(ts1_ns);
  if (pending_ns_.size() > kMaxPending) pending_ns_.pop_front();
  ++counters_.requests;
  return ts1_ns;
}

TimeUs TimesyncEstimator::median_rtt_us() const {
  std::vector<TimeUs> rtts;
  for (const Sample& s : samples_) rtts.push_back(s.rtt_us);
  return median(rtts);
}

void TimesyncEstimator::on_response(std::int64_t tc1_ns, std::int64_t ts1_ns, TimeUs now_us) {
  ++counters_.responses;
  // Only our own requests: another component's exchange (or an echo) carries another clock.
  const auto it = std::find(pending_ns_.begin(), pending_ns_.end(), ts1_ns);
  if (it == pending_ns_.end()) {
    ++counters_.unmatched;
    return;
  }
  pending_ns_.erase(it);
  const TimeUs sent_us = ts1_ns / kNsPerUs;
  const TimeUs rtt_us = now_us - sent_us;
  last_rtt_us_ = rtt_us;
  const bool slow = rtt_us < 0 || rtt_us > options_.max_rtt_us ||
                    (samples_.size() >= 3 &&
                     static_cast<double>(rtt_us) >
                         options_.rtt_outlier_factor * static_cast<double>(median_rtt_us()));
  if (slow) {
    ++counters_.rejected;
    return;
  }
  const TimeUs offset_us = tc1_ns / kNsPerUs - (sent_us + now_us) / 2;
  if (estimate_us_ && std::llabs(offset_us - *estimate_us_) > options_.reset_jump_us) {
    if (++disagreeing_ >= options_.reset_after) {
      // The flight controller's clock started again: forget the old one, keep this sample.
      samples_.clear();
      estimate_us_.reset();
      disagreeing_ = 0;
      ++counters_.resets;
    } else {
      return;  // one odd sample is not a reboot
    }
  } else {
    disagreeing_ = 0;
  }
  samples_.push_back(Sample{rtt_us, offset_us});
  while (static_cast<int>(samples_.size()) > options_.window) samples_.pop_front();
  last_good_us_ = now_us;
  update_estimate();
}

void TimesyncEstimator::update_estimate() {
  if (static_cast<int>(samples_.size()) < options_.min_samples) {
    // Keep no estimate yet, but let the reset check compare against the newest sample.
    estimate_us_.reset();
    return;
  }
  std::vector<TimeUs> offsets;
  for (const Sample& s : samples_) offsets.push_back(s.offset_us);
  estimate_us_ = median(offsets);
}

std::optional<TimeUs> TimesyncEstimator::offset_us(TimeUs now_us) const {
  if (!estimate_us_ || !last_good_us_ || now_us - *last_good_us_ > options_.max_age_us)
    return std::nullopt;
  return estimate_us_;
}

std::optional<TimeUs> TimesyncEstimator::to_local_us(TimeUs fc_us, TimeUs now_us) const {
  const std::optional<TimeUs> offset = offset_us(now_us);
  if (!offset) return std::nullopt;
  return fc_us - *offset;
}

}  // namespace vtol
