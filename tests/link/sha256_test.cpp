// SHA-256 against the FIPS 180-4 example vectors (csrc.nist.gov, SHA256.pdf and the long
// message), the padding's one- and two-block boundaries, and any chunking giving one digest.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "vtolpilot/link/sha256.hpp"

namespace vtol::mavlink {
namespace {

std::string hex(const Sha256Digest& d) {
  std::string out;
  char b[3];
  for (std::uint8_t v : d) {
    std::snprintf(b, sizeof b, "%02x", v);
    out += b;
  }
  return out;
}

std::string digest_of(const std::string& text) {
  return hex(sha256(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

TEST(Sha256, MatchesTheFipsExampleVectors) {
  // GIVEN the standard's messages WHEN hashed THEN the standard's digests
  EXPECT_EQ(digest_of("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(digest_of(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(digest_of("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),  // 448 bits
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, MatchesTheMillionAVector) {
  // GIVEN one million 'a' fed in 1000-byte pieces WHEN hashed THEN the standard's digest
  const std::string thousand(1000, 'a');
  Sha256 h;
  for (int i = 0; i < 1000; ++i)
    h.update(reinterpret_cast<const std::uint8_t*>(thousand.data()), thousand.size());
  EXPECT_EQ(hex(h.finish()), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PadsAcrossTheBlockBoundaries) {
  // GIVEN messages around 55/56 and 64 bytes, where the length moves to a second block
  // (digests from Python's hashlib) THEN each digest is right
  const std::pair<std::size_t, const char*> cases[] = {
      {55, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"},
      {56, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"},
      {63, "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"},
      {64, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"},
      {65, "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"},
      {119, "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb"},
      {120, "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c"},
  };
  for (const auto& [n, want] : cases) EXPECT_EQ(digest_of(std::string(n, 'a')), want) << n;
}

TEST(Sha256, AnyChunkingGivesTheSameDigest) {
  // GIVEN a 300-byte message WHEN fed whole, byte by byte, or split anywhere THEN one digest
  std::string text;
  for (int i = 0; i < 300; ++i) text += static_cast<char>(i * 7 + 3);
  const auto* p = reinterpret_cast<const std::uint8_t*>(text.data());
  const Sha256Digest whole = sha256(p, text.size());
  Sha256 bytewise;
  for (std::size_t i = 0; i < text.size(); ++i) bytewise.update(p + i, 1);
  EXPECT_EQ(bytewise.finish(), whole);
  for (std::size_t cut = 0; cut <= text.size(); cut += 13) {
    Sha256 h;
    h.update(p, cut);
    h.update(p + cut, text.size() - cut);
    EXPECT_EQ(h.finish(), whole) << cut;
  }
  // AND reset() starts over
  bytewise.reset();
  bytewise.update(p, text.size());
  EXPECT_EQ(bytewise.finish(), whole);
}

}  // namespace
}  // namespace vtol::mavlink
