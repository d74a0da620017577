// "sysfs" status light: a LED class brightness file or a GPIO value file.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "vtolpilot/hal/light_backends.hpp"

namespace vtol {

SysfsStatusLight::SysfsStatusLight(std::string name, std::string path, bool active_low,
                                   int max_brightness)
    : StatusLight(std::move(name), status_light_health_options()),
      path_(std::move(path)),
      active_low_(active_low),
      max_brightness_(max_brightness) {}

Status SysfsStatusLight::do_open() {
  // No O_CREAT: the attribute must exist; a typo must not create a plain file.
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    const int error_number = errno;
    return make_error(error_number == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIo,
                      name() + ": cannot write " + path_ + ": " + std::strerror(error_number));
  }
  ::close(fd);
  return ok_status();
}

Status SysfsStatusLight::set_on(bool on, TimeUs /*now_us*/) {
  const bool high = on != active_low_;
  const std::string text = std::to_string(high ? max_brightness_ : 0) + "\n";
  // Open, truncate, write, close, as `echo 1 > brightness` does: sysfs takes each write as one
  // value, and a plain file (tests) then holds exactly the last value.
  const int fd = ::open(path_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) {
    const int error_number = errno;
    return make_error(ErrorCode::kIo,
                      name() + ": cannot write " + path_ + ": " + std::strerror(error_number));
  }
  const ssize_t n = ::write(fd, text.data(), text.size());
  const int error_number = errno;
  ::close(fd);
  if (n != static_cast<ssize_t>(text.size())) {
    return make_error(ErrorCode::kIo, name() + ": write to " + path_ + " failed: " +
                                          (n < 0 ? std::strerror(error_number) : "short write"));
  }
  return ok_status();
}

}  // namespace vtol
