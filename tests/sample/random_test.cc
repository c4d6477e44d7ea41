#include "uavsec/sample/random.h"

#include <gtest/gtest.h>

#include <random>

namespace uavsec {
namespace {

// Known-answer vectors of Philox4x32-10 from Random123's kat_vectors (Salmon et al. 2011).
TEST(Philox, RandomThreeTwoThreeKnownAnswers) {
  EXPECT_EQ(PhiloxReference({0, 0, 0, 0}, {0, 0}),
            (PhiloxCounter{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}));
  EXPECT_EQ(PhiloxReference({0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu},
                            {0xffffffffu, 0xffffffffu}),
            (PhiloxCounter{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}));
  EXPECT_EQ(PhiloxReference({0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u},
                            {0xa4093822u, 0x299f31d0u}),
            (PhiloxCounter{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}));
}

// The batched generator equals Random123's bit for bit on every instruction set this CPU has
// (the hand-vectorized AVX-512 path and the auto-vectorized AVX2 and baseline ones), including
// across the 2^32 boundary of the pair index.
class PhiloxPaths : public ::testing::TestWithParam<Isa> {};

TEST_P(PhiloxPaths, BatchIsBitIdenticalToRandom123) {
  if (!IsaSupported(GetParam())) GTEST_SKIP() << IsaName(GetParam()) << " not on this CPU";
  alignas(64) std::uint32_t out[4][kBatchPairs];
  std::mt19937_64 rng(99);
  std::vector<std::uint64_t> firsts = {0, 1, 0xffffffffull - 7, 0xffffffffull + 1,
                                       ~0ull - kBatchPairs};
  for (int i = 0; i < 200; ++i) firsts.push_back(rng());
  for (std::uint64_t first : firsts) {
    const PhiloxKey key{static_cast<std::uint32_t>(rng()), static_cast<std::uint32_t>(rng())};
    const std::uint32_t slot = static_cast<std::uint32_t>(rng()),
                        stream = static_cast<std::uint32_t>(rng());
    PhiloxBatch(first, slot, stream, key, out, GetParam());
    for (int k = 0; k < kBatchPairs; ++k) {
      const std::uint64_t pair = first + static_cast<std::uint64_t>(k);
      const PhiloxCounter ref = PhiloxReference(
          {static_cast<std::uint32_t>(pair), static_cast<std::uint32_t>(pair >> 32), slot, stream},
          key);
      for (int w = 0; w < 4; ++w) ASSERT_EQ(out[w][k], ref[w]) << "pair " << pair << " word " << w;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isas, PhiloxPaths,
                         ::testing::Values(Isa::kBaseline, Isa::kAvx2, Isa::kAvx512),
                         [](const ::testing::TestParamInfo<Isa>& p) {
                           return std::string(IsaName(p.param));
                         });

}  // namespace
}  // namespace uavsec
