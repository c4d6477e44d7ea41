#ifndef UAVSEC_PLAN_MULTIPLIER_H_
#define UAVSEC_PLAN_MULTIPLIER_H_

#include <Eigen/Core>

namespace uavsec {

// Finds the multiplier lambda >= 0 at which the allocation power(lambda) (continuous and
// non-increasing in lambda) fills `budget`, and returns the allocation at the feasible end of the
// bracket, so the mean-power constraint always holds. The bracket shrinks by the Illinois variant
// of regula falsi, which keeps bisection's guarantee and converges superlinearly.
// The allocations at both ends of the final bracket: `feasible` fits the budget, `over` (the
// allocation just below the multiplier, empty when the multiplier is 0) does not.
// `capped`: the search stopped at its iteration cap before the bracket closed (the allocation is
// still feasible, but its multiplier is not resolved).
inline constexpr int kMaxMultiplierIterations = 400;
struct MultiplierBracket {
  Eigen::VectorXd feasible, over;
  bool capped = false;
};

template <typename Allocate>
inline MultiplierBracket BracketMultiplier(Allocate allocate, double lambda_max, double budget) {
  Eigen::VectorXd p = allocate(0.0);
  if (p.sum() <= budget) return {p, {}};
  double lo = 0.0, hi = lambda_max;
  double f_lo = p.sum() - budget;  // > 0: over budget
  Eigen::VectorXd p_hi = allocate(hi), p_lo = p;
  double f_hi = p_hi.sum() - budget;  // <= 0
  int side = 0;
  bool closed = false;
  for (int i = 0; i < kMaxMultiplierIterations; ++i) {
    if (hi - lo <= 1e-15 * hi || -f_hi <= 1e-13 * budget) {
      closed = true;
      break;
    }
    double mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) {
      closed = true;
      break;
    }
    Eigen::VectorXd p_mid = allocate(mid);
    const double f_mid = p_mid.sum() - budget;
    if (f_mid <= 0.0) {
      hi = mid, f_hi = f_mid, p_hi = std::move(p_mid);
      if (side == -1) f_lo *= 0.5;
      side = -1;
    } else {
      lo = mid, f_lo = f_mid, p_lo = std::move(p_mid);
      if (side == 1) f_hi *= 0.5;
      side = 1;
    }
  }
  return {p_hi, p_lo, !closed};
}

template <typename Allocate>
inline Eigen::VectorXd BisectMultiplier(Allocate allocate, double lambda_max, double budget) {
  return BracketMultiplier(allocate, lambda_max, budget).feasible;
}

}  // namespace uavsec

#endif  // UAVSEC_PLAN_MULTIPLIER_H_
