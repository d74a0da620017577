// synth-flight: writes the raw sensor streams of a scripted descent over the pad, for the
// project's own sample recordings before the closed-loop simulator exists:
//   OUT/frames/       rendered camera frames and frames.csv (what the "images" camera reads)
//   OUT/adc.csv       the four sonars as ADC counts (what the "csv" ADC reads)
//   OUT/fc.tlog       a flight controller's HEARTBEAT, ATTITUDE, LOCAL_POSITION_NED and ALTITUDE
//                     stream (the "tlog" link)
// The loop then records a real flight directory from these with `vtolpilot record`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/link/tlog.hpp"
#include "vtolpilot/record/adc_writer.hpp"
#include "vtolpilot/record/frame_writer.hpp"
#include "vtolpilot/sim/scene.hpp"
#include "vtolpilot/sim/sim_config.hpp"
#include "vtolpilot/vision/camera_model.hpp"

namespace {

struct Script {
  double duration_s = 4.0;
  double rate_hz = 10.0;
  double start_height_m = 5.0;
  double end_height_m = 0.6;
  double start_offset_m = 0.4;  // pad offset from the vehicle at the start (north)
  std::uint32_t seed = 1;
};

// Monotonic time of the synthetic flight's start, and its epoch offset (2026-01-01T00:00:00Z).
constexpr vtol::TimeUs kStartUs = 100 * vtol::kUsPerSecond;
constexpr vtol::TimeUs kEpochOffsetUs = 1767225600LL * vtol::kUsPerSecond - kStartUs;

vtol::VehiclePose pose_at(const Script& s, double t_s) {
  const double f = std::clamp(t_s / s.duration_s, 0.0, 1.0);
  vtol::VehiclePose pose;
  pose.p_ned_m = Eigen::Vector3d(-s.start_offset_m * (1 - f), 0.1 * std::sin(1.3 * t_s),
                                 -(s.start_height_m + (s.end_height_m - s.start_height_m) * f));
  pose.roll_rad = 3.0 * M_PI / 180 * std::sin(2.1 * t_s);
  pose.pitch_rad = 2.0 * M_PI / 180 * std::sin(1.7 * t_s + 0.5);
  pose.yaw_rad = 0.2 * f;
  return pose;
}

int fail(const std::string& what) {
  std::cerr << "synth-flight: " << what << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || std::string(argv[1]) != "--out") {
    std::cerr << "usage: synth-flight --out DIR\n";
    return 2;
  }
  const std::string out = argv[2];
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const Script script;
  const vtol::Config defaults;
  vtol::SceneOptions scene;
  scene.texture_seed = script.seed;
  std::mt19937 rng(script.seed);
  std::normal_distribution<double> sonar_noise_cm(0.0, 1.0);

  auto frames = vtol::FrameWriter::open(out, vtol::FrameFormat::kJpeg, 85);
  if (!frames) return fail(frames.error().message);
  auto adc = vtol::AdcWriter::open(out + "/adc.csv");
  if (!adc) return fail(adc.error().message);
  auto tlog = vtol::mavlink::TlogWriter::open(out + "/fc.tlog");
  if (!tlog) return fail(tlog.error().message);
  vtol::mavlink::Encoder fc(1, vtol::mavlink::kMavCompIdAutopilot1);

  const vtol::TimeUs end_us = kStartUs + vtol::s_to_us(script.duration_s);
  const vtol::TimeUs frame_period_us = vtol::s_to_us(1.0 / script.rate_hz);
  const vtol::TimeUs adc_period_us = 50'000;       // 20 Hz samples
  const vtol::TimeUs attitude_period_us = 20'000;  // 50 Hz ATTITUDE, as PX4 streams it
  // Each stream on its own schedule; each file is in time order.
  for (vtol::TimeUs t = kStartUs; t <= end_us; t += attitude_period_us) {
    const vtol::VehiclePose pose = pose_at(script, vtol::us_to_s(t - kStartUs));
    if ((t - kStartUs) % vtol::kUsPerSecond == 0) {
      vtol::mavlink::Heartbeat hb;
      hb.type = vtol::mavlink::kMavTypeQuadrotor;
      hb.autopilot = vtol::mavlink::kMavAutopilotPx4;
      hb.base_mode =
          vtol::mavlink::kMavModeFlagCustomModeEnabled | vtol::mavlink::kMavModeFlagSafetyArmed;
      hb.system_status = vtol::mavlink::kMavStateActive;
      if (!tlog->write(t + kEpochOffsetUs,
                       fc.encode(vtol::mavlink::kMsgIdHeartbeat, vtol::mavlink::pack(hb)))) {
        return fail("tlog write failed");
      }
    }
    vtol::mavlink::Attitude att;
    att.time_boot_ms = static_cast<std::uint32_t>(t / 1000);
    att.roll_rad = static_cast<float>(pose.roll_rad);
    att.pitch_rad = static_cast<float>(pose.pitch_rad);
    att.yaw_rad = static_cast<float>(pose.yaw_rad);
    // Body rates as a gyro measures them: ω× = Rᵀ·dR/dt, by central difference.
    const double h_s = 1e-4;
    auto rotation = [&script](double t_s) {
      const vtol::VehiclePose p = pose_at(script, t_s);
      return vtol::CameraModel::rotation_ned_body(p.roll_rad, p.pitch_rad, p.yaw_rad);
    };
    const double t_s = vtol::us_to_s(t - kStartUs);
    const Eigen::Matrix3d w_hat =
        rotation(t_s).transpose() * (rotation(t_s + h_s) - rotation(t_s - h_s)) / (2 * h_s);
    att.rollspeed_rad_s = static_cast<float>(w_hat(2, 1));
    att.pitchspeed_rad_s = static_cast<float>(w_hat(0, 2));
    att.yawspeed_rad_s = static_cast<float>(w_hat(1, 0));
    if (!tlog->write(t + kEpochOffsetUs,
                     fc.encode(vtol::mavlink::kMsgIdAttitude, vtol::mavlink::pack(att)))) {
      return fail("tlog write failed");
    }
    // LOCAL_POSITION_NED at 25 Hz and ALTITUDE at 10 Hz, as PX4 streams them to a companion;
    // the local frame's origin is the pad's (an EKF origin set on the pad).
    const vtol::TimeUs since_start_us = t - kStartUs;
    if (since_start_us % 40'000 == 0) {
      const double dt_s = 1e-3;
      const Eigen::Vector3d v = (pose_at(script, t_s + dt_s).p_ned_m - pose.p_ned_m) / dt_s;
      vtol::mavlink::LocalPositionNed lp;
      lp.time_boot_ms = att.time_boot_ms;
      lp.x_m = static_cast<float>(pose.p_ned_m.x());
      lp.y_m = static_cast<float>(pose.p_ned_m.y());
      lp.z_m = static_cast<float>(pose.p_ned_m.z());
      lp.vx_m_s = static_cast<float>(v.x());
      lp.vy_m_s = static_cast<float>(v.y());
      lp.vz_m_s = static_cast<float>(v.z());
      if (!tlog->write(t + kEpochOffsetUs, fc.encode(lp))) return fail("tlog write failed");
    }
    if (since_start_us % 100'000 == 0) {
      vtol::mavlink::Altitude alt;
      alt.time_usec = static_cast<std::uint64_t>(t);
      alt.altitude_local_m = static_cast<float>(-pose.p_ned_m.z());
      alt.altitude_relative_m = alt.altitude_local_m;
      alt.bottom_clearance_m = alt.altitude_local_m;
      if (!tlog->write(t + kEpochOffsetUs, fc.encode(alt))) return fail("tlog write failed");
    }
  }
  for (vtol::TimeUs t = kStartUs; t <= end_us; t += adc_period_us) {
    const vtol::VehiclePose pose = pose_at(script, vtol::us_to_s(t - kStartUs));
    vtol::AdcSample sample;
    sample.t_us = t;
    const Eigen::Matrix3d R =
        vtol::CameraModel::rotation_ned_body(pose.roll_rad, pose.pitch_rad, pose.yaw_rad);
    for (const vtol::SonarLegOptions& leg : defaults.sonars.legs) {
      // Beam along body z from the leg to the flat ground.
      const Eigen::Vector3d origin = pose.p_ned_m + R * Eigen::Vector3d(leg.x_m, leg.y_m, leg.z_m);
      const double range_cm = 100.0 * (-origin.z()) / R(2, 2) + sonar_noise_cm(rng);
      sample.counts[static_cast<std::size_t>(leg.channel)] =
          static_cast<std::uint16_t>(std::clamp(std::lround(range_cm), 0L, 1023L));
      sample.valid_mask |= static_cast<std::uint8_t>(1U << leg.channel);
    }
    if (!adc->write(sample)) return fail("adc write failed");
  }
  std::uint64_t sequence = 0;
  for (vtol::TimeUs t = kStartUs; t <= end_us; t += frame_period_us) {
    vtol::Frame frame;
    frame.image = vtol::render_view(scene, defaults.lens, defaults.mount,
                                    pose_at(script, vtol::us_to_s(t - kStartUs)));
    frame.t_capture_us = t;
    frame.sequence = sequence++;
    if (vtol::Status st = frames->write(frame); !st) return fail(st.error().message);
  }
  if (!frames->flush() || !adc->flush() || !tlog->flush()) return fail("flush failed");
  std::cout << "synth-flight: " << sequence << " frames, " << script.duration_s
            << " s, epoch offset " << kEpochOffsetUs << " us, in " << out << "\n";
  return 0;
}
