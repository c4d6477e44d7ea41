#include <cstdint>
#include <cstdio>
#include <iostream>

#include "cli.h"
#include "uavsec/error.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/evaluation_file.h"
#include "uavsec/io/ini.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec::cli {

int EvaluateCommand(const std::vector<std::string>& args) {
  po::options_description options(
      "uavsec evaluate design.h5 [--samples-per-slot N | --rel-stderr R] [--seed S] [--threads K]");
  options.add_options()("help,h", "print this help")("design", po::value<std::string>(),
                                                     "design file")(
      "samples-per-slot", po::value<std::int64_t>()->default_value(1'000'000),
      "Monte Carlo samples per slot (>= 2)")(
      "rel-stderr", po::value<double>(),
      "instead: sample each slot until stderr <= R x mean for R_U and R_E (0 < R < 1)")(
      "max-samples-per-slot", po::value<std::int64_t>()->default_value(100'000'000),
      "cap for --rel-stderr")("seed", po::value<std::string>()->default_value("1"),
                              "random seed, in [0, 2^64 - 1]")(
      "stream", po::value<std::string>()->default_value("0"),
      "fading realization id, in [0, 2^32 - 1] (same seed + stream = same draws: common random "
      "numbers)")("flights", po::value<std::int64_t>()->default_value(10'000),
                  "flights simulated for the distribution of secrecy bits per flight")(
      "precision", po::value<std::string>()->default_value("double"), "double or float")(
      "isa", po::value<std::string>()->default_value("auto"),
      "kernel instruction set: auto (the best this CPU has), baseline, avx2 or avx512; pin one "
      "to get bit-identical results on machines that differ")(
      "threads", po::value<int>()->default_value(1), "threads (results do not depend on it)")(
      "allow-infeasible",
      "evaluate a design that violates constraints (1)-(4) anyway, recording design_feasible = 0 "
      "and the violations")("quiet,q", "no progress on stderr");
  po::positional_options_description positional;
  positional.add("design", 1);
  po::variables_map vm;
  if (!ParseCommand(args, options, positional, &vm)) return kExitOk;
  if (!vm.count("design")) throw InputError("usage: uavsec evaluate design.h5 [options]");
  EvaluationOptions o;
  o.samples_per_slot = vm["samples-per-slot"].as<std::int64_t>();
  if (vm.count("rel-stderr")) {
    o.rel_stderr = vm["rel-stderr"].as<double>();
    if (!(o.rel_stderr > 0.0 && o.rel_stderr < 1.0)) {
      throw InputError("--rel-stderr = " + std::to_string(o.rel_stderr) + " must be in (0, 1)");
    }
  }
  o.max_samples_per_slot = vm["max-samples-per-slot"].as<std::int64_t>();
  o.seed = ParseUnsigned("--seed", vm["seed"].as<std::string>(), UINT64_MAX);
  o.stream = static_cast<std::uint32_t>(
      ParseUnsigned("--stream", vm["stream"].as<std::string>(), UINT32_MAX));
  o.flights = vm["flights"].as<std::int64_t>();
  o.threads = ThreadsOption(vm);
  const std::string precision = vm["precision"].as<std::string>();
  if (precision != "double" && precision != "float") {
    throw InputError("--precision = '" + precision + "' must be double or float");
  }
  o.precision = precision == "float" ? Precision::kFloat : Precision::kDouble;
  o.isa = ResolveIsa("--isa", vm["isa"].as<std::string>());
  if (o.samples_per_slot < 2 || o.samples_per_slot > 1'000'000'000'000) {
    throw InputError("--samples-per-slot = " + std::to_string(o.samples_per_slot) +
                     " must be in [2, 1e12]");
  }
  if (o.max_samples_per_slot < 2) {
    throw InputError("--max-samples-per-slot must be >= 2");
  }
  if (o.flights < 0 || o.flights > kMaxFlights) {
    throw InputError("--flights = " + std::to_string(o.flights) + " must be in [0, 1e7]");
  }
  const std::string path = vm["design"].as<std::string>();
  DesignEvaluationUpdate update(path);
  const DesignFile file = ReadDesignFile(update.copy_path(), path);
  const bool quiet = vm.count("quiet") > 0;
  // A design outside constraints (1)-(4) "beats" every feasible one; it is refused unless asked.
  const FeasibilityReport feasibility = CheckFeasibility(file.scenario, file.design);
  if (!feasibility.Feasible()) {
    if (!vm.count("allow-infeasible")) {
      throw InputError("'" + path + "' is infeasible: " + feasibility.Summary() +
                       "; --allow-infeasible evaluates it anyway");
    }
    for (const ConstraintViolation& v : feasibility.violations) {
      if (v.value < 0.0 && v.limit == 0.0 &&
          v.constraint.find("non-negative") != std::string::npos) {
        throw InputError("'" + path + "': " + v.Describe() +
                         "; the rates of a negative power are undefined, even with "
                         "--allow-infeasible");
      }
    }
    if (!quiet) {
      std::fprintf(stderr,
                   "evaluate: WARNING: the design is infeasible (%s); recorded as "
                   "design_feasible = 0\n",
                   feasibility.Summary().c_str());
    }
  }
  // Even with --quiet: the result rests on values the file does not hold.
  if (!file.defaulted.empty()) {
    std::string keys;
    for (const std::string& key : file.defaulted) keys += " " + key;
    std::fprintf(stderr,
                 "evaluate: warning: '%s' does not set %zu scenario keys, which take their "
                 "defaults (recorded in evaluation/defaulted_scenario_keys):%s\n",
                 path.c_str(), file.defaulted.size(), keys.c_str());
  }
  if (!quiet) {
    o.progress = [](int done, int total) {
      if (done > 0) std::fprintf(stderr, "evaluate: %d / %d slots at target\n", done, total);
    };
  }
  const Evaluation ev = Evaluate(file.scenario, file.design, o);
  update.Commit(ev, o, feasibility, file.defaulted);
  if (!quiet) {
    std::fprintf(
        stderr,
        "evaluate: true ergodic EE %.2f +- %.2f bit/J (95%% CI), bound EE %.2f, exact %.2f; "
        "bounds %s (over random slots min z_u %.2f, min z_e %.2f; deterministic slots UAV %d, "
        "E %d); %.2f s\n",
        ev.ee_ergodic_bits_per_j, ev.ee_ergodic_ci95, ev.ee_bound_bits_per_j,
        ev.ee_exact_bits_per_j,
        ev.bound_holds ? (ev.audit_applicable ? "hold" : "untested") : "VIOLATED", ev.min_z_u,
        ev.min_z_e, ev.deterministic_slots_u, ev.deterministic_slots_e, ev.wall_time_s);
  }
  if (!ev.audit_applicable) {
    std::fprintf(stderr, "evaluate: bound audit not applicable: %s\n", ev.audit_note.c_str());
  }
  if (!ev.bound_holds) {
    std::fprintf(stderr,
                 "evaluate: WARNING: a Jensen bound is violated (by more than 5 standard errors, "
                 "or beyond rounding where the rate is deterministic) in %d slots: this "
                 "indicates a bug; please report it\n",
                 ev.slots_violating);
  }
  return kExitOk;
}

}  // namespace uavsec::cli
