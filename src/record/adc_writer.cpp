#include "vtolpilot/record/adc_writer.hpp"

#include <filesystem>

#include "vtolpilot/hal/adc_backends.hpp"

namespace vtol {

namespace {
constexpr TimeUs kFlushIntervalUs = 1 * kUsPerSecond;
}  // namespace

AdcWriter::AdcWriter(std::string path, std::unique_ptr<std::ofstream> out)
    : path_(std::move(path)), out_(std::move(out)) {}

AdcWriter::~AdcWriter() {
  if (out_) (void)flush();
}

Expected<AdcWriter> AdcWriter::open(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::filesystem::create_directories(parent, ec);
    if (ec) {
      return make_error(ErrorCode::kIo,
                        "adc writer: cannot create " + parent.string() + ": " + ec.message());
    }
  }
  if (std::filesystem::exists(path, ec)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "adc writer: " + path + " exists; not overwriting it");
  }
  auto out = std::make_unique<std::ofstream>(path, std::ios::binary | std::ios::trunc);
  *out << kAdcCsvHeader << '\n';
  out->flush();
  if (!*out) return make_error(ErrorCode::kIo, "adc writer: cannot write " + path);
  return AdcWriter(path, std::move(out));
}

Status AdcWriter::write(const AdcSample& sample) {
  if (!out_) return make_error(ErrorCode::kIo, "adc writer: moved from");
  if (any_written_ && sample.t_us <= last_t_us_) {
    return make_error(ErrorCode::kInvalidArgument,
                      "adc writer: sample at " + std::to_string(sample.t_us) +
                          " us does not follow the one at " + std::to_string(last_t_us_) + " us");
  }
  for (int channel = 0; channel < kAdcMaxChannels; ++channel) {
    if (sample.valid(channel) && sample.counts[static_cast<std::size_t>(channel)] > kAdcMaxCounts) {
      return make_error(ErrorCode::kInvalidArgument,
                        "adc writer: channel " + std::to_string(channel) + " count " +
                            std::to_string(sample.counts[static_cast<std::size_t>(channel)]) +
                            " exceeds 10 bits");
    }
  }
  *out_ << format_adc_csv_row(sample);
  if (!*out_) return make_error(ErrorCode::kIo, "adc writer: cannot write " + path_);
  const bool first = !any_written_;
  any_written_ = true;
  last_t_us_ = sample.t_us;
  if (first || sample.t_us - last_flush_t_us_ >= kFlushIntervalUs) return flush();
  return ok_status();
}

Status AdcWriter::flush() {
  if (!out_) return make_error(ErrorCode::kIo, "adc writer: moved from");
  out_->flush();
  if (!*out_) return make_error(ErrorCode::kIo, "adc writer: cannot flush " + path_);
  last_flush_t_us_ = last_t_us_;
  return ok_status();
}

}  // namespace vtol
