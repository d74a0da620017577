#include "vtolpilot/loop/config.hpp"

namespace vtol {

void describe(config::Schema& s, Config& c) {
  s.child("camera", "The camera: device backend, lens and mounting", [&c](config::Schema& cam) {
    describe(cam, c.camera);
    cam.child("lens", "Lens model (intrinsics)",
              [&c](config::Schema& lens) { describe(lens, c.lens); });
    cam.child("mount", "Camera pose on the airframe",
              [&c](config::Schema& m) { describe(m, c.mount); });
  });
  s.child("adc", "The ADC the sonars are read through",
          [&c](config::Schema& a) { describe(a, c.adc); });
  s.child("rangefinder", "The downward laser rangefinder (none unless configured)",
          [&c](config::Schema& r) { describe(r, c.rangefinder); });
  s.child("sonars", "Sonar legs and their valid range",
          [&c](config::Schema& so) { describe(so, c.sonars); });
  s.child("height_filter",
          "Kalman filter for height and vertical rate (sonars, FC altitude, time-to-contact)",
          [&c](config::Schema& h) { describe(h, c.height_filter); });
  s.child("laser", "The height from a downward laser rangefinder (terrain following)",
          [&c](config::Schema& l) { describe(l, c.laser); });
  s.child("serial", "Byte link to the flight controller",
          [&c](config::Schema& se) { describe(se, c.serial); });
  s.child("mavlink", "MAVLink identities and link timing",
          [&c](config::Schema& m) { describe(m, c.mavlink); });
  s.child("status_light", "The status LED",
          [&c](config::Schema& l) { describe(l, c.status_light); });
  s.child("loop", "The real-time loop", [&c](config::Schema& l) { describe(l, c.loop); });
  s.child("supervisor", "Initialisation and fault reporting",
          [&c](config::Schema& su) { describe(su, c.supervisor); });
  s.child("record", "Flight recording", [&c](config::Schema& r) { describe(r, c.record); });
  s.child("detector", "Landing-pad detection (colour profiles, ROI, tracking)",
          [&c](config::Schema& d) { describe(d, c.detector); });
  s.child("flow", "Optical flow, focus of expansion and time-to-contact",
          [&c](config::Schema& f) { describe(f, c.flow); });
  s.child("terrain", "The terrain map from the camera's tracks (terrain following)",
          [&c](config::Schema& t) { describe(t, c.terrain); });
  s.child("flight",
          "Landing, take-off and terrain-following logic: pad filter, controller, failsafes",
          [&c](config::Schema& f) { describe(f, c.flight); });
  // Rules across elements, reported at the root element's line.
  s.require(c.laser.source != "device" || c.rangefinder.type != "none",
            "laser source device needs a <rangefinder> type other than none");
  s.require(c.flight.pad_filter.fc_velocity_window_us < c.mavlink.history_span_us,
            "flight pad_filter fc_velocity_window must be shorter than mavlink history_span (the "
            "window is looked up in that history)");
  for (const SonarLegOptions& leg : c.sonars.legs) {
    s.require((c.adc.channel_mask >> leg.channel) & 1,
              "sonar '" + leg.name + "' is on ADC channel " + std::to_string(leg.channel) +
                  ", which <adc channel_mask> does not enable");
  }
}

}  // namespace vtol
