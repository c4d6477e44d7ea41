#ifndef UAVSEC_MODEL_DESIGN_H_
#define UAVSEC_MODEL_DESIGN_H_

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "uavsec/model/scenario.h"

namespace uavsec {

// Trajectory q (N+1 rows x 2 columns, metres; row 0 is q0, row N is qF) and the slot powers
// (N entries, watts). Slot n = 1..N (array index n-1) uses q[n] for its rates and the segment
// q[n-1] -> q[n] for its propulsion energy, as in the paper.
struct Design {
  Eigen::Matrix<double, Eigen::Dynamic, 2> q_m;
  Eigen::VectorXd p_s_w;
  Eigen::VectorXd p_u_w;
  int NumSlots() const { return static_cast<int>(p_s_w.size()); }
};

// The paper's figures of merit for one design. EE values are physical bits per joule:
// B dt sum_n R[n] / sum_n E_p[n] (the paper's eq. (9) omits dt from the numerator).
struct DesignMetrics {
  Eigen::VectorXd speed_mps;      // N
  Eigen::VectorXd accel_mps2;     // N + 1: SlotAccelerations
  double max_accel_mps2 = 0.0;    // the largest of them
  Eigen::VectorXd energy_j;       // N: eq. (8)
  Eigen::VectorXd secrecy_bound;  // N: eq. (7), with [.]^+ (bps/Hz)
  Eigen::VectorXd secrecy_exact;  // N: [E R_U - E R_E]^+ from the closed forms (bps/Hz)
  double energy_j_total = 0.0;
  double secrecy_bits_bound = 0.0;  // B dt sum_n R_sec[n]
  double secrecy_bits_exact = 0.0;
  double ee_bound_bits_per_j = 0.0;  // objective (9), physical units
  double ee_exact_bits_per_j = 0.0;  // true ergodic EE
};

DesignMetrics ComputeMetrics(const Scenario& s, const Design& d);

// The length (m) of a horizontal displacement, by std::hypot: finite where the squares of
// norm() overflow (a point of a hand-edited design 1e300 m away), NaN for NaN coordinates.
inline double LengthM(const Eigen::RowVector2d& v) { return std::hypot(v[0], v[1]); }

// Speed of each slot, |q[n] - q[n-1]| / dt.
Eigen::VectorXd SlotSpeeds(const Scenario& s, const Eigen::Matrix<double, Eigen::Dynamic, 2>& q_m);

// |q[n+1] - 2 q[n] + q[n-1]| / dt^2 for n = 0..N, with q[-1] = q[0] and q[N+1] = q[N]: the
// UAV starts and ends at rest, so the ends count the change from and to hover.
Eigen::VectorXd SlotAccelerations(const Scenario& s,
                                  const Eigen::Matrix<double, Eigen::Dynamic, 2>& q_m);

// CheckFeasibility (model/feasibility.h) as one line: empty when feasible, else the first
// violation and how many there are.
std::string FeasibilityViolation(const Scenario& s, const Design& d, double rel_tol = 1e-9);

// The straight line q0 -> qF in N slots, feasible whenever T >= MinDurationS(): at constant speed,
// or with an acceleration limit at the speeds of MaxSlotStepsM(N) scaled to cover |qF - q0|
// (ramps from and to rest; strictly inside both limits when T is above the minimum).
Eigen::Matrix<double, Eigen::Dynamic, 2> StraightLine(const Scenario& s);

}  // namespace uavsec

#endif  // UAVSEC_MODEL_DESIGN_H_
