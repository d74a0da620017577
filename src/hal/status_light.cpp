#include "vtolpilot/hal/status_light.hpp"

namespace vtol {

const char* to_string(LightPattern pattern) {
  switch (pattern) {
    case LightPattern::kOff:
      return "off";
    case LightPattern::kBooting:
      return "booting";
    case LightPattern::kReady:
      return "ready";
    case LightPattern::kEngaged:
      return "engaged";
    case LightPattern::kFault:
      return "fault";
  }
  return "unknown";
}

bool light_is_on(LightPattern pattern, TimeUs now_us) {
  const TimeUs phase_ms = (now_us / 1000) % 1000;  // every pattern repeats each second
  switch (pattern) {
    case LightPattern::kOff:
      return false;
    case LightPattern::kReady:
      return true;
    case LightPattern::kBooting:
      return phase_ms < 500;  // 1 Hz
    case LightPattern::kEngaged:
      return (phase_ms / 125) % 2 == 0;  // 4 Hz
    case LightPattern::kFault:
      return phase_ms < 100 || (phase_ms >= 200 && phase_ms < 300);
  }
  return false;
}

Status StatusLight::show(LightPattern pattern, TimeUs now_us) {
  pattern_ = pattern;
  const int lit = light_is_on(pattern, now_us) ? 1 : 0;
  if (lit == lit_) return ok_status();
  Status status = set_on(lit == 1, now_us);
  if (!status) {
    mutable_health().on_failure(now_us, status.error());
    return status;
  }
  lit_ = lit;
  mutable_health().on_success(now_us);
  return ok_status();
}

}  // namespace vtol
