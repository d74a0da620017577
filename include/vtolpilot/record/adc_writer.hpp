// Records ADC samples in the CSV the "csv" ADC replays (t_us,ch0..ch7, empty = channel not
// valid; see hal/adc_backends.hpp).
#pragma once

#include <fstream>
#include <memory>
#include <string>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/hal/adc.hpp"

namespace vtol {

class AdcWriter {
 public:
  // Creates the file (and its folder) and writes the header; fails if the file exists.
  static Expected<AdcWriter> open(const std::string& path);

  AdcWriter(AdcWriter&&) noexcept = default;
  AdcWriter& operator=(AdcWriter&&) noexcept = default;
  ~AdcWriter();  // flushes

  // Samples must come with strictly increasing t_us. Flushed at least once per second of
  // sample time.
  Status write(const AdcSample& sample);
  // Hands the buffered rows to the OS (no fsync).
  Status flush();

  const std::string& path() const { return path_; }

 private:
  AdcWriter(std::string path, std::unique_ptr<std::ofstream> out);

  std::string path_;
  std::unique_ptr<std::ofstream> out_;  // null once moved from
  bool any_written_ = false;
  TimeUs last_t_us_ = 0;
  TimeUs last_flush_t_us_ = 0;
};

}  // namespace vtol
