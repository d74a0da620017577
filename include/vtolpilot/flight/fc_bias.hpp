// How far the flight controller's velocity estimate is off the velocity over the ground that
// optical flow measures: b = v_fc − v_ground (north/east), low-passed. Pure: measurements carry
// their times.
//
// Why: a position controller holds its velocity estimate at K_p·(setpoint − position); when that
// estimate is biased by b the vehicle really moves at −b until its position error reaches b/K_p
// (PX4 SITL: 0.3-0.5 m, for seconds, from an EKF velocity bias its GPS-pinned position does not
// follow). The controller leads the desired position by b/K_p (ControllerOptions::bias_lead) to
// cancel it. Where the estimate's position integrates its velocity (dead reckoning, optical flow)
// b is the local frame's drift, which the same lead tracks for a position loop without integral
// action.
//
// Filter: first order, b ← b + (1 − e^(−dt/τ))·(z − b), z = v_fc − R_ned_body·v_ground_body with
// the FC's velocity as reported. Valid after min_samples fresh measurements while the newest is
// at most stale_after old; a measurement further than max_bias from the estimate once it is
// valid is rejected (a bad flow field, not a bias), and stale_after without one restarts it.
#pragma once

#include <optional>

#include <Eigen/Core>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/flight/pad_filter.hpp"

namespace vtol {

struct FcBiasOptions {
  TimeUs time_constant_us = 1 * kUsPerSecond;  // τ
  TimeUs stale_after_us = 500'000;
  int min_samples = 10;
  double max_bias_m_s = 1.0;
};
void describe(config::Schema& s, FcBiasOptions& o);

class FcBiasFilter {
 public:
  explicit FcBiasFilter(const FcBiasOptions& options) : options_(options) {}
  // Advances with this step's flow measurement, if any; the estimate at t_us, if valid.
  std::optional<Eigen::Vector2d> step(TimeUs t_us, const std::optional<FlowMeasurement>& flow);
  int rejected() const { return rejected_; }

 private:
  FcBiasOptions options_;
  Eigen::Vector2d b_ = Eigen::Vector2d::Zero();
  std::optional<TimeUs> last_us_;
  int samples_ = 0;
  int rejected_ = 0;
};

}  // namespace vtol
