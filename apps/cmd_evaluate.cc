#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "cli.h"
#include "progress.h"
#include "uavsec/error.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/evaluation_file.h"
#include "uavsec/io/job_file.h"
#include "uavsec/printable.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec::cli {

namespace {

po::options_description EvaluateOptions() {
  po::options_description options(
      "uavsec evaluate design.h5 [--samples-per-slot N | --rel-stderr R] [--seed S] [--threads K]");
  options.add_options()("help,h", "print this help");
  AddOptionFlags(options, kEvaluationKeys);
  options.add_options()("allow-infeasible",
                        "evaluate a design that violates constraints (1)-(4) anyway, recording "
                        "design_feasible = 0 and the violations");
  AddOptionFlags(options, kProgressKeys);
  po::options_description truth_options(
      "Truth model (the channel the evaluation draws from; absent = the paper's model)");
  AddTruthOptions(truth_options);
  options.add(truth_options);
  return options;
}

// The flag of the evaluation option `name` (kEvaluationKeys).
std::string EvaluationFlag(std::string_view name) {
  for (const auto& k : kEvaluationKeys) {
    if (k.name == name) return std::string(k.flag);
  }
  throw std::logic_error("no evaluation option " + std::string(name));
}

// A design whose violations, energy or EEs are not finite cannot be recorded (the rule of
// `design import`, shared: UnrecordableReason).
void RequireRecordable(const std::string& path, const DesignFile& file,
                       const FeasibilityReport& feasibility) {
  const std::string reason =
      UnrecordableReason(feasibility, ComputeMetrics(file.scenario, file.design));
  if (!reason.empty()) {
    throw InputError("'" + path + "': " + reason +
                     (feasibility.Feasible() ? "" : ", even with --allow-infeasible"));
  }
}

// A design outside constraints (1)-(4) "beats" every feasible one: it is refused unless
// `allow_infeasible`, and even then when its rates or violations cannot be recorded.
void CheckInfeasible(const std::string& path, const DesignFile& file,
                     const FeasibilityReport& feasibility, bool allow_infeasible, bool quiet) {
  if (!allow_infeasible) {
    throw InputError("'" + path + "' is infeasible: " + feasibility.Summary() +
                     "; --allow-infeasible evaluates it anyway");
  }
  for (const ConstraintViolation& v : feasibility.violations) {
    if (v.value < 0.0 && v.limit == 0.0 && v.constraint.find("non-negative") != std::string::npos) {
      throw InputError("'" + path + "': " + v.Describe() +
                       "; the rates of a negative power are undefined, even with "
                       "--allow-infeasible");
    }
  }
  RequireRecordable(path, file, feasibility);
  if (!quiet) {
    std::fprintf(stderr,
                 "evaluate: WARNING: the design is infeasible (%s); recorded as "
                 "design_feasible = 0\n",
                 feasibility.Summary().c_str());
  }
}

// Even with --quiet: the result rests on values the file does not hold.
void WarnDefaultedKeys(const std::string& path, const DesignFile& file) {
  if (file.defaulted.empty()) return;
  std::string keys;
  for (const std::string& key : file.defaulted) keys += " " + key;
  std::fprintf(stderr,
               "evaluate: warning: '%s' does not set %zu scenario keys, which take their "
               "defaults (recorded in evaluation/defaulted_scenario_keys):%s\n",
               text::Printable(path).c_str(), file.defaulted.size(), keys.c_str());
}

void PrintSummary(const Evaluation& ev) {
  std::fprintf(
      stderr,
      "evaluate: true ergodic EE %.2f +- %.2f bit/J (95%% CI), bound EE %.2f, exact %.2f; "
      "bounds %s (over random slots min z_u %.2f, min z_e %.2f; deterministic slots UAV %d, "
      "E %d); %.2f s\n",
      ev.ee_ergodic_bits_per_j, ev.ee_ergodic_ci95, ev.ee_bound_bits_per_j, ev.ee_exact_bits_per_j,
      ev.bound_holds ? (ev.audit_applicable ? "hold" : "untested")
                     : (ev.IsTruthModel() ? "fail under the truth model" : "VIOLATED"),
      ev.min_z_u, ev.min_z_e, ev.deterministic_slots_u, ev.deterministic_slots_e, ev.wall_time_s);
}

// Under a truth model a failing bound is what the evaluation measures, not a bug.
void PrintTruthFindings(const Evaluation& ev, Precision precision, bool quiet) {
  if (!quiet || !ev.finding_slots_u.empty() || !ev.finding_slots_e.empty()) {
    std::fprintf(
        stderr,
        "evaluate: finding under the truth model (%s): bound (5) exceeds the true UAV rate in "
        "%zu of %d slots, bound (6) falls below E's true rate in %zu (by more than 5 standard "
        "errors); the bound EE %.2f %s the true EE %.2f by %.2f +- %.2f bit/J (95%% CI; (5) "
        "alone %.2f +- %.2f, (6) alone %.2f +- %.2f)\n",
        ev.truth_model.c_str(), ev.finding_slots_u.size(), static_cast<int>(ev.z_u.size()),
        ev.finding_slots_e.size(), ev.ee_bound_bits_per_j,
        ev.ee_bound_excess_bits_per_j >= 0.0 ? "overstates" : "understates",
        ev.ee_ergodic_bits_per_j, std::abs(ev.ee_bound_excess_bits_per_j), ev.ee_bound_excess_ci95,
        ev.ee_bound_excess_u_bits_per_j, ev.ee_bound_excess_u_ci95, ev.ee_bound_excess_e_bits_per_j,
        ev.ee_bound_excess_e_ci95);
  }
  if (ev.eve_ee_bits_per_j.size() > 0 && !quiet) {
    std::fprintf(
        stderr,
        "evaluate: over %lld positions of E: EE mean %.2f +- %.2f, 5%% quantile %.2f "
        "[%.2f, %.2f], median %.2f [%.2f, %.2f] bit/J (exact; 95%% CIs); worst of the disc "
        "%.2f bit/J at (%.2f, %.2f) m; Monte Carlo audit at %d positions: max |z| %.2f\n",
        static_cast<long long>(ev.eve_ee_bits_per_j.size()), ev.eve_ee_mean_bits_per_j,
        ev.eve_ee_mean_ci95, ev.eve_ee_q05.estimate, ev.eve_ee_q05.low, ev.eve_ee_q05.high,
        ev.eve_ee_q50.estimate, ev.eve_ee_q50.low, ev.eve_ee_q50.high, ev.eve_ee_worst_bits_per_j,
        ev.eve_ee_worst_x_m, ev.eve_ee_worst_y_m, ev.eve_audit_positions, ev.eve_audit_max_abs_z);
  }
  if (!ev.eve_audit_holds) {
    std::fprintf(stderr,
                 "evaluate: WARNING: E's Monte Carlo rate differs from its exact value by more "
                 "than 5 standard errors (max |z| %.2f) at an audited position: this indicates a "
                 "bug; please report it\n",
                 ev.eve_audit_max_abs_z);
  }
  const double tolerance = DeterministicTolerance(precision);
  if (ev.max_deterministic_residual_u > tolerance || ev.max_deterministic_residual_e > tolerance) {
    std::fprintf(stderr,
                 "evaluate: WARNING: a deterministic rate differs from its bound beyond rounding "
                 "(UAV %.3g, E %.3g): this indicates a bug; please report it\n",
                 ev.max_deterministic_residual_u, ev.max_deterministic_residual_e);
  }
}

// What the evaluation found, on stderr: the summary unless `quiet`, and always what needs
// attention (an audit that could not run, findings, bugs).
void ReportEvaluation(const Evaluation& ev, Precision precision, bool quiet) {
  if (!quiet) PrintSummary(ev);
  if (ev.slots_short_of_target > 0) {
    std::fprintf(stderr,
                 "evaluate: WARNING: %d of %d slots drew --max-samples-per-slot samples before "
                 "reaching the --rel-stderr target: their standard errors exceed it (recorded in "
                 "evaluation/slots_short_of_target)\n",
                 ev.slots_short_of_target, static_cast<int>(ev.samples.size()));
  }
  if (!ev.audit_applicable) {
    std::fprintf(stderr, "evaluate: bound audit not applicable: %s\n", ev.audit_note.c_str());
  }
  if (ev.IsTruthModel()) {
    PrintTruthFindings(ev, precision, quiet);
  } else if (!ev.bound_holds) {
    std::fprintf(stderr,
                 "evaluate: WARNING: a Jensen bound is violated (by more than 5 standard errors, "
                 "or beyond rounding where the rate is deterministic) in %d slots: this "
                 "indicates a bug; please report it\n",
                 ev.slots_violating);
  }
}

}  // namespace

int EvaluateCommand(const std::vector<std::string>& args) {
  const po::options_description options = EvaluateOptions();
  po::variables_map vm;
  if (!ParseCommand(args, options,
                    {{"design", "design.h5", "design file (the evaluation is added to it)"}},
                    &vm)) {
    return kExitOk;
  }
  if (!vm.count("design")) throw InputError("usage: uavsec evaluate design.h5 [options]");
  EvaluationOptions o;
  ApplyOptionFlags(vm, kEvaluationKeys, &o);
  const std::string conflict =
      SampleCountConflict([&](std::string_view name) { return vm.count(EvaluationFlag(name)) > 0; },
                          [](std::string_view name) { return "--" + EvaluationFlag(name); });
  if (!conflict.empty()) throw InputError(conflict);
  const TruthValues truth_values = TruthFromFlags(vm);
  const std::string path = vm["design"].as<std::string>();
  DesignEvaluationUpdate update(path);
  const DesignFile file = ReadDesignFile(update.copy_path(), path);
  ProgressOptions progress_options;
  ApplyOptionFlags(vm, kProgressKeys, &progress_options);
  const bool quiet = progress_options.quiet;
  const Truth truth = MakeTruth(truth_values, file.scenario);
  for (const char* flag : {"eve-positions", "eve-audit-positions"}) {
    if (vm.count(flag) && truth.eve_radius_m == 0.0) {
      throw InputError("--" + std::string(flag) +
                       " draws E's positions only under --truth_eve_radius_m > 0 "
                       "(absent or 0: E's position is known)");
    }
  }
  CheckPrecisionResolvesRates(file.scenario, file.design, o, "--precision");
  const FeasibilityReport feasibility = CheckFeasibility(file.scenario, file.design);
  if (!feasibility.Feasible()) {
    CheckInfeasible(path, file, feasibility, vm.count("allow-infeasible") > 0, quiet);
  }
  if (feasibility.Feasible()) {
    RequireRecordable(path, file, feasibility);
    // A planner's design whose stored EEs or energy do not follow from it was edited: its file
    // would hold a root that contradicts its evaluation. (An infeasible one is recorded as such.)
    CheckStoredDesignMetrics(h5::OpenFile(update.copy_path(), false, path), file, "'" + path + "'",
                             /*required=*/false);
  }
  WarnDefaultedKeys(path, file);
  ProgressReporter reporter = ProgressReporter::ForStderr(progress_options.interval_s);
  if (!quiet) o.progress = EvaluationProgressCallback(&reporter);
  const Evaluation ev = Evaluate(file.scenario, file.design, o, truth);
  reporter.Finish();
  update.Commit(ev, o, feasibility, file.defaulted);
  ReportEvaluation(ev, o.precision, quiet);
  return kExitOk;
}

}  // namespace uavsec::cli
