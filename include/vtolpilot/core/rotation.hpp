// Attitude as a rotation: the Z-Y-X (yaw, pitch, roll) Euler convention MAVLink's ATTITUDE uses,
// R_ned_body = Rz(yaw) · Ry(pitch) · Rx(roll), which takes body FRD vectors to local NED.
#pragma once

#include <Eigen/Core>

namespace vtol {

Eigen::Matrix3d rotation_ned_body(double roll_rad, double pitch_rad, double yaw_rad);

}  // namespace vtol
