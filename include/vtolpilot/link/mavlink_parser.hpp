// The MAVLink byte-stream parser: frames out of arbitrarily chunked bytes, with the counters a
// link reports (garbage, checksum errors, unknown ids, lost frames per sender).
//
// Search: skip to a magic byte, decode_frame() there. A bad checksum or an impossible length
// restarts the search at the byte after that magic, so a real frame hidden behind a false start
// is still found. An unknown id cannot be verified, so its frame is skipped whole only when the
// byte after it is a magic byte and no verifiable frame starts inside it; otherwise its header
// is taken for noise and the search restarts after its magic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "vtolpilot/link/mavlink_frame.hpp"

namespace vtol::mavlink {

struct ParserStats {
  std::uint64_t bytes_received = 0;
  std::uint64_t frames_ok = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t unknown_ids = 0;        // dropped: id not in the table
  std::uint64_t signed_frames = 0;      // of frames_ok: signed (mavlink::Signing checks them)
  std::uint64_t rejected_incompat = 0;  // dropped: unknown incompat flags
  std::uint64_t garbage_bytes = 0;      // bytes skipped while searching for a frame
  std::uint64_t lost_frames = 0;        // sequence gaps summed over every (sysid, compid)
};

// Stream parser. Accepts v2 and v1 frames in any chunking; after garbage or a bad checksum it
// restarts the search at the byte after the bad magic, so a real frame hidden behind a false
// start is still found. Frames with unknown ids are skipped only when the byte after them is a
// magic byte (otherwise their header may be noise and the search restarts after the magic).
class Parser {
 public:
  void push(const std::uint8_t* data, std::size_t n, std::vector<Frame>& out);
  const ParserStats& stats() const { return stats_; }
  // Frames lost from one sender (sequence gaps of its frames, including unknown and rejected
  // ones, which still carry its sequence numbers); 0 for a sender never heard.
  std::uint64_t lost_frames(std::uint8_t system_id, std::uint8_t component_id) const;
  std::size_t buffered() const { return buffer_.size() - start_; }

 private:
  struct SenderSeq {
    std::uint8_t last_seq;
    std::uint64_t lost;
  };
  void note_sequence(std::uint8_t system_id, std::uint8_t component_id, std::uint8_t seq);

  std::vector<std::uint8_t> buffer_;
  std::size_t start_ = 0;  // first unparsed byte in buffer_
  ParserStats stats_;
  std::map<std::pair<std::uint8_t, std::uint8_t>, SenderSeq> senders_;
};

}  // namespace vtol::mavlink
