#ifndef UAVSEC_MODEL_FEASIBILITY_H_
#define UAVSEC_MODEL_FEASIBILITY_H_

#include <string>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"

namespace uavsec {

// One violated constraint of problem (9): which one, the slot (1..N; 0 for q[0] and for
// constraints over all slots, such as a mean power), the design's value and the limit it breaks.
struct ConstraintViolation {
  std::string constraint;  // e.g. "mobility (1)", "source mean power (3)"
  int slot = 0;
  double value = 0.0;  // the step |q[n] - q[n-1]|, the distance from q0 or qF, or the power
  double limit = 0.0;
  std::string units;             // of value and limit: "m" or "W"
  std::string Describe() const;  // e.g. "source peak power (3) in slot 7: 100 W > 0.398 W"
};

struct FeasibilityReport {
  std::vector<ConstraintViolation> violations;  // every violated constraint, in slot order
  bool Feasible() const { return violations.empty(); }
  // "" when feasible; else the first violation and how many there are in all.
  std::string Summary() const;
};

// Checks constraints (1)-(4) of the paper with relative tolerance `rel_tol`: mobility
// |q[n] - q[n-1]| <= Vmax dt (1), end points q[0] = q0 and q[N] = qF (2) to rel_tol times
// max(1 m, |q0| + |qF|), peak and mean source (3) and jamming (4) powers, non-negative powers; and
// that every value is finite and the shapes match N; with a_max_mps2 > 0 also the acceleration
// limit |q[n+1] - 2 q[n] + q[n-1]| <= a_max dt^2 for n = 0..N, at rest before q[0] and after q[N].
FeasibilityReport CheckFeasibility(const Scenario& s, const Design& d, double rel_tol = 1e-9);

// "" when every value a design file records is finite: each violation's value, the propulsion
// energy (8), the speeds, accelerations and both EEs of `m` (ComputeMetrics); else why not, e.g.
// "mobility (1) in slot 3: 1e+300 m > 20 m: the propulsion energy (8) is inf J: beyond the
// largest double, it cannot be recorded". Import and evaluate refuse such a design even when
// infeasible ones are allowed.
std::string UnrecordableReason(const FeasibilityReport& f, const DesignMetrics& m);

}  // namespace uavsec

#endif  // UAVSEC_MODEL_FEASIBILITY_H_
