#include <cstdio>
#include <iostream>

#include "cli.h"
#include "progress.h"
#include "uavsec/durable/files.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/io/design_file.h"
#include "uavsec/plan/planner.h"
#include "uavsec/plan/planner_options.h"
#include "uavsec/printable.h"

namespace uavsec::cli {

int PlanCommand(const std::vector<std::string>& args) {
  po::options_description options(
      "uavsec plan [--scenario FILE] [--KEY VALUE ...] --algorithm A --out design.h5");
  options.add_options()("help,h", "print this help")(
      "scenario", po::value<std::string>()->default_value(""),
      "scenario file (INI); default: built-in paper scenario")(
      "algorithm", po::value<std::string>(), AlgorithmNameList().c_str())(
      "out", po::value<std::string>(), "design file to write (HDF5)");
  AddOptionFlags(options, kPlannerKeys);
  AddOptionFlags(options, kProgressKeys);
  AddScenarioOptions(options);
  po::variables_map vm;
  if (!ParseCommand(args, options, std::vector<Argument>{}, &vm)) return kExitOk;
  if (!vm.count("algorithm")) throw InputError("missing --algorithm (" + AlgorithmNameList() + ")");
  if (!vm.count("out")) throw InputError("missing --out FILE");
  const Algorithm algorithm = ParseAlgorithm(vm["algorithm"].as<std::string>());
  const Scenario s = ResolveScenario(vm["scenario"].as<std::string>(), vm);
  if (!vm["scenario"].as<std::string>().empty()) {
    durable::CheckOutputOutsideInputs("--out", vm["out"].as<std::string>(),
                                      {vm["scenario"].as<std::string>()});
  }
  durable::CheckWritableDestination(vm["out"].as<std::string>());

  PlannerOptions planner;
  ApplyOptionFlags(vm, kPlannerKeys, &planner);
  ProgressOptions progress_options;
  ApplyOptionFlags(vm, kProgressKeys, &progress_options);
  const bool quiet = progress_options.quiet;
  ProgressReporter reporter = ProgressReporter::ForStderr(progress_options.interval_s);
  if (!quiet) planner.progress = PlanProgressCallback(&reporter);
  const PlanResult result = Plan(s, algorithm, planner);
  reporter.Finish();
  WriteDesignFile(vm["out"].as<std::string>(), s, AlgorithmName(algorithm), result);
  if (!quiet) {
    const PlanSummary& summary = result.summary;
    const double ee = summary.ee_history_bits_per_j.back();
    std::fprintf(stderr,
                 "plan: %s T=%g s: EE %.2f bit/J after %d iterations (%s) in %.2f s -> %s\n",
                 AlgorithmName(algorithm).c_str(), s.duration_s, ee, summary.iterations,
                 TerminationName(summary.termination).c_str(), summary.solve_time_s,
                 text::Printable(vm["out"].as<std::string>()).c_str());
    std::fprintf(stderr, "plan: termination: %s\n", summary.termination_message.c_str());
    if (summary.eve_disc) {
      const EveDiscReport& e = *summary.eve_disc;
      std::fprintf(stderr,
                   "plan: E within %g m of (%g, %g) m: guaranteed worst-case bound EE %.2f bit/J; "
                   "dense search: %.2f bit/J at (%.1f, %.1f) m; %.2f bit/J at the nominal E\n",
                   s.eve_radius_m, s.eve_m.x(), s.eve_m.y(), e.ee_bound_worst_bits_per_j,
                   e.ee_bound_at_worst_bits_per_j, e.worst_m.x(), e.worst_m.y(),
                   BoundEnergyEfficiency(s, result.design));
    }
    if (summary.starts.size() > 1) {
      const StartRecord& winner = summary.Winner();
      std::fprintf(stderr,
                   "plan: kept start %s (%s) of %zu; best own start %.2f bit/J, best benchmark "
                   "start %.2f bit/J\n",
                   winner.name.c_str(), StartKindName(winner.kind).c_str(), summary.starts.size(),
                   summary.BestStartEe(StartKind::kOwn),
                   summary.BestStartEe(StartKind::kBenchmark));
    }
  }
  return kExitOk;
}

}  // namespace uavsec::cli
