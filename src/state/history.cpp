#include "vtolpilot/state/history.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "vtolpilot/core/rotation.hpp"

namespace vtol {

AttitudeSample interpolate(const AttitudeSample& a, const AttitudeSample& b, double f) {
  // On the rotation itself, not on the Euler angles: yaw wraps at ±π and Euler angles do not
  // interpolate along the shortest rotation.
  const Eigen::Quaterniond qa(rotation_ned_body(a.roll_rad, a.pitch_rad, a.yaw_rad));
  const Eigen::Quaterniond qb(rotation_ned_body(b.roll_rad, b.pitch_rad, b.yaw_rad));
  const Eigen::Matrix3d R = qa.slerp(f, qb).toRotationMatrix();
  AttitudeSample out;
  // Z-Y-X Euler angles of R_ned_body.
  out.roll_rad = std::atan2(R(2, 1), R(2, 2));
  out.pitch_rad = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  out.yaw_rad = std::atan2(R(1, 0), R(0, 0));
  out.rates_rad_s = a.rates_rad_s + f * (b.rates_rad_s - a.rates_rad_s);
  return out;
}

LocalPositionSample interpolate(const LocalPositionSample& a, const LocalPositionSample& b,
                                double f) {
  return LocalPositionSample{a.p_ned_m + f * (b.p_ned_m - a.p_ned_m),
                             a.v_ned_m_s + f * (b.v_ned_m_s - a.v_ned_m_s)};
}

AttitudeSample extrapolate(const AttitudeSample& a, double dt_s) {
  // Body rates turn the body frame: R(t + dt) = R(t) · exp([ω]× dt).
  const Eigen::Matrix3d R0 = rotation_ned_body(a.roll_rad, a.pitch_rad, a.yaw_rad);
  const Eigen::Vector3d w = a.rates_rad_s * dt_s;
  const double angle = w.norm();
  const Eigen::Matrix3d dR = angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix()
                                         : Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R = R0 * dR;
  AttitudeSample out;
  out.roll_rad = std::atan2(R(2, 1), R(2, 2));
  out.pitch_rad = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  out.yaw_rad = std::atan2(R(1, 0), R(0, 0));
  out.rates_rad_s = a.rates_rad_s;
  return out;
}

LocalPositionSample extrapolate(const LocalPositionSample& a, double dt_s) {
  return LocalPositionSample{a.p_ned_m + a.v_ned_m_s * dt_s, a.v_ned_m_s};
}

std::optional<Eigen::Vector3d> position_following_velocity(
    const TimeHistory<LocalPositionSample>& history, TimeUs t_us, TimeUs window_us) {
  const std::optional<LocalPositionSample> now = history.at(t_us);
  if (!now || window_us <= 0)
    return now ? std::optional<Eigen::Vector3d>(now->v_ned_m_s) : std::nullopt;
  constexpr int kIntervals = 4;
  constexpr double kSimpson[kIntervals + 1] = {1, 4, 2, 4, 1};
  Eigen::Vector3d v_sum = Eigen::Vector3d::Zero();
  std::optional<LocalPositionSample> first;
  for (int i = 0; i <= kIntervals; ++i) {
    const TimeUs t = t_us - window_us + window_us * i / kIntervals;
    const std::optional<LocalPositionSample> s = i == kIntervals ? now : history.at(t);
    if (!s) return std::nullopt;
    if (i == 0) first = s;
    v_sum += kSimpson[i] * s->v_ned_m_s;
  }
  const Eigen::Vector3d v_mean = v_sum / (3.0 * kIntervals);
  const Eigen::Vector3d p_rate = (now->p_ned_m - first->p_ned_m) / us_to_s(window_us);
  return Eigen::Vector3d(now->v_ned_m_s + p_rate - v_mean);
}

}  // namespace vtol
