// Camera interface. Camera frame (documented once, used everywhere): origin at the optical
// centre, x to the image's right (+u), y down the image (+v), z along the optical axis, out of
// the lens. Mounted looking down, the camera's z points along body +z (down).
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>

#include "vtolpilot/hal/device.hpp"

namespace vtol {

struct Frame {
  cv::Mat image;               // BGR 8-bit, as delivered
  TimeUs t_capture_us = 0;     // exposure time on the monotonic clock (or the recording's clock)
  std::uint64_t sequence = 0;  // counts frames delivered by this camera, from 0
};

class Camera : public Device {
 public:
  using Device::Device;
  // Blocks until the next frame (live) or returns the next recorded one (fakes).
  // kEndOfStream when a recording is exhausted, kTimeout when a live camera stalls.
  virtual Expected<Frame> grab() = 0;
};

}  // namespace vtol
