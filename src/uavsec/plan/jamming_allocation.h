#ifndef UAVSEC_PLAN_JAMMING_ALLOCATION_H_
#define UAVSEC_PLAN_JAMMING_ALLOCATION_H_

// The jamming block's convex subproblem at one trial multiplier (internal to plan/power.cc; a
// header so that its vectorized and scalar forms can be tested against each other).

#include <vector>

#include "uavsec/plan/power.h"

namespace uavsec {

// The parts of one slot's jamming subproblem that do not depend on the multiplier lambda,
// computed once per SCA step rather than at every trial multiplier (the same operations in the
// same order, so the allocation is bit for bit the same): the tangent slopes at pk, and the
// surrogate's derivative plus k at both ends of [0, p_max].
struct JammingStep {
  double tangents, slope_zero, slope_max;
};
JammingStep MakeJammingStep(const JammingSlot& j, double pk, double p_max);

// x[i] maximizes Surrogate_i(p; pk) - lambda p / ln2 over [0, p_max] for every slot. `vectorized`
// (where the CPU has AVX2) solves four slots at a time with the same IEEE operations in the same
// order as one at a time, so both give the same bits; it exists for speed (a third of planning
// time is here).
void AllocateJamming(const std::vector<JammingSlot>& slots, const std::vector<JammingStep>& steps,
                     double lambda, double p_max, bool vectorized, double* x);
// Whether AllocateJamming's vectorized form runs on this CPU.
bool JammingAllocationVectorizes();

}  // namespace uavsec

#endif  // UAVSEC_PLAN_JAMMING_ALLOCATION_H_
