#ifndef UAVSEC_SAMPLE_EVE_POSITIONS_H_
#define UAVSEC_SAMPLE_EVE_POSITIONS_H_

// E's positions under an uncertain E (truth_eve_radius_m > 0): the exact ergodic EE of a design
// conditional on E's position, and the dense search of the disc for the position where it is
// lowest. No Monte Carlo: E's rates are exact (EveRateExact), the UAV's are given.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"
#include "uavsec/model/truth.h"
#include "uavsec/sample/statistics.h"

namespace uavsec {

// The EE of design `d` conditional on E at w,
//   B dt sum_n [E R_U,n - E R_E,n(w)]^+ / E,
// with E R_U,n given (`rate_u`, exact: it does not depend on E) and E R_E,n(w) = EveRateExact on
// the world's link (TrueScenario: the truth's kappa, E at w). The sums run in slot order, so a
// position's EE does not depend on the threads.
class ExactEveEe {
 public:
  // `bits_per_rate` = B dt, `energy_j` the design's energy; `s`, `d`, `truth` must outlive this.
  ExactEveEe(const Scenario& s, const Design& d, const Truth& truth, std::vector<double> rate_u,
             double bits_per_rate, double energy_j);
  // E's exact rate in each slot with E at `eve_m`.
  std::vector<double> EveRates(const Eigen::Vector2d& eve_m) const;
  double At(const Eigen::Vector2d& eve_m) const;
  // At() of each position, in parallel over blocks of positions.
  std::vector<double> At(std::span<const Eigen::Vector2d> positions, int threads) const;
  // Whether E's rates are closed forms (the paper's E links) rather than quadratures.
  bool ClosedForm() const;

 private:
  // `world` is `s` with the truth's kappa and E at `eve_m` (one copy serves many positions).
  double AtIn(Scenario* world, const Eigen::Vector2d& eve_m) const;
  const Scenario& s_;
  const Design& d_;
  const Truth& truth_;
  std::vector<double> rate_u_;
  double bits_per_rate_, energy_j_;
};

// The dense search of the disc: a polar grid of `rings` rings (radii R k / rings, k = 1..rings) of
// `angles` points each, plus the centre, then a compass search (steps +-h in x and y, projected
// onto the disc; h halves after a round without a decrease, from R / rings down to min_step_rel
// R, at most max_refine positions) from each of the `starts` lowest grid points and from the
// lowest of the drawn positions. Deterministic: the grid in a fixed order, ties to the first.
struct WorstSearchDensity {
  int rings, angles, starts;
  double min_step_rel;
  int max_refine;
};
// E's exact rates by closed forms (the paper's E links): 513 grid positions, then to 1e-6 R.
inline constexpr WorstSearchDensity kClosedFormSearch{16, 32, 4, 1e-6, 4000};
// By quadrature (a fading truth model of E's links, each position about 100x dearer): 129 grid
// positions, then to 1e-4 R, at most 300 positions per start.
inline constexpr WorstSearchDensity kQuadratureSearch{8, 16, 2, 1e-4, 300};

struct WorstEvePosition {
  Eigen::Vector2d at_m = Eigen::Vector2d::Zero();
  double ee_bits_per_j = 0;
  int positions_evaluated = 0;  // the search's cost, in ExactEveEe::At calls
};
// The lowest EE found over the disc of `radius_m` around `center_m` at the density that `ee`'s
// rates afford (kClosedFormSearch or kQuadratureSearch), never above the lowest of the `drawn`
// positions' EEs `drawn_ee` (which it starts from too).
WorstEvePosition FindWorstEvePosition(const ExactEveEe& ee, const Eigen::Vector2d& center_m,
                                      double radius_m, std::span<const Eigen::Vector2d> drawn,
                                      std::span<const double> drawn_ee, int threads);

// The audit of the exact EEs over E's positions at one position: the largest |z| (AuditZ) of E's
// drawn rate in each slot, `drawn`, against its exact value `exact`, over the slots where the
// source transmits (`p_s_w` > 0; elsewhere both rates are 0), each difference less the kernel's
// rounding `tolerance` relative to the larger rate. Above kAuditSigmas it is a bug.
double EveAuditMaxAbsZ(std::span<const MeanError> drawn, std::span<const double> exact,
                       std::span<const double> p_s_w, double tolerance);

}  // namespace uavsec

#endif  // UAVSEC_SAMPLE_EVE_POSITIONS_H_
