// Issue 11: the vehicle's state at a frame's exposure, read through the whole receive path
// (MAVLink bytes with their arrival times → FcLink → ClockSync → histories), over the matrix of
// FC stream rates (10, 25, 50 Hz), with and without TIMESYNC answers, loop rates (10, 30 Hz) and
// arrival jitter (0, 20 ms), on FC clocks 1 % fast and 1 % slow. The pad seen from the true pose
// is put back into the world with the state FcLink gives for the exposure; its error must stay
// ≤ 0.10 m p95 and its lag (the part along −v) ≤ 5 ms in every combination. Before the fix the
// lag was ~70 ms (0.44 m rms at 4–8 m/s).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <random>
#include <vector>

#include "vtolpilot/core/rotation.hpp"
#include "vtolpilot/link/fc_link.hpp"

namespace vtol {
namespace {

// The true motion: north at 8 m/s at 5 m, weaving east (1 m, 1 rad/s), rolling and pitching.
struct Truth {
  Eigen::Vector3d p(double t) const { return {8.0 * t, std::sin(t), -5.0}; }
  Eigen::Vector3d v(double t) const { return {8.0, std::cos(t), 0.0}; }
  double roll(double t) const { return 0.1 * std::sin(2.0 * t); }
  double pitch(double t) const { return -0.15 + 0.05 * std::sin(3.0 * t); }
  double yaw(double) const { return 0.2; }
  Eigen::Vector3d rates(double t) const {
    // Body rates from the Euler rates (yaw constant): p = φ̇, q = θ̇ cos φ, r = −θ̇ sin φ.
    const double roll_dot = 0.2 * std::cos(2.0 * t);
    const double pitch_dot = 0.15 * std::cos(3.0 * t);
    return {roll_dot, pitch_dot * std::cos(roll(t)), -pitch_dot * std::sin(roll(t))};
  }
  Eigen::Matrix3d R(double t) const { return rotation_ned_body(roll(t), pitch(t), yaw(t)); }
};

struct Case {
  double fc_rate_hz;
  bool timesync;
  double loop_rate_hz;
  TimeUs jitter_us;
  double skew;
};

struct Result {
  double p95_m = 0.0;
  double lag_ms = 0.0;
  int samples = 0;
};

// The FC's side of the link: its clock, its telemetry as bytes queued with their arrival (a
// byte stream keeps its order), and TIMESYNC answered the moment a request reaches it.
class FakeFcLink {
 public:
  FakeFcLink(const Case& c, std::uint64_t seed)
      : c_(c), rng_(seed), jitter_(0, c.jitter_us), encoder_(1, 1) {}

  TimeUs fc_us(TimeUs t_us) const {
    return kBootOffset_us +
           static_cast<TimeUs>(std::llround(static_cast<double>(t_us) * (1.0 + c_.skew)));
  }
  void send(TimeUs t_us, const std::vector<std::uint8_t>& bytes) {
    TimeUs arrival = t_us + kMinDelay_us + jitter_(rng_);
    if (!queue_.empty()) arrival = std::max(arrival, queue_.back().t_us);
    queue_.push_back(TimedBytes{arrival, bytes});
  }
  void telemetry(TimeUs t_us, const Truth& truth) {
    const double t = us_to_s(t_us);
    const auto boot_ms = static_cast<std::uint32_t>(fc_us(t_us) / 1000);
    mavlink::Attitude a;
    a.time_boot_ms = boot_ms;
    a.roll_rad = static_cast<float>(truth.roll(t));
    a.pitch_rad = static_cast<float>(truth.pitch(t));
    a.yaw_rad = static_cast<float>(truth.yaw(t));
    a.rollspeed_rad_s = static_cast<float>(truth.rates(t).x());
    a.pitchspeed_rad_s = static_cast<float>(truth.rates(t).y());
    a.yawspeed_rad_s = static_cast<float>(truth.rates(t).z());
    mavlink::LocalPositionNed lp;
    lp.time_boot_ms = boot_ms;
    // Relative to where the pass starts, so that floats keep millimetres.
    lp.x_m = static_cast<float>(truth.p(t).x() - 8.0 * kStart_s);
    lp.y_m = static_cast<float>(truth.p(t).y());
    lp.z_m = static_cast<float>(truth.p(t).z());
    lp.vx_m_s = static_cast<float>(truth.v(t).x());
    lp.vy_m_s = static_cast<float>(truth.v(t).y());
    lp.vz_m_s = static_cast<float>(truth.v(t).z());
    std::vector<std::uint8_t> bytes = encoder_.encode(a);
    const std::vector<std::uint8_t> pos = encoder_.encode(lp);
    bytes.insert(bytes.end(), pos.begin(), pos.end());
    send(t_us, bytes);
  }
  void heartbeat(TimeUs t_us) { send(t_us, encoder_.encode(mavlink::Heartbeat{})); }
  // Our frames, written at t_us: TIMESYNC requests reach the FC a delay later and are answered.
  void from_us(TimeUs t_us, const std::vector<std::vector<std::uint8_t>>& frames) {
    for (const std::vector<std::uint8_t>& f : frames) {
      std::vector<mavlink::Frame> parsed;
      parser_.push(f.data(), f.size(), parsed);
      for (const mavlink::Frame& p : parsed) {
        auto ts = mavlink::unpack_timesync(p);
        if (!ts || ts->tc1_ns != 0 || !c_.timesync) continue;
        requests_.push_back({t_us + kMinDelay_us + jitter_(rng_), ts->ts1_ns});
      }
    }
  }
  void answer_due(TimeUs t_us) {
    while (!requests_.empty() && requests_.front().first <= t_us) {
      mavlink::Timesync answer;
      answer.tc1_ns = fc_us(requests_.front().first) * 1000;
      answer.ts1_ns = requests_.front().second;
      answer.target_system = 1;
      answer.target_component = 191;
      send(requests_.front().first, encoder_.encode(answer));
      requests_.pop_front();
    }
  }
  // What has arrived by t_us, chunk by chunk.
  std::vector<TimedBytes> arrived(TimeUs t_us) {
    std::vector<TimedBytes> out;
    while (!queue_.empty() && queue_.front().t_us <= t_us) {
      out.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
    return out;
  }

  static constexpr TimeUs kBootOffset_us = -400 * kUsPerSecond;  // FC at ~100 s at the start
  static constexpr TimeUs kMinDelay_us = 1'000;                  // a UART frame and scheduling
  static constexpr double kStart_s = 500.0;

 private:
  Case c_;
  std::mt19937_64 rng_;
  std::uniform_int_distribution<TimeUs> jitter_;
  mavlink::Encoder encoder_;
  mavlink::Parser parser_;
  std::deque<TimedBytes> queue_;
  std::deque<std::pair<TimeUs, std::int64_t>> requests_;
};

Result run(const Case& c, std::uint64_t seed) {
  const Truth truth;
  FakeFcLink fc(c, seed);
  FcLink link(MavlinkOptions{});
  const TimeUs t0 = s_to_us(FakeFcLink::kStart_s);
  const TimeUs warmup = 10 * kUsPerSecond, measured = 20 * kUsPerSecond;
  const TimeUs fc_period = s_to_us(1.0 / c.fc_rate_hz);
  const TimeUs tick_period = s_to_us(1.0 / c.loop_rate_hz);
  constexpr TimeUs kCaptureLatency_us = 30'000;  // exposure → frame at the loop
  // The pad on the ground under the middle of the measured pass.
  const Eigen::Vector3d pad(8.0 * (FakeFcLink::kStart_s + 20.0), 0.0, 0.0);
  TimeUs next_fc = t0, next_tick = t0 + 3'000, next_hb = t0;
  std::vector<double> errors;
  double lag_sum = 0.0;
  for (TimeUs t = t0; t < t0 + warmup + measured; t += 500) {
    if (t >= next_hb) {
      fc.heartbeat(t);
      next_hb += kUsPerSecond;
    }
    if (t >= next_fc) {
      fc.telemetry(t, truth);
      next_fc += fc_period;
    }
    fc.answer_due(t);
    if (t < next_tick) continue;
    next_tick += tick_period;
    // A loop tick: read what arrived, look at the frame exposed 30 ms ago, send what is due.
    link.receive(fc.arrived(t));
    fc.from_us(t, link.poll(t, 0));
    if (t < t0 + warmup) continue;
    const TimeUs exposure = t - kCaptureLatency_us;
    const std::optional<AttitudeSample> att = link.attitude_at(exposure);
    const std::optional<LocalPositionSample> pos = link.local_position_at(exposure);
    if (!att || !pos) {
      ADD_FAILURE() << "no state at the exposure " << exposure;
      continue;
    }
    const double te = us_to_s(exposure);
    // The pad as the camera sees it, from the true pose; put back with the estimated one.
    const Eigen::Vector3d seen_body = truth.R(te).transpose() * (pad - truth.p(te));
    Eigen::Vector3d p_est = pos->p_ned_m;
    p_est.x() += 8.0 * FakeFcLink::kStart_s;
    const Eigen::Vector3d fused =
        p_est + rotation_ned_body(att->roll_rad, att->pitch_rad, att->yaw_rad) * seen_body;
    const Eigen::Vector3d err = fused - pad;
    errors.push_back(err.head<2>().norm());
    // Lag: the error along −v, in time (a stamp late by τ puts the pad −v·τ off).
    const Eigen::Vector3d v = truth.v(te);
    lag_sum += -err.dot(v) / v.squaredNorm();
  }
  Result r;
  r.samples = static_cast<int>(errors.size());
  if (errors.empty()) return r;
  std::sort(errors.begin(), errors.end());
  r.p95_m = errors[static_cast<std::size_t>(0.95 * static_cast<double>(errors.size() - 1))];
  r.lag_ms = lag_sum / static_cast<double>(errors.size()) * 1e3;
  return r;
}

TEST(TimingMatrix, PadErrorAndLagStaySmallInEveryCombination) {
  // GIVEN every combination of FC rate, TIMESYNC, loop rate, jitter and FC clock (±1 %)
  int index = 0;
  for (double fc_rate : {10.0, 25.0, 50.0}) {
    for (bool timesync : {false, true}) {
      for (double loop_rate : {10.0, 30.0}) {
        for (TimeUs jitter : {TimeUs{0}, TimeUs{20'000}}) {
          for (double skew : {0.01, -0.01}) {
            const Case c{fc_rate, timesync, loop_rate, jitter, skew};
            // WHEN 20 s of a pass at 8 m/s are flown after 10 s of warm-up
            const Result r = run(c, 1000 + static_cast<std::uint64_t>(index));
            ++index;
            // THEN the fused pad error is ≤ 0.10 m p95 and the residual lag ≤ 5 ms
            std::printf(
                "fc %2.0f Hz  timesync %-3s  loop %2.0f Hz  jitter %2lld ms  skew %+.0f %%:"
                "  p95 %.3f m  lag %+.2f ms  (%d frames)\n",
                fc_rate, timesync ? "yes" : "no", loop_rate, static_cast<long long>(jitter / 1000),
                c.skew * 100, r.p95_m, r.lag_ms, r.samples);
            EXPECT_GT(r.samples, 150);
            EXPECT_LE(r.p95_m, 0.10);
            EXPECT_LE(std::abs(r.lag_ms), 5.0);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace vtol
