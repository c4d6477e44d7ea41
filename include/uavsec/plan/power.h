#ifndef UAVSEC_PLAN_POWER_H_
#define UAVSEC_PLAN_POWER_H_

#include <Eigen/Core>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"

namespace uavsec {

// LoS gains of every slot of a trajectory (slot n uses q[n]). With eve_radius_m > 0 the power
// blocks plan for the worst case over E's disc, slot by slot (MakeWorstSlotLink): h_UE[n] is the
// jamming gain at the disc's point farthest from q[n] and the S-E gain (in (10), (11) and the
// sums here) the one at its point nearest S. Problems (10) and (14) keep their form with these
// gains, so (10) stays exactly solved and the tangents (12)-(13) stay global upper bounds, tight
// at the expansion point: each block ascends on the safe worst-case objective as on (9).
struct SlotGains {
  Eigen::VectorXd source_uav;  // h_SU[n]
  Eigen::VectorXd uav_eve;     // h_UE[n]: WorstUavEveGain
};
SlotGains ComputeSlotGains(const Scenario& s, const Eigen::Matrix<double, Eigen::Dynamic, 2>& q_m);

// Sum over slots of the bound secrecy rate R_U_lb - R_E_ub (eq. (7) without [.]^+), bps/Hz.
double SignedSecrecySum(const Scenario& s, const SlotGains& g, const Eigen::VectorXd& p_s_w,
                        const Eigen::VectorXd& p_u_w);

// Problem (10): the optimal source powers for fixed jamming and trajectory. Per slot
// p* = min([eta_n]^+, P_S^max) if a_n > b_n, else 0, with the multiplier mu found by bisection so
// that the mean-power constraint holds (mu = 0 when it is slack). `multiplier_capped` (if given)
// is set when the multiplier search stopped at its iteration cap.
Eigen::VectorXd OptimizeSourcePower(const Scenario& s, const SlotGains& g,
                                    const Eigen::VectorXd& p_u_w,
                                    bool* multiplier_capped = nullptr);

// The jamming subproblem of one slot, eq. (11):
//   R(p) = log2(b0 p + 1 + c) - log2(b0 p + 1) - log2(e p + 1 + d) + log2(e p + 1),
// a difference of concave functions of the jamming power p (watts).
struct JammingSlot {
  double beta0;  // sigma_RSI^2 / sigma^2 (1/W)
  double c;      // p_S h_SU / sigma^2
  double d;      // p_S rho0 |wE|^-kappa / sigma^2
  double e;      // h_UE / sigma^2 (1/W)
  double Rate(double p_w) const;
  // The SCA surrogate of (13)-(14) at expansion point pk: the concave terms linearized, so it is a
  // concave lower bound of Rate() that touches it at pk.
  double Surrogate(double p_w, double pk_w) const;
};
JammingSlot MakeJammingSlot(const Scenario& s, double h_su, double h_ue, double p_s_w);

struct JammingSummary {
  int sca_iterations = 0;          // both starts
  int sca_cap_hits = 0;            // runs (of the two) that stopped at kMaxJammingScaIterations
  int multiplier_cap_hits = 0;     // convex subproblems whose multiplier search hit its cap
  bool converged = false;          // the kept run stopped on its tolerance, not on the cap
  bool started_from_zero = false;  // which of the two starts was kept
  std::vector<double> objective_history;  // sum_n R_n of the kept run, start then every iteration
};

// SCA on (14) converges slowly (it is majorization-minimization with strongly curved kept
// terms), so a BCD iteration runs at most `kMaxJammingScaIterations` SCA steps and the next BCD
// iteration resumes from where it stopped; the BCD tolerance decides when to stop.
inline constexpr int kMaxJammingScaIterations = 200;

// Problem (14): SCA on the jamming powers for fixed source powers and trajectory. Each convex
// subproblem is solved exactly: a bisection on the multiplier of the mean-power constraint, with
// each slot's concave 1-D problem solved by monotone Newton. Runs from `p_u_start` and from zero
// and keeps the better (SCA from the mean jamming power stalls where the source is silent).
Eigen::VectorXd OptimizeJammingPower(const Scenario& s, const SlotGains& g,
                                     const Eigen::VectorXd& p_s_w,
                                     const Eigen::VectorXd& p_u_start_w,
                                     JammingSummary* summary = nullptr, bool vectorized = true);

}  // namespace uavsec

#endif  // UAVSEC_PLAN_POWER_H_
