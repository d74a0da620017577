// The rangefinder CSV format (documented in hal/rangefinder_backends.hpp) and the "csv"
// rangefinder backend that replays it.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/rangefinder_backends.hpp"

namespace vtol {

namespace {

// A whole field as a finite decimal number (no blanks, no '+', no hex, no inf/nan).
bool parse_number(std::string_view field, double& out) {
  if (field.empty() || field.front() == '+') return false;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, out, std::chars_format::fixed);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

}  // namespace

Expected<std::vector<RangeSample>> parse_rangefinder_csv(const std::string& text,
                                                         const std::string& source) {
  csv::LineReader reader(text, source);
  if (Status header = reader.read_header(kRangefinderCsvHeader); !header) return header.error();
  std::vector<RangeSample> samples;
  while (const std::optional<std::string_view> row = reader.next_row()) {
    const std::vector<std::string_view> fields = csv::split(*row);
    if (fields.size() != 4) {
      return reader.error("expected 4 fields (t_us,distance_m,valid,signal_strength)");
    }
    RangeSample sample;
    if (!csv::parse_int(fields[0], sample.t_us)) return reader.error("t_us is not an integer");
    if (!parse_number(fields[1], sample.distance_m) || sample.distance_m < 0.0) {
      return reader.error("distance_m is not a decimal number of metres >= 0");
    }
    if (fields[2] == "1") {
      sample.valid = true;
    } else if (fields[2] != "0") {
      return reader.error("valid is not 0 or 1");
    }
    int strength = 0;
    if (!csv::parse_int(fields[3], strength) || strength < 0 || strength > 255) {
      return reader.error("signal_strength is not an integer in 0..255");
    }
    sample.signal_strength = static_cast<std::uint8_t>(strength);
    if (!samples.empty() && sample.t_us <= samples.back().t_us) {
      return reader.error("t_us does not increase");
    }
    samples.push_back(sample);
  }
  return samples;
}

std::string format_rangefinder_csv_row(const RangeSample& sample) {
  // Sized to the number: any distance the parser accepts (up to 1e308, 309 digits before the
  // point) is written whole, never cut to a buffer's length.
  const int length = std::snprintf(nullptr, 0, "%.3f", sample.distance_m);
  std::string distance(static_cast<std::size_t>(std::max(length, 0)) + 1, '\0');
  std::snprintf(distance.data(), distance.size(), "%.3f", sample.distance_m);
  distance.pop_back();  // the terminating NUL
  return std::to_string(sample.t_us) + ',' + distance + ',' + (sample.valid ? '1' : '0') + ',' +
         std::to_string(sample.signal_strength) + '\n';
}

namespace {

// Replays a recording: poll(now) gives the latest row at or before now that an earlier poll has
// not given (rows passed over between two polls are skipped, as a device polled that slowly would
// not have measured them), nullopt when there is none. A recorded valid row outside the
// configured min..max range is invalid. Every row given is a health success, so that a
// recording that has run out times out like a silent device.
class CsvRangefinder final : public Rangefinder {
 public:
  explicit CsvRangefinder(const RangefinderOptions& options)
      : Rangefinder("rangefinder",
                    HealthOptions{options.timeout_us, options.max_consecutive_failures}),
        path_(options.path),
        period_us_(s_to_us(1.0 / options.rate_hz)),
        min_range_m_(options.min_range_m),
        max_range_m_(options.max_range_m) {}

  Expected<std::optional<RangeSample>> poll(TimeUs now_us) override {
    if (!opened_) return make_error(ErrorCode::kIo, name() + ": not opened");
    const auto after =
        std::upper_bound(samples_.begin(), samples_.end(), now_us,
                         [](TimeUs t_us, const RangeSample& sample) { return t_us < sample.t_us; });
    const auto reached = static_cast<std::size_t>(after - samples_.begin());
    if (reached <= next_index_) return std::optional<RangeSample>{};
    next_index_ = reached;
    RangeSample sample = samples_[reached - 1];
    sample.valid =
        sample.valid && sample.distance_m >= min_range_m_ && sample.distance_m <= max_range_m_;
    mutable_health().on_success(now_us);
    return std::optional<RangeSample>{sample};
  }

  // The last row stands for one period; after that the recording has no more measurements.
  bool recording_ended(TimeUs now_us) const override {
    return opened_ && !samples_.empty() && now_us > samples_.back().t_us + period_us_;
  }

 protected:
  Status do_open() override {
    const Expected<std::string> text = csv::read_file(path_);
    if (!text) return make_error(text.error().code, name() + ": " + text.error().message);
    auto samples = parse_rangefinder_csv(*text, path_);
    if (!samples) return samples.error();
    samples_ = std::move(samples.value());
    next_index_ = 0;
    opened_ = true;
    return ok_status();
  }

 private:
  std::string path_;
  TimeUs period_us_;
  double min_range_m_;
  double max_range_m_;
  std::vector<RangeSample> samples_;
  std::size_t next_index_ = 0;  // rows before it have been given
  bool opened_ = false;
};

}  // namespace

std::unique_ptr<Rangefinder> make_csv_rangefinder(const RangefinderOptions& options) {
  return std::make_unique<CsvRangefinder>(options);
}

}  // namespace vtol
