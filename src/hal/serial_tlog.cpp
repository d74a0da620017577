// type="tlog": the flight controller's side of a recorded flight, replayed on time.
#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {

TlogReplayLink::TlogReplayLink(const SerialOptions& options)
    : SerialLink("tlog:" + options.path, serial_health_options(options)), options_(options) {}

Status TlogReplayLink::do_open() {
  // Read it through once: a file that is not a tlog (the reader stops at data that is no
  // record, and says at which byte) fails here, not silently in the middle of a replay.
  Expected<mavlink::TlogReader> check = mavlink::TlogReader::open(options_.path);
  if (!check) return check.error();
  while (check->next_entry()) {
  }
  if (check->error()) return *check->error();
  Expected<mavlink::TlogReader> reader = mavlink::TlogReader::open(options_.path);
  if (!reader) return reader.error();
  reader_.emplace(std::move(reader).value());
  return ok_status();
}

Expected<std::size_t> TlogReplayLink::read(TimeUs now_us, std::vector<std::uint8_t>& out) {
  std::vector<TimedBytes> chunks;
  Expected<std::size_t> n = read_timed(now_us, chunks);
  for (const TimedBytes& c : chunks) out.insert(out.end(), c.bytes.begin(), c.bytes.end());
  return n;
}

Expected<std::size_t> TlogReplayLink::read_timed(TimeUs now_us, std::vector<TimedBytes>& out) {
  if (!reader_) {
    Error error = make_error(ErrorCode::kIo, name() + ": not open");
    mutable_health().on_failure(now_us, error);
    return error;
  }
  std::size_t delivered = 0;
  while (!finished_) {
    if (!pending_) {
      pending_ = reader_->next();
      if (!pending_) {
        // End of the recording: from now on reads are empty and the health timeout trips.
        finished_ = true;
        break;
      }
    }
    const TimeUs t_mono_us = pending_->t_epoch_us - options_.tlog_epoch_offset_us;
    if (t_mono_us > now_us) break;
    // The recording holds both directions; replay only what the flight controller sent.
    const mavlink::Frame& frame = pending_->frame;
    if (frame.system_id == options_.replay_system_id &&
        (options_.replay_component_id == 0 || frame.component_id == options_.replay_component_id)) {
      out.push_back(TimedBytes{t_mono_us, frame.raw});
      delivered += frame.raw.size();
      ++frames_delivered_;
    }
    pending_.reset();
  }
  if (delivered > 0) mutable_health().on_success(now_us);
  return delivered;
}

Status TlogReplayLink::write(TimeUs /*now_us*/, const std::uint8_t* /*data*/, std::size_t size) {
  ++writes_discarded_;
  bytes_discarded_ += size;
  return ok_status();
}

}  // namespace vtol
