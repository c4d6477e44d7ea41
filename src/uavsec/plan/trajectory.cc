#include "uavsec/plan/trajectory.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>

#include "uavsec/model/energy.h"
#include "uavsec/model/rates.h"
#include "uavsec/plan/exact_rates.h"
#include "uavsec/plan/trajectory_losses.h"

namespace uavsec {
namespace {

using std::numbers::ln2;

// Ceres logs through glog to stderr (e.g. a warning per non-finite residual); the library never
// prints, so everything below FATAL is dropped, once, before the first solve. A FATAL (a failed
// Ceres CHECK) still aborts with its message: that is a bug to report.
void SilenceSolverLogging() {
  static std::once_flag once;
  std::call_once(once, [] { FLAGS_minloglevel = google::GLOG_FATAL; });
}

// -Numerator of (20) for one slot, up to a constant: the tangents (16)-(17) are linear in
// g = H^2 + |q|^2 and m = H^2 + |q - wE|^2 (robust: SlotSurrogate::EveSlack, quadratic too), so
// this is w_g |q|^2 + w_m |q - wE|^2 with non-negative weights: four residuals, exactly quadratic.
struct SlotRateSurrogateCost {
  SlotRateSurrogateCost(double w_g, double w_m, Eigen::Vector2d eve)
      : sqrt_2w_g(std::sqrt(2.0 * w_g)), sqrt_2w_m(std::sqrt(2.0 * w_m)), eve_m(eve) {}
  template <typename T>
  bool operator()(const T* q, T* r) const {
    r[0] = sqrt_2w_g * q[0];
    r[1] = sqrt_2w_g * q[1];
    r[2] = sqrt_2w_m * (q[0] - eve_m.x());
    r[3] = sqrt_2w_m * (q[1] - eve_m.y());
    return true;
  }
  static ceres::CostFunction* Create(double w_g, double w_m, const Eigen::Vector2d& eve) {
    return new ceres::AutoDiffCostFunction<SlotRateSurrogateCost, 4, 2>(
        new SlotRateSurrogateCost(w_g, w_m, eve));
  }
  const double sqrt_2w_g, sqrt_2w_m;
  const Eigen::Vector2d eve_m;
};

// -(E R_U - E R_E) of one slot for P&T-exact, as the residual sqrt(2 (K - rate)) with K above
// every value the rate takes: exact derivatives through e^x E1(x) in Jets, Gauss-Newton model.
struct SlotExactRateCost {
  SlotExactRateCost(const Scenario& s, double p_s, double p_u, double bound)
      : scenario(&s), p_s_w(p_s), p_u_w(p_u), k(bound) {}
  template <typename T>
  bool operator()(const T* q, T* r) const {
    r[0] = sqrt(2.0 * (T(k) - ExactSecrecyRateAt(*scenario, p_s_w, p_u_w, q)));
    return true;
  }
  static ceres::CostFunction* Create(const Scenario& s, double p_s, double p_u, double bound) {
    return new ceres::AutoDiffCostFunction<SlotExactRateCost, 1, 2>(
        new SlotExactRateCost(s, p_s, p_u, bound));
  }
  const Scenario* scenario;
  const double p_s_w, p_u_w, k;
};

// The segment velocity v_vec = (q[n] - q[n-1]) / dt as an affine residual; every term of the
// segment that depends on |v|^2 alone is applied to it through SegmentSpeedLoss, so Ceres'
// second-order loss correction makes their Gauss-Newton model exact.
struct SegmentVelocityResidual {
  explicit SegmentVelocityResidual(double slot_s) : inv_dt(1.0 / slot_s) {}
  template <typename T>
  bool operator()(const T* q_prev, const T* q, T* r) const {
    r[0] = (q[0] - q_prev[0]) * inv_dt;
    r[1] = (q[1] - q_prev[1]) * inv_dt;
    return true;
  }
  static ceres::CostFunction* Create(double slot_s) {
    return new ceres::AutoDiffCostFunction<SegmentVelocityResidual, 2, 2, 2>(
        new SegmentVelocityResidual(slot_s));
  }
  const double inv_dt;
};

// lambda times the induced power Pi s*(l) of one segment, l the linearized v^2/v0^2 of (19).
// l is affine in the positions, so it enters as the affine residual r = l_hi - l with the loss
// rho(r^2) = 2 lambda Pi s*(l_hi - r): Ceres' loss correction then models its curvature exactly.
// l_hi bounds l for every step up to 4 Vmax dt, so r > 0 wherever the solver can go; beyond it
// the loss mirrors to a larger value, which only makes such steps less attractive.
struct SegmentLinearizedSpeedResidual {
  SegmentLinearizedSpeedResidual(const Scenario& s, const SegmentSurrogate& seg)
      : psi(seg.psi_k),
        inv_v0dt2(1.0 / std::pow(s.uav.hover_induced_velocity_mps * s.slot_s, 2)),
        l_hi((8.0 * seg.psi_k.norm() * s.MaxStepM() - seg.psi_k.squaredNorm()) * inv_v0dt2 + 1.0) {}
  template <typename T>
  bool operator()(const T* q_prev, const T* q, T* r) const {
    const T dx = q[0] - q_prev[0], dy = q[1] - q_prev[1];
    r[0] = l_hi - (2.0 * (psi.x() * dx + psi.y() * dy) - psi.squaredNorm()) * inv_v0dt2;
    return true;
  }
  static ceres::CostFunction* Create(const Scenario& s, const SegmentSurrogate& seg) {
    return new ceres::AutoDiffCostFunction<SegmentLinearizedSpeedResidual, 1, 2, 2>(
        new SegmentLinearizedSpeedResidual(s, seg));
  }
  const Eigen::Vector2d psi;
  const double inv_v0dt2, l_hi;
};

// The second difference q[n+1] - 2 q[n] + q[n-1] (m) of the acceleration limit.
struct SecondDifferenceResidual {
  template <typename T>
  bool operator()(const T* q_prev, const T* q, const T* q_next, T* r) const {
    r[0] = q_next[0] - 2.0 * q[0] + q_prev[0];
    r[1] = q_next[1] - 2.0 * q[1] + q_prev[1];
    return true;
  }
  static ceres::CostFunction* Create() {
    return new ceres::AutoDiffCostFunction<SecondDifferenceResidual, 2, 2, 2, 2>(
        new SecondDifferenceResidual);
  }
};

// q_to - q_from: the second difference at an end point, where the UAV is at rest beyond it.
struct EndStepResidual {
  template <typename T>
  bool operator()(const T* q_from, const T* q_to, T* r) const {
    r[0] = q_to[0] - q_from[0];
    r[1] = q_to[1] - q_from[1];
    return true;
  }
  static ceres::CostFunction* Create() {
    return new ceres::AutoDiffCostFunction<EndStepResidual, 2, 2, 2>(new EndStepResidual);
  }
};

double MobilityViolation(const Scenario& s, const Trajectory& q, int segment) {
  return (q.row(segment + 1) - q.row(segment)).squaredNorm() / (s.MaxStepM() * s.MaxStepM()) - 1.0;
}

// |q[n+1] - 2 q[n] + q[n-1]| (m) for n = 0..N, at rest beyond the ends (SlotAccelerations).
double SecondDifferenceM(const Trajectory& q, Eigen::Index i) {
  const Eigen::Index n = q.rows() - 1;
  return (q.row(i == n ? n : i + 1) - 2.0 * q.row(i) + q.row(i == 0 ? 0 : i - 1)).norm();
}

double AccelViolation(const Scenario& s, const Trajectory& q, int point) {
  const double d = SecondDifferenceM(q, point) / s.MaxAccelStepM();
  return d * d - 1.0;
}

}  // namespace

double SlotSurrogate::RateLower(double g) const {
  return std::log1p(f / g_k) / ln2 - RateLowerSlope() * (g - g_k);
}

double SlotSurrogate::RateLowerSlope() const { return f / (ln2 * (g_k + f) * g_k); }

double SlotSurrogate::EveUpper(double m) const {
  return EveUpperSlope() * (m - m_k) + std::log1p(d * m_k / (gamma0_pu + m_k)) / ln2;
}

double SlotSurrogate::EveUpperSlope() const {
  return d * gamma0_pu / (ln2 * (gamma0_pu + (d + 1.0) * m_k) * (gamma0_pu + m_k));
}

double InducedSlack(double s_k, double l) {
  // h(s) = 1/s^2 - 2 s_k s + s_k^2 - l falls from +inf to -inf on s > 0 and is convex.
  auto h = [&](double s) { return 1.0 / (s * s) - 2.0 * s_k * s + s_k * s_k - l; };
  double s = s_k > 0.0 ? s_k : 1.0;
  for (int i = 0; i < 2000 && h(s) < 0.0; ++i) s *= 0.5;  // start left of the root
  for (int i = 0; i < 200; ++i) {
    const double step = h(s) / (2.0 / (s * s * s) + 2.0 * s_k);  // -h/h', h' < 0
    const double next = s + step;
    if (!(next > s)) break;  // from the left Newton only climbs; a stall means converged
    s = next;
  }
  return s;
}

double TrajectorySurrogate::LinearizedSpeedSquare(int segment, const Eigen::Vector2d& dq) const {
  const Scenario& s = *scenario;
  const Eigen::Vector2d& psi = segments[segment].psi_k;
  const double v0dt = s.uav.hover_induced_velocity_mps * s.slot_s;
  return (2.0 * psi.dot(dq) - psi.squaredNorm()) / (v0dt * v0dt);
}

double TrajectorySurrogate::Numerator(const Trajectory& q) const {
  const Scenario& s = *scenario;
  const double h2 = s.altitude_m * s.altitude_m;
  double sum = 0.0;
  for (size_t i = 0; i < slots.size(); ++i) {
    if (!slots[i].active) continue;
    const Eigen::Vector2d qn = q.row(i + 1).transpose();
    if (exact) {
      sum += ExactSecrecyRateAt(s, p_s_w[i], p_u_w[i], qn.data());
      continue;
    }
    sum += slots[i].RateLower(h2 + qn.squaredNorm()) -
           slots[i].EveUpper(slots[i].EveSlack(h2, qn - s.eve_m));
  }
  return sum;
}

double TrajectorySurrogate::Denominator(const Trajectory& q) const {
  const Scenario& s = *scenario;
  const Rotorcraft& u = s.uav;
  double sum = 0.0;
  for (size_t i = 0; i < segments.size(); ++i) {
    const Eigen::Vector2d dq = (q.row(i + 1) - q.row(i)).transpose();
    const double v = dq.norm() / s.slot_s;
    const double slack =
        InducedSlack(segments[i].s_k, LinearizedSpeedSquare(static_cast<int>(i), dq));
    sum += u.blade_profile_power_w * (1.0 + 3.0 * v * v / (u.tip_speed_mps * u.tip_speed_mps)) +
           u.induced_power_w * slack +
           0.5 * u.fuselage_drag_ratio * u.air_density_kgpm3 * u.rotor_solidity *
               u.rotor_disc_area_m2 * v * v * v;
  }
  return sum;
}

TrajectorySurrogate MakeTrajectorySurrogate(const Scenario& s, const Trajectory& q_k,
                                            const Eigen::VectorXd& p_s_w,
                                            const Eigen::VectorXd& p_u_w, bool exact_numerator) {
  const int n = static_cast<int>(p_s_w.size());
  TrajectorySurrogate sur{&s, {}, {}, exact_numerator, p_s_w, p_u_w, Eigen::VectorXd::Zero(n)};
  sur.slots.reserve(n);
  sur.segments.reserve(n);
  const double gamma0 = s.rho0 / s.noise_w;
  const double beta0 = s.rsi_gain_w / s.noise_w;
  const double h2 = s.altitude_m * s.altitude_m;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d qn = q_k.row(i + 1).transpose();
    const SlotLink link = MakeWorstSlotLink(s, qn, p_s_w[i], p_u_w[i]);
    sur.slots.push_back(SlotSurrogate{
        .active = SecrecyRateBound(link) > 0.0,
        .f = gamma0 * p_s_w[i] / (beta0 * p_u_w[i] + 1.0),
        .g_k = h2 + qn.squaredNorm(),
        .d = p_s_w[i] * gamma0 * std::pow(s.eve_m.norm() - s.eve_radius_m, -s.kappa),
        .gamma0_pu = gamma0 * p_u_w[i],
        .m_k = h2 + (qn - s.eve_m).squaredNorm(),
    });
    if (s.HasEveUncertainty()) {
      // The majorizer's rho_k kept above 1 mm: at rho_k -> 0 its weight diverges; any rho > 0
      // still majorizes (AM-GM), only not tightly, and BCD rejects a step that does not ascend.
      SlotSurrogate& slot = sur.slots.back();
      const double rho_m = (qn - s.eve_m).norm(), r = s.eve_radius_m;
      const double rho_k = std::max(rho_m, 1e-3);
      slot.m_k = h2 + (rho_m + r) * (rho_m + r);
      slot.eve_weight = 1.0 + r / rho_k;
      slot.eve_offset_m2 = r * r + r * rho_k;
    }
    if (exact_numerator) {
      sur.slots.back().active = RateUavExact(link) - RateEveExact(link) > 0.0;
      // E R_U is largest right above S and E R_E >= 0: a constant above the slot's exact rate.
      const Eigen::Vector2d above_s = Eigen::Vector2d::Zero();
      sur.exact_bound[i] = RateUavExact(MakeSlotLink(s, above_s, p_s_w[i], p_u_w[i])) + 1.0;
    }
    const Eigen::Vector2d psi = (q_k.row(i + 1) - q_k.row(i)).transpose();
    sur.segments.push_back(SegmentSurrogate{InducedFactor(s.uav, psi.norm() / s.slot_s), psi});
  }
  return sur;
}

bool IsMinimumTime(const Scenario& s) {
  if (s.HasAccelLimit()) {
    // Only the ramp profile at its limits covers the distance.
    return (s.qf_m - s.q0_m).norm() >= s.MaxSlotStepsM(s.num_slots).sum() * (1.0 - 1e-12);
  }
  return s.duration_s <= s.MinDurationS() * (1.0 + 1e-12);
}

double RestoreMobility(const Scenario& s, Trajectory* q) {
  const Trajectory line = StraightLine(s);
  const double omega = s.MaxStepM();
  double blend = 0.0;
  for (Eigen::Index i = 0; i + 1 < q->rows(); ++i) {
    const double v = (q->row(i + 1) - q->row(i)).norm();
    const double v_line = (line.row(i + 1) - line.row(i)).norm();
    if (v > omega) {
      // |(1-t) dq + t dq_line| <= (1-t) v + t v_line <= omega for t >= (v - omega)/(v - v_line).
      blend = std::max(blend, v - v_line > 0.0 ? (v - omega) / (v - v_line) : 1.0);
    }
  }
  if (s.HasAccelLimit()) {
    // The same for each second difference: it is linear in q, and the line's is below the limit.
    const double limit_m = s.MaxAccelStepM();
    for (Eigen::Index i = 0; i < q->rows(); ++i) {
      const double a = SecondDifferenceM(*q, i), a_line = SecondDifferenceM(line, i);
      if (a > limit_m)
        blend = std::max(blend, a - a_line > 0.0 ? (a - limit_m) / (a - a_line) : 1.0);
    }
  }
  if (blend <= 0.0) return 0.0;
  blend = std::min(1.0, blend * (1.0 + 1e-9) + 1e-15);
  if (blend >= 1.0 || IsMinimumTime(s)) {
    *q = line;
    return 1.0;
  }
  *q = (1.0 - blend) * (*q) + blend * line;
  q->row(0) = s.q0_m.transpose();
  q->row(q->rows() - 1) = s.qf_m.transpose();
  return blend;
}

namespace {

// The unknowns and augmented-Lagrangian state of one Dinkelbach subproblem. The Ceres problem's
// losses hold pointers into it, so it stays where it is made.
struct SubproblemState {
  // Positions as one row-major array of N+1 two-vectors; the end points are constant blocks.
  std::vector<double> x;
  std::vector<double> multipliers;        // mobility (1), one per segment
  std::vector<double> accel_multipliers;  // acceleration, one per point (none without a limit)
  SubproblemWeights weights;
  SubproblemWeights accel_weights;

  SubproblemState(const Scenario& s, double lambda, const Trajectory& q_start)
      : x(2 * q_start.rows()),
        multipliers(q_start.rows() - 1, 0.0),
        accel_multipliers(s.HasAccelLimit() ? q_start.rows() : 0, 0.0),
        weights{lambda, 10.0},
        // The acceleration penalty on the scale of the mobility one in metres: a_max dt^2 is
        // often far below Vmax dt, and a penalty as stiff per metre as it is makes every
        // activation a kink that Levenberg-Marquardt crawls along.
        accel_weights{lambda, weights.penalty * std::pow(s.MaxAccelStepM() / s.MaxStepM(), 2)} {
    for (Eigen::Index i = 0; i < q_start.rows(); ++i) {
      x[2 * i] = q_start(i, 0), x[2 * i + 1] = q_start(i, 1);
    }
  }

  Trajectory Positions() const {
    const int points = static_cast<int>(x.size() / 2);
    Trajectory q(points, 2);
    for (int i = 0; i < points; ++i) q(i, 0) = x[2 * i], q(i, 1) = x[2 * i + 1];
    return q;
  }
};

// The subproblem's residual blocks: each active slot's rate surrogate (or exact rate), each
// segment's speed and induced-power terms, and the acceleration limits.
void AddSubproblemCosts(const TrajectorySurrogate& sur, SubproblemState* st,
                        ceres::Problem* problem) {
  const Scenario& s = *sur.scenario;
  const int n = static_cast<int>(sur.slots.size());
  std::vector<double>& x = st->x;
  for (int i = 0; i <= n; ++i) problem->AddParameterBlock(&x[2 * i], 2);
  problem->SetParameterBlockConstant(&x[0]);
  problem->SetParameterBlockConstant(&x[2 * n]);
  for (int i = 0; i < n; ++i) {
    const SlotSurrogate& slot = sur.slots[i];
    if (slot.active && i + 1 < n && sur.exact) {
      problem->AddResidualBlock(
          SlotExactRateCost::Create(s, sur.p_s_w[i], sur.p_u_w[i], sur.exact_bound[i]), nullptr,
          &x[2 * (i + 1)]);
    } else if (slot.active && i + 1 < n) {
      problem->AddResidualBlock(
          SlotRateSurrogateCost::Create(slot.RateLowerSlope(),
                                        slot.EveUpperSlope() * slot.eve_weight, s.eve_m),
          nullptr, &x[2 * (i + 1)]);
    }
    problem->AddResidualBlock(SegmentVelocityResidual::Create(s.slot_s),
                              new SegmentSpeedLoss(s, &st->weights, &st->multipliers[i]), &x[2 * i],
                              &x[2 * (i + 1)]);
    const SegmentLinearizedSpeedResidual linearized(s, sur.segments[i]);
    problem->AddResidualBlock(
        SegmentLinearizedSpeedResidual::Create(s, sur.segments[i]),
        new SegmentInducedLoss(s, sur.segments[i], linearized.l_hi, &st->weights), &x[2 * i],
        &x[2 * (i + 1)]);
  }
  if (s.HasAccelLimit() && n >= 2) {
    // At each end only the step to the first free point moves; for N = 1 nothing does.
    const double limit_m = s.MaxAccelStepM();
    auto limit = [&](int i) {
      return new NormLimitLoss(limit_m, &st->accel_weights, &st->accel_multipliers[i]);
    };
    problem->AddResidualBlock(EndStepResidual::Create(), limit(0), &x[0], &x[2]);
    for (int i = 1; i < n; ++i) {
      problem->AddResidualBlock(SecondDifferenceResidual::Create(), limit(i), &x[2 * (i - 1)],
                                &x[2 * i], &x[2 * (i + 1)]);
    }
    problem->AddResidualBlock(EndStepResidual::Create(), limit(n), &x[2 * n], &x[2 * (n - 1)]);
  }
}

ceres::Solver::Options SubproblemSolverOptions(const Scenario& s,
                                               const TrajectoryOptions& options) {
  ceres::Solver::Options solver;
  solver.minimizer_type = ceres::TRUST_REGION;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_ceres_iterations;
  solver.function_tolerance = 1e-14;
  solver.gradient_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-13;
  if (s.HasAccelLimit()) {
    // The acceleration penalties switch on and off along whole ramps and turns: looser stops and
    // non-monotonic steps keep Levenberg-Marquardt from crawling along those kinks.
    solver.function_tolerance = options.accel_solver_tolerance;
    solver.parameter_tolerance = options.accel_solver_tolerance;
    solver.use_nonmonotonic_steps = true;
    solver.max_num_iterations = options.accel_ceres_iteration_factor * options.max_ceres_iterations;
  }
  solver.num_threads = 1;  // Ceres' threaded evaluation sums in scheduling order: not reproducible
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  return solver;
}

void RecordCeresSolve(const ceres::Solver::Summary& ceres_summary, TrajectorySummary* summary) {
  if (!summary) return;
  summary->ceres_iterations += static_cast<int>(ceres_summary.iterations.size());
  switch (ceres_summary.termination_type) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS:
      ++summary->ceres_convergence;
      break;
    case ceres::NO_CONVERGENCE:
      ++summary->ceres_no_convergence;
      break;
    default:
      ++summary->ceres_failure;
  }
}

// How far a stage's solution is from feasible: the largest mobility violation (m) and the
// largest acceleration violation (m).
struct StageViolation {
  double mobility_m = 0.0;
  double accel_m = 0.0;
};

// The multiplier step of the augmented Lagrangian after a stage: lambda += penalty * violation,
// kept >= 0.
StageViolation UpdateMultipliers(const Scenario& s, SubproblemState* st) {
  const Trajectory q = st->Positions();
  StageViolation v;
  for (size_t i = 0; i < st->multipliers.size(); ++i) {
    const double c = MobilityViolation(s, q, static_cast<int>(i));
    v.mobility_m = std::max(v.mobility_m, c);
    st->multipliers[i] = std::max(0.0, st->multipliers[i] + st->weights.penalty * c);
  }
  for (size_t i = 0; i < st->accel_multipliers.size(); ++i) {
    const double c = AccelViolation(s, q, static_cast<int>(i));
    v.accel_m = std::max(v.accel_m, c);
    st->accel_multipliers[i] =
        std::max(0.0, st->accel_multipliers[i] + st->accel_weights.penalty * c);
  }
  return v;
}

}  // namespace

Trajectory SolveDinkelbachSubproblem(const TrajectorySurrogate& sur, double lambda,
                                     const Trajectory& q_start, const TrajectoryOptions& options,
                                     TrajectorySummary* summary,
                                     std::vector<double>* accel_multipliers_io) {
  const Scenario& s = *sur.scenario;
  SubproblemState st(s, lambda, q_start);
  // The previous subproblem's multipliers (the active set changes little between Dinkelbach
  // steps), when it ended within tolerance.
  if (accel_multipliers_io && accel_multipliers_io->size() == st.accel_multipliers.size()) {
    st.accel_multipliers = *accel_multipliers_io;
  }
  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  AddSubproblemCosts(sur, &st, &problem);
  const ceres::Solver::Options solver = SubproblemSolverOptions(s, options);
  SilenceSolverLogging();

  double previous_violation = std::numeric_limits<double>::infinity();
  int stage = 0;
  bool feasible = false;
  for (; stage < options.max_penalty_stages; ++stage) {
    ceres::Solver::Summary ceres_summary;
    ceres::Solve(solver, &problem, &ceres_summary);
    RecordCeresSolve(ceres_summary, summary);
    const StageViolation v = UpdateMultipliers(s, &st);
    const double violation = std::max(v.mobility_m, v.accel_m * options.feasibility_tolerance /
                                                        options.accel_feasibility_tolerance);
    if (violation <= options.feasibility_tolerance) {
      feasible = true;
      ++stage;
      break;
    }
    // Many second differences sit at the limit together; when a stage no longer reduces a small
    // violation, more penalty only worsens the conditioning: the restoration blend takes over.
    if (s.HasAccelLimit() && violation > 0.25 * previous_violation &&
        (v.accel_m <= options.accel_stall_tolerance || stage + 1 >= options.accel_stall_stages)) {
      feasible = true;
      ++stage;
      break;
    }
    if (violation > 0.25 * previous_violation) {
      st.weights.penalty *= 10.0;
      st.accel_weights.penalty *= 10.0;
    }
    previous_violation = violation;
  }
  if (accel_multipliers_io) {
    *accel_multipliers_io = feasible ? st.accel_multipliers : std::vector<double>();
  }
  Trajectory q = st.Positions();
  const double blend = RestoreMobility(s, &q);
  if (summary) {
    summary->penalty_stages += stage;
    if (!feasible) ++summary->penalty_stage_cap_hits;
    summary->restoration_blend = std::max(summary->restoration_blend, blend);
  }
  return q;
}

Trajectory OptimizeTrajectory(const Scenario& s, const Trajectory& q_k,
                              const Eigen::VectorXd& p_s_w, const Eigen::VectorXd& p_u_w,
                              const TrajectoryOptions& options, TrajectorySummary* summary,
                              bool exact_numerator) {
  if (IsMinimumTime(s)) return StraightLine(s);
  const TrajectorySurrogate sur = MakeTrajectorySurrogate(s, q_k, p_s_w, p_u_w, exact_numerator);
  Trajectory q = q_k;
  double lambda = sur.Numerator(q) / sur.Denominator(q);
  if (!(lambda > 0.0)) return q_k;  // no slot has a positive secrecy rate: nothing to trade
  std::vector<double> accel_multipliers;
  for (int it = 0;; ++it) {
    if (it == options.max_dinkelbach_iterations) {
      if (summary) ++summary->dinkelbach_cap_hits;
      break;
    }
    if (summary) ++summary->dinkelbach_iterations;
    const Trajectory candidate =
        SolveDinkelbachSubproblem(sur, lambda, q, options, summary, &accel_multipliers);
    const double num = sur.Numerator(candidate), den = sur.Denominator(candidate);
    const double gap = num - lambda * den;  // F(lambda) of Dinkelbach's method, >= 0 at optimum
    const double next_lambda = num / den;
    if (!(next_lambda > lambda)) break;  // no ascent left within solver precision
    q = candidate;
    lambda = next_lambda;
    if (gap <= options.dinkelbach_tolerance * lambda * den) break;
  }
  return q;
}

}  // namespace uavsec
