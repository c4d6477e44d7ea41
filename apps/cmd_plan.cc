#include <cstdio>
#include <iostream>

#include "cli.h"
#include "uavsec/error.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/hdf5_interface.h"
#include "uavsec/plan/planner.h"
#include "uavsec/plan/planner_options.h"

namespace uavsec::cli {

int PlanCommand(const std::vector<std::string>& args) {
  po::options_description options(
      "uavsec plan [--scenario FILE] [--KEY VALUE ...] --algorithm A --out design.h5");
  options.add_options()("help,h", "print this help")(
      "scenario", po::value<std::string>()->default_value(""),
      "scenario file (INI); default: built-in paper scenario")(
      "algorithm", po::value<std::string>(), AlgorithmNameList().c_str())(
      "out", po::value<std::string>(), "design file to write (HDF5)")("quiet,q",
                                                                      "no progress on stderr");
  AddOptionFlags(options, kPlannerKeys);
  AddScenarioOptions(options);
  po::variables_map vm;
  if (!ParseCommand(args, options, {}, &vm)) return kExitOk;
  if (!vm.count("algorithm")) throw InputError("missing --algorithm (" + AlgorithmNameList() + ")");
  if (!vm.count("out")) throw InputError("missing --out FILE");
  const Algorithm algorithm = ParseAlgorithm(vm["algorithm"].as<std::string>());
  const Scenario s = ResolveScenario(vm["scenario"].as<std::string>(), vm);
  if (!vm["scenario"].as<std::string>().empty()) {
    h5::CheckOutputOutsideInputs("--out", vm["out"].as<std::string>(),
                                 {vm["scenario"].as<std::string>()});
  }
  h5::CheckWritableDestination(vm["out"].as<std::string>());

  PlannerOptions planner;
  ApplyOptionFlags(vm, kPlannerKeys, &planner);
  const bool quiet = vm.count("quiet") > 0;
  if (!quiet) {
    planner.progress = [](const PlannerProgress& p) {
#pragma omp critical(uavsec_progress)
      std::fprintf(stderr, "plan: start %-18s iteration %3d  EE %10.2f bit/J  %6.2f s\n",
                   p.start.c_str(), p.iteration, p.ee_bits_per_j, p.elapsed_s);
    };
  }
  const PlanResult result = Plan(s, algorithm, planner);
  WriteDesignFile(vm["out"].as<std::string>(), s, AlgorithmName(algorithm), result);
  if (!quiet) {
    const PlanSummary& summary = result.summary;
    const double ee = summary.ee_history_bits_per_j.back();
    std::fprintf(stderr,
                 "plan: %s T=%g s: EE %.2f bit/J after %d iterations (%s) in %.2f s -> %s\n",
                 AlgorithmName(algorithm).c_str(), s.duration_s, ee, summary.iterations,
                 TerminationName(summary.termination).c_str(), summary.solve_time_s,
                 vm["out"].as<std::string>().c_str());
    std::fprintf(stderr, "plan: termination: %s\n", summary.termination_message.c_str());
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
