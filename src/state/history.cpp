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

}  // namespace vtol
