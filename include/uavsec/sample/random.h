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

// The named random streams of a truth model (model/truth.h), after OpenMC's STREAM_*: every link
// draws from a sub-stream of its own, its number in the top 16 bits of the 64-bit pair index
// (the paper's draws above use stream 0, pair indices below 2^48), so the draws of one link do not
// depend on which model the other links follow, and designs evaluated with the same seed and
// stream see the same draws link by link (common random numbers).
enum class TruthStream : std::uint64_t {
  kSourceUav = 1,    // G_SU, the S-U power gain
  kRsi = 2,          // X, the loop interference gain
  kUavEve = 3,       // G_UE, the U-E jamming gain
  kSourceEve = 4,    // Z, the S-E gain
  kEvePosition = 5,  // E's true position, one draw per flight
};
inline constexpr int kTruthStreamShift = 48;
// Under an uncertain E position (truth_eve_radius_m) the E links of position draw p draw from
// sub-streams of their own too: the 16-bit stream number is the link (bits 0-2) and p + 1 (bits
// 3-15; 0 for E at its nominal position), so each position's fading is independent of the others'.
inline constexpr int kMaxEvePositions = (1 << 13) - 1;

// The word layout of a truth link. A link whose model takes W words per draw (fading.h: Words())
// uses B = ceil(W / 4) Philox outputs per sample: samples come in batches of kBatchPairs, and
// sample j of batch t takes block k (k < B) from the pair index
//   (stream << 48) + (t B + k) kBatchPairs + j,   counter = {that index, slot, design stream},
// word w of its draw being word w % 4 of block w / 4.
struct TruthDraws {
  static constexpr int kMaxBlocks = 6;  // Nakagami m <= 20: at most 21 words
  static constexpr std::uint64_t kMaxSamples = 1'000'000'000'000;  // kEvaluationKeys' cap
  static constexpr int Blocks(int words) { return (words + kPhiloxWords - 1) / kPhiloxWords; }
  // The 16-bit stream number of `link` for E's position draw `position` (-1: E's nominal one).
  static constexpr std::uint64_t StreamNumber(TruthStream link, int position = -1) {
    return static_cast<std::uint64_t>(link) + (static_cast<std::uint64_t>(position + 1) << 3);
  }
  static constexpr std::uint64_t FirstPair(std::uint64_t stream_number, std::uint64_t batch,
                                           int blocks, int block) {
    return (stream_number << kTruthStreamShift) +
           (batch * static_cast<std::uint64_t>(blocks) + static_cast<std::uint64_t>(block)) *
               kBatchPairs;
  }
  // E's position draw p (one per flight): words 0 (radius) and 1 (angle) of the counter
  // {(kEvePosition << 48) + p, slot word 0, design stream}.
  static constexpr std::uint64_t PositionPair(std::uint64_t position) {
    return (static_cast<std::uint64_t>(TruthStream::kEvePosition) << kTruthStreamShift) + position;
  }
};
static_assert(TruthDraws::StreamNumber(TruthStream::kEvePosition, kMaxEvePositions - 1) < (1 << 16),
              "stream numbers fit the top 16 bits of the pair index");
static_assert(TruthDraws::kMaxSamples / kBatchPairs * TruthDraws::kMaxBlocks * kBatchPairs <
                  (std::uint64_t{1} << kTruthStreamShift),
              "a link's pair indices stay below the next stream's");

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
