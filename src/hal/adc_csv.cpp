// The ADC CSV format (documented in hal/adc_backends.hpp) and the "csv" ADC backend that
// replays it.
#include <algorithm>

#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/hal/adc_backends.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {

Expected<std::vector<AdcSample>> parse_adc_csv(const std::string& text, const std::string& source) {
  csv::LineReader reader(text, source);
  if (Status header = reader.read_header(kAdcCsvHeader); !header) return header.error();
  std::vector<AdcSample> samples;
  while (const std::optional<std::string_view> row = reader.next_row()) {
    const std::vector<std::string_view> fields = csv::split(*row);
    if (fields.size() != kAdcMaxChannels + 1) {
      return reader.error("expected " + std::to_string(kAdcMaxChannels + 1) +
                          " fields (t_us and 8 channels)");
    }
    AdcSample sample;
    if (!csv::parse_int(fields[0], sample.t_us)) return reader.error("t_us is not an integer");
    for (int channel = 0; channel < kAdcMaxChannels; ++channel) {
      const std::string_view field = fields[static_cast<std::size_t>(channel) + 1];
      if (field.empty()) continue;  // channel not read
      int counts = 0;
      if (!csv::parse_int(field, counts) || counts < 0 || counts > kAdcMaxCounts) {
        return reader.error("ch" + std::to_string(channel) + " is not a count in 0..1023");
      }
      sample.counts[static_cast<std::size_t>(channel)] = static_cast<std::uint16_t>(counts);
      sample.valid_mask = static_cast<std::uint8_t>(sample.valid_mask | (1U << channel));
    }
    if (!samples.empty() && sample.t_us <= samples.back().t_us) {
      return reader.error("t_us does not increase");
    }
    samples.push_back(sample);
  }
  return samples;
}

std::string format_adc_csv_row(const AdcSample& sample) {
  std::string row = std::to_string(sample.t_us);
  for (int channel = 0; channel < kAdcMaxChannels; ++channel) {
    row += ',';
    if (sample.valid(channel))
      row += std::to_string(sample.counts[static_cast<std::size_t>(channel)]);
  }
  row += '\n';
  return row;
}

namespace {

// Replays a recording: read(now) gives the latest row at or before now, limited to the enabled
// channels. The health record gets a success only when a new row is reached, so that a
// recording that has run out times out like a silent device.
class CsvAdc final : public Adc {
 public:
  explicit CsvAdc(const AdcOptions& options)
      : Adc("adc", HealthOptions{options.timeout_us, options.max_consecutive_failures}),
        path_(options.path),
        period_us_(s_to_us(1.0 / options.rate_hz)),
        channel_mask_(static_cast<std::uint8_t>(options.channel_mask & 0xFF)) {}

  Expected<AdcSample> read(TimeUs now_us) override {
    if (!opened_) return make_error(ErrorCode::kIo, name() + ": not opened");
    // First row after now_us; the one before it is the answer.
    const auto after =
        std::upper_bound(samples_.begin(), samples_.end(), now_us,
                         [](TimeUs t_us, const AdcSample& sample) { return t_us < sample.t_us; });
    if (after == samples_.begin()) {
      return make_error(
          ErrorCode::kEndOfStream,
          name() + ": " + path_ + " has no row at or before " + std::to_string(now_us) + " us");
    }
    const auto index = static_cast<std::size_t>(after - samples_.begin()) - 1;
    AdcSample sample = samples_[index];
    sample.valid_mask = static_cast<std::uint8_t>(sample.valid_mask & channel_mask_);
    for (int channel = 0; channel < kAdcMaxChannels; ++channel) {
      if (!sample.valid(channel)) sample.counts[static_cast<std::size_t>(channel)] = 0;
    }
    if (!delivered_any_ || index != last_index_) {
      delivered_any_ = true;
      last_index_ = index;
      if (sample.valid_mask == channel_mask_) {
        mutable_health().on_success(now_us);
      } else {
        mutable_health().on_failure(
            now_us,
            make_error(ErrorCode::kProtocol, name() + ": row at " + std::to_string(sample.t_us) +
                                                 " us lacks enabled channels"));
      }
    }
    return sample;
  }

  // The last row stands for one ADC period; after that the recording has no more samples.
  bool recording_ended(TimeUs now_us) const override {
    return opened_ && !samples_.empty() && now_us > samples_.back().t_us + period_us_;
  }

 protected:
  Status do_open() override {
    if (channel_mask_ == 0) {
      return make_error(ErrorCode::kInvalidArgument, name() + ": channel_mask enables nothing");
    }
    const Expected<std::string> text = csv::read_file(path_);
    if (!text) return make_error(text.error().code, name() + ": " + text.error().message);
    auto samples = parse_adc_csv(*text, path_);
    if (!samples) return samples.error();
    samples_ = std::move(samples.value());
    opened_ = true;
    return ok_status();
  }

 private:
  std::string path_;
  TimeUs period_us_;
  std::uint8_t channel_mask_;
  std::vector<AdcSample> samples_;
  std::size_t last_index_ = 0;
  bool delivered_any_ = false;
  bool opened_ = false;
};

}  // namespace

std::unique_ptr<Adc> make_csv_adc(const AdcOptions& options) {
  return std::make_unique<CsvAdc>(options);
}

}  // namespace vtol
