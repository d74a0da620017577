// SHA-256 (FIPS 180-4), for MAVLink 2 message signing (mavlink_signing.hpp). Written from the
// standard; no crypto library is linked for a 48-bit signature over at most 280 bytes.
//
// The message is processed in 64-byte blocks: each is expanded to 64 words (W[t] = σ1(W[t-2]) +
// W[t-7] + σ0(W[t-15]) + W[t-16]) and mixed into the eight-word state by 64 rounds with the round
// constants K (the first 32 bits of the fractional parts of the cube roots of the first 64
// primes). finish() pads with 0x80, zeros and the message length in bits (big-endian, 64 bits) to
// a whole block and returns the state big-endian. Not constant-time in the data's length, which
// is public here (a frame's length is on the wire).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace vtol::mavlink {

constexpr std::size_t kSha256DigestLen = 32;
using Sha256Digest = std::array<std::uint8_t, kSha256DigestLen>;

class Sha256 {
 public:
  Sha256();
  void update(const std::uint8_t* data, std::size_t n);
  // The digest of everything updated so far; the object is spent afterwards (reset() to reuse).
  Sha256Digest finish();
  void reset();

 private:
  void compress(const std::uint8_t* block);

  std::array<std::uint32_t, 8> state_{};
  std::array<std::uint8_t, 64> block_{};
  std::size_t block_len_ = 0;        // bytes waiting in block_
  std::uint64_t message_bytes_ = 0;  // all bytes updated
};

inline Sha256Digest sha256(const std::uint8_t* data, std::size_t n) {
  Sha256 h;
  h.update(data, n);
  return h.finish();
}

}  // namespace vtol::mavlink
