#include "uavsec/sample/kernel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "uavsec/error.h"

namespace uavsec {
namespace {

struct Rates {
  double u, e;
};

// One sample computed the slow way, as random.h and kernel.h document it: Random123's own
// Philox4x32-10 words, the words PaperDraws names, the Rayleigh gains of fading.h, rates in plain
// double (this file is not compiled with -ffast-math).
Rates ReferenceSample(const SlotSampler& p, const SampleStream& where, std::uint64_t sample) {
  const std::uint64_t batch = sample / kBatchSamples;
  const int within = static_cast<int>(sample % kBatchSamples);
  const int half = within / kBatchPairs;
  const std::uint64_t pair = batch * kBatchPairs + static_cast<std::uint64_t>(within % kBatchPairs);
  const PhiloxCounter w =
      PhiloxReference({static_cast<std::uint32_t>(pair), static_cast<std::uint32_t>(pair >> 32),
                       where.slot, where.stream},
                      KeyFromSeed(where.seed));
  const auto draw = [&](int link) {
    return fading::Rayleigh::Gain<double>(
        [&](int word) { return w[PaperDraws::WordOf(half, link, word)]; });
  };
  const double x = draw(PaperDraws::kRsi), z = draw(PaperDraws::kSourceEve);
  return {std::log2(1.0 + p.a / (p.b * x + p.c)), std::log2(1.0 + p.t * z)};
}

// The documented layout itself: X of the first half is -ln((w0 + 1) 2^-32), Z of the second half
// -ln((w3 + 1) 2^-32), written out by hand.
TEST(PaperDraws, WordsAreTheDocumentedOnes) {
  const PhiloxCounter w = PhiloxReference({5, 0, 2, 9}, KeyFromSeed(1234));
  const auto at = [&](int half, int link) {
    return fading::Rayleigh::Gain<double>(
        [&](int word) { return w[PaperDraws::WordOf(half, link, word)]; });
  };
  EXPECT_EQ(at(0, PaperDraws::kRsi), -std::log((static_cast<double>(w[0]) + 1.0) * 0x1p-32));
  EXPECT_EQ(at(0, PaperDraws::kSourceEve), -std::log((static_cast<double>(w[1]) + 1.0) * 0x1p-32));
  EXPECT_EQ(at(1, PaperDraws::kRsi), -std::log((static_cast<double>(w[2]) + 1.0) * 0x1p-32));
  EXPECT_EQ(at(1, PaperDraws::kSourceEve), -std::log((static_cast<double>(w[3]) + 1.0) * 0x1p-32));
}

// Links from strong to no RSI (b = 0 takes the kernel's deterministic branch), E strong to weak.
std::vector<SlotSampler> Links() {
  std::vector<SlotSampler> out;
  for (const SlotLink& l :
       {SlotLink{1e-9, 1e-8, 1e-10, 1e-11, 1e-13}, SlotLink{1e-11, 1e-15, 1e-12, 1e-12, 1e-13},
        SlotLink{3e-10, 0.0, 2e-12, 0.0, 1e-13}, SlotLink{1e-13, 1e-14, 1e-9, 1e-14, 1e-13}}) {
    out.push_back(MakeSlotSampler(l));
  }
  return out;
}

class KernelOnIsa : public ::testing::TestWithParam<Isa> {
 protected:
  void SetUp() override {
    if (!IsaSupported(GetParam())) GTEST_SKIP() << IsaName(GetParam()) << " not on this CPU";
  }
};

// Every sample the kernel draws is the documented one, on every instruction set: the
// instantaneous secrecy rates agree sample by sample with the scalar reference (libmvec's
// logarithms are within a few ulp of glibc's scalar ones).
TEST_P(KernelOnIsa, InstantSecrecyMatchesTheScalarReferenceSampleBySample) {
  const std::uint64_t count = 3 * kBatchSamples + 17;  // ends inside a batch
  std::vector<double> out(count);
  for (const SlotSampler& p : Links()) {
    const SampleStream where{0x123456789abcull, 7, 42};
    SampleInstantSecrecy(p, where, count, out.data(), GetParam());
    for (std::uint64_t i = 0; i < count; ++i) {
      const Rates r = ReferenceSample(p, where, i);
      const double expected = std::max(r.u - r.e, 0.0);
      ASSERT_NEAR(out[i], expected, 1e-13 * std::max(1.0, std::abs(r.u) + std::abs(r.e)))
          << "sample " << i << " on " << IsaName(GetParam());
    }
  }
}

// The summed moments (from a batch other than the first, with a partial last batch) agree with
// sums over the reference samples: to 1e-12 in double, and within float's resolution in float.
TEST_P(KernelOnIsa, MomentsMatchSumsOfTheScalarReference) {
  const std::uint64_t first = 5 * kBatchSamples, count = 4 * kBatchSamples + 100;
  for (const SlotSampler& p : Links()) {
    const SampleStream where{99, 3, 11};
    long double su = 0, sse = 0, ss = 0;
    for (std::uint64_t i = first; i < first + count; ++i) {
      const Rates r = ReferenceSample(p, where, i);
      su += static_cast<long double>(r.u - p.ref_u);
      sse += static_cast<long double>((r.e - p.ref_e) * (r.e - p.ref_e));
      ss += static_cast<long double>(std::max(r.u - r.e, 0.0) - p.ref_s);
    }
    const double n = static_cast<double>(count);
    for (Precision precision : {Precision::kDouble, Precision::kFloat}) {
      const RateMoments m = SampleSlot(p, where, first, count, precision, GetParam());
      const double tol = precision == Precision::kDouble ? 1e-12 : 2e-5;
      const double scale = std::max(1.0, p.ref_u + p.ref_e);
      ASSERT_EQ(m.count, static_cast<std::int64_t>(count));
      EXPECT_NEAR(m.sum_u / n, static_cast<double>(su) / n, tol * scale);
      EXPECT_NEAR(m.sumsq_e / n, static_cast<double>(sse) / n, tol * scale * scale);
      EXPECT_NEAR(m.sum_s / n, static_cast<double>(ss) / n, tol * scale);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Isas, KernelOnIsa,
                         ::testing::Values(Isa::kBaseline, Isa::kAvx2, Isa::kAvx512),
                         [](const ::testing::TestParamInfo<Isa>& p) {
                           return std::string(IsaName(p.param));
                         });

TEST(Isa, NamesResolveAndBadNamesAreRejected) {
  EXPECT_EQ(ResolveIsa("--isa", "auto"), BestIsa());
  EXPECT_EQ(ResolveIsa("--isa", "baseline"), Isa::kBaseline);
  for (Isa isa : SupportedIsas()) EXPECT_EQ(ResolveIsa("--isa", IsaName(isa)), isa);
  EXPECT_EQ(SupportedIsas().back(), BestIsa());
  try {
    ResolveIsa("--isa", "sse9");
    FAIL() << "sse9 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--isa = 'sse9' must be auto, baseline, avx2 or avx512"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace uavsec
