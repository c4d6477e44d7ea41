// The Monte Carlo kernel. This file alone is compiled with -ffast-math so that GCC vectorizes the
// logarithms through glibc's vector math library (libmvec). The kernel body is inlined into one
// wrapper per instruction set (isa.h), each compiled for its own; the caller picks one. Dispatch
// is by CPU feature, not CPU model: GCC's target_clones("arch=skylake-avx512") tests the model,
// and so ran the AVX2 clone on AVX-512 AMD processors at half the speed.
#include "uavsec/sample/kernel.h"

#include <cmath>
#include <numbers>

namespace uavsec {
namespace {

constexpr double kInvLn2 = 1.0 / std::numbers::ln2;

// Rates of the kBatchSamples samples of one batch under the paper's model (PaperDraws).
template <typename Real>
__attribute__((always_inline)) inline void BatchRates(
    const SlotSampler& p, const std::uint32_t w[kPhiloxWords][kBatchPairs], Real* __restrict ru,
    Real* __restrict re) {
  using fading::Rayleigh;
  const Real a = static_cast<Real>(p.a), b = static_cast<Real>(p.b), c = static_cast<Real>(p.c);
  const Real t = static_cast<Real>(p.t);
  const Real inv_ln2 = static_cast<Real>(kInvLn2);
  for (int half = 0; half < kSamplesPerPair; ++half) {
    const std::uint32_t* __restrict wx = w[PaperDraws::WordOf(half, PaperDraws::kRsi)];
    const std::uint32_t* __restrict wz = w[PaperDraws::WordOf(half, PaperDraws::kSourceEve)];
    Real* __restrict u_out = ru + half * kBatchPairs;
    Real* __restrict e_out = re + half * kBatchPairs;
    if (b > Real(0)) {
      for (int k = 0; k < kBatchPairs; ++k) {
        const Real x = Rayleigh::GainFromWord<Real>(wx[k]);
        const Real z = Rayleigh::GainFromWord<Real>(wz[k]);
        u_out[k] = std::log1p(a / (b * x + c)) * inv_ln2;
        e_out[k] = std::log1p(t * z) * inv_ln2;
      }
    } else {
      // No RSI: R_U is deterministic and must equal the bound exactly.
      const Real fixed = static_cast<Real>(p.rate_u_without_rsi);
      for (int k = 0; k < kBatchPairs; ++k) {
        const Real z = Rayleigh::GainFromWord<Real>(wz[k]);
        u_out[k] = fixed;
        e_out[k] = std::log1p(t * z) * inv_ln2;
      }
    }
  }
}

template <typename Real>
__attribute__((always_inline)) inline RateMoments SampleSlotBody(const SlotSampler& p,
                                                                 const SampleStream& where,
                                                                 std::uint64_t first,
                                                                 std::uint64_t count, Isa isa) {
  alignas(64) std::uint32_t words[kPhiloxWords][kBatchPairs];
  alignas(64) Real ru[kBatchSamples];
  alignas(64) Real re[kBatchSamples];
  const PhiloxKey key = KeyFromSeed(where.seed);
  RateMoments m;
  for (std::uint64_t done = 0; done < count; done += kBatchSamples) {
    const std::uint64_t batch = (first + done) / kBatchSamples;
    PhiloxBatch(batch * kBatchPairs, where.slot, where.stream, key, words, isa);
    BatchRates<Real>(p, words, ru, re);
    const int n = static_cast<int>(std::min<std::uint64_t>(kBatchSamples, count - done));
    double su = 0, ssu = 0, se = 0, sse = 0, ss = 0, sss = 0;
    for (int i = 0; i < n; ++i) {
      const double r_u = static_cast<double>(ru[i]), r_e = static_cast<double>(re[i]);
      const double u = r_u - p.ref_u, e = r_e - p.ref_e;
      const double s = (r_u > r_e ? r_u - r_e : 0.0) - p.ref_s;
      su += u, ssu += u * u, se += e, sse += e * e, ss += s, sss += s * s;
    }
    m.sum_u += su, m.sumsq_u += ssu, m.sum_e += se, m.sumsq_e += sse, m.sum_s += ss,
        m.sumsq_s += sss;
    m.count += n;
  }
  return m;
}

__attribute__((always_inline)) inline void InstantSecrecyBody(const SlotSampler& p,
                                                              const SampleStream& where,
                                                              std::uint64_t count, double* out,
                                                              Isa isa) {
  alignas(64) std::uint32_t words[kPhiloxWords][kBatchPairs];
  alignas(64) double ru[kBatchSamples];
  alignas(64) double re[kBatchSamples];
  const PhiloxKey key = KeyFromSeed(where.seed);
  for (std::uint64_t done = 0; done < count; done += kBatchSamples) {
    PhiloxBatch((done / kBatchSamples) * kBatchPairs, where.slot, where.stream, key, words, isa);
    BatchRates<double>(p, words, ru, re);
    const int n = static_cast<int>(std::min<std::uint64_t>(kBatchSamples, count - done));
    for (int i = 0; i < n; ++i) out[done + i] = ru[i] > re[i] ? ru[i] - re[i] : 0.0;
  }
}

// body(isa), compiled for `isa`: the body (always_inline, like the kernels it calls) is inlined
// into one wrapper per instruction set, and each wrapper is vectorized for its own.
template <typename Body>
decltype(auto) OnBaseline(const Body& body) {
  return body(Isa::kBaseline);
}
template <typename Body>
__attribute__((target("avx2,fma"))) decltype(auto) OnAvx2(const Body& body) {
  return body(Isa::kAvx2);
}
template <typename Body>
__attribute__((target("avx512f"))) decltype(auto) OnAvx512(const Body& body) {
  return body(Isa::kAvx512);
}
template <typename Body>
decltype(auto) OnIsa(Isa isa, const Body& body) {
  switch (isa) {
    case Isa::kAvx512:
      return OnAvx512(body);
    case Isa::kAvx2:
      return OnAvx2(body);
    case Isa::kBaseline:
      break;
  }
  return OnBaseline(body);
}

}  // namespace

SlotSampler MakeSlotSampler(const SlotLink& l) {
  const double ref_u = RateUavExact(l), ref_e = RateEveExact(l);
  return SlotSampler{l.signal_u_w,
                     l.rsi_u_w,
                     l.noise_w,
                     l.signal_e_w / (l.jam_e_w + l.noise_w),
                     ref_u,
                     ref_e,
                     ref_u > ref_e ? ref_u - ref_e : 0.0,
                     fading::LineOfSight::ErgodicRateNats(l.signal_u_w / l.noise_w) * kInvLn2};
}

void RateMoments::Add(const RateMoments& o) {
  count += o.count;
  sum_u += o.sum_u, sumsq_u += o.sumsq_u;
  sum_e += o.sum_e, sumsq_e += o.sumsq_e;
  sum_s += o.sum_s, sumsq_s += o.sumsq_s;
}

RateMoments SampleSlot(const SlotSampler& slot, const SampleStream& where, std::uint64_t first,
                       std::uint64_t count, Precision precision, Isa isa) {
  if (precision == Precision::kFloat) {
    return OnIsa(
        isa, [&](Isa on) __attribute__((always_inline)) {
          return SampleSlotBody<float>(slot, where, first, count, on);
        });
  }
  return OnIsa(
      isa, [&](Isa on) __attribute__((always_inline)) {
        return SampleSlotBody<double>(slot, where, first, count, on);
      });
}

void SampleInstantSecrecy(const SlotSampler& slot, const SampleStream& where, std::uint64_t count,
                          double* out, Isa isa) {
  OnIsa(
      isa, [&](Isa on)
               __attribute__((always_inline)) { InstantSecrecyBody(slot, where, count, out, on); });
}

}  // namespace uavsec
