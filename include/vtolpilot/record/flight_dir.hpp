// A flight directory (docs/replay-format.md): what one run of the loop saw and did.
//   flight.xml       this file's metadata (format version, clock offset)
//   config.xml       the effective configuration of the run
//   frames/          the camera frames and frames.csv (index,t_us,file)
//   adc.csv          every ADC sample the loop read (t_us,ch0..ch7)
//   flight.tlog      every MAVLink frame received and sent, QGroundControl .tlog format
//   decisions.jsonl  one JSON object per tick
//   timing.json      per-stage durations (the only file that differs between identical replays)
#pragma once

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/camera.hpp"
#include "vtolpilot/link/tlog.hpp"
#include "vtolpilot/record/record_options.hpp"

namespace vtol {

constexpr int kFlightFormatVersion = 1;

struct FlightMeta {
  int format_version = kFlightFormatVersion;
  // Unix-epoch time minus the loop's monotonic time: tlog stamps are t_us + this.
  TimeUs epoch_offset_us = 0;
  std::string producer;  // the vtolpilot version that wrote it
  std::string source;    // "run", "replay" or "sim"
};

// flight.xml is one element, <flight format_version=… epoch_offset_us=… producer=… source=…/>:
// the writer formats it and saves the text, the reader loads the file and parses the text (the
// parser alone is what the fuzz target runs; source names the text in errors).
std::string format_flight_meta(const FlightMeta& meta);
Expected<FlightMeta> parse_flight_meta(const std::string& text, const std::string& source);
Status write_flight_meta(const std::string& dir, const FlightMeta& meta);
Expected<FlightMeta> read_flight_meta(const std::string& dir);

struct FlightPaths {
  std::string dir;
  std::string meta() const { return dir + "/flight.xml"; }
  std::string config() const { return dir + "/config.xml"; }
  std::string frames() const { return dir + "/frames"; }
  std::string frames_csv() const { return dir + "/frames/frames.csv"; }
  std::string adc() const { return dir + "/adc.csv"; }
  std::string tlog() const { return dir + "/flight.tlog"; }
  std::string decisions() const { return dir + "/decisions.jsonl"; }
  std::string timing() const { return dir + "/timing.json"; }
};

struct RecorderContents {
  bool sensors = true;  // frames and ADC samples (a recording); off for replay outputs
};

class FrameWriter;
class AdcWriter;

// Writes a flight directory as the loop runs; flushes at the loop's flush interval so that a
// killed process loses at most that much.
class FlightRecorder {
 public:
  static Expected<std::unique_ptr<FlightRecorder>> open(const std::string& dir,
                                                        const RecordOptions& options,
                                                        RecorderContents contents,
                                                        const FlightMeta& meta,
                                                        const std::string& effective_config_xml);
  ~FlightRecorder();

  Status frame(const Frame& frame);
  Status adc(const AdcSample& sample);
  Status link_frame(TimeUs t_us, const std::vector<std::uint8_t>& raw);
  Status decision(const std::string& json_line);
  Status flush_if_due(TimeUs now_us, TimeUs interval_us);
  Status finish(const std::string& timing_json);
  const FlightPaths& paths() const { return paths_; }

 private:
  FlightRecorder() = default;
  Status flush();

  FlightPaths paths_;
  FlightMeta meta_;
  std::unique_ptr<FrameWriter> frames_;
  std::unique_ptr<AdcWriter> adc_;
  std::optional<mavlink::TlogWriter> tlog_;
  std::FILE* decisions_ = nullptr;
  std::optional<TimeUs> last_flush_us_;
  std::optional<TimeUs> last_adc_t_us_;
};

}  // namespace vtol
