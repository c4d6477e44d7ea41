#ifndef UAVSEC_SAMPLE_TRUTH_KERNEL_H_
#define UAVSEC_SAMPLE_TRUTH_KERNEL_H_

#include <cstdint>

#include "uavsec/model/truth.h"
#include "uavsec/sample/kernel.h"

namespace uavsec {

// One slot's link under a truth model (model/truth.h), with G_SU, X, G_UE, Z the unit-mean gains of
// the S-U link, the loop interference, the U-E link and the S-E link, each drawn from its own
// named stream (random.h: TruthDraws):
//   R_U = log2(1 + a G_SU / (b X + c)),   a = pS hSU, b = pU sigma_RSI^2, c = noise
//   R_E = log2(1 + s Z / (j G_UE + c)),   s = pS rho0 |wE|^-kappa, j = pU hUE
// at E's true position and the world's kappa (the SlotLink it is made from). The shifts of the
// sums are the exact ergodic rates by numerical integration (fading_reference.h).
struct TruthSlotSampler {
  fading::Model source_uav, rsi, uav_eve, source_eve;
  double a, b, c, s, j;
  double ref_u, ref_e, ref_s;  // E R_U, E R_E, [E R_U - E R_E]^+
  bool u_varies, e_varies;     // whether any draw enters R_U, R_E (else they are fixed numbers)
  // E's position draw whose sub-streams the E links draw from (random.h: kMaxEvePositions); -1
  // for E at its nominal position.
  int eve_position = -1;
};
TruthSlotSampler MakeTruthSlotSampler(const SlotLink& world_link, const Truth& truth);
// The same without the references: for E's rate at position draw `eve_position` only, shifted by
// bound (6) at that position (a shift near the mean; no quadrature per position).
TruthSlotSampler MakeEveSlotSampler(const SlotLink& world_link, const Truth& truth,
                                    int eve_position);
// E's position draw p: uniform in the disc of radius truth.eve_radius_m around `nominal_m`
// (radius R sqrt(u0), angle 2 pi u1 from TruthDraws::PositionPair(p)).
Eigen::Vector2d DrawEvePosition(const Truth& truth, const Eigen::Vector2d& nominal_m,
                                std::uint64_t seed, std::uint32_t stream, int position);

// SampleSlot and SampleInstantSecrecy under a truth model, in double: fading.h's transforms
// vectorized over batches of kBatchPairs samples, compiled for each instruction set (`isa`, which
// the CPU must support, picks the build). A sample's value does not depend on how the samples are
// split over calls (every batch is computed whole), so results are bit-identical for any thread
// count; across instruction sets they agree to a few ulp, as SampleSlot's do. `first` must be a
// multiple of kBatchPairs.
RateMoments SampleSlotTruth(const TruthSlotSampler& slot, const SampleStream& where,
                            std::uint64_t first, std::uint64_t count, Isa isa = BestIsa());
// Sums of R_E only (sum_e, sumsq_e; the R_U and secrecy sums stay 0).
RateMoments SampleEveRateTruth(const TruthSlotSampler& slot, const SampleStream& where,
                               std::uint64_t first, std::uint64_t count, Isa isa = BestIsa());
void SampleInstantSecrecyTruth(const TruthSlotSampler& slot, const SampleStream& where,
                               std::uint64_t count, double* out, Isa isa = BestIsa());

}  // namespace uavsec

#endif  // UAVSEC_SAMPLE_TRUTH_KERNEL_H_
