// Physical constants shared by the flight logic and the simulator.
#pragma once

namespace vtol {

constexpr double kGravity_m_s2 = 9.80665;  // standard gravity

}  // namespace vtol
