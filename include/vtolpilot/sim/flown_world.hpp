// What one closed-loop run needs of its world, whoever flies the vehicle: our vehicle and FC
// models in simulated time (SimWorld), or PX4 SITL in real time (Px4World). The run's judge reads
// the truth through it, and the simulator's camera and ADC devices (type="sim") render from it.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/core/time.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/camera.hpp"
#include "vtolpilot/hal/devices.hpp"
#include "vtolpilot/sim/vehicle.hpp"

namespace vtol {

class FlownWorld {
 public:
  virtual ~FlownWorld() = default;

  virtual const Clock& clock() const = 0;
  TimeUs now_us() const { return clock().now_us(); }
  // Time moves to t_us: a simulated world integrates up to it, a real-time one waits for it.
  virtual void advance_to(TimeUs t_us) = 0;

  // Camera: the next frame, rendered from the true pose at its exposure; nullopt while the
  // camera is stalled. ADC: the sonars' outputs at now.
  virtual std::optional<Frame> next_frame() = 0;
  virtual AdcSample adc_sample(TimeUs now_us) = 0;

  // Truth, for the judge and the logs.
  virtual const VehicleState& vehicle() const = 0;
  virtual Eigen::Vector2d pad_ne_m() const = 0;
  // The ground's z (NED, down) at (north, east): 0 for a world on flat ground (PX4 SITL's SIH).
  virtual double ground_z_ned_m(const Eigen::Vector2d& ne_m) const {
    (void)ne_m;
    return 0.0;
  }
  // The body origin's height above the ground under it.
  double height_above_ground_m(const Eigen::Vector3d& p_ned_m) const {
    return ground_z_ned_m(p_ned_m.head<2>()) - p_ned_m.z();
  }
  virtual bool fc_armed() const = 0;
  // The FC in the mode that takes our setpoints (PX4 OFFBOARD, ArduPilot GUIDED).
  virtual bool fc_in_guided() const = 0;
  virtual Eigen::Vector3d wind_ned_m_s() const = 0;
  virtual double max_gust_m_s() const = 0;
  virtual const cv::Mat& last_image() const = 0;  // the last frame rendered
  // The pilot switches the FC to its position hold (a takeover); false where the world cannot.
  virtual bool pilot_takeover(TimeUs /*t_us*/) { return false; }

  // The devices the loop runs on: type="sim" camera and ADC over this world, and the FC link
  // where the world provides one.
  virtual BackendRegistry backends() = 0;
};

// The type="sim" camera and ADC over a world.
std::unique_ptr<Camera> make_sim_camera(FlownWorld& world);
std::unique_ptr<Adc> make_sim_adc(FlownWorld& world);

}  // namespace vtol
