#include "vtolpilot/sim/world.hpp"

#include <algorithm>
#include <cmath>

#include "vtolpilot/flight/flight_logic.hpp"
#include "vtolpilot/hal/adc_backends.hpp"
#include "vtolpilot/link/autopilot_modes.hpp"
#include "vtolpilot/link/mavlink_frame.hpp"

namespace vtol {

using config::Dimension;

void describe(config::Schema& s, SimSonarOptions& o) {
  s.number("rate", o.rate_hz, Dimension::kFrequency, 1, 50, "Ranging rate of each sonar");
  s.number("noise", o.noise_sigma_m, Dimension::kLength, 0, 1, "Range noise, 1σ per reading");
  s.number("spike_probability", o.spike_probability, Dimension::kRatio, 0, 1,
           "Chance per reading of a random range (a spurious echo)");
  s.number("beam_half_angle", o.beam_half_angle_rad, Dimension::kAngle, 0.01, 1.5,
           "Beam tilt from the vertical past which the ground echo is lost (reads maximum)");
}

void describe(config::Schema& s, SimFaultOptions& o) {
  s.flag("pad_visible", o.pad_visible, "false: there is no pad to find");
  s.number("occlusion_height", o.occlusion_height_m, Dimension::kLength, -1, 100,
           "The pad is covered when the vehicle first comes down to this height (negative: never)");
  s.number("occlusion_duration", o.occlusion_duration_s, Dimension::kRatio, 0, 1e4,
           "Seconds the pad stays covered");
  s.number("sonar_failure_height", o.sonar_failure_height_m, Dimension::kLength, -1, 100,
           "Sonars die (read 0 V) from this height down (negative: never)");
  s.integer("sonar_failed_legs", o.sonar_failed_legs, 1, 4, "How many sonars die (the first N)");
  s.number("camera_stall_height", o.camera_stall_height_m, Dimension::kLength, -1, 100,
           "The camera stops delivering at this height (negative: never)");
  s.number("camera_stall_duration", o.camera_stall_duration_s, Dimension::kRatio, 0, 1e4,
           "Seconds the camera stays stalled");
  s.number("link_loss_height", o.link_loss_height_m, Dimension::kLength, -1, 100,
           "The serial link goes silent both ways at this height (negative: never)");
  s.number("link_loss_duration", o.link_loss_duration_s, Dimension::kRatio, 0, 1e4,
           "Seconds the link stays silent");
  s.integer("distractors", o.distractors, 0, 100, "Red patches on the ground that are not the pad");
  s.number("decoy_distance", o.decoy_distance_m, Dimension::kLength, -1, 100,
           "A second pad, the same red disc, this far from the pad in a random direction "
           "(negative: none)");
  s.number("gps_glitch_height", o.gps_glitch_height_m, Dimension::kLength, -1, 100,
           "The flight controller's local position jumps (a GPS glitch) when the vehicle first "
           "comes down to this height (negative: never)");
  s.number("gps_glitch", o.gps_glitch_m, Dimension::kLength, 0, 100,
           "Size of that jump, horizontal, in a random direction; it stays");
  std::vector<std::string> states{"none"};
  for (int i = 0; i <= static_cast<int>(FlightState::kFollow); ++i) {
    states.emplace_back(to_string(static_cast<FlightState>(i)));
  }
  s.choice("pilot_takeover_state", o.pilot_takeover_state, states,
           "The pilot switches the flight controller to position hold (PX4 POSCTL, ArduPilot "
           "LOITER) when the flight logic enters this state (none: never)");
  s.number("request_repeat", o.request_repeat_s, Dimension::kRatio, 0, 1e4,
           "Seconds between repeats of the ground station's request (NAV_LAND again while "
           "landing; 0: sent once)");
  s.number("request_retry", o.request_retry_s, Dimension::kRatio, 0, 60,
           "Seconds after which the ground station sends an unanswered request again (no "
           "COMMAND_ACK from us), at most 5 times, as MAVLink's command protocol does (0: never)");
  s.flag("fc_refuses_control", o.fc_refuses_control,
         "The flight controller denies the switch to OFFBOARD / GUIDED (a mode it will not "
         "enter)");
  s.flag("fc_refuses_arming", o.fc_refuses_arming,
         "The flight controller denies arming (a failed pre-arm check)");
  s.number("fc_reboot_height", o.fc_reboot_height_m, Dimension::kLength, -1, 100,
           "The flight controller reboots in flight when the vehicle first comes down to this "
           "height: silent, then a new boot clock, a new local origin, position hold (negative: "
           "never)");
  s.number("fc_reboot_gap", o.fc_reboot_gap_s, Dimension::kRatio, 0, 60,
           "Seconds the rebooting flight controller is silent");
  s.number("serial_garbage_rate", o.serial_garbage_rate_hz, Dimension::kFrequency, 0, 100,
           "Bursts of random bytes on the serial link per second, each way, the whole run "
           "(0: none)");
  s.integer("serial_garbage_max", o.serial_garbage_max_bytes, 1, 4096,
            "Largest burst of random bytes (each 1 … this)");
  s.number("serial_frame_loss", o.serial_frame_loss, Dimension::kRatio, 0, 1,
           "Chance that a MAVLink frame is lost on the serial link, each way, the whole run");
  s.number("frame_drop_rate", o.frame_drop_rate_hz, Dimension::kFrequency, 0, 30,
           "Bursts of dropped camera frames per second, the whole run (0: none)");
  s.integer("frame_drop_max", o.frame_drop_max, 1, 300,
            "Largest burst of dropped frames (each 1 … this)");
  s.duration("exposure_jitter", o.exposure_jitter_us, 0, kUsPerSecond,
             "Each frame is delivered up to this much later than capture_latency (uniform, in "
             "order: frames behind a late one wait in a 4-buffer queue, more are lost); stamped "
             "with the true exposure");
  s.number("sonar_stuck_height", o.sonar_stuck_height_m, Dimension::kLength, -1, 100,
           "Sonars stick at the reading they had when the vehicle first comes down to this "
           "height, for good (negative: never)");
  s.integer("sonar_stuck_legs", o.sonar_stuck_legs, 1, 4, "How many sonars stick (the first N)");
  s.flag("request_on_ground", o.request_on_ground,
         "Landing: the vehicle stands disarmed on the pad when the request comes");
}

void describe(config::Schema& s, SimOptions& o) {
  s.text("scenario", o.scenario,
         "Named preset (vtolpilot sim --help lists them), applied over the values below: it "
         "sets the mission, wind and faults it is about");
  s.choice("flight_stack", o.flight_stack, {"model", "px4-sitl"},
           "Who flies the vehicle: model = our vehicle and flight-controller models in simulated "
           "time; px4-sitl = PX4 SITL (SIH physics) as vehicle and flight controller, in real "
           "time, the daemon talking to it over UDP (see <px4_sitl>)");
  s.choice("mission", o.mission, {"land", "takeoff", "follow"},
           "What the ground station asks for: a landing (NAV_LAND), a take-off (NAV_TAKEOFF) or "
           "terrain following (MISSION_START), the latter two from the air");
  s.choice("role", o.role, {"steer", "report"},
           "steer: the ground station asks the daemon, which flies the flight controller; "
           "report: the daemon only sends LANDING_TARGET and the ground station switches the FC "
           "to its own precision landing (PX4 AUTO.PRECLAND, PLD_* parameters; px4-sitl, land "
           "only)");
  s.number("start_height", o.start_height_m, Dimension::kLength, 1, 50,
           "Landing: hover height above the ground when the request comes");
  s.number("max_start_offset", o.max_start_offset_m, Dimension::kLength, 0, 50,
           "Landing: largest horizontal distance of the start from the pad (GPS error)");
  s.number("takeoff_offset", o.takeoff_offset_m, Dimension::kLength, 0, 0.7,
           "Take-off: largest distance of the vehicle from the pad's centre");
  s.duration("request_delay", o.request_delay_us, 0, 60 * kUsPerSecond,
             "When the ground station's NAV_LAND / NAV_TAKEOFF comes, after the start");
  s.duration("time_limit", o.time_limit_us, kUsPerSecond, 3600 * kUsPerSecond,
             "A run still going then ends and is judged as it is");
  s.number("physics_rate", o.physics_rate_hz, Dimension::kFrequency, 100, 5000,
           "Integration rate of the vehicle and the flight controller");
  s.duration("capture_latency", o.capture_latency_us, 0, kUsPerSecond,
             "Exposure to frame delivery");
  s.duration("link_latency", o.link_latency_us, 0, kUsPerSecond, "Serial latency, each way");
  s.duration("link_jitter", o.link_jitter_us, 0, kUsPerSecond,
             "Extra delay FC to us, uniform in 0 … this (bytes keep their order)");
  s.number("pad_north", o.pad_ne_m.x(), Dimension::kLength, -1000, 1000, "Pad centre, north");
  s.number("pad_east", o.pad_ne_m.y(), Dimension::kLength, -1000, 1000, "Pad centre, east");
  s.child("airframe", "The simulated quadrotor",
          [&o](config::Schema& c) { describe(c, o.airframe); });
  s.child("wind", "Steady wind, gusts and turbulence",
          [&o](config::Schema& c) { describe(c, o.wind); });
  s.child("fc", "The simulated flight controller", [&o](config::Schema& c) { describe(c, o.fc); });
  s.child("px4_sitl", "PX4 SITL, when flight_stack is px4-sitl",
          [&o](config::Schema& c) { describe(c, o.px4); });
  s.child("sonar", "The simulated sonars", [&o](config::Schema& c) { describe(c, o.sonar); });
  s.child("faults", "The scenario's faults", [&o](config::Schema& c) { describe(c, o.faults); });
  s.child("terrain",
          "The ground's shape and its feature-poor patches (flight_stack model; PX4 SITL's "
          "ground stays flat)",
          [&o](config::Schema& c) { describe(c, o.terrain); });
}

double ground_contact_z_ned_m(const Terrain& terrain, const AirframeOptions& airframe,
                              const Eigen::Vector2d& ne_m, double yaw_rad) {
  double z = terrain.ground_z_ned_m(ne_m);
  if (terrain.flat()) return z;
  // The feet: under the rotors (the legs' footprint), turned with the heading.
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  for (const Eigen::Vector3d& r : rotor_positions_body_m(airframe)) {
    const Eigen::Vector2d foot =
        ne_m + Eigen::Vector2d(c * r.x() - s * r.y(), s * r.x() + c * r.y());
    z = std::min(z, terrain.ground_z_ned_m(foot));
  }
  return z;
}

namespace {

constexpr TimeUs kStartUs = 10 * kUsPerSecond;  // the world's clock at the start of a run

Eigen::Vector2d random_in_disc(std::mt19937_64& rng, double radius_m) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = radius_m * std::sqrt(u(rng));
  const double a = 2.0 * M_PI * u(rng);
  return Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
}

bool starts_on_ground(const SimOptions& o) {
  return o.mission == "takeoff" || (o.mission == "land" && o.faults.request_on_ground);
}

VehicleState initial_state(const SimOptions& o, const Terrain& terrain, std::mt19937_64& rng) {
  if (starts_on_ground(o)) {
    const Eigen::Vector2d ne = o.pad_ne_m + random_in_disc(rng, o.takeoff_offset_m);
    return resting_state(o.airframe, ne, 0.0, ground_contact_z_ned_m(terrain, o.airframe, ne, 0.0));
  }
  // start_height above the ground under the start.
  const Eigen::Vector2d ne = o.pad_ne_m + random_in_disc(rng, o.max_start_offset_m);
  const double ground_z = terrain.ground_z_ned_m(ne);
  return hover_state(o.airframe, Eigen::Vector3d(ne.x(), ne.y(), ground_z - o.start_height_m), 0.0,
                     ground_contact_z_ned_m(terrain, o.airframe, ne, 0.0));
}

}  // namespace

SimWorld::SimWorld(const Config& config, const SimOptions& options, std::uint64_t seed)
    : config_(config),
      options_(options),
      clock_(kStartUs),
      t0_us_(kStartUs),
      terrain_(std::make_shared<const Terrain>(options.terrain, options.pad_ne_m,
                                               config.detector.pad_radius_m, seed)),
      random_(seed),
      vehicle_(options.airframe, initial_state(options, *terrain_, random_.rng)),
      wind_(options.wind, seed ^ 0x9E3779B97F4A7C15ULL),
      fc_(options.fc, options.airframe, seed ^ 0xC2B2AE3D27D4EB4FULL, kStartUs),
      sensors_(config, options, options.pad_ne_m, seed, terrain_) {
  fc_.set_terrain(terrain_);
  fc_.refuse_control(options_.faults.fc_refuses_control);
  fc_.refuse_arming(options_.faults.fc_refuses_arming);
  physics_us_ = kStartUs;
  last_write_us_ = kStartUs;
  physics_dt_us_ = std::max<TimeUs>(100, s_to_us(1.0 / options_.physics_rate_hz));
  frame_period_us_ = s_to_us(1.0 / config_.camera.rate_hz);
  next_exposure_us_ = kStartUs + frame_period_us_;
  sonar_period_us_ = s_to_us(1.0 / options_.sonar.rate_hz);
  next_sonar_us_ = kStartUs;

  const bool on_ground = starts_on_ground(options_);
  fc_.start(on_ground ? mavlink::FlightMode::kPosition : mavlink::FlightMode::kHold, !on_ground,
            vehicle_.state(), kStartUs);
  sensors_.range_sonars(kStartUs, vehicle_.state(), random_);
}

bool SimWorld::link_down(TimeUs t_us) const {
  return sensors_.fault_active(SimFault::kLink, t_us);
}

void SimWorld::advance_to(TimeUs t_us) {
  while (physics_us_ + physics_dt_us_ <= t_us) {
    physics_us_ += physics_dt_us_;
    physics_step(physics_us_, us_to_s(physics_dt_us_));
  }
  if (t_us > clock_.now_us()) clock_.set_us(t_us);
}

void SimWorld::physics_step(TimeUs t_us, double dt_s) {
  // The request at request_delay, and again every request_repeat if set.
  const TimeUs request_us = t0_us_ + options_.request_delay_us;
  const TimeUs repeat_us = s_to_us(options_.faults.request_repeat_s);
  bool request_due =
      t_us >= request_us && (repeat_us > 0 ? (t_us - request_us) % repeat_us < physics_dt_us_
                                           : t_us - physics_dt_us_ < request_us);
  const bool takeoff = options_.mission == "takeoff";
  const std::uint16_t request = takeoff                        ? mavlink::kMavCmdNavTakeoff
                                : options_.mission == "follow" ? mavlink::kMavCmdMissionStart
                                                               : mavlink::kMavCmdNavLand;
  // MAVLink's command protocol: an unanswered command is sent again (at most kRequestRetries).
  const TimeUs retry_us = s_to_us(options_.faults.request_retry_s);
  if (retry_us > 0 && request_sent_us_ && request_attempts_ <= kRequestRetries &&
      t_us - *request_sent_us_ >= retry_us) {
    const auto& acks = fc_.companion_acks();
    request_due = request_due || std::none_of(acks.begin(), acks.end(), [request](const auto& a) {
                    return a.command == request;
                  });
    if (!request_due) request_attempts_ = kRequestRetries + 1;  // answered: done
  }
  if (request_due) {
    std::array<float, 7> params{};
    if (takeoff) params[6] = static_cast<float>(config_.flight.landing.h1_m);
    fc_.send_companion_command(request, params);
    request_sent_us_ = t_us;
    ++request_attempts_;
  }
  while (!to_fc_.empty() && to_fc_.front().first <= t_us) {
    fc_.receive(to_fc_.front().first, to_fc_.front().second.data(), to_fc_.front().second.size());
    to_fc_.pop_front();
  }
  sensors_.update_triggers(t_us, t_us >= t0_us_ + options_.request_delay_us,
                           height_above_ground_m(vehicle_.state().p_ned_m));
  if (!gps_glitched_ && sensors_.fault_active(SimFault::kGpsGlitch, t_us)) {
    const double angle = 2.0 * M_PI * random_.uniform(random_.rng);
    fc_.jump_position_estimate(options_.faults.gps_glitch_m *
                               Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    gps_glitched_ = true;
  }
  if (!fc_rebooted_ && sensors_.fault_active(SimFault::kFcReboot, t_us)) {
    fc_.reboot(t_us, s_to_us(options_.faults.fc_reboot_gap_s));
    fc_rebooted_ = true;
  }
  const Eigen::Vector3d wind = wind_.step(dt_s);
  fc_out_.clear();
  const std::array<double, 4> command = fc_.step(t_us, dt_s, vehicle_.state(), fc_out_);
  const VehicleState& v = vehicle_.state();
  vehicle_.step(dt_s, command, wind,
                ground_contact_z_ned_m(*terrain_, options_.airframe, v.p_ned_m.head<2>(),
                                       terrain_->flat() ? 0.0 : v.yaw_rad()));
  if (!link_down(t_us)) {
    damage_serial(fc_out_, dt_s);
    if (!fc_out_.empty()) {
      // A byte stream keeps its order: jitter delays a chunk, and those behind it wait.
      TimeUs arrival = t_us + options_.link_latency_us;
      if (options_.link_jitter_us > 0)
        arrival += static_cast<TimeUs>(random_.uniform(random_.rng) *
                                       static_cast<double>(options_.link_jitter_us));
      if (!from_fc_.empty()) arrival = std::max(arrival, from_fc_.back().first);
      from_fc_.emplace_back(arrival, fc_out_);
    }
  }
  if (t_us >= next_sonar_us_) {
    sensors_.range_sonars(t_us, vehicle_.state(), random_);
    next_sonar_us_ += sonar_period_us_;
  }
}

std::optional<Frame> SimWorld::next_frame() {
  if (camera_queue_.empty()) expose_frame();
  // Frames exposed before the front one is delivered wait behind it (rendered at their own
  // exposure, from the state then).
  while (next_exposure_us_ <= camera_queue_.front().delivery_us) expose_frame();
  QueuedFrame front = std::move(camera_queue_.front());
  camera_queue_.pop_front();
  advance_to(front.delivery_us);
  return std::move(front.frame);
}

void SimWorld::expose_frame() {
  const SimFaultOptions& f = options_.faults;
  const TimeUs t_exposure_us = next_exposure_us_;
  next_exposure_us_ += frame_period_us_;
  advance_to(t_exposure_us);
  // Drop bursts: one may start at each exposure, at the scenario's rate.
  if (f.frame_drop_rate_hz > 0.0 && frames_to_drop_ == 0 &&
      random_.uniform(random_.rng) < f.frame_drop_rate_hz * us_to_s(frame_period_us_)) {
    frames_to_drop_ = 1 + static_cast<int>(random_.uniform(random_.rng) * f.frame_drop_max);
  }
  const bool dropped = frames_to_drop_ > 0;
  if (dropped) --frames_to_drop_;
  QueuedFrame q;
  q.delivery_us = t_exposure_us + options_.capture_latency_us;
  if (f.exposure_jitter_us > 0) {
    q.delivery_us += static_cast<TimeUs>(random_.uniform(random_.rng) *
                                         static_cast<double>(f.exposure_jitter_us));
    // In order: one delivered late holds back those behind it.
    if (!camera_queue_.empty())
      q.delivery_us = std::max(q.delivery_us, camera_queue_.back().delivery_us);
  }
  // The driver's buffers all full: this exposure is lost.
  if (camera_queue_.size() >= kCameraBuffers) return;
  if (!dropped && !sensors_.fault_active(SimFault::kCamera, t_exposure_us)) {
    q.frame = sensors_.render(t_exposure_us, vehicle_.state());
  }
  camera_queue_.push_back(std::move(q));
}

void SimWorld::damage_serial(std::vector<std::uint8_t>& bytes, double dt_s) {
  const SimFaultOptions& f = options_.faults;
  if (f.serial_frame_loss > 0.0 && !bytes.empty()) {
    // Frame by frame, as long as each frame's header says; anything else passes as it is.
    std::vector<std::uint8_t> kept;
    std::size_t i = 0;
    while (i < bytes.size()) {
      const std::size_t n =
          std::min(mavlink::claimed_frame_length(bytes.data() + i, bytes.size() - i).value_or(1),
                   bytes.size() - i);
      if (n == 1 || random_.uniform(random_.rng) >= f.serial_frame_loss)
        kept.insert(kept.end(), bytes.begin() + static_cast<std::ptrdiff_t>(i),
                    bytes.begin() + static_cast<std::ptrdiff_t>(i + n));
      i += n;
    }
    bytes.swap(kept);
  }
  if (f.serial_garbage_rate_hz > 0.0 &&
      random_.uniform(random_.rng) < f.serial_garbage_rate_hz * dt_s) {
    const auto n =
        1 + static_cast<std::size_t>(random_.uniform(random_.rng) * f.serial_garbage_max_bytes);
    std::vector<std::uint8_t> burst(n);
    for (std::uint8_t& b : burst) b = static_cast<std::uint8_t>(random_.rng() & 0xFF);
    const auto at = static_cast<std::ptrdiff_t>(random_.uniform(random_.rng) *
                                                static_cast<double>(bytes.size() + 1));
    bytes.insert(bytes.begin() + std::min<std::ptrdiff_t>(at, bytes.size()), burst.begin(),
                 burst.end());
  }
}

AdcSample SimWorld::adc_sample(TimeUs now_us) {
  advance_to(now_us);
  return sensors_.adc_sample(now_us);
}

std::size_t SimWorld::read_serial(TimeUs now_us, std::vector<TimedBytes>& out) {
  advance_to(now_us);
  std::size_t n = 0;
  while (!from_fc_.empty() && from_fc_.front().first <= now_us) {
    n += from_fc_.front().second.size();
    out.push_back(TimedBytes{from_fc_.front().first, std::move(from_fc_.front().second)});
    from_fc_.pop_front();
  }
  return n;
}

void SimWorld::read_serial(TimeUs now_us, std::vector<std::uint8_t>& out) {
  std::vector<TimedBytes> chunks;
  read_serial(now_us, chunks);
  for (const TimedBytes& c : chunks) out.insert(out.end(), c.bytes.begin(), c.bytes.end());
}

void SimWorld::write_serial(TimeUs now_us, const std::uint8_t* data, std::size_t size) {
  if (link_down(now_us)) return;
  std::vector<std::uint8_t> bytes(data, data + size);
  damage_serial(bytes, us_to_s(std::max<TimeUs>(0, now_us - last_write_us_)));
  last_write_us_ = now_us;
  if (!bytes.empty()) to_fc_.emplace_back(now_us + options_.link_latency_us, std::move(bytes));
}

// ---- The devices ------------------------------------------------------------------------------

namespace {

class SimSerial final : public SerialLink {
 public:
  explicit SimSerial(SimWorld& world)
      : SerialLink("serial (sim)", HealthOptions{}), world_(world) {}
  Expected<std::size_t> read(TimeUs now_us, std::vector<std::uint8_t>& out) override {
    std::vector<TimedBytes> chunks;
    Expected<std::size_t> n = read_timed(now_us, chunks);
    for (const TimedBytes& c : chunks) out.insert(out.end(), c.bytes.begin(), c.bytes.end());
    return n;
  }
  Expected<std::size_t> read_timed(TimeUs now_us, std::vector<TimedBytes>& out) override {
    const std::size_t n = world_.read_serial(now_us, out);
    mutable_health().on_success(now_us);
    return n;
  }
  Status write(TimeUs now_us, const std::uint8_t* data, std::size_t size) override {
    world_.write_serial(now_us, data, size);
    return ok_status();
  }

 protected:
  Status do_open() override { return ok_status(); }

 private:
  SimWorld& world_;
};

}  // namespace

std::unique_ptr<SerialLink> make_sim_serial(SimWorld& world) {
  return std::make_unique<SimSerial>(world);
}

BackendRegistry SimWorld::backends() {
  BackendRegistry r;
  r.cameras["sim"] = [this] { return make_sim_camera(*this); };
  r.adcs["sim"] = [this] { return make_sim_adc(*this); };
  r.serial_links["sim"] = [this] { return make_sim_serial(*this); };
  return r;
}

}  // namespace vtol
