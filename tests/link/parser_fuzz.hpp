// The MAVLink parser's fuzz entry point, shared by the libFuzzer target
// (tests/link/parser_fuzz_main.cpp, built with -DVTOL_FUZZ=ON and clang) and by the
// deterministic corpus run in every test pass (tests/link/mavlink_fuzz_test.cpp).
//
// It feeds arbitrary bytes to the parser and checks what must hold for any input: the same
// frames and counters whether the bytes come in one piece or in uneven chunks; every delivered
// frame re-decodes to itself from its raw bytes; its typed message packs back to its payload;
// the encoder and parser agree on it; nothing is delivered that the table does not know; the
// buffer stays bounded. Memory errors are for the sanitizers to catch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vtolpilot/link/mavlink.hpp"

namespace vtol::mavlink::fuzz {

using Bytes = std::vector<std::uint8_t>;

// pack(unpack(frame)) for the frame's message; nullopt for an id without a typed message.
inline std::optional<Bytes> repack(const Frame& f) {
  if (auto m = unpack_heartbeat(f)) return pack(*m);
  if (auto m = unpack_sys_status(f)) return pack(*m);
  if (auto m = unpack_attitude(f)) return pack(*m);
  if (auto m = unpack_local_position_ned(f)) return pack(*m);
  if (auto m = unpack_global_position_int(f)) return pack(*m);
  if (auto m = unpack_command_long(f)) return pack(*m);
  if (auto m = unpack_command_ack(f)) return pack(*m);
  if (auto m = unpack_set_position_target_local_ned(f)) return pack(*m);
  if (auto m = unpack_position_target_local_ned(f)) return pack(*m);
  if (auto m = unpack_optical_flow_rad(f)) return pack(*m);
  if (auto m = unpack_timesync(f)) return pack(*m);
  if (auto m = unpack_distance_sensor(f)) return pack(*m);
  if (auto m = unpack_altitude(f)) return pack(*m);
  if (auto m = unpack_extended_sys_state(f)) return pack(*m);
  if (auto m = unpack<HilStateQuaternion>(f)) return pack(*m);
  if (auto m = unpack_landing_target(f)) return pack(*m);
  if (auto m = unpack_statustext(f)) return pack(*m);
  if (auto m = unpack<VisionPositionEstimate>(f)) return pack(*m);
  if (auto m = unpack<AttPosMocap>(f)) return pack(*m);
  if (auto m = unpack<Odometry>(f)) return pack(*m);
  return std::nullopt;
}

inline bool same_stats(const ParserStats& a, const ParserStats& b) {
  return a.bytes_received == b.bytes_received && a.frames_ok == b.frames_ok &&
         a.crc_errors == b.crc_errors && a.unknown_ids == b.unknown_ids &&
         a.signed_frames == b.signed_frames && a.rejected_incompat == b.rejected_incompat &&
         a.garbage_bytes == b.garbage_bytes && a.lost_frames == b.lost_frames;
}

inline bool same_frame(const Frame& a, const Frame& b) {
  return a.v2 == b.v2 && a.incompat_flags == b.incompat_flags && a.compat_flags == b.compat_flags &&
         a.seq == b.seq && a.system_id == b.system_id && a.component_id == b.component_id &&
         a.message_id == b.message_id && a.payload == b.payload && a.raw == b.raw &&
         a.link_id == b.link_id && a.signature_timestamp == b.signature_timestamp;
}

// The payload as pack(unpack()) must give it back: our length, and for STATUSTEXT the text
// bytes after its first NUL cleared (the text ends there).
inline Bytes expected_repack(const Frame& f, const MessageInfo& info) {
  Bytes want(f.payload.begin(), f.payload.begin() + info.payload_len);
  if (f.message_id == kMsgIdStatustext) {
    bool ended = false;
    for (std::size_t i = 1; i <= kStatustextLen; ++i) {
      if (want[i] == 0) ended = true;
      if (ended) want[i] = 0;
    }
  }
  return want;
}

inline Bytes trimmed(Bytes b) {
  while (!b.empty() && b.back() == 0) b.pop_back();
  return b;
}

// Empty when every property holds, otherwise what failed.
inline std::string check_parser(const std::uint8_t* data, std::size_t n) {
  Parser whole;
  std::vector<Frame> frames;
  whole.push(data, n, frames);

  // Uneven chunks, their sizes drawn from the data itself.
  Parser chunked;
  std::vector<Frame> frames2;
  std::size_t at = 0;
  std::size_t k = 0;
  while (at < n) {
    const std::size_t step = 1 + (data[k++ % n] % 23);
    const std::size_t len = step < n - at ? step : n - at;
    chunked.push(data + at, len, frames2);
    at += len;
  }
  chunked.push(data, 0, frames2);  // an empty push changes nothing

  if (frames.size() != frames2.size()) return "chunking changed the number of frames";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (!same_frame(frames[i], frames2[i])) return "chunking changed a frame";
  }
  if (!same_stats(whole.stats(), chunked.stats())) return "chunking changed the counters";
  if (whole.buffered() != chunked.buffered()) return "chunking changed what stays buffered";

  const ParserStats& s = whole.stats();
  if (s.bytes_received != n) return "bytes_received is not the input length";
  if (s.frames_ok != frames.size()) return "frames_ok differs from the frames delivered";
  if (whole.buffered() > 2 * kMaxFrameLen) return "the buffer grew past two frames";
  std::size_t delivered_bytes = 0;
  for (const Frame& f : frames) delivered_bytes += f.raw.size();
  if (delivered_bytes + s.garbage_bytes + whole.buffered() > n) {
    return "delivered + garbage + buffered bytes exceed the input";
  }

  Encoder encoder(0, 0);
  for (const Frame& f : frames) {
    const MessageInfo* info = find_message(f.message_id);
    if (info == nullptr) return "a frame with an unknown id was delivered";
    if (f.v2 && (f.incompat_flags & ~kIncompatFlagSigned) != 0)
      return "a frame with an unknown incompat flag was delivered";
    if (f.is_signed() && f.raw.size() < kSignatureLen + kChecksumLen + kHeaderLenV2)
      return "a signed frame was delivered without its signature";
    if (f.payload.size() < info->payload_len) return "a payload was not zero-extended";
    if (!f.v2 && f.payload.size() > info->payload_len) return "a v1 payload is too long";

    Frame again;
    std::size_t consumed = 0;
    if (decode_frame(f.raw.data(), f.raw.size(), again, consumed) != DecodeResult::kOk ||
        consumed != f.raw.size() || !same_frame(again, f)) {
      return "a delivered frame does not re-decode to itself";
    }

    const std::optional<Bytes> repacked = repack(f);
    if (!repacked) return "a known id has no typed message";
    if (*repacked != expected_repack(f, *info)) return "pack(unpack()) differs from the payload";

    // What we would send for it parses back to the same payload.
    const Bytes sent = encoder.encode(f.message_id, f.payload);
    Parser back;
    std::vector<Frame> echoed;
    back.push(sent.data(), sent.size(), echoed);
    if (echoed.size() != 1 || trimmed(echoed[0].payload) != trimmed(f.payload)) {
      return "the encoder and parser disagree on a payload";
    }
  }
  return {};
}

}  // namespace vtol::mavlink::fuzz
