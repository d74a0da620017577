#include "vtolpilot/app/cmd_selftest.hpp"

#include <cstdio>
#include <ostream>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/link/fc_link.hpp"

namespace vtol {

const char* const kUsageSelftest =
    "usage: vtolpilot selftest --config FILE [--timeout SECONDS]\n"
    "Grabs a frame, reads every enabled ADC channel, waits for a flight-controller heartbeat\n"
    "(default 5 s; sending ours meanwhile) and switches the status light. Prints a table; exit\n"
    "0 only if all pass.\n";

namespace {

// One line of the self-test table.
struct Check {
  std::string device;
  std::string test;
  bool passed = false;
  std::string detail;
};

}  // namespace

int cmd_selftest(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Expected<CommandArgs> args = CommandArgs::parse(argv, {"config", "timeout"}, {});
  if (!args) return usage_error(err, "selftest", args.error().message);
  Expected<SimConfig> config = load_or_report(*args, "selftest", err);
  if (!config) return kExitUsage;
  Expected<double> timeout_s = args->get_seconds("timeout", 5.0);
  if (!timeout_s) return usage_error(err, "selftest", timeout_s.error().message);

  MonotonicClock monotonic;
  SimClock sim;
  const bool replayed = config->loop.clock == "replay";
  const Clock& clock = replayed ? static_cast<const Clock&>(sim) : monotonic;
  // Waiting: replayed time jumps forward; real time sleeps.
  auto wait = [&](TimeUs dt_us) {
    if (replayed) {
      sim.advance_us(dt_us);
    } else {
      sleep_until_monotonic(monotonic.now_us() + dt_us);
    }
  };
  Expected<OwnedDevices> devices = make_devices(
      {config->camera, config->adc, config->serial, config->status_light, config->rangefinder},
      clock);
  if (!devices) {
    err << "vtolpilot selftest: " << devices.error().message << "\n";
    return kExitUsage;
  }
  std::vector<Check> checks;
  auto opened = [&](Device& d, const std::string& backend) {
    Status s = d.open(clock.now_us());
    checks.push_back({d.name(), "open (" + backend + ")", bool(s), s ? "" : s.error().message});
    return bool(s);
  };

  if (opened(*devices->camera, config->camera.type)) {
    Expected<Frame> frame = devices->camera->grab();
    Check c{devices->camera->name(), "grab a frame", false, ""};
    if (!frame) {
      c.detail = frame.error().message;
    } else {
      if (replayed) sim.set_us(frame->t_capture_us);
      c.passed = frame->image.cols == config->camera.width_px &&
                 frame->image.rows == config->camera.height_px;
      c.detail = std::to_string(frame->image.cols) + "x" + std::to_string(frame->image.rows) +
                 ", t=" + std::to_string(frame->t_capture_us) + " us";
    }
    checks.push_back(c);
  }
  if (opened(*devices->adc, config->adc.type)) {
    Expected<AdcSample> sample = devices->adc->read(clock.now_us());
    for (int ch = 0; ch < kAdcMaxChannels; ++ch) {
      if (((config->adc.channel_mask >> ch) & 1) == 0) continue;
      Check c{devices->adc->name(), "read channel " + std::to_string(ch), false, ""};
      if (!sample) {
        c.detail = sample.error().message;
      } else if (!sample->valid(ch)) {
        c.detail = "no valid conversion";
      } else {
        c.passed = true;
        c.detail = std::to_string(sample->counts[static_cast<std::size_t>(ch)]) + " counts";
      }
      checks.push_back(c);
    }
  }
  if (opened(*devices->serial, config->serial.type)) {
    Check c{devices->serial->name(), "flight controller heartbeat", false, ""};
    FcLink link(config->mavlink);
    std::vector<std::uint8_t> bytes;
    const TimeUs deadline_us = clock.now_us() + s_to_us(*timeout_s);
    while (clock.now_us() <= deadline_us && !link.fc_heartbeat()) {
      // Our HEARTBEAT too: an FC (or router) on UDP that answers whoever spoke to it last
      // would otherwise never send us anything.
      for (const std::vector<std::uint8_t>& frame :
           link.poll(clock.now_us(), mavlink::kMavStateBoot)) {
        (void)devices->serial->write(clock.now_us(), frame.data(), frame.size());
      }
      bytes.clear();
      if (devices->serial->read(clock.now_us(), bytes)) link.receive(bytes, clock.now_us());
      if (!link.fc_heartbeat()) wait(10'000);
    }
    if (const auto& hb = link.fc_heartbeat()) {
      c.passed = true;
      c.detail = "system " + std::to_string(config->mavlink.fc_system_id) + ", type " +
                 std::to_string(hb->type) + ", autopilot " + std::to_string(hb->autopilot);
    } else {
      // Every way a byte stream can fail to be our FC's heartbeat, so that the cause shows.
      const LinkParserStats& st = link.parser_stats();
      c.detail = "none within " + std::to_string(*timeout_s) + " s (" +
                 std::to_string(st.frames_ok) + " frames (" + std::to_string(st.signed_frames) +
                 " signed), " + std::to_string(link.counters().frames_ignored) +
                 " from other ids, " + std::to_string(st.crc_errors) + " CRC errors, " +
                 std::to_string(st.rejected_incompat) + " with unknown incompat flags, " +
                 std::to_string(st.unknown_ids) + " unknown ids, " +
                 std::to_string(st.garbage_bytes) + " garbage bytes)";
      // Under signing, frames that parse may still be refused: say which way.
      const mavlink::Signing& signing = link.signing();
      if (signing.mode() != mavlink::SigningMode::kOff) {
        c.detail += "; signing " + std::string(mavlink::to_string(signing.mode())) + ": " +
                    (signing.key_status() ? mavlink::refusals_to_string(signing.counters())
                                          : signing.key_status().error().message);
      }
    }
    checks.push_back(c);
  }
  if (opened(*devices->light, config->status_light.type)) {
    Status on = devices->light->show(LightPattern::kReady, clock.now_us());
    Status off = on ? devices->light->show(LightPattern::kOff, clock.now_us()) : on;
    checks.push_back(
        {devices->light->name(), "switch on and off", bool(off), off ? "" : off.error().message});
  }

  bool all = true;
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %-30s %-6s %s\n", "device", "test", "result", "detail");
  out << line;
  for (const Check& c : checks) {
    all = all && c.passed;
    std::snprintf(line, sizeof line, "%-8s %-30s %-6s %s\n", c.device.c_str(), c.test.c_str(),
                  c.passed ? "PASS" : "FAIL", c.detail.c_str());
    out << line;
  }
  out << (all ? "selftest passed\n" : "selftest FAILED\n");
  return all ? kExitOk : kExitFailed;
}

}  // namespace vtol
