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

#include "vtolpilot/flight/flight_logic.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/camera.hpp"
#include "vtolpilot/hal/rangefinder.hpp"
#include "vtolpilot/hal/serial_link.hpp"
#include "vtolpilot/hal/status_light.hpp"
#include "vtolpilot/link/fc_link.hpp"
#include "vtolpilot/loop/config.hpp"
#include "vtolpilot/loop/perception.hpp"
#include "vtolpilot/loop/service.hpp"
#include "vtolpilot/loop/supervisor.hpp"
#include "vtolpilot/loop/timing.hpp"
#include "vtolpilot/sense/laser_height.hpp"
#include "vtolpilot/sense/sonar.hpp"
#include "vtolpilot/sense/sonar_height.hpp"

namespace vtol {

class FlightRecorder;

struct LoopDevices {
  Camera& camera;
  Adc& adc;
  SerialLink& serial;
  StatusLight& light;
  Rangefinder* rangefinder = nullptr;  // <rangefinder type="none">: none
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

enum class StopReason { kNone, kRequested, kEndOfRecording, kTickLimit };
const char* to_string(StopReason reason);

struct LoopSummary {
  std::uint64_t ticks = 0;
  std::uint64_t frames = 0;
  StopReason reason = StopReason::kNone;
  SupervisorState final_state = SupervisorState::kInitialising;
  FlightState final_flight_state = FlightState::kStandby;
  TimingReport timing;
  LinkParserStats parser;
  FcLinkCounters link;
  // Why the recording stopped mid-run (a full disk, a write error); empty while it records or
  // when there is none. The loop flies on: a recording is never worth a flight.
  std::string recording_failure;
};

class Loop {
 public:
  Loop(const Config& config, LoopDevices devices, LoopTime time, LoopServices services);

  // Opens every device (without throwing on failure: the supervisor then reports the fault
  // and never engages) and tells the service manager we are up. Once only.
  void start();
  // After start(): every device opened and the vision stage built; else what failed.
  bool devices_opened() const { return opened_; }
  const std::string& open_failure() const { return open_failure_; }
  // One tick; false when the loop should end.
  bool tick();
  // start() (unless done), then ticks until stopped or max_ticks (0: no limit). A replay also
  // ends when a recorded device has nothing left (the shortest stream).
  LoopSummary run(std::uint64_t max_ticks = 0);

  const LoopSummary& summary() const { return summary_; }
  const Supervisor& supervisor() const { return supervisor_; }
  const FcLink& fc_link() const { return fc_link_; }
  const FlightLogic& flight() const { return flight_; }
  // The terrain map's estimator (<terrain enabled>), nullptr without one.
  const TerrainEstimator* terrain() const { return terrain_ ? &*terrain_ : nullptr; }
  // The flight logic's output of the last tick (for the simulator's judge).
  const FlightOutput& last_flight_output() const { return last_flight_; }
  // The pad found in the last tick's frame, if any.
  const std::optional<PadDetection>& last_pad() const { return last_pad_; }

 private:
  // What one tick has found and decided so far, handed from step to step.
  struct Tick {
    TimeUs now_us = 0;
    std::optional<Frame> frame;
    bool adc_new = false;
    std::optional<PerceptionOutput> seen;
    std::optional<PadMeasurement> pad_fix;  // the pad seen, with the state it was seen in
    std::optional<FlowMeasurement> flow_fix;
    std::optional<FcTiming> exposure_timing;   // the FC's state and clock at the frame's exposure
    std::optional<TerrainFrameStats> terrain;  // the frame added to the terrain map
    // The FC's local frame jumped by this since the last tick (read with the link, before the
    // frame is placed in it).
    std::optional<Eigen::Vector3d> local_frame_shift_ned_m;
    SupervisorInput health;
    SupervisorOutput decision;
    FlightOutput flight;
    bool engaged = false;
    std::vector<std::string> events;
  };
  // The steps of a tick, in order (README "The loop").
  bool grab(Tick& k);          // 1. false at the end of a recording
  void advance_time(Tick& k);  //    replayed time, or the idle pace without a camera
  void read_adc(Tick& k);      // 2. (and the rangefinder, when there is one)
  void receive(Tick& k);       // 3. the link, then the sonar chain and the FC's altitude
  void sense(Tick& k);
  void perceive(Tick& k);      // 4. the frame at its exposure's state
  void supervise(Tick& k);     // 5. device health and the supervisor's state
  void fly(Tick& k);           //    the flight logic on this tick's state, requests answered
  void transmit(Tick& k);      // 6. what is due to the FC, the light
  void record(Tick& k);        // 7. the decision line (a failed recording stops, not the loop)
  void finish(const Tick& k);  // 8. the summary, the watchdog

  TimeUs now() const { return time_.clock.now_us(); }
  void send(TimeUs now_us, const std::vector<std::uint8_t>& frame);
  // The recorder while it records: nullptr without one or once it failed.
  FlightRecorder* recorder() const;
  // A recorder write's result: the first failure stops the recording, said once to the log (the
  // journal), the FC (STATUSTEXT) and the service manager's status.
  void recorded(const Status& status);
  void log(const std::string& line) const;
  // The flight request this tick carries (the pending one), where it lands or takes off from.
  // The pending request into the flight input; a mission file that cannot be read is an event
  // (the flight logic then refuses: no waypoints).
  void request_into(FlightInput& in, std::vector<std::string>& events) const;
  // Terrain following's height sources (sonar, laser, the terrain map) and the map's lookup.
  void terrain_heights_into(FlightInput& in) const;
  void send_commands(const FlightOutput& out);

  const Config& config_;
  LoopDevices devices_;
  LoopTime time_;
  LoopServices services_;

  Supervisor supervisor_;
  FcLink fc_link_;
  std::optional<Perception> perception_;     // empty when it could not be built: a fault
  std::optional<TerrainEstimator> terrain_;  // with <terrain enabled>: empty is then a fault
  SonarHeight sonar_height_;                 // per-leg filter, ground plane, height filter
  FlightLogic flight_;
  FlightOutput last_flight_;
  Eigen::Vector3d frame_shift_ = Eigen::Vector3d::Zero();  // the link's, handed to the flight
  std::optional<PadDetection> last_pad_;
  std::optional<CompanionRequest> pending_request_;  // answered once the flight logic decided
  std::optional<TimeUs> last_frame_us_;
  std::optional<SonarHeightStep> last_sonar_step_;
  std::optional<TimeUs> last_fc_altitude_us_;
  std::optional<TimeUs> last_work_start_us_;  // the previous tick's, for the period's jitter
  bool started_ = false;
  bool opened_ = false;
  bool camera_opened_ = false;  // devices that failed to open are not touched again
  bool adc_opened_ = false;
  bool serial_opened_ = false;
  bool rangefinder_opened_ = false;
  std::string open_failure_;
  std::string vision_failure_;
  std::optional<TimeUs> next_adc_us_;
  std::optional<TimeUs> next_idle_tick_us_;
  std::optional<AdcSample> last_adc_;
  std::optional<RangeReading> last_range_;  // the rangefinder's newest valid sample
  std::vector<TimedBytes> rx_chunks_;
  bool link_was_alive_ = false;
  bool frame_size_was_ok_ = true;
  LoopSummary summary_;
};

}  // namespace vtol
