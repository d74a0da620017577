// Helpers for the HAL and recording tests: camera fakes made and opened in one step, byte
// transfers over ptys and serial links with a deadline, and a schema that records what
// describe() declares. Header-only, so that each test binary takes only what it uses.
#pragma once

#include <poll.h>
#include <sched.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/hal/backends.hpp"

namespace vtol::test {

using Bytes = std::vector<std::uint8_t>;

// Options of a file camera ("images" or "video") with the given frame size.
inline CameraOptions file_camera_options(const std::string& type, const std::string& path,
                                         int width_px, int height_px) {
  CameraOptions options;
  options.type = type;
  options.path = path;
  options.width_px = width_px;
  options.height_px = height_px;
  return options;
}

// Makes and opens a camera at the clock's time; a failure fails the test and gives nullptr.
inline std::unique_ptr<Camera> open_camera(const CameraOptions& options, const Clock& clock) {
  auto camera = make_camera(options, clock);
  EXPECT_TRUE(camera.has_value());
  if (!camera) return nullptr;
  const Status opened = camera.value()->open(clock.now_us());
  EXPECT_TRUE(opened.has_value()) << (opened ? "" : opened.error().message);
  return opened ? std::move(camera.value()) : nullptr;
}

// Reads from the link at now_us until n bytes arrived or 5 s passed (pty transfer is
// asynchronous).
inline Bytes read_link(SerialLink& link, std::size_t n, TimeUs now_us) {
  Bytes got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got.size() < n && std::chrono::steady_clock::now() < deadline) {
    Expected<std::size_t> r = link.read(now_us, got);
    if (!r) break;
    if (*r == 0) sched_yield();
  }
  return got;
}

// Reads from an fd until n bytes arrived or 5 s passed.
inline Bytes read_fd(int fd, std::size_t n) {
  Bytes got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (got.size() < n && std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    std::uint8_t buf[1024];
    const ssize_t k = ::read(fd, buf, sizeof buf);
    if (k <= 0) break;
    got.insert(got.end(), buf, buf + k);
  }
  return got;
}

// Records what describe() declares, checks each default lies in its range, and can assign
// values by attribute name (as the XML loader would) to show the binding to the member.
class RecordingSchema final : public config::Schema {
 public:
  std::vector<std::string> names;
  std::vector<std::string> out_of_range;
  std::map<std::string, std::vector<std::string>> choices;
  std::map<std::string, int> set_integer;
  std::map<std::string, double> set_number;
  std::map<std::string, std::string> set_text;

  void number(const char* attr, double& value, config::Dimension, double min, double max,
              const char*) override {
    visit(attr, value >= min && value <= max);
    if (set_number.count(attr)) value = set_number[attr];
  }
  void integer(const char* attr, int& value, int min, int max, const char*) override {
    visit(attr, value >= min && value <= max);
    if (set_integer.count(attr)) value = set_integer[attr];
  }
  void duration(const char* attr, TimeUs& value, TimeUs min_us, TimeUs max_us,
                const char*) override {
    visit(attr, value >= min_us && value <= max_us);
  }
  void text(const char* attr, std::string& value, const char*) override { assign(attr, value); }
  void choice(const char* attr, std::string& value, const std::vector<std::string>& options,
              const char*) override {
    visit(attr, std::find(options.begin(), options.end(), value) != options.end());
    choices[attr] = options;
    if (set_text.count(attr)) value = set_text[attr];
  }
  void path(const char* attr, std::string& value, const char*) override { assign(attr, value); }
  void flag(const char* attr, bool&, const char*) override { visit(attr, true); }
  void child(const char*, const char*, const std::function<void(Schema&)>& body) override {
    body(*this);
  }
  void list(const char*, const char*, std::size_t, std::size_t,
            const config::ListAccess&) override {}

 private:
  void visit(const char* attr, bool in_range) {
    names.emplace_back(attr);
    if (!in_range) out_of_range.emplace_back(attr);
  }
  void assign(const char* attr, std::string& value) {
    visit(attr, true);
    if (set_text.count(attr)) value = set_text[attr];
  }
};

}  // namespace vtol::test
