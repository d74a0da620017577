// A short, time-indexed history of what the flight controller reported (attitude, local
// position), so that a camera frame is fused with the vehicle's state at its exposure time, not
// at the time the frame or the message arrived. Samples are kept for `span_us`; a query between
// two samples interpolates (attitude by quaternion slerp, rates and positions linearly); a query
// after the newest, up to `max_hold_us`, extrapolates it (position with its velocity, attitude
// with its body rates: at 8 m/s a held sample 70 ms old is 0.56 m off, an extrapolated one a
// few cm at most); anything else has no answer.
#pragma once

#include <deque>
#include <optional>

#include <Eigen/Core>

#include "vtolpilot/core/time.hpp"

namespace vtol {

struct AttitudeSample {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  Eigen::Vector3d rates_rad_s = Eigen::Vector3d::Zero();  // body FRD: roll, pitch, yaw rates
};
AttitudeSample interpolate(const AttitudeSample& a, const AttitudeSample& b, double f);

struct LocalPositionSample {
  Eigen::Vector3d p_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ned_m_s = Eigen::Vector3d::Zero();
};
LocalPositionSample interpolate(const LocalPositionSample& a, const LocalPositionSample& b,
                                double f);
// The sample dt_s later, at constant body rates / constant velocity.
AttitudeSample extrapolate(const AttitudeSample& a, double dt_s);
LocalPositionSample extrapolate(const LocalPositionSample& a, double dt_s);

template <class T>
class TimeHistory {
 public:
  TimeHistory(TimeUs span_us, TimeUs max_hold_us) : span_us_(span_us), max_hold_us_(max_hold_us) {}

  // Samples must come in time order; an older or equal stamp than the newest is dropped (and
  // counted), since a reordered link would otherwise fold time back.
  bool push(TimeUs t_us, const T& value) {
    if (!samples_.empty() && t_us <= samples_.back().t_us) {
      ++out_of_order_;
      return false;
    }
    samples_.push_back(Entry{t_us, value});
    while (samples_.size() > 2 && samples_.front().t_us < t_us - span_us_) samples_.pop_front();
    return true;
  }

  std::optional<T> at(TimeUs t_us) const {
    if (samples_.empty() || t_us < samples_.front().t_us) return std::nullopt;
    const Entry& newest = samples_.back();
    if (t_us >= newest.t_us) {
      if (t_us - newest.t_us > max_hold_us_) return std::nullopt;
      if (t_us == newest.t_us) return newest.value;
      return extrapolate(newest.value, us_to_s(t_us - newest.t_us));
    }
    // The first sample after t (there is one: t < newest).
    std::size_t hi = samples_.size() - 1;
    while (hi > 0 && samples_[hi - 1].t_us > t_us) --hi;
    const Entry& b = samples_[hi];
    const Entry& a = samples_[hi - 1];
    const double f = static_cast<double>(t_us - a.t_us) / static_cast<double>(b.t_us - a.t_us);
    return interpolate(a.value, b.value, f);
  }

  std::optional<TimeUs> newest_us() const {
    if (samples_.empty()) return std::nullopt;
    return samples_.back().t_us;
  }
  std::size_t size() const { return samples_.size(); }
  bool empty() const { return samples_.empty(); }
  TimeUs max_hold_us() const { return max_hold_us_; }
  std::uint64_t out_of_order() const { return out_of_order_; }
  // The newest sample's value, if any.
  const T* newest() const { return samples_.empty() ? nullptr : &samples_.back().value; }
  // Applies f to every kept value (re-expressing them all in another frame).
  template <class F>
  void transform(F f) {
    for (Entry& e : samples_) f(e.value);
  }

 private:
  struct Entry {
    TimeUs t_us;
    T value;
  };
  TimeUs span_us_;
  TimeUs max_hold_us_;
  std::deque<Entry> samples_;
  std::uint64_t out_of_order_ = 0;
};

// The flight controller's velocity at t as its own position follows it:
//   v*(t) = v(t) + (p(t) − p(t−W))/W − (1/W)·∫ v dt over [t−W, t]
// (the integral by Simpson's rule on four intervals of interpolated samples). For an estimate
// whose position integrates its velocity (dead reckoning, optical flow, VIO) the correction is
// zero. One pinned to GPS may report a velocity its position does not follow (PX4 SITL: biased
// by up to 0.5 m/s for seconds while the position stays within the GPS noise): the correction
// removes that bias, so v* minus the velocity over the ground is how fast the local frame
// itself moves. W = 0: v(t). nullopt when [t−W, t] is not in the history.
std::optional<Eigen::Vector3d> position_following_velocity(
    const TimeHistory<LocalPositionSample>& history, TimeUs t_us, TimeUs window_us);

}  // namespace vtol
