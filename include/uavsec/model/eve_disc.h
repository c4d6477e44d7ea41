#ifndef UAVSEC_MODEL_EVE_DISC_H_
#define UAVSEC_MODEL_EVE_DISC_H_

// An eavesdropper known only to lie in the disc of radius eve_radius_m around (eve_x_m, eve_y_m),
// one point for the whole flight: the guaranteed worst case of a design's bound EE (9) over the
// disc, and an independent dense search of the disc that checks it.

#include <Eigen/Core>

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"

namespace uavsec {

// The safe per-slot lower bound of the worst case over the disc of the bound EE (9):
//   B dt sum_n [R_U[n] - R_E^worst[n]]^+ / sum_n E_p[n],
// R_E^worst[n] being E's bound rate (6) with both of E's gains at their worst over the disc
// (MakeWorstSlotLink). For every E in the disc and every slot R_E[n] <= R_E^worst[n], and [.]^+
// is non-decreasing, so every position's bound EE is at least this. The bound EE (9) at r = 0.
double WorstCaseBoundEnergyEfficiency(const Scenario& s, const Design& d);

// The bound EE (9) of `d` (ComputeMetrics' ee_bound_bits_per_j) with E known at `eve_m`.
double BoundEnergyEfficiencyWithEveAt(const Scenario& s, const Design& d,
                                      const Eigen::Vector2d& eve_m);

// What a design guarantees over the disc and what a dense search of the disc finds.
struct EveDiscReport {
  double ee_bound_worst_bits_per_j = 0.0;  // WorstCaseBoundEnergyEfficiency: the guarantee
  Eigen::Vector2d worst_m = Eigen::Vector2d::Zero();  // the lowest bound EE the search found
  double ee_bound_at_worst_bits_per_j = 0.0;          // the bound EE (9) with E there
  int positions = 0;                                  // bound EEs the search evaluated
};

// The guarantee and the search: a polar grid of the disc (its centre, 15 rings of 8k points, the
// boundary at 512), then a compass search from the grid's worst point, projected onto the disc,
// down to steps of 1e-9 r; each position's bound EE by BoundEnergyEfficiencyWithEveAt, never the
// guarantee's worst-case gains. A position below the guarantee (beyond 1e-12 relative) would
// contradict it: std::logic_error (a bug, exit 1). Needs s.eve_radius_m > 0.
EveDiscReport AssessEveDisc(const Scenario& s, const Design& d);

}  // namespace uavsec

#endif  // UAVSEC_MODEL_EVE_DISC_H_
