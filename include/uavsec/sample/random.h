#ifndef UAVSEC_SAMPLE_RANDOM_H_
#define UAVSEC_SAMPLE_RANDOM_H_

#include <array>
#include <cstdint>

#include "uavsec/model/fading.h"
#include "uavsec/sample/isa.h"

namespace uavsec {

// uavsec's random numbers are Philox4x32-10 (Salmon et al., SC'11), a counter-based generator:
// the four 32-bit words drawn for a counter are a pure function of (counter, key). A slot's
// samples are identified by
//   key     = {seed bits 0-31, seed bits 32-63}
//   counter = {pair index bits 0-31, pair index bits 32-63, slot, stream}
// where `stream` names the design (the same for every algorithm of one scenario point, so their
// evaluations see the same fading: common random numbers). Within a batch of kBatchPairs pairs,
// sample h kBatchPairs + s (half h = 0, 1) uses the words of pair s that PaperDraws names. No
// sample depends on which thread drew it.
inline constexpr int kBatchPairs = 256;
inline constexpr int kSamplesPerPair = 2;
inline constexpr int kBatchSamples = kSamplesPerPair * kBatchPairs;
inline constexpr int kPhiloxWords = 4;

// The draws of one sample under the paper's model, in the words of its pair: the S-U and U-E
// links are LoS (no draws); the RSI gain X and the S-E gain Z are Rayleigh, one word each.
struct PaperDraws {
  static constexpr int kRsi = 0;                                      // first word of X
  static constexpr int kSourceEve = kRsi + fading::Rayleigh::kWords;  // first word of Z
  static constexpr int kWordsPerSample = kSourceEve + fading::Rayleigh::kWords;
  // Word `link` + `word` of the sample in half `half` of a batch.
  static constexpr int WordOf(int half, int link, int word = 0) {
    return half * kWordsPerSample + link + word;
  }
};
static_assert(kSamplesPerPair * PaperDraws::kWordsPerSample == kPhiloxWords,
              "the paper's draws use every word of a pair");

struct PhiloxKey {
  std::uint32_t k0, k1;
};
using PhiloxCounter = std::array<std::uint32_t, 4>;

inline PhiloxKey KeyFromSeed(std::uint64_t seed) {
  return {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
}

// Random123's own Philox4x32-10 (the reference the batched generator is checked against).
PhiloxCounter PhiloxReference(const PhiloxCounter& counter, PhiloxKey key);

// Philox4x32-10 for the kBatchPairs counters {first_pair + k (64-bit, split over words 0-1),
// slot, stream}, k = 0..kBatchPairs-1, written word-major: out[w][k]. Bit-identical to
// PhiloxReference on every instruction set (tested): kAvx512 runs a hand-vectorized path, the
// others the same rounds written for the auto-vectorizer. `isa` must be supported by the CPU.
void PhiloxBatch(std::uint64_t first_pair, std::uint32_t slot, std::uint32_t stream, PhiloxKey key,
                 std::uint32_t out[kPhiloxWords][kBatchPairs], Isa isa = BestIsa());

}  // namespace uavsec

#endif  // UAVSEC_SAMPLE_RANDOM_H_
