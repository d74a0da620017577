#include "vtolpilot/sense/sonar.hpp"

#include <algorithm>
#include <cmath>

namespace vtol {

using config::Dimension;

namespace {
constexpr double kRadPerDeg = M_PI / 180.0;
}  // namespace

void describe(config::Schema& s, SonarFilterOptions& o) {
  s.duration("stuck_time", o.stuck_time_us, 100'000, 60 * kUsPerSecond,
             "A leg whose counts stay identical this long while another leg's range varies by "
             "stuck_variation is stuck");
  s.number("stuck_variation", o.stuck_variation_m, Dimension::kLength, 0.001, 1,
           "How much another leg must vary meanwhile for the stuck_time rule");
  s.duration("stuck_timeout", o.stuck_timeout_us, 0, 600 * kUsPerSecond,
             "Identical counts this long make a leg stuck whatever the others do (0s: never)");
  s.number("max_vertical_speed", o.max_vertical_speed_m_s, Dimension::kSpeed, 0.1, 30,
           "Fastest physically possible change of a range; a faster jump is a spike");
  s.number("spike_margin", o.spike_margin_m, Dimension::kLength, 0, 5,
           "Jump allowed on top of max_vertical_speed times the time since the last accepted "
           "range (noise, tilt)");
  s.integer("spike_confirm", o.spike_confirm, 1, 50,
            "Consecutive agreeing readings that confirm a jump as real (1: no spike rejection)");
  s.duration("stale_timeout", o.stale_timeout_us, 10'000, 10 * kUsPerSecond,
             "A leg's reading older than this is stale");
  s.require(o.stuck_timeout_us == 0 || o.stuck_timeout_us >= o.stuck_time_us,
            "stuck_timeout must be 0 or at least stuck_time");
}

void describe(config::Schema& s, GroundFusionOptions& o) {
  s.number("leg_sigma", o.leg_sigma_m, Dimension::kLength, 0.001, 1,
           "One leg's range noise (1 sigma), for the fused height's uncertainty");
  s.number("unmodelled_slope", o.unmodelled_slope_rad, Dimension::kAngle, 0, 45 * kRadPerDeg,
           "Ground slope assumed (1 sigma) where the valid legs cannot measure it (2 legs: across "
           "their line; 1 leg: everywhere)");
  s.number("max_tilt", o.max_tilt_rad, Dimension::kAngle, 1 * kRadPerDeg, 80 * kRadPerDeg,
           "Vehicle tilt beyond which the beams are not trusted: no ground estimate");
}

void describe(config::Schema& s, SonarLegOptions& o) {
  s.text("name", o.name, "Leg name, used in logs");
  s.integer("channel", o.channel, 0, kAdcMaxChannels - 1, "ADC channel the sonar is wired to");
  s.number("x", o.x_m, Dimension::kLength, -5, 5, "Sensor position, body x (forward)");
  s.number("y", o.y_m, Dimension::kLength, -5, 5, "Sensor position, body y (right)");
  s.number("z", o.z_m, Dimension::kLength, -5, 5, "Sensor position, body z (down)");
}

void describe(config::Schema& s, SonarOptions& o) {
  s.number("min_range", o.min_range_m, Dimension::kLength, 0, 10, "Shortest valid range");
  s.number("max_range", o.max_range_m, Dimension::kLength, 0.1, 10, "Longest valid range");
  s.number("standing_height", o.standing_height_m, Dimension::kLength, 0, 2,
           "Body origin above the ground standing on the legs: the height on the ground, where "
           "every sonar reads below its minimum range");
  s.number("per_count", o.m_per_count, Dimension::kLength, 0.0001, 1, "Range per ADC count");
  s.child("filter", "Per-sensor rejection: stuck values, spikes, stale readings",
          [&o](config::Schema& f) { describe(f, o.filter); });
  s.child("fusion", "Fusion of the valid legs into height and ground plane",
          [&o](config::Schema& f) { describe(f, o.fusion); });
  s.list("sonar", "One sonar leg", 1, kAdcMaxChannels,
         config::list_of(o.legs,
                         [](config::Schema& item, SonarLegOptions& leg) { describe(item, leg); }));
  s.require(o.min_range_m < o.max_range_m, "min_range must be below max_range");
  for (std::size_t i = 0; i < o.legs.size(); ++i) {
    for (std::size_t j = i + 1; j < o.legs.size(); ++j) {
      s.require(o.legs[i].channel != o.legs[j].channel,
                "sonars '" + o.legs[i].name + "' and '" + o.legs[j].name + "' share ADC channel " +
                    std::to_string(o.legs[i].channel));
    }
  }
}

const char* to_string(SonarStatus status) {
  switch (status) {
    case SonarStatus::kOk:
      return "ok";
    case SonarStatus::kNoReading:
      return "no-reading";
    case SonarStatus::kBelowRange:
      return "below-range";
    case SonarStatus::kAboveRange:
      return "above-range";
    case SonarStatus::kStuck:
      return "stuck";
    case SonarStatus::kSpike:
      return "spike";
    case SonarStatus::kStale:
      return "stale";
  }
  return "unknown";
}

std::vector<SonarRange> sonar_ranges(const SonarOptions& options, const AdcSample& sample) {
  std::vector<SonarRange> ranges;
  ranges.reserve(options.legs.size());
  for (const SonarLegOptions& leg : options.legs) {
    SonarRange r;
    r.t_us = sample.t_us;
    if (sample.valid(leg.channel)) {
      r.range_m = sample.counts[static_cast<std::size_t>(leg.channel)] * options.m_per_count;
      // The MB1210 reports its minimum for anything closer: a reading at the minimum (to half a
      // count) is the ground at or below it, not a range. It reports its maximum when no echo
      // came back (nothing in range, the beam tilted off the ground, the transducer against
      // it): a reading at the maximum is no range either — as a height it would be 7 m while
      // standing on the ground (seen against PX4 SITL).
      r.status =
          r.range_m <= options.min_range_m + 0.5 * options.m_per_count   ? SonarStatus::kBelowRange
          : r.range_m >= options.max_range_m - 0.5 * options.m_per_count ? SonarStatus::kAboveRange
                                                                         : SonarStatus::kOk;
    }
    ranges.push_back(r);
  }
  return ranges;
}

SonarFilter::SonarFilter(const SonarOptions& options)
    : options_(options), legs_(options.legs.size()), last_(options.legs.size()) {
  for (Leg& leg : legs_) {
    leg.others_min_m.assign(options.legs.size(), 0.0);
    leg.others_max_m.assign(options.legs.size(), 0.0);
    leg.others_seen.assign(options.legs.size(), false);
  }
}

const std::vector<SonarRange>& SonarFilter::update(const AdcSample& sample) {
  if (has_sample_ && sample.t_us <= last_sample_us_) return last_;
  has_sample_ = true;
  last_sample_us_ = sample.t_us;
  std::vector<SonarRange> ranges = sonar_ranges(options_, sample);
  const std::size_t n = legs_.size();

  // Which legs' counts changed: a change restarts that leg's stuck watch.
  for (std::size_t i = 0; i < n; ++i) {
    Leg& leg = legs_[i];
    const int channel = options_.legs[i].channel;
    if (!sample.valid(channel)) {
      leg.has_counts = false;
      continue;
    }
    const std::uint16_t counts = sample.counts[static_cast<std::size_t>(channel)];
    if (!leg.has_counts || counts != leg.counts) {
      leg.has_counts = true;
      leg.counts = counts;
      leg.unchanged_since_us = sample.t_us;
      std::fill(leg.others_seen.begin(), leg.others_seen.end(), false);
    }
  }
  // How much every in-window leg has varied since each leg last changed.
  for (Leg& leg : legs_) {
    if (!leg.has_counts) continue;
    for (std::size_t j = 0; j < n; ++j) {
      if (ranges[j].status != SonarStatus::kOk) continue;
      const double r = ranges[j].range_m;
      if (!leg.others_seen[j]) {
        leg.others_seen[j] = true;
        leg.others_min_m[j] = leg.others_max_m[j] = r;
      } else {
        leg.others_min_m[j] = std::min(leg.others_min_m[j], r);
        leg.others_max_m[j] = std::max(leg.others_max_m[j], r);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    SonarRange& r = ranges[i];
    if (r.status == SonarStatus::kBelowRange) {
      // The ground is at or below the minimum: what a jump away from it is judged against (a
      // vehicle standing on its legs does not see the ground at 5 m on one echo).
      legs_[i].has_accepted = true;
      legs_[i].accepted_m = options_.min_range_m;
      legs_[i].accepted_us = sample.t_us;
      legs_[i].candidates = 0;
    }
    if (r.status != SonarStatus::kOk) continue;
    r.status =
        stuck(i, sample.t_us) ? SonarStatus::kStuck : spike_check(legs_[i], r.range_m, sample.t_us);
  }
  last_ = std::move(ranges);
  return last_;
}

bool SonarFilter::stuck(std::size_t i, TimeUs t_us) const {
  const SonarFilterOptions& f = options_.filter;
  const Leg& leg = legs_[i];
  const TimeUs unchanged_us = t_us - leg.unchanged_since_us;
  if (f.stuck_timeout_us > 0 && unchanged_us >= f.stuck_timeout_us) return true;
  if (unchanged_us < f.stuck_time_us) return false;
  for (std::size_t j = 0; j < legs_.size(); ++j) {
    if (j == i || !leg.others_seen[j]) continue;
    // A small tolerance: ranges are whole counts times a factor that is not exact in binary.
    if (leg.others_max_m[j] - leg.others_min_m[j] >= f.stuck_variation_m - 1e-9) return true;
  }
  return false;
}

SonarStatus SonarFilter::spike_check(Leg& leg, double range_m, TimeUs t_us) const {
  const SonarFilterOptions& f = options_.filter;
  auto possible_m = [&f](TimeUs dt_us) {
    return f.max_vertical_speed_m_s * us_to_s(dt_us) + f.spike_margin_m;
  };
  auto accept = [&] {
    leg.has_accepted = true;
    leg.accepted_m = range_m;
    leg.accepted_us = t_us;
    leg.candidates = 0;
    return SonarStatus::kOk;
  };
  if (!leg.has_accepted || std::abs(range_m - leg.accepted_m) <= possible_m(t_us - leg.accepted_us))
    return accept();
  // A jump: it becomes real once spike_confirm consecutive readings agree with each other.
  const bool continues = leg.candidates > 0 &&
                         std::abs(range_m - leg.candidate_m) <= possible_m(t_us - leg.candidate_us);
  leg.candidates = continues ? leg.candidates + 1 : 1;
  leg.candidate_m = range_m;
  leg.candidate_us = t_us;
  if (leg.candidates >= f.spike_confirm) return accept();
  return SonarStatus::kSpike;
}

std::vector<SonarRange> SonarFilter::at(TimeUs now_us) const {
  std::vector<SonarRange> ranges = last_;
  if (!has_sample_) return ranges;
  for (SonarRange& r : ranges) {
    if (now_us - r.t_us > options_.filter.stale_timeout_us) r.status = SonarStatus::kStale;
  }
  return ranges;
}

}  // namespace vtol
