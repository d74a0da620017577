// The whole configuration: one XML file describes the devices and every algorithm parameter.
#pragma once

#include <string>

#include "vtolpilot/flight/options.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/loop/options.hpp"
#include "vtolpilot/loop/supervisor.hpp"
#include "vtolpilot/sense/height_filter.hpp"
#include "vtolpilot/sense/sonar.hpp"
#include "vtolpilot/sim/sim_options.hpp"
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
  SonarOptions sonars;
  HeightFilterOptions height_filter;
  SerialOptions serial;
  MavlinkOptions mavlink;
  StatusLightOptions status_light;
  LoopOptions loop;
  SupervisorOptions supervisor;
  RecordOptions record;
  DetectorOptions detector;
  FlowOptions flow;
  FlightOptions flight;
  SimOptions sim;  // used by `vtolpilot sim` only
};
void describe(config::Schema& s, Config& c);

Expected<Config> load_config(const std::string& path);
std::string print_config(const Config& config);
std::string config_reference_markdown();

}  // namespace vtol
