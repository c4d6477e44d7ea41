#include "uavsec/sample/random.h"

#include <Random123/philox.h>
#include <immintrin.h>

namespace uavsec {

PhiloxCounter PhiloxReference(const PhiloxCounter& counter, PhiloxKey key) {
  r123::Philox4x32 generator;
  const r123::Philox4x32::ctr_type c = {{counter[0], counter[1], counter[2], counter[3]}};
  const r123::Philox4x32::key_type k = {{key.k0, key.k1}};
  const r123::Philox4x32::ctr_type r = generator(c, k);
  return {r[0], r[1], r[2], r[3]};
}

namespace {

// AVX-512: 16 counters per vector. _mm512_mul_epu32 multiplies the even 32-bit lanes into 64-bit
// products, so the odd lanes go through a second multiply after swapping the halves of each
// 64-bit lane; hi/lo halves are then blended back into 16 lanes. Bit-identical to the portable
// rounds below (tested).
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_* operands that -Wuninitialized flags once
// inlined (GCC bug 105593, fixed in GCC 13); the suppression covers this function only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
__attribute__((target("avx512f"))) void PhiloxBatchAvx512(std::uint64_t first_pair,
                                                          std::uint32_t slot, std::uint32_t stream,
                                                          PhiloxKey key,
                                                          std::uint32_t out[4][kBatchPairs]) {
  const __m512i m0 = _mm512_set1_epi64(0xD2511F53), m1 = _mm512_set1_epi64(0xCD9E8D57);
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  constexpr __mmask16 kOdd = 0xAAAA;
  for (int k = 0; k < kBatchPairs; k += 16) {
    // Counter words 0-1: the 64-bit pair index, split; the carry into word 1 is per lane.
    const std::uint64_t base = first_pair + static_cast<std::uint64_t>(k);
    const __m512i lo_base = _mm512_set1_epi32(static_cast<int>(static_cast<std::uint32_t>(base)));
    __m512i c0 = _mm512_add_epi32(lo_base, lane);
    const __mmask16 carry = _mm512_cmplt_epu32_mask(c0, lo_base);
    __m512i c1 = _mm512_mask_add_epi32(
        _mm512_set1_epi32(static_cast<int>(static_cast<std::uint32_t>(base >> 32))), carry,
        _mm512_set1_epi32(static_cast<int>(static_cast<std::uint32_t>(base >> 32))),
        _mm512_set1_epi32(1));
    __m512i c2 = _mm512_set1_epi32(static_cast<int>(slot));
    __m512i c3 = _mm512_set1_epi32(static_cast<int>(stream));
    std::uint32_t k0 = key.k0, k1 = key.k1;
    for (int round = 0; round < 10; ++round) {
      const __m512i p0_even = _mm512_mul_epu32(c0, m0);
      const __m512i p0_odd = _mm512_mul_epu32(_mm512_shuffle_epi32(c0, _MM_PERM_CDAB), m0);
      const __m512i p1_even = _mm512_mul_epu32(c2, m1);
      const __m512i p1_odd = _mm512_mul_epu32(_mm512_shuffle_epi32(c2, _MM_PERM_CDAB), m1);
      const __m512i lo0 =
          _mm512_mask_blend_epi32(kOdd, p0_even, _mm512_shuffle_epi32(p0_odd, _MM_PERM_CDAB));
      const __m512i hi0 =
          _mm512_mask_blend_epi32(kOdd, _mm512_shuffle_epi32(p0_even, _MM_PERM_CDAB), p0_odd);
      const __m512i lo1 =
          _mm512_mask_blend_epi32(kOdd, p1_even, _mm512_shuffle_epi32(p1_odd, _MM_PERM_CDAB));
      const __m512i hi1 =
          _mm512_mask_blend_epi32(kOdd, _mm512_shuffle_epi32(p1_even, _MM_PERM_CDAB), p1_odd);
      const __m512i n0 =
          _mm512_xor_si512(_mm512_xor_si512(hi1, c1), _mm512_set1_epi32(static_cast<int>(k0)));
      const __m512i n2 =
          _mm512_xor_si512(_mm512_xor_si512(hi0, c3), _mm512_set1_epi32(static_cast<int>(k1)));
      c0 = n0, c1 = lo1, c2 = n2, c3 = lo0;
      k0 += 0x9E3779B9u;
      k1 += 0xBB67AE85u;
    }
    _mm512_storeu_si512(out[0] + k, c0);
    _mm512_storeu_si512(out[1] + k, c1);
    _mm512_storeu_si512(out[2] + k, c2);
    _mm512_storeu_si512(out[3] + k, c3);
  }
}
#pragma GCC diagnostic pop

// Rounds of Philox4x32 (Random123's philox4x32round / bumpkey) on structure-of-arrays data,
// inlined into one wrapper per instruction set so that each is vectorized for its own.
__attribute__((always_inline)) inline void PhiloxRounds(std::uint64_t first_pair,
                                                        std::uint32_t slot, std::uint32_t stream,
                                                        PhiloxKey key,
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

void PhiloxBatchBaseline(std::uint64_t first_pair, std::uint32_t slot, std::uint32_t stream,
                         PhiloxKey key, std::uint32_t out[4][kBatchPairs]) {
  PhiloxRounds(first_pair, slot, stream, key, out);
}

__attribute__((target("avx2,fma"))) void PhiloxBatchAvx2(std::uint64_t first_pair,
                                                         std::uint32_t slot, std::uint32_t stream,
                                                         PhiloxKey key,
                                                         std::uint32_t out[4][kBatchPairs]) {
  PhiloxRounds(first_pair, slot, stream, key, out);
}

}  // namespace

void PhiloxBatch(std::uint64_t first_pair, std::uint32_t slot, std::uint32_t stream, PhiloxKey key,
                 std::uint32_t out[4][kBatchPairs], Isa isa) {
  switch (isa) {
    case Isa::kAvx512:
      return PhiloxBatchAvx512(first_pair, slot, stream, key, out);
    case Isa::kAvx2:
      return PhiloxBatchAvx2(first_pair, slot, stream, key, out);
    case Isa::kBaseline:
      return PhiloxBatchBaseline(first_pair, slot, stream, key, out);
  }
}

}  // namespace uavsec
