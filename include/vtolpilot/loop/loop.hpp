// The real-time loop: one tick per camera frame. Each tick grabs a frame, reads the ADC when it
// is due, drains and parses the serial link, runs the stages, sends what they decided, drives
// the status light, logs one decision line and pets the watchdog. The stages themselves are
// pure; all I/O and time reading happens here.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vtolpilot/app/config.hpp"
#include "vtolpilot/flight/flight_logic.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/camera.hpp"
#include "vtolpilot/hal/serial_link.hpp"
#include "vtolpilot/hal/status_light.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/loop/fc_link.hpp"
#include "vtolpilot/loop/perception.hpp"
#include "vtolpilot/loop/service.hpp"
#include "vtolpilot/loop/supervisor.hpp"
#include "vtolpilot/loop/timing.hpp"
#include "vtolpilot/sense/sonar.hpp"
#include "vtolpilot/sense/sonar_height.hpp"

namespace vtol {

class FlightRecorder;

struct LoopDevices {
  Camera& camera;
  Adc& adc;
  SerialLink& serial;
  StatusLight& light;
};

// Where the loop's time comes from. Live: a monotonic clock. Replay: a simulated clock the loop
// sets to each frame's capture time, so the run is deterministic and as fast as the CPU allows.
struct LoopTime {
  const Clock& clock;
  SimClock* replay = nullptr;  // non-null: replayed time
  const Clock& profiler;       // real time for the stage durations, whatever the loop runs on
  // Live only: sleeps until the given time on `clock` when no frame paced the tick.
  std::function<void(TimeUs)> wait_until;
};

struct LoopServices {
  ServiceNotifier& notifier;
  StopSource& stop;
  FlightRecorder* recorder = nullptr;           // optional
  std::function<void(const std::string&)> log;  // human log: state changes, not every frame
};

enum class StopReason { kNone, kRequested, kEndOfRecording, kTickLimit, kRecorderFailed };
const char* to_string(StopReason reason);

struct LoopSummary {
  std::uint64_t ticks = 0;
  std::uint64_t frames = 0;
  StopReason reason = StopReason::kNone;
  SupervisorState final_state = SupervisorState::kInitialising;
  FlightState final_flight_state = FlightState::kStandby;
  TimingReport timing;
  mavlink::ParserStats parser;
  FcLinkCounters link;
};

class Loop {
 public:
  Loop(const Config& config, LoopDevices devices, LoopTime time, LoopServices services);

  // Opens every device (without throwing on failure: the supervisor then reports the fault
  // and never engages) and tells the service manager we are up.
  void start();
  // One tick; false when the loop should end.
  bool tick();
  // start(), then ticks until stopped or max_ticks (0: no limit).
  LoopSummary run(std::uint64_t max_ticks = 0);

  const LoopSummary& summary() const { return summary_; }
  const Supervisor& supervisor() const { return supervisor_; }
  const FcLink& fc_link() const { return fc_link_; }
  const FlightLogic& flight() const { return flight_; }
  // The flight logic's output of the last tick (for the simulator's judge).
  const FlightOutput& last_flight_output() const { return last_flight_; }
  // The pad found in the last tick's frame, if any.
  const std::optional<PadDetection>& last_pad() const { return last_pad_; }

 private:
  TimeUs now() const { return time_.clock.now_us(); }
  void send(TimeUs now_us, const std::vector<std::uint8_t>& frame);
  void log(const std::string& line) const;
  FcState fc_state(TimeUs now_us);
  // Every sonar reads below its minimum range and the FC says it is on the ground (or
  // disarmed): the vehicle stands on its legs.
  bool standing_on_the_ground(TimeUs now_us) const;
  // Turns the commands addressed to us into at most one flight request (answering each).
  void take_requests(FlightInput& in, std::vector<std::string>& events);
  void send_commands(const FlightOutput& out);

  const Config& config_;
  LoopDevices devices_;
  LoopTime time_;
  LoopServices services_;

  Supervisor supervisor_;
  FcLink fc_link_;
  std::optional<Perception> perception_;  // empty when it could not be built: a fault
  SonarHeight sonar_height_;              // per-leg filter, ground plane, height filter
  FlightLogic flight_;
  FlightOutput last_flight_;
  std::optional<PadDetection> last_pad_;
  std::optional<CompanionCommand> pending_request_;  // answered once the flight logic decided
  std::uint64_t acks_seen_ = 0;
  // The FC's mode when we asked for control: where a hand-back returns it to.
  std::optional<std::uint32_t> hand_back_mode_;
  std::optional<TimeUs> last_frame_us_;
  std::optional<SonarHeightStep> last_sonar_step_;
  std::optional<TimeUs> last_fc_altitude_us_;
  mavlink::Parser parser_;
  bool opened_ = false;
  bool camera_opened_ = false;  // devices that failed to open are not touched again
  bool adc_opened_ = false;
  bool serial_opened_ = false;
  std::string open_failure_;
  std::string vision_failure_;
  std::optional<TimeUs> next_adc_us_;
  std::optional<TimeUs> next_idle_tick_us_;
  std::optional<AdcSample> last_adc_;
  std::vector<std::uint8_t> rx_buffer_;
  std::vector<mavlink::Frame> rx_frames_;
  bool link_was_alive_ = false;
  bool frame_size_was_ok_ = true;
  LoopSummary summary_;
};

}  // namespace vtol
