// The ADC CSV format (documented in hal/adc_backends.hpp) and the "csv" ADC backend that
// replays it.
#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <string_view>

#include "vtolpilot/hal/adc_backends.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol {

namespace {

template <class Int>
bool parse_int(std::string_view field, Int& out) {
  if (field.empty()) return false;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, out);
  return ec == std::errc() && ptr == end;
}

Error row_error(const std::string& source, int line_no, const std::string& what) {
  return make_error(ErrorCode::kInvalidArgument,
                    source + ": line " + std::to_string(line_no) + ": " + what);
}

}  // namespace

Expected<std::vector<AdcSample>> parse_adc_csv(const std::string& text, const std::string& source) {
  std::vector<AdcSample> samples;
  bool header_seen = false;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!header_seen) {
      if (line != kAdcCsvHeader) {
        return row_error(source, line_no,
                         "expected the header '" + std::string(kAdcCsvHeader) + "', found '" +
                             std::string(line) + "'");
      }
      header_seen = true;
      continue;
    }
    if (line.empty()) continue;
    if (std::count(line.begin(), line.end(), ',') != kAdcMaxChannels) {
      return row_error(
          source, line_no,
          "expected " + std::to_string(kAdcMaxChannels + 1) + " fields (t_us and 8 channels)");
    }
    AdcSample sample;
    std::size_t comma = line.find(',');
    if (!parse_int(line.substr(0, comma), sample.t_us)) {
      return row_error(source, line_no, "t_us is not an integer");
    }
    for (int channel = 0; channel < kAdcMaxChannels; ++channel) {
      const std::size_t start = comma + 1;
      comma = line.find(',', start);
      const std::string_view field = line.substr(
          start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      if (field.empty()) continue;  // channel not read
      int counts = 0;
      if (!parse_int(field, counts) || counts < 0 || counts > kAdcMaxCounts) {
        return row_error(source, line_no,
                         "ch" + std::to_string(channel) + " is not a count in 0..1023");
      }
      sample.counts[static_cast<std::size_t>(channel)] = static_cast<std::uint16_t>(counts);
      sample.valid_mask = static_cast<std::uint8_t>(sample.valid_mask | (1U << channel));
    }
    if (!samples.empty() && sample.t_us <= samples.back().t_us) {
      return row_error(source, line_no, "t_us does not increase");
    }
    samples.push_back(sample);
  }
  if (!header_seen) {
    return make_error(ErrorCode::kInvalidArgument,
                      source + ": empty, expected the header '" + kAdcCsvHeader + "'");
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

 protected:
  Status do_open() override {
    if (channel_mask_ == 0) {
      return make_error(ErrorCode::kInvalidArgument, name() + ": channel_mask enables nothing");
    }
    std::ifstream in(path_, std::ios::binary);
    if (!in) return make_error(ErrorCode::kNotFound, name() + ": cannot read " + path_);
    std::ostringstream text;
    text << in.rdbuf();
    auto samples = parse_adc_csv(text.str(), path_);
    if (!samples) return samples.error();
    samples_ = std::move(samples.value());
    opened_ = true;
    return ok_status();
  }

 private:
  std::string path_;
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
