#ifndef UAVSEC_SAMPLE_KERNEL_H_
#define UAVSEC_SAMPLE_KERNEL_H_

#include <cstdint>

#include "uavsec/model/rates.h"
#include "uavsec/sample/random.h"

namespace uavsec {

// One slot's link prepared for sampling, with X, Z ~ Exp(1):
//   R_U = log2(1 + a / (b X + c)),  |h_UU|^2 = sigma_RSI^2 X, a = pS hSU, b = pU sigma^2, c = noise
//   R_E = log2(1 + t Z),            t = pS rho0 |wE|^-kappa / (pU hUE + noise)
// The sums are taken of each value minus a reference (the closed-form mean), so a variance that
// is tiny against the mean (weak RSI) does not cancel away.
struct SlotSampler {
  double a, b, c, t;
  double ref_u, ref_e, ref_s;  // shifts of the sums: E R_U, E R_E, [E R_U - E R_E]^+
  double rate_u_without_rsi;   // R_U when b = 0 (no RSI: deterministic), log2(1 + a / c)
};
SlotSampler MakeSlotSampler(const SlotLink& link);

// Shifted raw sums over samples (means and standard errors are derived from them when read):
// sum_u = sum (R_U - ref_u), sumsq_u = sum (R_U - ref_u)^2, and likewise for R_E and for the
// instantaneous secrecy rate [R_U - R_E]^+.
struct RateMoments {
  std::int64_t count = 0;
  double sum_u = 0, sumsq_u = 0;
  double sum_e = 0, sumsq_e = 0;
  double sum_s = 0, sumsq_s = 0;
  void Add(const RateMoments& o);
};

enum class Precision { kDouble, kFloat };

// Where a slot's samples come from (see random.h).
struct SampleStream {
  std::uint64_t seed;
  std::uint32_t stream;
  std::uint32_t slot;
};

// Sums of the rates over samples [first, first + count) of `where`; `first` must be a multiple of
// kBatchSamples. Float precision computes the variates and rates in float and sums in double.
// `isa` (supported by the CPU) picks the compiled variant; the draws are the same on all.
RateMoments SampleSlot(const SlotSampler& slot, const SampleStream& where, std::uint64_t first,
                       std::uint64_t count, Precision precision = Precision::kDouble,
                       Isa isa = BestIsa());

// The instantaneous secrecy rates [R_U - R_E]^+ of samples [0, count) of `where`, in sample
// order (the same draws SampleSlot sums).
void SampleInstantSecrecy(const SlotSampler& slot, const SampleStream& where, std::uint64_t count,
                          double* out, Isa isa = BestIsa());

}  // namespace uavsec

#endif  // UAVSEC_SAMPLE_KERNEL_H_
