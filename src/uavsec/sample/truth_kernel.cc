// The Monte Carlo kernel under a truth model (kernel.h: TruthSlotSampler). Unlike kernel.cc this
// file is compiled without -ffast-math: the gains go through fading.h's scalar transforms (Box-
// Muller's cos/sin, the Nakagami sums), whose results must not depend on the instruction set.
#include "uavsec/sample/truth_kernel.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "uavsec/model/fading_reference.h"

namespace uavsec {
namespace {

constexpr double kInvLn2 = 1.0 / std::numbers::ln2;

// The gains of link `stream` for the kBatchPairs samples of batch `batch` (TruthDraws' layout).
void LinkGains(const fading::Model& model, std::uint64_t stream, std::uint64_t batch,
               const SampleStream& where, PhiloxKey key, Isa isa, double* gain) {
  const int words = fading::Words(model);
  if (words == 0) {  // LoS: G = 1, nothing drawn
    std::fill(gain, gain + kBatchPairs, 1.0);
    return;
  }
  const int blocks = TruthDraws::Blocks(words);
  alignas(64) std::uint32_t w[TruthDraws::kMaxBlocks][kPhiloxWords][kBatchPairs];
  for (int k = 0; k < blocks; ++k) {
    PhiloxBatch(TruthDraws::FirstPair(stream, batch, blocks, k), where.slot, where.stream, key,
                w[k], isa);
  }
  std::visit(
      [&](const auto& f) {
        for (int j = 0; j < kBatchPairs; ++j) {
          gain[j] = f.template Gain<double>(
              [&](int i) { return w[i / kPhiloxWords][i % kPhiloxWords][j]; });
        }
      },
      model);
}

// R_E (and R_U unless `eve_only`) of the kBatchPairs samples of batch `batch`.
void BatchRatesTruth(const TruthSlotSampler& p, const SampleStream& where, std::uint64_t batch,
                     Isa isa, double* ru, double* re, bool eve_only = false) {
  const PhiloxKey key = KeyFromSeed(where.seed);
  alignas(64) double g_su[kBatchPairs], x[kBatchPairs], g_ue[kBatchPairs], z[kBatchPairs];
  const auto stream = [&](TruthStream link, int position = -1) {
    return TruthDraws::StreamNumber(link, position);
  };
  LinkGains(p.uav_eve, stream(TruthStream::kUavEve, p.eve_position), batch, where, key, isa, g_ue);
  LinkGains(p.source_eve, stream(TruthStream::kSourceEve, p.eve_position), batch, where, key, isa,
            z);
  for (int k = 0; k < kBatchPairs; ++k) {
    re[k] = std::log1p(p.s * z[k] / (p.j * g_ue[k] + p.c)) * kInvLn2;
  }
  if (eve_only) return;
  LinkGains(p.source_uav, stream(TruthStream::kSourceUav), batch, where, key, isa, g_su);
  LinkGains(p.rsi, stream(TruthStream::kRsi), batch, where, key, isa, x);
  for (int k = 0; k < kBatchPairs; ++k) {
    ru[k] = std::log1p(p.a * g_su[k] / (p.b * x[k] + p.c)) * kInvLn2;
  }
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
  alignas(64) double ru[kBatchPairs], re[kBatchPairs];
  RateMoments m;
  for (std::uint64_t done = 0; done < count; done += kBatchPairs) {
    BatchRatesTruth(p, where, (first + done) / kBatchPairs, isa, ru, re, /*eve_only=*/true);
    const int n = static_cast<int>(std::min<std::uint64_t>(kBatchPairs, count - done));
    double se = 0, sse = 0;
    for (int i = 0; i < n; ++i) {
      const double e = re[i] - p.ref_e;
      se += e, sse += e * e;
    }
    m.sum_e += se, m.sumsq_e += sse;
    m.count += n;
  }
  return m;
}

RateMoments SampleSlotTruth(const TruthSlotSampler& p, const SampleStream& where,
                            std::uint64_t first, std::uint64_t count, Isa isa) {
  alignas(64) double ru[kBatchPairs], re[kBatchPairs];
  RateMoments m;
  for (std::uint64_t done = 0; done < count; done += kBatchPairs) {
    BatchRatesTruth(p, where, (first + done) / kBatchPairs, isa, ru, re);
    const int n = static_cast<int>(std::min<std::uint64_t>(kBatchPairs, count - done));
    double su = 0, ssu = 0, se = 0, sse = 0, ss = 0, sss = 0;
    for (int i = 0; i < n; ++i) {
      const double u = ru[i] - p.ref_u, e = re[i] - p.ref_e;
      const double s = (ru[i] > re[i] ? ru[i] - re[i] : 0.0) - p.ref_s;
      su += u, ssu += u * u, se += e, sse += e * e, ss += s, sss += s * s;
    }
    m.sum_u += su, m.sumsq_u += ssu, m.sum_e += se, m.sumsq_e += sse, m.sum_s += ss,
        m.sumsq_s += sss;
    m.count += n;
  }
  return m;
}

void SampleInstantSecrecyTruth(const TruthSlotSampler& p, const SampleStream& where,
                               std::uint64_t count, double* out, Isa isa) {
  alignas(64) double ru[kBatchPairs], re[kBatchPairs];
  for (std::uint64_t done = 0; done < count; done += kBatchPairs) {
    BatchRatesTruth(p, where, done / kBatchPairs, isa, ru, re);
    const int n = static_cast<int>(std::min<std::uint64_t>(kBatchPairs, count - done));
    for (int i = 0; i < n; ++i) out[done + i] = ru[i] > re[i] ? ru[i] - re[i] : 0.0;
  }
}

}  // namespace uavsec
