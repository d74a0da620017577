#include "vtolpilot/sim/px4_world.hpp"

#include <poll.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "vtolpilot/core/geodetic.hpp"
#include "vtolpilot/link/autopilot_modes.hpp"
#include "vtolpilot/link/mavlink_messages.hpp"

namespace vtol {

namespace {

constexpr TimeUs kMaxExtrapolationUs = 100'000;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Eigen::Vector2d random_in_disc(std::mt19937_64& rng, double radius_m) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = radius_m * std::sqrt(u(rng));
  const double a = 2.0 * M_PI * u(rng);
  return Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
}

std::vector<std::string> split_words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

}  // namespace

Px4World::Px4World(const SimConfig& config, std::uint64_t seed)
    : config_(config), options_(config.sim), seed_(seed), random_(seed) {
  frame_period_us_ = s_to_us(1.0 / config_.camera.rate_hz);
  sonar_period_us_ = s_to_us(1.0 / options_.sonar.rate_hz);
}

Px4World::~Px4World() {
  if (relay_ && sensors_) log_(ekf_error_summary());
  relay_.reset();
  process_.reset();
}

Expected<std::unique_ptr<Px4World>> Px4World::start(
    SimConfig& config, std::uint64_t seed, const std::function<void(const std::string&)>& log) {
  std::unique_ptr<Px4World> w(new Px4World(config, seed));
  w->log_ = log ? log : [](const std::string&) {};
  if (Status s = w->boot(config, w->log_); !s) return s.error();
  return w;
}

Status Px4World::boot(SimConfig& config, const std::function<void(const std::string&)>& log) {
  const bool takeoff = options_.mission == "takeoff";
  std::vector<std::string> params;
  const double contact_m = options_.airframe.contact_height_m;
  if (!takeoff) {
    char p[64];
    std::snprintf(p, sizeof p, "MIS_TAKEOFF_ALT=%.2f", options_.start_height_m - contact_m);
    params.push_back(p);
  }
  for (const std::string& kv : split_words(options_.px4.params)) params.push_back(kv);
  Expected<std::unique_ptr<Px4Process>> process = Px4Process::start(options_.px4, params);
  if (!process) return process.error();
  process_ = std::move(process).value();
  log("PX4 SITL instance " + std::to_string(process_->instance()) + " ready (" +
      process_->workdir() + ")");
  Expected<std::unique_ptr<Px4Relay>> relay =
      Px4Relay::open(process_->offboard_port(), process_->system_id());
  if (!relay) return relay.error();
  relay_ = std::move(relay).value();

  // The ground truth and the heartbeat start once PX4 has heard our ground station.
  const TimeUs deadline_us = clock_.now_us() + 10 * kUsPerSecond;
  while (relay_->truth().empty() || !relay_->status().heartbeat) {
    if (clock_.now_us() > deadline_us) {
      return make_error(ErrorCode::kTimeout,
                        "PX4 SITL sends no HIL_STATE_QUATERNION or HEARTBEAT on udp " +
                            std::to_string(process_->offboard_port()) + ":\n" +
                            process_->console_tail(10));
    }
    ::poll(nullptr, 0, 20);
  }
  // A copy: truth() returns its deque by value.
  const mavlink::HilStateQuaternion t0 = relay_->truth().back().state;
  origin_ = {t0.lat_1e7deg * 1e-7, t0.lon_1e7deg * 1e-7, t0.alt_mm * 1e-3};

  if (takeoff) {
    pad_ne_m_ = -random_in_disc(random_.rng, options_.takeoff_offset_m);
  } else {
    if (Status s = take_off_to_start(log); !s) return s;
    const std::optional<VehicleState> v = truth_at(clock_.now_us());
    pad_ne_m_ = v->p_ned_m.head<2>() - random_in_disc(random_.rng, options_.max_start_offset_m);
  }
  sensors_ = std::make_unique<SimSensors>(config_, options_, pad_ne_m_, seed_);

  // The daemon talks to PX4 through the relay, as the vehicle's companion.
  config.serial.type = "udp";
  config.serial.local_address = "127.0.0.1";
  config.serial.local_port = 0;
  config.serial.remote_address = "127.0.0.1";
  config.serial.remote_port = relay_->daemon_port();
  config.mavlink.system_id = process_->system_id();
  config.mavlink.fc_system_id = process_->system_id();
  config.mavlink.fc_component_id = 1;

  t0_us_ = clock_.now_us();
  next_exposure_us_ = t0_us_ + frame_period_us_;
  next_sonar_us_ = t0_us_;
  service(t0_us_);
  return ok_status();
}

Status Px4World::take_off_to_start(const std::function<void(const std::string&)>& log) {
  const TimeUs start_us = clock_.now_us();
  const TimeUs deadline_us = start_us + options_.px4.setup_timeout_us;
  TimeUs next_try_us = start_us;
  TimeUs settled_since_us = -1;  // -1: not settled
  TimeUs next_report_us = start_us;
  const std::uint32_t takeoff_mode = mavlink::px4_custom_mode(4, 2);  // AUTO.TAKEOFF
  while (true) {
    const TimeUs now_us = clock_.now_us();
    const Px4Status st = relay_->status();
    const std::optional<VehicleState> v = truth_at(now_us);
    if (now_us > deadline_us) {
      char state[160];
      std::snprintf(state, sizeof state, "mode 0x%08x, %s, height %.2f m, speed %.2f m/s",
                    st.heartbeat ? st.heartbeat->custom_mode : 0u,
                    st.heartbeat && mavlink::armed(*st.heartbeat) ? "armed" : "disarmed",
                    v ? -v->p_ned_m.z() : -1.0, v ? v->v_ned_m_s.norm() : -1.0);
      return make_error(ErrorCode::kTimeout,
                        "PX4 did not climb to the start height and hold within " +
                            std::to_string(options_.px4.setup_timeout_us / kUsPerSecond) + " s (" +
                            state + "):\n" + process_->console_tail(10));
    }
    const bool armed = st.heartbeat && mavlink::armed(*st.heartbeat);
    if (!armed && now_us >= next_try_us) {
      // NAV_TAKEOFF switches to AUTO.TAKEOFF (to MIS_TAKEOFF_ALT); arming there starts it.
      if (st.heartbeat && st.heartbeat->custom_mode == takeoff_mode) {
        relay_->command_px4(mavlink::kMavCmdComponentArmDisarm, {1, 0, 0, 0, 0, 0, 0});
      } else {
        relay_->command_px4(mavlink::kMavCmdNavTakeoff, {-1, 0, 0, kNaN, kNaN, kNaN, kNaN});
      }
      next_try_us = now_us + 1 * kUsPerSecond;
    }
    for (const std::string& text : relay_->take_statustexts()) log("PX4: " + text);
    (void)relay_->take_gcs_acks();
    const bool holding = st.heartbeat && mavlink::flight_mode_of(mavlink::Autopilot::kPx4,
                                                                 st.heartbeat->custom_mode) ==
                                             mavlink::FlightMode::kHold;
    const bool there =
        v && std::abs(-v->p_ned_m.z() - options_.start_height_m) < 0.3 && v->v_ned_m_s.norm() < 0.3;
    if (v && now_us >= next_report_us) {
      char line[120];
      std::snprintf(line, sizeof line, "PX4 set-up: %s, mode 0x%08x, height %.2f m, speed %.2f m/s",
                    armed ? "armed" : "disarmed", st.heartbeat ? st.heartbeat->custom_mode : 0u,
                    -v->p_ned_m.z(), v->v_ned_m_s.norm());
      log(line);
      next_report_us = now_us + 2 * kUsPerSecond;
    }
    if (armed && holding && there) {
      if (settled_since_us < 0) settled_since_us = now_us;
      if (now_us - settled_since_us >= 1 * kUsPerSecond) break;
    } else {
      settled_since_us = -1;
    }
    ::poll(nullptr, 0, 20);
  }
  log("PX4 holding at the start height after " +
      std::to_string(static_cast<int>(us_to_s(clock_.now_us() - start_us))) + " s");
  return ok_status();
}

std::optional<VehicleState> Px4World::truth_at(TimeUs t_us) const {
  const std::deque<Px4Truth> truth = relay_->truth();
  if (truth.empty()) return std::nullopt;
  const double contact_m = options_.airframe.contact_height_m;
  auto state_of = [&](const Px4Truth& s) {
    VehicleState v;
    const mavlink::HilStateQuaternion& h = s.state;
    v.p_ned_m = local_ned_m(origin_, h.lat_1e7deg * 1e-7, h.lon_1e7deg * 1e-7, h.alt_mm * 1e-3) -
                Eigen::Vector3d(0.0, 0.0, contact_m);
    v.v_ned_m_s = Eigen::Vector3d(h.vx_cm_s, h.vy_cm_s, h.vz_cm_s) * 0.01;
    v.q_ned_body = Eigen::Quaterniond(h.attitude_quaternion[0], h.attitude_quaternion[1],
                                      h.attitude_quaternion[2], h.attitude_quaternion[3])
                       .normalized();
    v.omega_body_rad_s = Eigen::Vector3d(h.rollspeed_rad_s, h.pitchspeed_rad_s, h.yawspeed_rad_s);
    v.on_ground = h.alt_mm * 1e-3 - origin_.alt_m < 0.05;  // SIH's ground is where it stood at boot
    return v;
  };
  std::size_t i = truth.size() - 1;
  while (i > 0 && truth[i].t_rx_us > t_us) --i;
  const Px4Truth& a = truth[i];
  if (i + 1 >= truth.size() || a.t_rx_us > t_us) {
    // Past the newest (or before the oldest): the nearest, moved by its velocity.
    VehicleState v = state_of(a);
    const TimeUs dt_us =
        std::clamp<TimeUs>(t_us - a.t_rx_us, -kMaxExtrapolationUs, kMaxExtrapolationUs);
    v.p_ned_m += v.v_ned_m_s * us_to_s(dt_us);
    return v;
  }
  const Px4Truth& b = truth[i + 1];
  const double f = b.t_rx_us > a.t_rx_us ? static_cast<double>(t_us - a.t_rx_us) /
                                               static_cast<double>(b.t_rx_us - a.t_rx_us)
                                         : 0.0;
  VehicleState va = state_of(a);
  const VehicleState vb = state_of(b);
  va.p_ned_m += f * (vb.p_ned_m - va.p_ned_m);
  va.v_ned_m_s += f * (vb.v_ned_m_s - va.v_ned_m_s);
  va.q_ned_body = va.q_ned_body.slerp(f, vb.q_ned_body);
  va.omega_body_rad_s += f * (vb.omega_body_rad_s - va.omega_body_rad_s);
  va.on_ground = va.on_ground && vb.on_ground;
  return va;
}

void Px4World::service(TimeUs now_us) {
  if (std::optional<VehicleState> v = truth_at(now_us)) vehicle_ = *v;
  const Px4Status st = relay_->status();
  if (st.local_position && st.last_truth) {
    // Both at about the same instant (50 Hz each); their difference is PX4's estimation error.
    const std::optional<VehicleState> t = truth_at(st.last_truth->t_rx_us);
    const Eigen::Vector2d d =
        Eigen::Vector2d(st.local_position->x_m, st.local_position->y_m) - t->p_ned_m.head<2>();
    if (!ekf_offset0_m_) ekf_offset0_m_ = d;
    const double e = (d - *ekf_offset0_m_).norm();
    ekf_error_sum_sq_ += e * e;
    ekf_error_max_m_ = std::max(ekf_error_max_m_, e);
    ++ekf_samples_;
  }
  const bool requested = now_us >= t0_us_ + options_.request_delay_us;
  sensors_->update_triggers(now_us, requested, -vehicle_.p_ned_m.z());
  relay_->set_link_down(sensors_->fault_active(SimFault::kLink, now_us));
  while (now_us >= next_sonar_us_) {
    sensors_->range_sonars(next_sonar_us_, truth_at(next_sonar_us_).value_or(vehicle_), random_);
    next_sonar_us_ += sonar_period_us_;
  }
  if (requested && !request_sent_ && options_.role == "report") {
    // PX4's own precision landing, on the LANDING_TARGETs the daemon sends.
    relay_->command_px4(mavlink::kMavCmdDoSetMode,
                        {1, 4, 9, 0, 0, 0, 0});  // custom, AUTO, PRECLAND
    request_sent_ = true;
  }
  if (requested && !request_sent_) {
    const bool takeoff = options_.mission == "takeoff";
    std::array<float, 7> params{};
    if (takeoff) params[6] = static_cast<float>(config_.flight.landing.h1_m);
    relay_->command_daemon(static_cast<std::uint8_t>(config_.mavlink.system_id),
                           static_cast<std::uint8_t>(config_.mavlink.component_id),
                           takeoff                        ? mavlink::kMavCmdNavTakeoff
                           : options_.mission == "follow" ? mavlink::kMavCmdMissionStart
                                                          : mavlink::kMavCmdNavLand,
                           params);
    request_sent_ = true;
  }
  for (const std::string& text : relay_->take_statustexts()) log_("PX4: " + text);
  for (const mavlink::CommandAck& ack : relay_->take_gcs_acks()) {
    log_("PX4 answered the ground station's command " + std::to_string(ack.command) +
         " with result " + std::to_string(ack.result));
  }
}

std::string Px4World::ekf_error_summary() const {
  if (ekf_samples_ == 0) return "PX4 estimation error: no samples";
  char text[160];
  std::snprintf(text, sizeof text,
                "PX4 horizontal estimation error (local position - truth, less the start offset "
                "%.2f, %.2f m): rms %.3f m, max %.3f m over %llu samples",
                ekf_offset0_m_->x(), ekf_offset0_m_->y(),
                std::sqrt(ekf_error_sum_sq_ / static_cast<double>(ekf_samples_)), ekf_error_max_m_,
                static_cast<unsigned long long>(ekf_samples_));
  return text;
}

void Px4World::sleep_until(TimeUs t_us) {
  while (true) {
    const TimeUs now_us = clock_.now_us();
    service(now_us);
    if (now_us >= t_us) return;
    const TimeUs wait_us = std::min<TimeUs>(t_us - now_us, 5'000);
    ::poll(nullptr, 0, static_cast<int>((wait_us + 999) / 1000));
  }
}

void Px4World::advance_to(TimeUs t_us) {
  sleep_until(t_us);
}

std::optional<Frame> Px4World::next_frame() {
  const TimeUs now_us = clock_.now_us();
  if (next_exposure_us_ + frame_period_us_ < now_us) {
    // The loop fell behind: the camera kept its rate, the frames in between are gone.
    const TimeUs periods = (now_us - next_exposure_us_) / frame_period_us_;
    next_exposure_us_ += periods * frame_period_us_;
  }
  const TimeUs t_exposure_us = next_exposure_us_;
  next_exposure_us_ += frame_period_us_;
  sleep_until(t_exposure_us + options_.capture_latency_us);
  if (sensors_->fault_active(SimFault::kCamera, t_exposure_us)) return std::nullopt;
  return sensors_->render(t_exposure_us, truth_at(t_exposure_us).value_or(vehicle_));
}

AdcSample Px4World::adc_sample(TimeUs now_us) {
  service(now_us);
  return sensors_->adc_sample(now_us);
}

bool Px4World::fc_armed() const {
  const Px4Status st = relay_->status();
  return st.heartbeat && mavlink::armed(*st.heartbeat);
}

bool Px4World::fc_in_guided() const {
  const Px4Status st = relay_->status();
  return st.heartbeat &&
         mavlink::flight_mode_of(mavlink::Autopilot::kPx4, st.heartbeat->custom_mode) ==
             mavlink::FlightMode::kGuided;
}

BackendRegistry Px4World::backends() {
  BackendRegistry r;
  r.cameras["sim"] = [this] { return make_sim_camera(*this); };
  r.adcs["sim"] = [this] { return make_sim_adc(*this); };
  return r;
}

}  // namespace vtol
