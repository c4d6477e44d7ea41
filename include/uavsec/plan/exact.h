#ifndef UAVSEC_PLAN_EXACT_H_
#define UAVSEC_PLAN_EXACT_H_

// "P&T-exact": block coordinate descent on the true ergodic EE, with the exact expectations over
// the Rayleigh RSI and S-E fading instead of the paper's Jensen bounds.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/plan/multiplier.h"
#include "uavsec/plan/planner.h"
#include "uavsec/plan/power.h"

namespace uavsec {

// Maximizes sum_n f_n(p_n) subject to sum_n p_n <= budget and 0 <= p_n <= p_max, where every f_n
// is smooth but possibly non-concave: one multiplier for the budget (bracketing search) and, per
// slot, max f_n(p) - lambda p over [0, p_max] by checking every stationary point (each sign
// change of f_n' - lambda on a fixed grid, refined to machine precision) and both bounds. Where
// the f_n are not concave the one-multiplier solution can leave a duality gap of about one
// slot's non-concavity (Shapley-Folkman); it is small against a sum over many slots.
// `value(n, p)` and `slope(n, p)` give f_n and f_n'. Returns the allocation and never one worse
// than `current` (which it returns when the dual solution does not improve on it).
template <typename Value, typename Slope>
Eigen::VectorXd MaximizeSeparable(int n, double p_max, double budget,
                                  const Eigen::VectorXd& current, Value value, Slope slope);

// The exact source-power and jamming-power blocks (fixed trajectory and other power).
Eigen::VectorXd OptimizeSourcePowerExact(const Scenario& s, const Trajectory& q,
                                         const Eigen::VectorXd& p_s_w,
                                         const Eigen::VectorXd& p_u_w);
Eigen::VectorXd OptimizeJammingPowerExact(const Scenario& s, const Trajectory& q,
                                          const Eigen::VectorXd& p_s_w,
                                          const Eigen::VectorXd& p_u_w);

// Runs the exact BCD from `start` (the P&T design), accepting only steps that do not decrease the
// exact EE; the summary's history is the exact EE. Called by Plan() for
// Algorithm::kPowerAndTrajectoryExact.
PlanResult RefineExact(const Scenario& s, const Design& start, const PlannerOptions& options);

namespace internal {
// Grid on [0, p_max] used to bracket the stationary points: 0, 24 geometric points from 1e-7
// p_max and 24 linear ones, sorted.
inline std::vector<double> Grid(double p_max) {
  std::vector<double> g{0.0};
  for (int i = 0; i < 24; ++i) g.push_back(p_max * std::pow(10.0, -7.0 + 7.0 * i / 23.0));
  for (int i = 1; i <= 24; ++i) g.push_back(p_max * i / 24.0);
  std::sort(g.begin(), g.end());
  g.erase(std::unique(g.begin(), g.end()), g.end());
  return g;
}

// max f(p) - lambda p over [0, p_max]: every local maximum is bracketed by a + to - sign change
// of f' - lambda between grid points (`grid_slopes` = f' on Grid(p_max), computed if null) and
// refined by bisection to machine precision; they are compared with both bounds.
template <typename F, typename DF>
double MaximizePenalizedSlot(F f, DF df, double p_max, double lambda,
                             const double* grid_slopes = nullptr) {
  const std::vector<double> grid = Grid(p_max);
  std::vector<double> own;
  if (!grid_slopes) {
    for (double p : grid) own.push_back(df(p));
    grid_slopes = own.data();
  }
  double best_p = 0.0, best_h = f(0.0);
  auto consider = [&](double p) {
    const double h = f(p) - lambda * p;
    if (h > best_h) best_h = h, best_p = p;
  };
  consider(p_max);
  for (size_t k = 0; k + 1 < grid.size(); ++k) {
    if (!(grid_slopes[k] - lambda > 0.0 && grid_slopes[k + 1] - lambda <= 0.0)) continue;
    double lo = grid[k], hi = grid[k + 1];
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (df(mid) - lambda > 0.0 ? lo : hi) = mid;
    }
    consider(lo);
  }
  return best_p;
}

}  // namespace internal

template <typename Value, typename Slope>
Eigen::VectorXd MaximizeSeparable(int n, double p_max, double budget,
                                  const Eigen::VectorXd& current, Value value, Slope slope) {
  const std::vector<double> grid = internal::Grid(p_max);
  const size_t m = grid.size();
  std::vector<double> slopes(static_cast<size_t>(n) * m);
  double lambda_max = 0.0;
  for (int i = 0; i < n; ++i) {
    for (size_t k = 0; k < m; ++k) {
      slopes[i * m + k] = slope(i, grid[k]);
      lambda_max = std::max(lambda_max, slopes[i * m + k]);
    }
  }
  auto best_for = [&](int i, double lambda) {
    return internal::MaximizePenalizedSlot([&](double p) { return value(i, p); },
                                           [&](double p) { return slope(i, p); }, p_max, lambda,
                                           &slopes[i * m]);
  };
  auto allocate = [&](double lambda) {
    Eigen::VectorXd p(n);
    for (int i = 0; i < n; ++i) p[i] = best_for(i, lambda);
    return p;
  };
  // The grid can miss the largest slope between its points: widen until nothing is allocated.
  lambda_max = 2.0 * lambda_max + 1e-300;
  for (int i = 0; i < 60 && allocate(lambda_max).sum() > budget; ++i) lambda_max *= 2.0;
  const MultiplierBracket bracket = BracketMultiplier(allocate, lambda_max, budget);
  Eigen::VectorXd candidate = bracket.feasible;
  if (bracket.over.size() == n) {
    // Non-concave slots jump together at the critical multiplier, which can strand budget. As in
    // the Shapley-Folkman construction, move slots to their higher branch one at a time, best
    // gain per watt first, while the budget allows.
    std::vector<std::pair<double, int>> order;
    for (int i = 0; i < n; ++i) {
      const double extra = bracket.over[i] - candidate[i];
      if (extra > 0.0) {
        order.emplace_back(-(value(i, bracket.over[i]) - value(i, candidate[i])) / extra, i);
      }
    }
    std::sort(order.begin(), order.end());
    double used = candidate.sum();
    for (const auto& [negative_gain, i] : order) {
      const double extra = bracket.over[i] - candidate[i];
      if (negative_gain < 0.0 && used + extra <= budget) {
        candidate[i] = bracket.over[i];
        used += extra;
      }
    }
  }
  double old_sum = 0.0, new_sum = 0.0;
  for (int i = 0; i < n; ++i) old_sum += value(i, current[i]), new_sum += value(i, candidate[i]);
  return new_sum >= old_sum ? candidate : current;
}

}  // namespace uavsec

#endif  // UAVSEC_PLAN_EXACT_H_
