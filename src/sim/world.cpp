#include "vtolpilot/sim/world.hpp"

#include <algorithm>
#include <cmath>

#include "vtolpilot/flight/flight_logic.hpp"
#include "vtolpilot/hal/adc_backends.hpp"
#include "vtolpilot/link/autopilot_modes.hpp"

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
  s.flag("fc_refuses_control", o.fc_refuses_control,
         "The flight controller denies the switch to OFFBOARD / GUIDED (a mode it will not "
         "enter)");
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

VehicleState initial_state(const SimOptions& o, const Terrain& terrain, std::mt19937_64& rng) {
  if (o.mission == "takeoff") {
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
  physics_us_ = kStartUs;
  physics_dt_us_ = std::max<TimeUs>(100, s_to_us(1.0 / options_.physics_rate_hz));
  frame_period_us_ = s_to_us(1.0 / config_.camera.rate_hz);
  next_exposure_us_ = kStartUs + frame_period_us_;
  sonar_period_us_ = s_to_us(1.0 / options_.sonar.rate_hz);
  next_sonar_us_ = kStartUs;

  const bool takeoff = options_.mission == "takeoff";
  fc_.start(takeoff ? mavlink::FlightMode::kPosition : mavlink::FlightMode::kHold, !takeoff,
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
  const bool request_due =
      t_us >= request_us && (repeat_us > 0 ? (t_us - request_us) % repeat_us < physics_dt_us_
                                           : t_us - physics_dt_us_ < request_us);
  if (request_due) {
    std::array<float, 7> params{};
    const bool takeoff = options_.mission == "takeoff";
    if (takeoff) params[6] = static_cast<float>(config_.flight.landing.h1_m);
    const std::uint16_t command = takeoff                        ? mavlink::kMavCmdNavTakeoff
                                  : options_.mission == "follow" ? mavlink::kMavCmdMissionStart
                                                                 : mavlink::kMavCmdNavLand;
    fc_.send_companion_command(command, params);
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
  const Eigen::Vector3d wind = wind_.step(dt_s);
  fc_out_.clear();
  const std::array<double, 4> command = fc_.step(t_us, dt_s, vehicle_.state(), fc_out_);
  const VehicleState& v = vehicle_.state();
  vehicle_.step(dt_s, command, wind,
                ground_contact_z_ned_m(*terrain_, options_.airframe, v.p_ned_m.head<2>(),
                                       terrain_->flat() ? 0.0 : v.yaw_rad()));
  if (!fc_out_.empty() && !link_down(t_us)) {
    // A byte stream keeps its order: jitter delays a chunk, and those behind it wait.
    TimeUs arrival = t_us + options_.link_latency_us;
    if (options_.link_jitter_us > 0)
      arrival += static_cast<TimeUs>(random_.uniform(random_.rng) *
                                     static_cast<double>(options_.link_jitter_us));
    if (!from_fc_.empty()) arrival = std::max(arrival, from_fc_.back().first);
    from_fc_.emplace_back(arrival, fc_out_);
  }
  if (t_us >= next_sonar_us_) {
    sensors_.range_sonars(t_us, vehicle_.state(), random_);
    next_sonar_us_ += sonar_period_us_;
  }
}

std::optional<Frame> SimWorld::next_frame() {
  const TimeUs t_exposure_us = next_exposure_us_;
  next_exposure_us_ += frame_period_us_;
  advance_to(t_exposure_us);
  std::optional<Frame> frame;
  if (!sensors_.fault_active(SimFault::kCamera, t_exposure_us)) {
    frame = sensors_.render(t_exposure_us, vehicle_.state());
  }
  advance_to(t_exposure_us + options_.capture_latency_us);
  return frame;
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
  to_fc_.emplace_back(now_us + options_.link_latency_us,
                      std::vector<std::uint8_t>(data, data + size));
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
