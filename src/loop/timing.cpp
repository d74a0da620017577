#include "vtolpilot/loop/timing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vtolpilot/core/json.hpp"

namespace vtol {

const char* to_string(Stage stage) {
  switch (stage) {
    case Stage::kGrab:
      return "grab";
    case Stage::kAdc:
      return "adc";
    case Stage::kLinkRx:
      return "link_rx";
    case Stage::kVision:
      return "vision";
    case Stage::kDecide:
      return "decide";
    case Stage::kLinkTx:
      return "link_tx";
    case Stage::kRecord:
      return "record";
    case Stage::kWork:
      return "work";
    case Stage::kCount:
      break;
  }
  return "unknown";
}

namespace {
constexpr double kPerDecade = 20.0;
int bucket_of(TimeUs us) {
  if (us <= 1) return 0;
  return static_cast<int>(std::ceil(std::log10(static_cast<double>(us)) * kPerDecade));
}
double bucket_upper_us(int bucket) {
  return std::pow(10.0, bucket / kPerDecade);
}
}  // namespace

void DurationStats::add(TimeUs duration_us) {
  duration_us = std::max<TimeUs>(duration_us, 0);
  const int b = std::min(bucket_of(duration_us), kBuckets - 1);
  ++buckets_[static_cast<std::size_t>(b)];
  ++count_;
  sum_us_ += duration_us;
  max_us_ = std::max(max_us_, duration_us);
}

double DurationStats::quantile_us(double q) const {
  if (count_ == 0) return 0.0;
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += buckets_[static_cast<std::size_t>(b)];
    if (seen >= std::max<std::uint64_t>(target, 1)) {
      return std::min(bucket_upper_us(b), static_cast<double>(max_us_));
    }
  }
  return static_cast<double>(max_us_);
}

std::string TimingReport::table() const {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "%-8s %8s %10s %10s %10s %10s\n", "stage", "count", "mean_ms",
                "p50_ms", "p99_ms", "max_ms");
  out += line;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const DurationStats& s = stages[i];
    std::snprintf(line, sizeof line, "%-8s %8llu %10.3f %10.3f %10.3f %10.3f\n",
                  to_string(static_cast<Stage>(i)), static_cast<unsigned long long>(s.count()),
                  s.mean_us() / 1e3, s.quantile_us(0.5) / 1e3, s.quantile_us(0.99) / 1e3,
                  static_cast<double>(s.max_us()) / 1e3);
    out += line;
  }
  if (latency.exposure_to_processed.count() > 0) {
    std::snprintf(line, sizeof line,
                  "latency: exposure->processed p50 %.1f ms, FC sample age at exposure p50 %.1f "
                  "ms p95 %.1f ms, offset uncertainty p50 %.1f ms\n",
                  latency.exposure_to_processed.quantile_us(0.5) / 1e3,
                  latency.fc_sample_age.quantile_us(0.5) / 1e3,
                  latency.fc_sample_age.quantile_us(0.95) / 1e3,
                  latency.offset_uncertainty.quantile_us(0.5) / 1e3);
    out += line;
  }
  if (period.count() > 0) {
    std::snprintf(line, sizeof line, "period: p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
                  period.quantile_us(0.5) / 1e3, period.quantile_us(0.99) / 1e3,
                  static_cast<double>(period.max_us()) / 1e3);
    out += line;
  }
  std::snprintf(line, sizeof line, "budget %.3f ms, overruns %llu of %llu ticks\n",
                static_cast<double>(budget_us) / 1e3, static_cast<unsigned long long>(overruns),
                static_cast<unsigned long long>(at(Stage::kWork).count()));
  out += line;
  return out;
}

std::string TimingReport::json() const {
  // count, mean, p50, the upper percentile q (named `upper`) and max, in ms.
  auto stats = [](const DurationStats& s, const char* upper = "p95_ms", double q = 0.95) {
    return JsonObject()
        .field("count", s.count())
        .field("mean_ms", s.mean_us() / 1e3)
        .field("p50_ms", s.quantile_us(0.5) / 1e3)
        .field(upper, s.quantile_us(q) / 1e3)
        .field("max_ms", static_cast<double>(s.max_us()) / 1e3);
  };
  JsonObject stages_json;
  for (std::size_t i = 0; i < stages.size(); ++i)
    stages_json.field(to_string(static_cast<Stage>(i)), stats(stages[i], "p99_ms", 0.99));
  const JsonObject latency_json =
      JsonObject()
          .field("exposure_to_processed", stats(latency.exposure_to_processed))
          .field("fc_sample_age", stats(latency.fc_sample_age))
          .field("offset_source", JsonObject()
                                      .field("assumed", latency.offset_source[0])
                                      .field("min-delay", latency.offset_source[1])
                                      .field("timesync", latency.offset_source[2]))
          .field("offset_uncertainty", stats(latency.offset_uncertainty));
  return JsonObject()
      .field("budget_ms", static_cast<double>(budget_us) / 1e3)
      .field("overruns", overruns)
      .field("stages", stages_json)
      .field("period", stats(period, "p99_ms", 0.99))
      .field("latency", latency_json)
      .str();
}

}  // namespace vtol
