#ifndef UAVSEC_TESTS_PLAN_IPOPT_REFERENCE_H_
#define UAVSEC_TESTS_PLAN_IPOPT_REFERENCE_H_

#include "uavsec/plan/trajectory.h"

namespace uavsec::testing {

// An independent solver for one Dinkelbach subproblem of (20), used by the tests only: Ipopt on
// the paper's own formulation with the slack variables g, m and s kept explicit and every
// constraint of (20)-(24) stated as is:
//   min  lambda sum_n [P0 (1 + 3v^2/Utip^2) + Pi s[n] + c3 v^3] - sum_active [R_lb(g) - R_ub(m)]
//   s.t. 1/s^2 <= F^k(s, q), g >= H^2 + |q|^2, m >= H^2 + w_n |q - wE|^2 + o_n, |dq| <= Vmax dt,
//        s >= 0 (w_n = 1, o_n = 0 for a known E; with eve_radius_m > 0 the slot's majorizer of
//        H^2 + (|q - wE| + r)^2, SlotSurrogate::eve_weight and eve_offset_m2),
//        and with a_max_mps2 > 0 |q[n+1] - 2 q[n] + q[n-1]|^2 <= (a_max dt^2)^2 for n = 0..N
//        (q[-1] = q0, q[N+1] = qF: at rest beyond the ends).
// Returns Ipopt's optimal objective (the constant P0 N lambda included) and the trajectory.
double SolveDinkelbachWithIpopt(const TrajectorySurrogate& surrogate, double lambda,
                                const Trajectory& start, Trajectory* solution);

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_PLAN_IPOPT_REFERENCE_H_
