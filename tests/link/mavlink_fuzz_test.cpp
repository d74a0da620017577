// The parser's fuzz entry point (tests/link/parser_fuzz.hpp) over a deterministic corpus, so
// that every build runs it (under ASan/UBSan in tools/test.sh): valid frames of every message
// in both versions, signed frames, unknown ids and garbage, then mutated (bit flips, bytes set,
// inserted and deleted, truncation, duplicated and swapped slices), plus plain random bytes.
// The real fuzzer explores from here: see README "MAVLink".
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "link/mavlink_test_support.hpp"
#include "link/parser_fuzz.hpp"
#include "vtolpilot/link/mavlink.hpp"

namespace vtol::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Building blocks: every sample message as v2 and v1, a signed one, an unknown id.
std::vector<Bytes> seed_frames() {
  std::vector<Bytes> seeds;
  Encoder fc(1, 1);
  Encoder us(42, kMavCompIdOnboardComputer);
  for (const test::Sample& s : test::sample_messages()) {
    seeds.push_back(us.encode(s.id, s.payload));
    const MessageInfo* info = find_message(s.id);
    const Bytes base(s.payload.begin(), s.payload.begin() + info->base_len);
    seeds.push_back(
        test::hand_v1(fc.next_seq(), 1, 1, static_cast<std::uint8_t>(s.id), base, info->crc_extra));
    fc.encode(s.id, s.payload);
  }
  seeds.push_back(
      test::hand_v2(3, 1, 1, kMsgIdHeartbeat, pack(Heartbeat{}), 50, kIncompatFlagSigned));
  Bytes unknown = {kMagicV2, 12, 0, 0, 7, 1, 1, 24, 0, 0};  // GPS_RAW_INT: not in the table
  for (int i = 0; i < 14; ++i) unknown.push_back(static_cast<std::uint8_t>(i * 37));
  seeds.push_back(unknown);
  return seeds;
}

class Corpus {
 public:
  explicit Corpus(std::uint32_t seed) : rng_(seed), seeds_(seed_frames()) {}

  Bytes next() {
    Bytes input;
    const int parts = pick(0, 8);
    for (int p = 0; p < parts; ++p) {
      if (pick(0, 3) == 0) append_garbage(input, pick(1, 40));
      const Bytes& f =
          seeds_[static_cast<std::size_t>(pick(0, static_cast<int>(seeds_.size()) - 1))];
      input.insert(input.end(), f.begin(), f.end());
    }
    if (parts == 0) append_garbage(input, pick(0, 600));
    const int mutations = pick(0, 6);
    for (int m = 0; m < mutations && !input.empty(); ++m) mutate(input);
    return input;
  }

 private:
  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  std::size_t index(const Bytes& b) {
    return static_cast<std::size_t>(pick(0, static_cast<int>(b.size()) - 1));
  }

  // Random bytes, rich in magic bytes so that false frame starts are common.
  void append_garbage(Bytes& b, int n) {
    for (int i = 0; i < n; ++i) {
      const int r = pick(0, 255);
      b.push_back(static_cast<std::uint8_t>(r < 24 ? 0xFD : r < 40 ? 0xFE : pick(0, 255)));
    }
  }

  void mutate(Bytes& b) {
    switch (pick(0, 6)) {
      case 0:
        b[index(b)] ^= static_cast<std::uint8_t>(1u << pick(0, 7));
        break;
      case 1:
        b[index(b)] = static_cast<std::uint8_t>(pick(0, 255));
        break;
      case 2:
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(index(b)),
                 static_cast<std::uint8_t>(pick(0, 255)));
        break;
      case 3:
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(index(b)));
        break;
      case 4:
        b.resize(index(b));
        break;
      case 5: {
        const std::size_t from = index(b);
        const std::size_t len =
            std::min<std::size_t>(static_cast<std::size_t>(pick(1, 60)), b.size() - from);
        const Bytes slice(b.begin() + static_cast<std::ptrdiff_t>(from),
                          b.begin() + static_cast<std::ptrdiff_t>(from + len));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(index(b)), slice.begin(), slice.end());
        break;
      }
      default: {
        const std::size_t i = index(b);
        const std::size_t j = index(b);
        std::swap(b[i], b[j]);
        break;
      }
    }
  }

  std::mt19937 rng_;
  std::vector<Bytes> seeds_;
};

TEST(MavlinkFuzzCorpus, EveryPropertyHoldsOnMutatedStreams) {
  // GIVEN 10000 deterministic inputs built from valid frames, garbage and mutations
  Corpus corpus(20251213);
  std::size_t frames_found = 0;
  std::size_t bytes = 0;
  for (int i = 0; i < 10000; ++i) {
    const Bytes input = corpus.next();
    bytes += input.size();
    // WHEN the fuzz entry point runs on each
    const std::string failure = fuzz::check_parser(input.data(), input.size());
    // THEN no property fails
    ASSERT_EQ(failure, "") << "input " << i << " (" << input.size() << " bytes)";
    Parser p;
    std::vector<Frame> out;
    p.push(input.data(), input.size(), out);
    frames_found += out.size();
  }
  // AND the corpus did reach the frame-handling code, not only the garbage skipping
  EXPECT_GT(frames_found, 10000u);
  EXPECT_GT(bytes, 1000000u);
}

TEST(MavlinkFuzzCorpus, EveryPropertyHoldsOnRandomBytes) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(0, 2000);
  for (int i = 0; i < 300; ++i) {
    Bytes input(static_cast<std::size_t>(length(rng)));
    for (std::uint8_t& b : input) b = static_cast<std::uint8_t>(byte(rng));
    ASSERT_EQ(fuzz::check_parser(input.data(), input.size()), "") << "input " << i;
  }
  EXPECT_EQ(fuzz::check_parser(nullptr, 0), "");
}

TEST(MavlinkFuzzCorpus, TheChecksSeeADamagedFrame) {
  // GIVEN a decoded frame and a copy whose payload no longer matches its raw bytes
  Encoder e(1, 1);
  const Bytes frame =
      e.encode(kMsgIdAttitude, pack(Attitude{1, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f}));
  Frame f;
  std::size_t consumed = 0;
  ASSERT_EQ(decode_frame(frame.data(), frame.size(), f, consumed), DecodeResult::kOk);
  Frame tampered = f;
  tampered.payload[5] ^= 0x40;
  // THEN the harness's frame comparison and repack check tell them apart
  EXPECT_TRUE(fuzz::same_frame(f, f));
  EXPECT_FALSE(fuzz::same_frame(f, tampered));
  EXPECT_EQ(*fuzz::repack(f), fuzz::expected_repack(f, *find_message(kMsgIdAttitude)));
  EXPECT_NE(*fuzz::repack(tampered), fuzz::expected_repack(f, *find_message(kMsgIdAttitude)));
}

}  // namespace
}  // namespace vtol::mavlink
