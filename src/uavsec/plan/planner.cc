#include "uavsec/plan/planner.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "uavsec/error.h"
#include "uavsec/model/energy.h"
#include "uavsec/model/feasibility.h"
#include "uavsec/parallel.h"
#include "uavsec/plan/exact.h"
#include "uavsec/plan/planner_options.h"
#include "uavsec/plan/power.h"

namespace uavsec {
namespace {

// A path through waypoints flown at the given speeds, sampled at t = n dt; the last leg absorbs
// the time that remains (its speed is what is left over, never more than requested). With an
// acceleration limit every leg runs from rest to rest: it accelerates at a_max to its speed,
// cruises and decelerates at a_max (a triangle when it is too short to reach the speed), so
// every sampled second difference is at most a_max dt^2 and the joints need no turn at speed.
struct Leg {
  Eigen::Vector2d to;
  double speed_mps;  // <= 0: hover at the current point for `hover_s`
  double hover_s = 0.0;
};

// The time a leg of `length_m` takes at cruise speed `speed_mps` (ramps if `accel_mps2` > 0).
double LegTimeS(double length_m, double speed_mps, double accel_mps2) {
  if (!(accel_mps2 > 0.0)) return length_m / speed_mps;
  if (length_m >= speed_mps * speed_mps / accel_mps2) {
    return length_m / speed_mps + speed_mps / accel_mps2;
  }
  return 2.0 * std::sqrt(length_m / accel_mps2);
}

// The distance covered `tau` seconds into that leg, which ends at `duration_s`.
double LegDistanceM(double tau, double duration_s, double length_m, double speed_mps,
                    double accel_mps2) {
  tau = std::clamp(tau, 0.0, duration_s);
  const double ramp_s = std::min(speed_mps / accel_mps2, 0.5 * duration_s);
  if (tau <= ramp_s) return 0.5 * accel_mps2 * tau * tau;
  const double left_s = duration_s - tau;
  if (left_s <= ramp_s) return length_m - 0.5 * accel_mps2 * left_s * left_s;
  return 0.5 * accel_mps2 * ramp_s * ramp_s + speed_mps * (tau - ramp_s);
}

// The duration of flying `legs` from q0.
double PathTimeS(const Scenario& s, const std::vector<Leg>& legs) {
  Eigen::Vector2d here = s.q0_m;
  double t = 0.0;
  for (const Leg& leg : legs) {
    t += leg.speed_mps > 0.0 ? LegTimeS((leg.to - here).norm(), leg.speed_mps, s.max_accel_mps2)
                             : leg.hover_s;
    here = leg.to;
  }
  return t;
}

Trajectory SamplePath(const Scenario& s, const std::vector<Leg>& legs) {
  const int n = s.num_slots;
  const bool ramps = s.HasAccelLimit();
  std::vector<double> t_end;
  std::vector<Eigen::Vector2d> from;
  Eigen::Vector2d here = s.q0_m;
  double t = 0.0;
  for (const Leg& leg : legs) {
    from.push_back(here);
    t += leg.speed_mps > 0.0 ? LegTimeS((leg.to - here).norm(), leg.speed_mps, s.max_accel_mps2)
                             : leg.hover_s;
    t_end.push_back(t);
    here = leg.to;
  }
  Trajectory q(n + 1, 2);
  for (int i = 0; i <= n; ++i) {
    const double ti = std::min(i * s.slot_s, t);
    size_t k = 0;
    while (k + 1 < legs.size() && ti > t_end[k]) ++k;
    const double t0 = k == 0 ? 0.0 : t_end[k - 1];
    const double span = t_end[k] - t0;
    double frac = span > 0.0 ? std::clamp((ti - t0) / span, 0.0, 1.0) : 1.0;
    const double length_m = (legs[k].to - from[k]).norm();
    if (ramps && legs[k].speed_mps > 0.0 && span > 0.0 && length_m > 0.0) {
      frac = LegDistanceM(ti - t0, span, length_m, legs[k].speed_mps, s.max_accel_mps2) / length_m;
    }
    q.row(i) = ((1.0 - frac) * from[k] + frac * legs[k].to).transpose();
  }
  q.row(0) = s.q0_m.transpose();
  q.row(n) = s.qf_m.transpose();
  return q;
}

double EnergyEfficiency(const Scenario& s, const Trajectory& q, const Eigen::VectorXd& p_s,
                        const Eigen::VectorXd& p_u) {
  return PlanningEnergyEfficiency(s, Design{q, p_s, p_u});
}

struct StartResult {
  Design design;
  PlanSummary summary;
  double ee = 0.0;
};

// The powers a start begins with: the mean powers, or none for jamming where it is not used.
Design StartFromTrajectory(const Scenario& s, const AlgorithmInfo& algorithm, const Trajectory& q) {
  const int n = s.num_slots;
  return Design{q, Eigen::VectorXd::Constant(n, s.source_power_avg_w),
                Eigen::VectorXd::Constant(n, algorithm.jams ? s.jam_power_avg_w : 0.0)};
}

StartResult RunBcd(const Scenario& s, const AlgorithmInfo& algorithm, const Design& start,
                   const std::string& start_name, const PlannerOptions& options,
                   std::chrono::steady_clock::time_point t0) {
  const bool optimize_powers = algorithm.source_power_block;
  const bool optimize_jamming = algorithm.jamming_block;
  const bool optimize_trajectory = algorithm.trajectory_block;

  StartResult r;
  Trajectory q = start.q_m;
  Eigen::VectorXd p_s = start.p_s_w;
  Eigen::VectorXd p_u = start.p_u_w;
  r.summary.start = start_name;
  double ee = EnergyEfficiency(s, q, p_s, p_u);
  r.summary.ee_history_bits_per_j.push_back(ee);
  // BCD is monotone in theory; the best iterate is returned whatever happens.
  Design best = start;
  double best_ee = ee;
  BlockDiagnostics& diag = r.summary.diagnostics;
  for (int k = 1; k <= options.max_iterations; ++k) {
    if (optimize_powers || optimize_jamming) {
      const SlotGains gains = ComputeSlotGains(s, q);
      if (optimize_powers) {
        bool capped = false;
        p_s = OptimizeSourcePower(s, gains, p_u, &capped);
        if (capped) ++diag.multiplier_cap_hits;
      }
      if (optimize_jamming) {
        JammingSummary js;
        p_u = OptimizeJammingPower(s, gains, p_s, p_u, &js, options.vectorize_jamming);
        r.summary.jamming_sca_iterations += js.sca_iterations;
        diag.jamming_sca_cap_hits += js.sca_cap_hits;
        diag.multiplier_cap_hits += js.multiplier_cap_hits;
      }
    }
    if (optimize_trajectory) {
      TrajectorySummary ts;
      Trajectory next = OptimizeTrajectory(s, q, p_s, p_u, options.trajectory, &ts);
      r.summary.dinkelbach_iterations += ts.dinkelbach_iterations;
      r.summary.penalty_stages += ts.penalty_stages;
      r.summary.ceres_iterations += ts.ceres_iterations;
      diag.Add(ts);
      // Theory guarantees ascent; a solve that falls short of it by rounding is not taken.
      if (EnergyEfficiency(s, next, p_s, p_u) >= EnergyEfficiency(s, q, p_s, p_u)) {
        q = next;
      } else {
        ++diag.trajectory_steps_rejected;
      }
    }
    if (options.perturb_iterate_for_testing) {
      Design iterate{q, p_s, p_u};
      options.perturb_iterate_for_testing(k, &iterate);
      q = iterate.q_m, p_s = iterate.p_s_w, p_u = iterate.p_u_w;
    }
    const double next_ee = EnergyEfficiency(s, q, p_s, p_u);
    if (next_ee > best_ee) best = Design{q, p_s, p_u}, best_ee = next_ee;
    if (FinishBcdIteration(k, next_ee, s.epsilon, start_name, options, t0, &ee, &r.summary)) {
      break;
    }
  }
  FinishBcdRun(&r.summary);
  r.design = std::move(best);
  r.ee = best_ee;
  return r;
}

}  // namespace

std::string InitialTrajectoryName(InitialTrajectory t) {
  return t == InitialTrajectory::kStraightLine ? "straight-line" : "loiter-at-source";
}

Trajectory MakeInitialTrajectory(const Scenario& s, InitialTrajectory t) {
  if (t == InitialTrajectory::kStraightLine || IsMinimumTime(s)) return StraightLine(s);
  // Transit at the max-range speed (or faster if time is short), shuttle through S along the
  // S->E direction at the minimum-power speed, never hovering: from a hover start the SCA
  // linearization of v^2 is flat and the trajectory block cannot leave it.
  const double transit_m = s.q0_m.norm() + s.qf_m.norm();
  const double v_transit = std::min(s.max_speed_mps, MaxRangeSpeedMps(s.uav));
  const double a = s.max_accel_mps2;
  const double loiter_s = s.HasAccelLimit() ? s.duration_s - LegTimeS(s.q0_m.norm(), v_transit, a) -
                                                  LegTimeS(s.qf_m.norm(), v_transit, a)
                                            : s.duration_s - transit_m / v_transit;
  if (loiter_s <= 4.0 * s.slot_s) return StraightLine(s);
  const double v_loiter = std::min(MinPowerSpeedMps(s.uav), s.max_speed_mps);
  const Eigen::Vector2d axis = s.eve_m.normalized();
  // Out and back along the axis: 4 * amplitude per cycle, as many cycles as fit at ~100 m.
  const double path_m = v_loiter * loiter_s;
  const int cycles = std::max(1, static_cast<int>(std::round(path_m / 400.0)));
  double amplitude = path_m / (4.0 * cycles);
  if (s.HasAccelLimit()) {
    // Legs A, 2A, A per cycle, each from rest to rest: the largest A whose cycles fit (the
    // cycle time grows with A).
    auto cycles_s = [&](double amp) {
      return cycles * (2.0 * LegTimeS(amp, v_loiter, a) + LegTimeS(2.0 * amp, v_loiter, a));
    };
    double lo = 0.0, hi = amplitude;
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (cycles_s(mid) <= loiter_s ? lo : hi) = mid;
    }
    amplitude = lo;
  }
  std::vector<Leg> legs{{Eigen::Vector2d::Zero(), v_transit}};
  for (int c = 0; c < cycles; ++c) {
    legs.push_back({amplitude * axis, v_loiter});
    legs.push_back({-amplitude * axis, v_loiter});
    legs.push_back({Eigen::Vector2d::Zero(), v_loiter});
  }
  legs.push_back({s.qf_m, v_transit});
  // The amplitude search leaves the cycles within the loiter time up to rounding.
  if (s.HasAccelLimit() && PathTimeS(s, legs) > s.duration_s * (1.0 + 1e-9)) {
    return StraightLine(s);
  }
  return SamplePath(s, legs);
}

Trajectory BestEffortTrajectory(const Scenario& s) {
  const double path_m = s.q0_m.norm() + s.qf_m.norm();
  if (!s.HasAccelLimit()) {
    if (path_m > s.max_speed_mps * s.duration_s) return StraightLine(s);
    const double hover_s = s.duration_s - path_m / s.max_speed_mps;
    return SamplePath(s, {{Eigen::Vector2d::Zero(), s.max_speed_mps},
                          {Eigen::Vector2d::Zero(), 0.0, hover_s},
                          {s.qf_m, s.max_speed_mps}});
  }
  // To S and on to qF at Vmax, each leg with its ramps from and to rest (SamplePath).
  const std::vector<Leg> legs{{Eigen::Vector2d::Zero(), s.max_speed_mps},
                              {s.qf_m, s.max_speed_mps}};
  const double hover_s = s.duration_s - PathTimeS(s, legs);
  if (hover_s < 0.0) return StraightLine(s);
  return SamplePath(s, {legs[0], {Eigen::Vector2d::Zero(), 0.0, hover_s}, legs[1]});
}

std::string TerminationName(Termination t) {
  switch (t) {
    case Termination::kConverged:
      return "converged";
    case Termination::kMaxIterations:
      return "max_iterations";
    case Termination::kStalled:
      return "stalled";
    case Termination::kFailed:
      return "failed";
    case Termination::kImported:
      return "imported";
  }
  return "?";
}

std::string StartKindName(StartKind k) { return k == StartKind::kOwn ? "own" : "benchmark"; }

void BlockDiagnostics::Add(const TrajectorySummary& t) {
  ceres_convergence += t.ceres_convergence;
  ceres_no_convergence += t.ceres_no_convergence;
  ceres_failure += t.ceres_failure;
  penalty_stage_cap_hits += t.penalty_stage_cap_hits;
  dinkelbach_cap_hits += t.dinkelbach_cap_hits;
  max_restoration_blend = std::max(max_restoration_blend, t.restoration_blend);
}

std::string BlockDiagnostics::Abnormal() const {
  std::string out;
  auto add = [&](int count, const std::string& what) {
    if (count > 0) out += (out.empty() ? "" : ", ") + std::to_string(count) + " " + what;
  };
  add(ceres_failure, "Ceres solves failed");
  add(ceres_no_convergence, "Ceres solves hit their iteration cap");
  add(dinkelbach_cap_hits, "Dinkelbach searches hit their iteration cap");
  add(multiplier_cap_hits, "multiplier searches hit their iteration cap");
  add(penalty_stage_cap_hits, "trajectory subproblems used every penalty stage");
  return out;
}

double PlanSummary::BestStartEe(StartKind kind) const {
  double best = 0.0;
  for (const StartRecord& r : starts) {
    if (r.kind == kind) best = std::max(best, r.ee_bound_bits_per_j);
  }
  return best;
}

const StartRecord& PlanSummary::Winner() const {
  for (const StartRecord& r : starts) {
    if (r.name == start) return r;
  }
  throw std::logic_error("plan summary: the kept start '" + start + "' has no record");
}

bool FinishBcdIteration(int k, double next_ee, double epsilon, const std::string& start,
                        const PlannerOptions& options, std::chrono::steady_clock::time_point t0,
                        double* ee, PlanSummary* summary) {
  summary->ee_history_bits_per_j.push_back(next_ee);
  summary->iterations = k;
  if (options.progress) {
    options.progress(
        {start, k, next_ee,
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
  }
  auto stop = [&](Termination t, const std::string& message) {
    summary->termination = t;
    summary->termination_message = message;
    return true;
  };
  auto text = [](double x) {
    std::ostringstream out;
    out.precision(12);
    out << x;
    return out.str();
  };
  const std::string after = " after " + std::to_string(k) + " BCD iterations";
  if (!std::isfinite(next_ee)) {
    return stop(Termination::kFailed, "the EE is not finite" + after);
  }
  const double increase = (next_ee - *ee) / std::max(std::abs(*ee), 1e-300);
  if (increase < -1e-12) {
    return stop(Termination::kStalled, "BCD iteration " + std::to_string(k) +
                                           " lowered the bound EE from " + text(*ee) + " to " +
                                           text(next_ee) + " bits/J; the best iterate is kept");
  }
  *ee = next_ee;
  if (increase < epsilon) {
    // At EE 0 no slot has a positive secrecy rate, so no block has anything to trade: BCD did
    // not converge to anything, it could not start.
    if (next_ee == 0.0) {
      return stop(Termination::kStalled, "the EE is 0" + after +
                                             ": no slot has a positive secrecy rate, so no block "
                                             "can improve");
    }
    return stop(Termination::kConverged,
                "fractional EE increase " + text(increase) + " < epsilon" + after);
  }
  if (k >= options.max_iterations) {
    return stop(Termination::kMaxIterations, "iteration cap reached" + after +
                                                 " (last fractional EE increase " + text(increase) +
                                                 " >= epsilon)");
  }
  return false;
}

void FinishBcdRun(PlanSummary* summary) {
  const std::string abnormal = summary->diagnostics.Abnormal();
  if (summary->termination == Termination::kConverged && !abnormal.empty()) {
    summary->termination =
        summary->diagnostics.ceres_failure > 0 ? Termination::kFailed : Termination::kStalled;
    summary->termination_message += ", but " + abnormal;
  }
  summary->converged = summary->termination == Termination::kConverged;
}

bool PlannerOptions::IsValid(std::string* error) const {
  if (!OptionsInRange(kPlannerKeys, *this, error)) return false;
  if (starts.empty() || pt_own_starts.empty()) {
    *error = "at least one initial trajectory is needed";
    return false;
  }
  return true;
}

double BoundEnergyEfficiency(const Scenario& s, const Design& d) {
  return ComputeMetrics(s, d).ee_bound_bits_per_j;
}

double PlanningEnergyEfficiency(const Scenario& s, const Design& d) {
  return s.HasEveUncertainty() ? WorstCaseBoundEnergyEfficiency(s, d) : BoundEnergyEfficiency(s, d);
}

namespace {

// The plan of prerequisite `p` of an algorithm: from `planned`, else planned here.
PlanResult PrerequisitePlan(const Scenario& s, Algorithm p, const PlannerOptions& options,
                            const PlannedDesigns& planned) {
  const auto it = planned.find(p);
  if (it != planned.end()) return it->second;
  PlannerOptions inner = options;
  inner.perturb_iterate_for_testing = nullptr;
  // Its progress is part of this plan's: its starts are named after it.
  if (options.progress) {
    inner.progress = [&options, name = AlgorithmName(p)](const PlannerProgress& q) {
      PlannerProgress named = q;
      named.start = name + " " + q.start;
      options.progress(named);
    };
  }
  return Plan(s, p, inner, planned);
}

// The plans of `r.algorithm.starts_from`, in its order.
std::vector<PlanResult> PrerequisitePlans(const PlanRequest& r) {
  std::vector<PlanResult> out;
  for (Algorithm p : r.algorithm.starts_from) {
    out.push_back(PrerequisitePlan(r.scenario, p, r.options, r.planned));
  }
  return out;
}

// Their solve times as they recorded them: a plan's solve time is its own planning plus this,
// the time to plan it alone, however many of them were planned already.
double SolveTimeS(const std::vector<PlanResult>& plans) {
  double total_s = 0.0;
  for (const PlanResult& p : plans) total_s += p.summary.solve_time_s;
  return total_s;
}

struct Start {
  Design design;
  std::string name;
  StartKind kind;
};

// Adds the start of path `q` at the algorithm's initial powers. From mean jamming the source step
// can silence every slot when the RSI is strong (LIL -70 dBm), and BCD cannot leave that state;
// from zero jamming (mean source power) it can.
void AddOwnStart(const PlanRequest& r, const Trajectory& q, const std::string& name,
                 bool mean_jamming, std::vector<Start>* starts) {
  starts->push_back({StartFromTrajectory(r.scenario, r.algorithm, q), name, StartKind::kOwn});
  if (!mean_jamming) {
    starts->back().name += "-no-jamming-start";
    starts->back().design.p_u_w.setZero();
  }
}

// BCD from each of `starts` and, with PlannerOptions::start_from_benchmarks, from the designs of
// the algorithm's starts_from; keeps the best final EE among the starts that did not fail.
PlanResult PlanFromStarts(const PlanRequest& r, std::vector<Start> starts) {
  const std::vector<PlanResult> prerequisites =
      r.options.start_from_benchmarks ? PrerequisitePlans(r) : std::vector<PlanResult>{};
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t i = 0; i < prerequisites.size(); ++i) {
    starts.push_back({prerequisites[i].design, "from-" + AlgorithmName(r.algorithm.starts_from[i]),
                      StartKind::kBenchmark});
  }
  const Scenario& s = r.scenario;
  std::vector<StartResult> results(starts.size());
  // Each start is deterministic and independent, so the result does not depend on the threads.
  ParallelFor(starts.size(), r.options.threads, [&](size_t i) {
    results[i] = RunBcd(s, r.algorithm, starts[i].design, starts[i].name, r.options, t0);
  });
  // The best final EE among the starts that did not fail (the first start if all failed).
  size_t best = 0;
  auto usable = [&](size_t i) { return results[i].summary.termination != Termination::kFailed; };
  for (size_t i = 1; i < results.size(); ++i) {
    if (usable(i) && (!usable(best) || results[i].ee > results[best].ee)) best = i;
  }
  PlanResult out{results[best].design, results[best].summary};
  for (size_t i = 0; i < results.size(); ++i) {
    const PlanSummary& summary = results[i].summary;
    const DesignMetrics m = ComputeMetrics(s, results[i].design);
    out.summary.starts.push_back({starts[i].name, starts[i].kind, m.ee_bound_bits_per_j,
                                  m.ee_exact_bits_per_j, summary.iterations, summary.termination,
                                  summary.termination_message});
  }
  out.summary.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() +
      SolveTimeS(prerequisites);
  return out;
}

const std::string& StraightLineName() {
  static const std::string name = InitialTrajectoryName(InitialTrajectory::kStraightLine);
  return name;
}

}  // namespace

PlanResult PlanFromPowerAndTrajectoryStarts(const PlanRequest& r) {
  const Scenario& s = r.scenario;
  std::vector<Start> starts;
  if (IsMinimumTime(s)) {
    AddOwnStart(r, StraightLine(s), StraightLineName(), true, &starts);
    AddOwnStart(r, StraightLine(s), StraightLineName(), false, &starts);
    return PlanFromStarts(r, std::move(starts));
  }
  // P&T's own starts (PlannerOptions::pt_own_starts): the straight line with mean jamming, which
  // wins where jamming pays from the start; every benchmark path with zero jamming, for strong
  // RSI; and the best-effort path (over S) with mean jamming, for E so close to S (tens of
  // metres) that only a jamming UAV over S hears more than E: there every other own start ends at
  // EE 0. tests/plan/planner_test.cc checks >= 0.99 of the best of all starts on the paper grid,
  // ten drawn off-paper scenarios and two with E near S.
  for (const PlannerOptions::OwnStart& o : r.options.pt_own_starts) {
    const Trajectory q = o.best_effort ? BestEffortTrajectory(s) : MakeInitialTrajectory(s, o.path);
    AddOwnStart(r, q, o.best_effort ? "best-effort" : InitialTrajectoryName(o.path), o.mean_jamming,
                &starts);
  }
  return PlanFromStarts(r, std::move(starts));
}

PlanResult PlanFromMeanPowerStarts(const PlanRequest& r) {
  const Scenario& s = r.scenario;
  std::vector<Start> starts;
  if (IsMinimumTime(s)) {
    AddOwnStart(r, StraightLine(s), StraightLineName(), true, &starts);
  } else {
    for (InitialTrajectory t : r.options.starts) {
      AddOwnStart(r, MakeInitialTrajectory(s, t), InitialTrajectoryName(t), true, &starts);
    }
  }
  return PlanFromStarts(r, std::move(starts));
}

PlanResult PlanFromBestEffortPath(const PlanRequest& request) {
  // EveUncertaintyHandling::kNominal: the blocks plan for E at its nominal position.
  Scenario nominal = request.scenario;
  nominal.eve_radius_m = 0.0;
  const PlanRequest r{nominal, request.algorithm, request.options, request.planned};
  std::vector<Start> starts;
  AddOwnStart(r, BestEffortTrajectory(r.scenario), "best-effort", true, &starts);
  AddOwnStart(r, BestEffortTrajectory(r.scenario), "best-effort", false, &starts);
  return PlanFromStarts(r, std::move(starts));
}

PlanResult RefineExactly(const PlanRequest& r) {
  if (r.algorithm.starts_from.size() != 1) {
    throw std::logic_error(r.algorithm.name + ": a refinement needs exactly one prerequisite");
  }
  const std::vector<PlanResult> prerequisites = PrerequisitePlans(r);
  const PlanResult& start = prerequisites.front();
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult out = RefineExact(r.scenario, start.design, r.options);
  // The refinement inherits how its start was made: the start plan's starts are listed first,
  // the refinement's kind is that of the start that won, and a start plan that did not converge
  // makes the refinement not converged either.
  PlanSummary& summary = out.summary;
  StartRecord refined = summary.starts.back();
  refined.kind = start.summary.Winner().kind;
  summary.starts = start.summary.starts;
  summary.starts.push_back(refined);
  if (start.summary.termination != Termination::kConverged &&
      summary.termination != Termination::kFailed) {
    summary.termination = start.summary.termination;
    summary.termination_message = "its P&T start ended " + TerminationName(summary.termination) +
                                  " (" + start.summary.termination_message + "); the refinement " +
                                  summary.termination_message;
    summary.starts.back().termination = summary.termination;
    summary.starts.back().termination_message = summary.termination_message;
    summary.converged = false;
  }
  summary.jamming_sca_iterations += start.summary.jamming_sca_iterations;
  summary.dinkelbach_iterations += start.summary.dinkelbach_iterations;
  summary.ceres_iterations += start.summary.ceres_iterations;
  summary.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() +
      SolveTimeS(prerequisites);
  return out;
}

void RequirePlannable(const Scenario& s, Algorithm algorithm) {
  const AlgorithmInfo& info = Info(algorithm);
  if (s.HasEveUncertainty() && info.eve_uncertainty == EveUncertaintyHandling::kRefused) {
    std::ostringstream radius;
    radius << s.eve_radius_m;
    throw InputError(info.name + " plans for a known eavesdropper: scenario key 'eve_radius_m' = " +
                     radius.str() + " must be 0 (" +
                     AlgorithmNameList(EveUncertaintyHandling::kWorstCase, " and ") +
                     " plan for its worst case)");
  }
}

PlanResult Plan(const Scenario& s, Algorithm algorithm, const PlannerOptions& options,
                const PlannedDesigns& planned) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("planner options: " + error);
  RequirePlannable(s, algorithm);
  const AlgorithmInfo& info = Info(algorithm);
  PlanResult out = info.plan({s, info, options, planned});
  // Every block keeps its iterate feasible; a violation here is a planner bug, never a result.
  const FeasibilityReport report = CheckFeasibility(s, out.design);
  if (!report.Feasible()) {
    throw std::logic_error("planner bug: the " + AlgorithmName(algorithm) + " design (start '" +
                           out.summary.start + "') is infeasible: " + report.Summary());
  }
  if (s.HasEveUncertainty()) {
    try {
      out.summary.eve_disc = AssessEveDisc(s, out.design);
    } catch (const std::logic_error& e) {
      throw std::logic_error("planner bug: the " + AlgorithmName(algorithm) +
                             " design: " + e.what());
    }
  }
  return out;
}

PlannedDesigns PlanEach(const Scenario& s, const std::vector<Algorithm>& algorithms,
                        const PlannerOptions& options) {
  PlannedDesigns planned;
  for (Algorithm a : PlanningOrder(algorithms)) {
    PlanResult plan = Plan(s, a, options, planned);
    planned.emplace(a, std::move(plan));
  }
  return planned;
}

}  // namespace uavsec
