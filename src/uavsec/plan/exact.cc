#include "uavsec/plan/exact.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "uavsec/model/rates.h"
#include "uavsec/plan/multiplier.h"
#include "uavsec/plan/trajectory.h"

namespace uavsec {
namespace {

// The exact slot rates as functions of one power with everything else fixed.
struct ExactSlot {
  const Scenario* s;
  Eigen::Vector2d q;
  double p_s, p_u;
  double Rate(double ps, double pu) const {
    const SlotLink l = MakeSlotLink(*s, q, ps, pu);
    return RateUavExact(l) - RateEveExact(l);
  }
};

}  // namespace

namespace {

// One exact power block: `source` selects which of the two powers varies; the other stays fixed.
Eigen::VectorXd OptimizeExactPowerBlock(const Scenario& s, const Trajectory& q,
                                        const Eigen::VectorXd& p_s_w, const Eigen::VectorXd& p_u_w,
                                        bool source) {
  const int n = static_cast<int>(p_s_w.size());
  std::vector<ExactSlot> slots;
  for (int i = 0; i < n; ++i) slots.push_back({&s, q.row(i + 1).transpose(), p_s_w[i], p_u_w[i]});
  const double peak = source ? s.source_power_max_w : s.jam_power_max_w;
  const double mean = source ? s.source_power_avg_w : s.jam_power_avg_w;
  return MaximizeSeparable(
      n, peak, n * mean, source ? p_s_w : p_u_w,
      [&](int i, double p) {
        return source ? slots[i].Rate(p, slots[i].p_u) : slots[i].Rate(slots[i].p_s, p);
      },
      [&](int i, double p) {
        const ExactRateSlopes d = source ? ExactRateDerivatives(s, slots[i].q, p, slots[i].p_u)
                                         : ExactRateDerivatives(s, slots[i].q, slots[i].p_s, p);
        return source ? d.du_dps - d.de_dps : d.du_dpu - d.de_dpu;
      });
}

}  // namespace

Eigen::VectorXd OptimizeSourcePowerExact(const Scenario& s, const Trajectory& q,
                                         const Eigen::VectorXd& p_s_w,
                                         const Eigen::VectorXd& p_u_w) {
  return OptimizeExactPowerBlock(s, q, p_s_w, p_u_w, /*source=*/true);
}

Eigen::VectorXd OptimizeJammingPowerExact(const Scenario& s, const Trajectory& q,
                                          const Eigen::VectorXd& p_s_w,
                                          const Eigen::VectorXd& p_u_w) {
  return OptimizeExactPowerBlock(s, q, p_s_w, p_u_w, /*source=*/false);
}

PlanResult RefineExact(const Scenario& s, const Design& start, const PlannerOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  auto exact_ee = [&](const Design& d) { return ComputeMetrics(s, d).ee_exact_bits_per_j; };
  PlanResult r{start, {}};
  r.summary.start = "from-P&T";
  Design& d = r.design;
  double ee = exact_ee(d);
  r.summary.ee_history_bits_per_j.push_back(ee);
  double current = ee;  // the exact EE of d
  // Each block only takes a step that does not lower the exact EE.
  auto take_if_not_worse = [&](const Design& trial) {
    const double value = exact_ee(trial);
    if (value >= current) d = trial, current = value;
  };
  for (int k = 1; k <= options.max_iterations; ++k) {
    Design trial = d;
    trial.p_s_w = OptimizeSourcePowerExact(s, d.q_m, d.p_s_w, d.p_u_w);
    take_if_not_worse(trial);
    trial = d;
    trial.p_u_w = OptimizeJammingPowerExact(s, d.q_m, d.p_s_w, d.p_u_w);
    take_if_not_worse(trial);
    if (!IsMinimumTime(s)) {
      TrajectorySummary ts;
      trial = d;
      trial.q_m = OptimizeTrajectory(s, d.q_m, d.p_s_w, d.p_u_w, options.trajectory, &ts,
                                     /*exact_numerator=*/true);
      r.summary.dinkelbach_iterations += ts.dinkelbach_iterations;
      r.summary.penalty_stages += ts.penalty_stages;
      r.summary.ceres_iterations += ts.ceres_iterations;
      r.summary.diagnostics.Add(ts);
      take_if_not_worse(trial);
    }
    if (FinishBcdIteration(k, current, s.epsilon, "from-P&T (exact)", options, t0, &ee,
                           &r.summary)) {
      break;
    }
  }
  FinishBcdRun(&r.summary);
  const DesignMetrics m = ComputeMetrics(s, d);
  r.summary.starts.push_back({r.summary.start, StartKind::kOwn, m.ee_bound_bits_per_j,
                              m.ee_exact_bits_per_j, r.summary.iterations, r.summary.termination,
                              r.summary.termination_message});
  return r;
}

}  // namespace uavsec
