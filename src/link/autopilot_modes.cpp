#include "vtolpilot/link/autopilot_modes.hpp"

#include <cmath>

namespace vtol::mavlink {

namespace {

// px4_custom_mode.h
constexpr int kPx4MainPosctl = 3;
constexpr int kPx4MainAuto = 4;
constexpr int kPx4MainOffboard = 6;
constexpr int kPx4SubAutoLoiter = 3;
constexpr int kPx4SubAutoLand = 6;
// ArduCopter mode numbers.
constexpr std::uint32_t kApGuided = 4;
constexpr std::uint32_t kApLoiter = 5;
constexpr std::uint32_t kApLand = 9;
constexpr std::uint32_t kApBrake = 17;

}  // namespace

const char* to_string(Autopilot autopilot) {
  switch (autopilot) {
    case Autopilot::kUnknown:
      return "unknown";
    case Autopilot::kPx4:
      return "px4";
    case Autopilot::kArduPilot:
      return "ardupilot";
  }
  return "unknown";
}

Autopilot autopilot_of(const Heartbeat& heartbeat) {
  if (heartbeat.autopilot == kMavAutopilotPx4) return Autopilot::kPx4;
  if (heartbeat.autopilot == kMavAutopilotArdupilotmega) return Autopilot::kArduPilot;
  return Autopilot::kUnknown;
}

const char* to_string(FlightMode mode) {
  switch (mode) {
    case FlightMode::kOther:
      return "other";
    case FlightMode::kPosition:
      return "position";
    case FlightMode::kHold:
      return "hold";
    case FlightMode::kGuided:
      return "guided";
    case FlightMode::kLand:
      return "land";
  }
  return "other";
}

std::uint32_t px4_custom_mode(int main_mode, int sub_mode) {
  return (static_cast<std::uint32_t>(main_mode) << 16) |
         (static_cast<std::uint32_t>(sub_mode) << 24);
}

FlightMode flight_mode_of(Autopilot autopilot, std::uint32_t custom_mode) {
  if (autopilot == Autopilot::kPx4) {
    const int main_mode = static_cast<int>((custom_mode >> 16) & 0xFF);
    const int sub_mode = static_cast<int>((custom_mode >> 24) & 0xFF);
    if (main_mode == kPx4MainPosctl) return FlightMode::kPosition;
    if (main_mode == kPx4MainOffboard) return FlightMode::kGuided;
    if (main_mode == kPx4MainAuto && sub_mode == kPx4SubAutoLoiter) return FlightMode::kHold;
    if (main_mode == kPx4MainAuto && sub_mode == kPx4SubAutoLand) return FlightMode::kLand;
  } else if (autopilot == Autopilot::kArduPilot) {
    if (custom_mode == kApLoiter) return FlightMode::kPosition;
    if (custom_mode == kApGuided) return FlightMode::kGuided;
    if (custom_mode == kApBrake) return FlightMode::kHold;
    if (custom_mode == kApLand) return FlightMode::kLand;
  }
  return FlightMode::kOther;
}

std::uint32_t custom_mode_of(Autopilot autopilot, FlightMode mode) {
  if (autopilot == Autopilot::kPx4) {
    switch (mode) {
      case FlightMode::kPosition:
        return px4_custom_mode(kPx4MainPosctl, 0);
      case FlightMode::kHold:
        return px4_custom_mode(kPx4MainAuto, kPx4SubAutoLoiter);
      case FlightMode::kGuided:
        return px4_custom_mode(kPx4MainOffboard, 0);
      case FlightMode::kLand:
        return px4_custom_mode(kPx4MainAuto, kPx4SubAutoLand);
      case FlightMode::kOther:
        return 0;
    }
  } else if (autopilot == Autopilot::kArduPilot) {
    switch (mode) {
      case FlightMode::kPosition:
        return kApLoiter;
      case FlightMode::kHold:
        return kApBrake;
      case FlightMode::kGuided:
        return kApGuided;
      case FlightMode::kLand:
        return kApLand;
      case FlightMode::kOther:
        return 0;
    }
  }
  return 0;
}

std::array<float, 7> set_mode_params(Autopilot autopilot, std::uint32_t custom_mode) {
  std::array<float, 7> p{};
  p[0] = kMavModeFlagCustomModeEnabled;
  if (autopilot == Autopilot::kPx4) {
    p[1] = static_cast<float>((custom_mode >> 16) & 0xFF);
    p[2] = static_cast<float>((custom_mode >> 24) & 0xFF);
  } else {
    p[1] = static_cast<float>(custom_mode);
  }
  return p;
}

std::optional<std::uint32_t> custom_mode_of_set_mode(Autopilot autopilot,
                                                     const std::array<float, 7>& params) {
  if ((static_cast<int>(params[0]) & kMavModeFlagCustomModeEnabled) == 0) return std::nullopt;
  const auto number = [](float v) { return static_cast<int>(std::lround(v)); };
  const int main_mode = number(params[1]);
  const int sub_mode = autopilot == Autopilot::kPx4 ? number(params[2]) : 0;
  if (main_mode < 0 || main_mode > 0xFF || sub_mode < 0 || sub_mode > 0xFF) return std::nullopt;
  return autopilot == Autopilot::kPx4 ? px4_custom_mode(main_mode, sub_mode)
                                      : static_cast<std::uint32_t>(main_mode);
}

}  // namespace vtol::mavlink
