// How serious a message is, numbered as the RFC 5424 (syslog) levels, which MAV_SEVERITY uses
// too, so that a STATUSTEXT carries the value as it is. Unscoped so that it reads as the number.
#pragma once

#include <cstdint>

namespace vtol {

enum Severity : std::uint8_t {
  kSeverityEmergency = 0,
  kSeverityAlert = 1,
  kSeverityCritical = 2,
  kSeverityError = 3,
  kSeverityWarning = 4,
  kSeverityNotice = 5,
  kSeverityInfo = 6,
  kSeverityDebug = 7,
};

}  // namespace vtol
