// Status light backends behind make_status_light().
#pragma once

#include <string>
#include <vector>

#include "vtolpilot/hal/status_light.hpp"

namespace vtol {

// StatusLight::show() reports to the health record only when the light switches, and a steady
// pattern never switches: lights get a timeout long enough never to expire.
HealthOptions status_light_health_options();

// "sysfs": writes max_brightness (on) or 0 (off), inverted when active_low, as decimal text to
// a LED brightness file or a GPIO value file (its direction must already be "out").
class SysfsStatusLight final : public StatusLight {
 public:
  SysfsStatusLight(std::string name, std::string path, bool active_low, int max_brightness);

 protected:
  Status do_open() override;
  Status set_on(bool on, TimeUs now_us) override;

 private:
  std::string path_;
  bool active_low_;
  int max_brightness_;
};

struct LightTransition {
  TimeUs t_us = 0;
  bool on = false;
  bool operator==(const LightTransition& other) const {
    return t_us == other.t_us && on == other.on;
  }
};

// "memory": records every switch; the fake for tests and simulation.
class MemoryStatusLight final : public StatusLight {
 public:
  explicit MemoryStatusLight(std::string name = "status-light");
  const std::vector<LightTransition>& transitions() const { return transitions_; }
  bool is_on() const { return !transitions_.empty() && transitions_.back().on; }

 protected:
  Status do_open() override { return ok_status(); }
  Status set_on(bool on, TimeUs now_us) override;

 private:
  std::vector<LightTransition> transitions_;
};

// "none": no light fitted.
class NoneStatusLight final : public StatusLight {
 public:
  explicit NoneStatusLight(std::string name = "status-light");

 protected:
  Status do_open() override { return ok_status(); }
  Status set_on(bool /*on*/, TimeUs /*now_us*/) override { return ok_status(); }
};

}  // namespace vtol
