#include "vtolpilot/loop/fc_link.hpp"

namespace vtol {

FcLink::FcLink(const MavlinkOptions& options)
    : options_(options),
      encoder_(static_cast<std::uint8_t>(options.system_id),
               static_cast<std::uint8_t>(options.component_id)) {}

void FcLink::on_frame(const mavlink::Frame& frame, TimeUs now_us) {
  if (frame.system_id != options_.fc_system_id || frame.component_id != options_.fc_component_id) {
    ++counters_.frames_ignored;
    return;
  }
  ++counters_.frames_from_fc;
  if (auto hb = mavlink::unpack_heartbeat(frame)) {
    ++counters_.heartbeats;
    fc_heartbeat_ = *hb;
    last_heartbeat_us_ = now_us;
  } else if (auto att = mavlink::unpack_attitude(frame)) {
    attitude_ = *att;
  }
}

bool FcLink::alive(TimeUs now_us) const {
  const auto age = heartbeat_age_us(now_us);
  return age && *age <= options_.link_timeout_us;
}

std::optional<TimeUs> FcLink::heartbeat_age_us(TimeUs now_us) const {
  if (!last_heartbeat_us_) return std::nullopt;
  return now_us - *last_heartbeat_us_;
}

void FcLink::queue_statustext(std::uint8_t severity, const std::string& text) {
  // Long texts are split so nothing is lost to the 50-character field.
  for (std::size_t start = 0; start < text.size() || start == 0; start += mavlink::kStatustextLen) {
    mavlink::Statustext m;
    m.severity = severity;
    m.text = text.substr(start, mavlink::kStatustextLen);
    outbox_.push_back(m);
    if (text.empty()) break;
  }
}

std::vector<std::vector<std::uint8_t>> FcLink::poll(TimeUs now_us, std::uint8_t mav_state) {
  std::vector<std::vector<std::uint8_t>> out;
  if (!next_heartbeat_us_ || now_us >= *next_heartbeat_us_) {
    mavlink::Heartbeat hb;
    hb.type = mavlink::kMavTypeOnboardController;
    hb.autopilot = mavlink::kMavAutopilotInvalid;
    hb.system_status = mav_state;
    out.push_back(encoder_.encode(mavlink::kMsgIdHeartbeat, mavlink::pack(hb)));
    const TimeUs period_us = s_to_us(1.0 / options_.heartbeat_rate_hz);
    // Keep the schedule on a grid; after a long gap restart it from now instead of bursting.
    next_heartbeat_us_ = next_heartbeat_us_ && now_us - *next_heartbeat_us_ < period_us
                             ? *next_heartbeat_us_ + period_us
                             : now_us + period_us;
  }
  while (!outbox_.empty()) {
    out.push_back(encoder_.encode(mavlink::kMsgIdStatustext, mavlink::pack(outbox_.front())));
    outbox_.pop_front();
  }
  counters_.frames_sent += out.size();
  return out;
}

}  // namespace vtol
