// Where the pad is relative to the vehicle, from its pixel, the lens, the attitude at the
// frame's exposure and the camera's height above the (flat) ground: the line of sight in the
// body frame, the pad's position in the body frame and, with the vehicle's local position at the
// same time, in local NED. These are what LANDING_TARGET carries to PX4 (local NED x, y, z) and to
// ArduPilot (body FRD x, y, z or angle_x/angle_y + distance). Pure.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "vtolpilot/state/history.hpp"
#include "vtolpilot/state/pad_target.hpp"
#include "vtolpilot/vision/camera_model.hpp"

namespace vtol {

// nullopt when the pixel has no ray, or the ray does not reach the ground (at or above the
// horizon), or the height is not positive.
std::optional<PadTarget> pad_target(const CameraModel& camera, double u_px, double v_px,
                                    const AttitudeSample& attitude, double camera_height_m,
                                    const std::optional<LocalPositionSample>& local);

}  // namespace vtol
