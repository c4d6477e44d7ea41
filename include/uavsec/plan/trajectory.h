#ifndef UAVSEC_PLAN_TRAJECTORY_H_
#define UAVSEC_PLAN_TRAJECTORY_H_

#include <Eigen/Core>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"

namespace uavsec {

using Trajectory = Eigen::Matrix<double, Eigen::Dynamic, 2>;

// The SCA surrogate of one slot's secrecy rate, (15)-(17), at the expansion point q^k, in the
// paper's notation. The slacks g >= H^2 + |q|^2 and m >= H^2 + |q - wE|^2 are tight at the
// optimum (the surrogate falls in both), so they are evaluated at equality.
struct SlotSurrogate {
  bool active;       // R_sec^k[n] > 0: only these slots count (a lower bound of sum [.]^+)
  double f;          // f_n = gamma0 pS / (beta0 pU + 1), m^2
  double g_k;        // H^2 + |q^k[n]|^2, m^2
  double d;          // d_n = pS gamma0 |wE|^-kappa
  double gamma0_pu;  // gamma0 pU[n], m^2
  double m_k;        // H^2 + |q^k[n] - wE|^2, m^2 (robust: H^2 + (|q^k[n] - wE| + r)^2)
  // With E anywhere in the disc of radius r = eve_radius_m > 0 the slot plans for E's worst case
  // (MakeWorstSlotLink): d_n at the disc's point nearest S, d = |wE| - r, and the slack
  // m >= H^2 + (|q - wE| + r)^2 at its point farthest from q. That is convex but not quadratic;
  // since 2 r |x| <= (r/rho_k) |x|^2 + r rho_k for all x (AM-GM, equal at |x| = rho_k),
  //   H^2 + (|q - wE| + r)^2 <= H^2 + (1 + r/rho_k) |q - wE|^2 + r^2 + r rho_k,
  // rho_k = |q^k[n] - wE|: a quadratic majorizer, equal at q^k, which keeps the slot's cost the
  // exact quadratic of the nominal case. (17) is non-decreasing in m (C^k[n] >= 0), so
  //   R_E^worst[n](q) <= EveUpper(m_worst(q)) <= EveUpper(EveSlack(q)),
  // equal at q^k: the numerator stays a global lower bound of sum_n [R_sec^worst[n]]^+ for fixed
  // powers, tight at q^k, and Dinkelbach's ascent on (20) is an ascent of the worst case.
  double eve_weight = 1.0;     // 1 + r/rho_k (1 at r = 0)
  double eve_offset_m2 = 0.0;  // r^2 + r rho_k (0 at r = 0)
  // H^2 + eve_weight |q - wE|^2 + eve_offset_m2: the slack m of (20) at q (tight at r = 0).
  double EveSlack(double h2, const Eigen::Vector2d& q_minus_eve) const {
    return h2 + eve_weight * q_minus_eve.squaredNorm() + eve_offset_m2;
  }
  // (16): the convex log2(1 + f/g) replaced by its tangent in g at g_k (a lower bound).
  double RateLower(double g) const;
  // (17): the concave log2(1 + d m/(gamma0 pU + m)) replaced by its tangent at m_k (upper bound).
  double EveUpper(double m) const;
  double RateLowerSlope() const;  // -dRateLower/dg >= 0
  double EveUpperSlope() const;   // dEveUpper/dm = C^k[n] >= 0
};

// The SCA data of one segment q[n-1] -> q[n], (18)-(19): the slack s >= sqrt(induced factor)
// with 1/s^2 <= F^k = (s^k)^2 + 2 s^k (s - s^k) - |psi|^2/(v0 dt)^2 + 2 psi.(dq)/(v0 dt)^2.
struct SegmentSurrogate {
  double s_k;             // the induced factor at the expansion point (tight slack)
  Eigen::Vector2d psi_k;  // q^k[n] - q^k[n-1]
};

// The smallest s > 0 with 1/s^2 <= 2 s_k s - s_k^2 + l: the root of a decreasing convex function,
// found by monotone Newton. It is convex and decreasing in l, and equals s_k at the expansion
// point.
double InducedSlack(double s_k, double l);

// The surrogate problem (20) at one expansion point: numerator (bps/Hz, summed over slots) and
// denominator (propulsion power summed over slots, W; dt cancels in the ratio).
struct TrajectorySurrogate {
  const Scenario* scenario;
  std::vector<SlotSurrogate> slots;        // N
  std::vector<SegmentSurrogate> segments;  // N
  // P&T-exact: the numerator is the exact sum of E R_U - E R_E over the active slots (those with
  // a positive exact secrecy rate at q^k), not its tangent bound; the denominator keeps the
  // majorizer s*. `exact_bound` holds a constant above each slot's exact rate, for residuals.
  bool exact = false;
  Eigen::VectorXd p_s_w, p_u_w, exact_bound;
  double Numerator(const Trajectory& q) const;
  double Denominator(const Trajectory& q) const;
  // l of segment n in (19): the linearized v^2/v0^2 at q.
  double LinearizedSpeedSquare(int segment, const Eigen::Vector2d& dq) const;
};

TrajectorySurrogate MakeTrajectorySurrogate(const Scenario& s, const Trajectory& q_k,
                                            const Eigen::VectorXd& p_s_w,
                                            const Eigen::VectorXd& p_u_w,
                                            bool exact_numerator = false);

struct TrajectoryOptions {
  int max_dinkelbach_iterations = 30;    // each costs one constrained Ceres solve
  double dinkelbach_tolerance = 1e-10;   // stop when F(lambda) <= this * lambda * denominator
  int max_ceres_iterations = 200;        // per augmented-Lagrangian stage
  int max_penalty_stages = 40;           // augmented-Lagrangian outer iterations
  double feasibility_tolerance = 1e-10;  // relative violation of |dq| <= Vmax dt before restoration
  // With an acceleration limit: the relative violation of it accepted before restoration, the
  // violation below which a stage that makes no progress ends the penalty stages (at any
  // violation after accel_stall_stages), and Ceres' function and parameter tolerances (each
  // looser: faster, a larger restoration blend).
  double accel_feasibility_tolerance = 1e-6;
  double accel_stall_tolerance = 1e-3;
  int accel_stall_stages = 10;  // after this many stages any stalled violation goes to the blend
  double accel_solver_tolerance = 1e-10;
  int accel_ceres_iteration_factor = 5;  // times max_ceres_iterations per stage, near-kink crawls
};

struct TrajectorySummary {
  int dinkelbach_iterations = 0;
  int penalty_stages = 0;
  int ceres_iterations = 0;
  // Ceres' Solver::Summary::termination_type of every solve: CONVERGENCE, NO_CONVERGENCE (its
  // iteration cap) and FAILURE (or USER_FAILURE).
  int ceres_convergence = 0;
  int ceres_no_convergence = 0;
  int ceres_failure = 0;
  // Subproblems whose augmented Lagrangian used all max_penalty_stages without reaching
  // feasibility_tolerance (the restoration blend then makes the result feasible).
  int penalty_stage_cap_hits = 0;
  // Dinkelbach searches that used all max_dinkelbach_iterations while still ascending.
  int dinkelbach_cap_hits = 0;
  double restoration_blend = 0.0;  // largest weight of the straight line mixed in for feasibility
};

// Minimizes lambda * Denominator(q) - Numerator(q) subject to mobility (1), end points (2) and
// the acceleration limit if the scenario sets one, starting from `q_start`, on Ceres with an
// augmented Lagrangian for the mobility and acceleration constraints. `accel_multipliers`, if
// given, holds the acceleration multipliers to start from and returns the final ones (empty when
// the penalty stages ran out).
// The result satisfies every constraint exactly (a final convex blend towards the straight line).
Trajectory SolveDinkelbachSubproblem(const TrajectorySurrogate& surrogate, double lambda,
                                     const Trajectory& q_start, const TrajectoryOptions& options,
                                     TrajectorySummary* summary = nullptr,
                                     std::vector<double>* accel_multipliers = nullptr);

// One SCA step of the trajectory block: maximizes the surrogate ratio (20) by Dinkelbach's method
// from q^k. Never returns a trajectory with a smaller surrogate ratio than q^k's.
Trajectory OptimizeTrajectory(const Scenario& s, const Trajectory& q_k,
                              const Eigen::VectorXd& p_s_w, const Eigen::VectorXd& p_u_w,
                              const TrajectoryOptions& options,
                              TrajectorySummary* summary = nullptr, bool exact_numerator = false);

// Mixes in the straight line q0 -> qF (StraightLine) just enough for every segment to satisfy
// |dq| <= Vmax dt and, with a limit, every point the acceleration limit: both are norms of linear
// maps of q, so the mix's norm is at most the mix of the norms. Returns the weight used (0 when
// `q` was already feasible).
double RestoreMobility(const Scenario& s, Trajectory* q);

// True when T is the minimum flight time: the straight line at Vmax (with a limit: at the ramp
// profile MaxSlotStepsM) is the only feasible path.
bool IsMinimumTime(const Scenario& s);

}  // namespace uavsec

#endif  // UAVSEC_PLAN_TRAJECTORY_H_
