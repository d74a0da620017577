#include "vtolpilot/link/mavlink_parser.hpp"

#include "vtolpilot/link/mavlink_messages.hpp"

namespace vtol::mavlink {

void Parser::note_sequence(std::uint8_t system_id, std::uint8_t component_id, std::uint8_t seq) {
  const auto key = std::make_pair(system_id, component_id);
  auto it = senders_.find(key);
  if (it != senders_.end()) {
    const auto gap = static_cast<std::uint8_t>(seq - it->second.last_seq - 1);
    stats_.lost_frames += gap;
    it->second.lost += gap;
    it->second.last_seq = seq;
  } else {
    senders_.emplace(key, SenderSeq{seq, 0});
  }
}

std::uint64_t Parser::lost_frames(std::uint8_t system_id, std::uint8_t component_id) const {
  auto it = senders_.find(std::make_pair(system_id, component_id));
  return it == senders_.end() ? 0 : it->second.lost;
}

namespace {

enum class UnknownVerdict { kSkipWhole, kNotAFrame, kWait };

// An unknown id's CRC cannot be checked, so its header may be noise. Trust its length only if
// a frame starts right after it and no frame we can verify starts inside it: then noise never
// costs a real frame, and real unknown frames (most of an autopilot's stream) are skipped
// whole, with their sequence numbers.
UnknownVerdict judge_unknown(const std::uint8_t* p, std::size_t len, std::size_t avail) {
  bool inner_incomplete = false;
  for (std::size_t q = 1; q < len; ++q) {
    if (!is_magic_byte(p[q])) continue;
    const std::optional<FrameHeader> h = read_frame_header(p + q, avail - q);
    if (!h) {
      inner_incomplete = true;
      continue;
    }
    if (find_message(h->message_id) == nullptr) continue;  // nothing verifiable starts here
    Frame inner;
    std::size_t inner_len = 0;
    switch (decode_frame(p + q, avail - q, inner, inner_len)) {
      case DecodeResult::kOk:
      case DecodeResult::kRejectedIncompat:
        return UnknownVerdict::kNotAFrame;  // a real frame hides in it: resync now
      case DecodeResult::kNeedMore:
        inner_incomplete = true;
        break;
      default:
        break;
    }
  }
  if (avail > len && !is_magic_byte(p[len])) return UnknownVerdict::kNotAFrame;
  // Wait for the next frame's header: then every candidate inside can be judged too.
  if (avail < len + kHeaderLenV2 || inner_incomplete) return UnknownVerdict::kWait;
  return UnknownVerdict::kSkipWhole;
}

}  // namespace

void Parser::push(const std::uint8_t* data, std::size_t n, std::vector<Frame>& out) {
  stats_.bytes_received += n;
  buffer_.insert(buffer_.end(), data, data + n);

  bool waiting = false;
  while (!waiting && start_ < buffer_.size()) {
    const std::uint8_t* p = buffer_.data() + start_;
    const std::size_t avail = buffer_.size() - start_;
    // Not a frame here: search on from the next byte.
    const auto skip_byte = [this] {
      ++stats_.garbage_bytes;
      ++start_;
    };
    if (!is_magic_byte(p[0])) {
      skip_byte();
      continue;
    }
    // decode_frame() leaves the header fields in `frame` whatever the outcome past the header.
    Frame frame;
    std::size_t consumed = 0;
    // A whole frame, delivered or dropped: it still carries its sender's sequence number.
    const auto take_frame = [&](std::uint64_t& counter) {
      ++counter;
      note_sequence(frame.system_id, frame.component_id, frame.seq);
      start_ += consumed;
    };
    switch (decode_frame(p, avail, frame, consumed)) {
      case DecodeResult::kOk:
        take_frame(stats_.frames_ok);
        if (frame.is_signed()) ++stats_.signed_frames;
        out.push_back(std::move(frame));
        break;
      case DecodeResult::kRejectedIncompat:
        take_frame(stats_.rejected_incompat);
        break;
      case DecodeResult::kUnknownId:
        switch (judge_unknown(p, consumed, avail)) {
          case UnknownVerdict::kSkipWhole:
            take_frame(stats_.unknown_ids);
            break;
          case UnknownVerdict::kNotAFrame:
            skip_byte();
            break;
          case UnknownVerdict::kWait:
            waiting = true;
            break;
        }
        break;
      case DecodeResult::kCrcError:
        ++stats_.crc_errors;
        skip_byte();  // restart the search inside the false frame
        break;
      case DecodeResult::kBadLength:
        skip_byte();
        break;
      case DecodeResult::kNeedMore:
        waiting = true;
        break;
      case DecodeResult::kNotMagic:
        break;  // excluded above
    }
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
  start_ = 0;
}

}  // namespace vtol::mavlink
