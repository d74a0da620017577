// The daemon's configuration: every device and algorithm parameter the loop runs with, one
// describe() over the modules' own options. The file that holds it may also carry the
// simulator's <sim> element (sim/sim_config.hpp reads and writes whole files).
#pragma once

#include "vtolpilot/flight/options.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/link/link_options.hpp"
#include "vtolpilot/loop/options.hpp"
#include "vtolpilot/loop/supervisor.hpp"
#include "vtolpilot/record/record_options.hpp"
#include "vtolpilot/sense/height_filter.hpp"
#include "vtolpilot/sense/laser_height.hpp"
#include "vtolpilot/sense/sonar.hpp"
#include "vtolpilot/terrain/terrain_estimator.hpp"
#include "vtolpilot/vision/camera_options.hpp"
#include "vtolpilot/vision/optical_flow.hpp"
#include "vtolpilot/vision/pad_detector.hpp"

namespace vtol {

constexpr const char* kConfigRoot = "vtolpilot";

struct Config {
  CameraOptions camera;
  LensOptions lens;
  CameraMountOptions mount;
  AdcOptions adc;
  RangefinderOptions rangefinder;
  SonarOptions sonars;
  HeightFilterOptions height_filter;
  LaserHeightOptions laser;
  SerialOptions serial;
  MavlinkOptions mavlink;
  StatusLightOptions status_light;
  LoopOptions loop;
  SupervisorOptions supervisor;
  RecordOptions record;
  DetectorOptions detector;
  FlowOptions flow;
  TerrainOptions terrain;
  FlightOptions flight;
};
// The elements under the root, in file order, and the rules across them.
void describe(config::Schema& s, Config& c);

}  // namespace vtol
