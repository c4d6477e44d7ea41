#include "uavsec/sample/random.h"

#include <Random123/philox.h>

namespace uavsec {

PhiloxCounter PhiloxReference(const PhiloxCounter& counter, PhiloxKey key) {
  r123::Philox4x32 generator;
  const r123::Philox4x32::ctr_type c = {{counter[0], counter[1], counter[2], counter[3]}};
  const r123::Philox4x32::key_type k = {{key.k0, key.k1}};
  const r123::Philox4x32::ctr_type r = generator(c, k);
  return {r[0], r[1], r[2], r[3]};
}

// Rounds of Philox4x32 (Random123's philox4x32round / bumpkey) on structure-of-arrays data.
__attribute__((target_clones("default", "avx2", "arch=skylake-avx512"))) void PhiloxBatch(
    std::uint64_t first_pair, std::uint32_t slot, std::uint32_t stream, PhiloxKey key,
    std::uint32_t out[4][kBatchPairs]) {
  constexpr std::uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
  std::uint32_t* __restrict c0 = out[0];
  std::uint32_t* __restrict c1 = out[1];
  std::uint32_t* __restrict c2 = out[2];
  std::uint32_t* __restrict c3 = out[3];
  for (int k = 0; k < kBatchPairs; ++k) {
    const std::uint64_t pair = first_pair + static_cast<std::uint64_t>(k);
    c0[k] = static_cast<std::uint32_t>(pair);
    c1[k] = static_cast<std::uint32_t>(pair >> 32);
    c2[k] = slot;
    c3[k] = stream;
  }
  std::uint32_t k0 = key.k0, k1 = key.k1;
  for (int round = 0; round < 10; ++round) {
    for (int k = 0; k < kBatchPairs; ++k) {
      const std::uint64_t p0 = static_cast<std::uint64_t>(kM0) * c0[k];
      const std::uint64_t p1 = static_cast<std::uint64_t>(kM1) * c2[k];
      const std::uint32_t n0 = static_cast<std::uint32_t>(p1 >> 32) ^ c1[k] ^ k0;
      const std::uint32_t n2 = static_cast<std::uint32_t>(p0 >> 32) ^ c3[k] ^ k1;
      c1[k] = static_cast<std::uint32_t>(p1);
      c3[k] = static_cast<std::uint32_t>(p0);
      c0[k] = n0;
      c2[k] = n2;
    }
    k0 += kW0;
    k1 += kW1;
  }
}

}  // namespace uavsec
