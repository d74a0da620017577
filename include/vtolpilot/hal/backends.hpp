// Options of every device and the factories that pick a backend by the XML `type` attribute.
// All backends (real, file/replay, pty) are compiled into the production binary.
#pragma once

#include <memory>
#include <string>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/hal/adc.hpp"
#include "vtolpilot/hal/camera.hpp"
#include "vtolpilot/hal/rangefinder.hpp"
#include "vtolpilot/hal/serial_link.hpp"
#include "vtolpilot/hal/status_light.hpp"

namespace vtol {

struct CameraOptions {
  std::string type = "v4l2";           // v4l2 | video | images
  std::string device = "/dev/video0";  // v4l2: device node
  int width_px = 640;
  int height_px = 480;
  double rate_hz = 30.0;
  std::string fourcc = "MJPG";  // v4l2: pixel format requested from the driver
  std::string path;             // video: the file; images: the directory
  std::string timestamps;       // fakes: frames CSV (default: frames.csv beside path)
  TimeUs timeout_us = 1 * kUsPerSecond;
  int max_consecutive_failures = 5;
};
void describe(config::Schema& s, CameraOptions& o);

struct AdcOptions {
  std::string type = "ad7997";     // ad7997 | csv
  std::string bus = "/dev/i2c-1";  // ad7997: the I2C bus device
  int address = 0x23;              // ad7997: 7-bit address (0x21..0x24 by AS pin and part)
  int channel_mask = 0x0F;         // channels to convert, bit c = channel c (0..7)
  double rate_hz = 20.0;           // how often the loop reads it
  std::string path;                // csv: the recording (t_us,ch0..ch7)
  TimeUs timeout_us = 500'000;
  int max_consecutive_failures = 5;
};
void describe(config::Schema& s, AdcOptions& o);

// The downward laser altimeter (issue 13), mounted pointing down along body +z.
struct RangefinderOptions {
  std::string type = "none";         // none (no rangefinder) | lidarlite | csv | sim
  std::string bus = "/dev/i2c-1";    // lidarlite: the I2C bus device
  int address = 0x62;                // lidarlite: 7-bit address (the LIDAR-Lite v3's default)
  double rate_hz = 50.0;             // measurements started per second, at most
  double min_range_m = 0.05;         // readings below are invalid
  double max_range_m = 40.0;         // readings above are invalid (the v3's specified range)
  std::string orientation = "down";  // only "down": along body +z
  std::string path;                  // csv: the recording (t_us,distance_m,valid,signal_strength)
  TimeUs measurement_timeout_us = 100'000;  // lidarlite: busy this long → reset the part
  TimeUs timeout_us = 500'000;
  int max_consecutive_failures = 5;
};
void describe(config::Schema& s, RangefinderOptions& o);

struct SerialOptions {
  std::string type = "serial";        // serial | tlog | pty | udp | tcp
  std::string device = "/dev/ttyO2";  // serial: the tty; pty: where to link the slave end
  int baud = 57600;
  // udp: the address and port bound here (port 0: any free one), and where datagrams go; no
  // remote = reply to whoever sent the latest datagram (a server, as mavlink-router's).
  std::string local_address = "0.0.0.0";
  int local_port = 0;
  std::string remote_address;
  int remote_port = 0;
  // tcp: connect to address:port (client) or listen there for one client (server).
  std::string mode = "client";  // client | server
  std::string address = "127.0.0.1";
  int port = 0;
  std::string path;                 // tlog: a recorded flight.tlog to replay
  int replay_system_id = 1;         // tlog: replay only frames sent by this system id
  int replay_component_id = 1;      // ... and this component (the companion may share the id)
  TimeUs tlog_epoch_offset_us = 0;  // tlog: epoch minus monotonic time of the recording
  TimeUs timeout_us = 3 * kUsPerSecond;
  int max_consecutive_failures = 5;
};
void describe(config::Schema& s, SerialOptions& o);
// The rules across the link's values (a udp link needs a local port or a remote, a tcp one a
// port, ...): the loader and make_serial_link both check them here.
Status check_serial_options(const SerialOptions& o);

struct StatusLightOptions {
  std::string type = "none";  // sysfs | memory | none
  std::string path;           // sysfs: a LED brightness file or a GPIO value file
  bool active_low = false;
  int max_brightness = 1;  // value written for "on"
};
void describe(config::Schema& s, StatusLightOptions& o);

// type="sim" devices exist only inside `vtolpilot sim`, over its simulated world.
inline constexpr const char* kSimOnly =
    "type \"sim\" is the closed-loop simulator's device: run it with 'vtolpilot sim'";

Expected<std::unique_ptr<Camera>> make_camera(const CameraOptions& options, const Clock& clock);
Expected<std::unique_ptr<Adc>> make_adc(const AdcOptions& options, const Clock& clock);
// type "none" gives nullptr: no rangefinder.
Expected<std::unique_ptr<Rangefinder>> make_rangefinder(const RangefinderOptions& options,
                                                        const Clock& clock);
Expected<std::unique_ptr<SerialLink>> make_serial_link(const SerialOptions& options);
Expected<std::unique_ptr<StatusLight>> make_status_light(const StatusLightOptions& options);

}  // namespace vtol
