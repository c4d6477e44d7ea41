// The Monte Carlo kernel under a truth model (truth_kernel.h). Like kernel.cc (whose design it
// follows) this file is compiled with -ffast-math, so that GCC vectorizes the transforms of
// fading.h (logarithm, cosine, square root) and the rates' log1p through glibc's vector math
// library (libmvec); the kernel body is inlined into one wrapper per instruction set (isa.h), each
// compiled for its own. Every loop over a batch runs the full kBatchPairs samples (a partial last
// batch is computed and then left out of the sums), so each sample takes the same vector code
// path wherever it falls in a call: the results do not depend on how the samples are split over
// calls or threads. Across instruction sets they agree to a few ulp (libmvec's widths differ), as
// the Rayleigh kernel's do.
#include "uavsec/sample/truth_kernel.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "uavsec/model/fading_reference.h"

namespace uavsec {
namespace {

constexpr double kInvLn2 = 1.0 / std::numbers::ln2;

// One link: its fading model, the Philox outputs a sample takes and the stream they come from.
struct LinkPlan {
  fading::Model model;
  int blocks = 0;            // TruthDraws::Blocks of the model's words (0 for LoS)
  std::uint64_t stream = 0;  // TruthDraws::StreamNumber
};

LinkPlan PlanLink(const fading::Model& model, std::uint64_t stream) {
  return {model, TruthDraws::Blocks(fading::Words(model)), stream};
}

// std::visit over the models with every alternative inlined into the caller, so that each
// instruction-set wrapper compiles the batch loops for its own width (std::visit may call
// through a table of function pointers, compiled for none).
template <typename Visitor, typename... Models>
__attribute__((always_inline)) inline void VisitInline(const std::variant<Models...>& model,
                                                       const Visitor& visitor) {
  const auto visit_if = [&](const auto* alternative) __attribute__((always_inline)) {
    if (alternative) visitor(*alternative);
  };
  (visit_if(std::get_if<Models>(&model)), ...);
}

using Words = std::uint32_t[TruthDraws::kMaxBlocks][kPhiloxWords][kBatchPairs];

// The gains of one link for the kBatchPairs samples of batch `batch`: its Philox outputs
// (TruthDraws' layout: word i of a draw is word i % 4 of block i / 4), then its model's
// BatchGains.
__attribute__((always_inline)) inline void LinkGains(const LinkPlan& plan, std::uint64_t batch,
                                                     const SampleStream& where, PhiloxKey key,
                                                     Isa isa, Words& w, double* __restrict gain) {
  for (int k = 0; k < plan.blocks; ++k) {
    PhiloxBatch(TruthDraws::FirstPair(plan.stream, batch, plan.blocks, k), where.slot, where.stream,
                key, w[k], isa);
  }
  const auto word = [&](int i) -> const std::uint32_t* {
    return w[i / kPhiloxWords][i % kPhiloxWords];
  };
  VisitInline(
      plan.model, [&](const auto& model) __attribute__((always_inline)) {
        model.template BatchGains<kBatchPairs>(word, gain);
      });
}

struct Plans {
  LinkPlan source_uav, rsi, uav_eve, source_eve;
};
Plans PlanLinks(const TruthSlotSampler& p) {
  return {
      PlanLink(p.source_uav, TruthDraws::StreamNumber(TruthStream::kSourceUav)),
      PlanLink(p.rsi, TruthDraws::StreamNumber(TruthStream::kRsi)),
      PlanLink(p.uav_eve, TruthDraws::StreamNumber(TruthStream::kUavEve, p.eve_position)),
      PlanLink(p.source_eve, TruthDraws::StreamNumber(TruthStream::kSourceEve, p.eve_position))};
}

// R_E (and R_U unless `eve_only`) of the kBatchPairs samples of batch `batch`.
__attribute__((always_inline)) inline void BatchRatesTruth(
    const TruthSlotSampler& p, const Plans& plans, const SampleStream& where, std::uint64_t batch,
    Isa isa, double* __restrict ru, double* __restrict re, bool eve_only) {
  const PhiloxKey key = KeyFromSeed(where.seed);
  alignas(64) Words w;
  alignas(64) double g[kBatchPairs], h[kBatchPairs];
  const double s = p.s, j = p.j, a = p.a, b = p.b, c = p.c;
  LinkGains(plans.uav_eve, batch, where, key, isa, w, h);
  LinkGains(plans.source_eve, batch, where, key, isa, w, g);
  for (int k = 0; k < kBatchPairs; ++k) re[k] = std::log1p(s * g[k] / (j * h[k] + c)) * kInvLn2;
  if (eve_only) return;
  LinkGains(plans.source_uav, batch, where, key, isa, w, g);
  LinkGains(plans.rsi, batch, where, key, isa, w, h);
  for (int k = 0; k < kBatchPairs; ++k) ru[k] = std::log1p(a * g[k] / (b * h[k] + c)) * kInvLn2;
}

// Sums of the rates over samples [first, first + count) (R_E only if `eve_only`).
__attribute__((always_inline)) inline RateMoments MomentsBody(const TruthSlotSampler& p,
                                                              const SampleStream& where,
                                                              std::uint64_t first,
                                                              std::uint64_t count, bool eve_only,
                                                              Isa isa) {
  const Plans plans = PlanLinks(p);
  alignas(64) double ru[kBatchPairs], re[kBatchPairs];
  RateMoments m;
  for (std::uint64_t done = 0; done < count; done += kBatchPairs) {
    BatchRatesTruth(p, plans, where, (first + done) / kBatchPairs, isa, ru, re, eve_only);
    const int n = static_cast<int>(std::min<std::uint64_t>(kBatchPairs, count - done));
    double su = 0, ssu = 0, se = 0, sse = 0, ss = 0, sss = 0;
    if (eve_only) {
      for (int i = 0; i < n; ++i) {
        const double e = re[i] - p.ref_e;
        se += e, sse += e * e;
      }
    } else {
      for (int i = 0; i < n; ++i) {
        const double u = ru[i] - p.ref_u, e = re[i] - p.ref_e;
        const double sec = (ru[i] > re[i] ? ru[i] - re[i] : 0.0) - p.ref_s;
        su += u, ssu += u * u, se += e, sse += e * e, ss += sec, sss += sec * sec;
      }
    }
    m.sum_u += su, m.sumsq_u += ssu, m.sum_e += se, m.sumsq_e += sse, m.sum_s += ss,
        m.sumsq_s += sss;
    m.count += n;
  }
  return m;
}

__attribute__((always_inline)) inline void InstantSecrecyBody(const TruthSlotSampler& p,
                                                              const SampleStream& where,
                                                              std::uint64_t count, double* out,
                                                              Isa isa) {
  const Plans plans = PlanLinks(p);
  alignas(64) double ru[kBatchPairs], re[kBatchPairs];
  for (std::uint64_t done = 0; done < count; done += kBatchPairs) {
    BatchRatesTruth(p, plans, where, done / kBatchPairs, isa, ru, re, /*eve_only=*/false);
    const int n = static_cast<int>(std::min<std::uint64_t>(kBatchPairs, count - done));
    for (int i = 0; i < n; ++i) out[done + i] = ru[i] > re[i] ? ru[i] - re[i] : 0.0;
  }
}

// body(isa), compiled for `isa` (kernel.cc's OnIsa; named apart so that kernel_vectorized.sh
// checks each file's wrappers for their own vector functions).
template <typename Body>
decltype(auto) TruthOnBaseline(const Body& body) {
  return body(Isa::kBaseline);
}
template <typename Body>
__attribute__((target("avx2,fma"))) decltype(auto) TruthOnAvx2(const Body& body) {
  return body(Isa::kAvx2);
}
template <typename Body>
__attribute__((target("avx512f"))) decltype(auto) TruthOnAvx512(const Body& body) {
  return body(Isa::kAvx512);
}
template <typename Body>
decltype(auto) TruthOnIsa(Isa isa, const Body& body) {
  switch (isa) {
    case Isa::kAvx512:
      return TruthOnAvx512(body);
    case Isa::kAvx2:
      return TruthOnAvx2(body);
    case Isa::kBaseline:
      break;
  }
  return TruthOnBaseline(body);
}

}  // namespace

TruthSlotSampler MakeTruthSlotSampler(const SlotLink& l, const Truth& truth) {
  TruthSlotSampler p{truth.source_uav,
                     truth.rsi,
                     truth.uav_eve,
                     truth.source_eve,
                     l.signal_u_w,
                     l.rsi_u_w,
                     l.noise_w,
                     l.signal_e_w,
                     l.jam_e_w,
                     0.0,
                     0.0,
                     0.0,
                     false,
                     false,
                     -1};
  p.ref_u = fading::ErgodicRateReference(p.source_uav, p.a, p.rsi, p.b, p.c);
  p.ref_e = fading::ErgodicRateReference(p.source_eve, p.s, p.uav_eve, p.j, p.c);
  p.ref_s = p.ref_u > p.ref_e ? p.ref_u - p.ref_e : 0.0;
  const bool su_fades = fading::Words(p.source_uav) > 0;
  // R_U is fixed without signal, or with a LoS S-U link and no loop interference; R_E without
  // signal (Z always fades: kTruthKeys' K-factors are finite).
  p.u_varies = p.a > 0.0 && (p.b > 0.0 || su_fades);
  p.e_varies = p.s > 0.0;
  return p;
}

TruthSlotSampler MakeEveSlotSampler(const SlotLink& l, const Truth& truth, int eve_position) {
  TruthSlotSampler p{truth.source_uav, truth.rsi, truth.uav_eve, truth.source_eve,   l.signal_u_w,
                     l.rsi_u_w,        l.noise_w, l.signal_e_w,  l.jam_e_w,          0.0,
                     RateEveBound(l),  0.0,       false,         l.signal_e_w > 0.0, eve_position};
  return p;
}

Eigen::Vector2d DrawEvePosition(const Truth& truth, const Eigen::Vector2d& nominal_m,
                                std::uint64_t seed, std::uint32_t stream, int position) {
  const std::uint64_t pair = TruthDraws::PositionPair(static_cast<std::uint64_t>(position));
  const PhiloxCounter w = PhiloxReference(
      {static_cast<std::uint32_t>(pair), static_cast<std::uint32_t>(pair >> 32), 0, stream},
      KeyFromSeed(seed));
  // Uniform in the disc: P(r <= rho) = (rho / R)^2, so r = R sqrt(u).
  const double r = truth.eve_radius_m * std::sqrt(fading::UniformFromWord<double>(w[0]));
  const double angle = 2.0 * std::numbers::pi * fading::UniformFromWord<double>(w[1]);
  return nominal_m + r * Eigen::Vector2d(std::cos(angle), std::sin(angle));
}

RateMoments SampleEveRateTruth(const TruthSlotSampler& p, const SampleStream& where,
                               std::uint64_t first, std::uint64_t count, Isa isa) {
  return TruthOnIsa(
      isa, [&](Isa on) __attribute__((always_inline)) {
        return MomentsBody(p, where, first, count, /*eve_only=*/true, on);
      });
}

RateMoments SampleSlotTruth(const TruthSlotSampler& p, const SampleStream& where,
                            std::uint64_t first, std::uint64_t count, Isa isa) {
  return TruthOnIsa(
      isa, [&](Isa on) __attribute__((always_inline)) {
        return MomentsBody(p, where, first, count, /*eve_only=*/false, on);
      });
}

void SampleInstantSecrecyTruth(const TruthSlotSampler& p, const SampleStream& where,
                               std::uint64_t count, double* out, Isa isa) {
  TruthOnIsa(
      isa, [&](Isa on)
               __attribute__((always_inline)) { InstantSecrecyBody(p, where, count, out, on); });
}

}  // namespace uavsec
