#include <cstdio>
#include <iostream>

#include "cli.h"
#include "progress.h"
#include "uavsec/campaign/campaign.h"
#include "uavsec/campaign/results.h"
#include "uavsec/campaign/runner.h"
#include "uavsec/campaign/runner_options.h"
#include "uavsec/error.h"

namespace uavsec::cli {
namespace {

std::string Duration(double s) {
  char buffer[32];
  if (s < 120) {
    std::snprintf(buffer, sizeof buffer, "%.0f s", s);
  } else if (s < 7200) {
    std::snprintf(buffer, sizeof buffer, "%.1f min", s / 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.1f h", s / 3600);
  }
  return buffer;
}

int Run(const std::vector<std::string>& args) {
  po::options_description options("uavsec campaign run FILE --out DIR [options]");
  options.add_options()("help,h", "print this help")(
      "out", po::value<std::string>(), "campaign directory (created; re-running resumes)")(
      "resume", "resume an interrupted run (re-running the same command does the same)")(
      "shard", po::value<std::string>(),
      "run shard K/M of the job list (default: from SLURM_ARRAY_TASK_ID/COUNT, else 1/1)");
  AddOptionFlags(options, kRunKeys);
  AddOptionFlags(options, kProgressKeys);
  po::variables_map vm;
  if (!ParseCommand(args, options, {{"file", "FILE", "campaign file (INI)"}}, &vm)) return kExitOk;
  if (!vm.count("file")) throw InputError("usage: uavsec campaign run FILE --out DIR");
  const Campaign c = ReadCampaignFile(vm["file"].as<std::string>());
  RunOptions o;
  ApplyOptionFlags(vm, kRunKeys, &o);
  o.shard = vm.count("shard") ? ParseShard(vm["shard"].as<std::string>()) : ShardFromEnvironment();
  if (!o.dry_run && !vm.count("out")) throw InputError("missing --out DIR");
  ProgressOptions progress_options;
  ApplyOptionFlags(vm, kProgressKeys, &progress_options);
  const bool quiet = progress_options.quiet;
  const bool terminal = StderrIsTerminal();
  ProgressReporter reporter = ProgressReporter::ForStderr(progress_options.interval_s);
  if (!quiet && !o.dry_run) {
    o.progress = [terminal, &reporter](const RunProgress& p) {
      reporter.Update([&](double) {
        const double rate = p.elapsed_s > 0 ? p.done / p.elapsed_s : 0.0;
        const std::string eta = Duration(rate > 0 ? (p.total - p.done) / rate : 0.0);
        char line[512];
        if (terminal) {
          const int width = 30, filled = p.total ? width * p.done / p.total : width;
          std::snprintf(line, sizeof line, "[%s%s] %d/%d  %s  ETA %s",
                        std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                        p.done, p.total, p.current.c_str(), eta.c_str());
        } else {
          std::snprintf(line, sizeof line, "campaign: %d/%d jobs, last %s, %.2f jobs/min, ETA %s",
                        p.done, p.total, p.current.c_str(), 60 * rate, eta.c_str());
        }
        return std::string(line);
      });
    };
  }
  const std::string dir = vm.count("out") ? vm["out"].as<std::string>() : "";
  const RunReport r = RunCampaign(c, dir, o);
  reporter.Finish();
  for (const std::string& w : r.warnings)
    std::fprintf(stderr, "campaign: warning: %s\n", w.c_str());
  if (o.dry_run) {
    std::printf(
        "campaign '%s' (hash %s): %d points x %d replications x %zu algorithms = %d jobs; "
        "shard %d/%d runs %d of them; estimated %s on %d thread(s)\n",
        c.name.c_str(), c.Hash().c_str(), c.NumPoints(), c.replications, c.algorithms.size(),
        r.total_jobs, o.shard.index, o.shard.count, r.shard_jobs, Duration(r.estimate_s).c_str(),
        o.threads);
    return kExitOk;
  }
  if (!quiet) {
    std::fprintf(stderr,
                 "campaign '%s': shard %d/%d, %d jobs: %d run, %d already done (%d temporaries "
                 "discarded), %d failed, in %s -> %s\n",
                 c.name.c_str(), o.shard.index, o.shard.count, r.shard_jobs, r.ran, r.skipped,
                 r.discarded_temporaries, r.failed, Duration(r.wall_s).c_str(), dir.c_str());
  }
  for (const std::string& f : r.failures) std::fprintf(stderr, "campaign: failed: %s\n", f.c_str());
  return r.failed ? kExitJobsFailed : kExitOk;
}

int Merge(const std::vector<std::string>& args) {
  po::options_description options("uavsec campaign merge DIR... --out results.h5");
  options.add_options()("help,h", "print this help")(
      "out", po::value<std::string>(), "merged file (HDF5)")("quiet,q", "no report on stderr");
  po::variables_map vm;
  if (!ParseCommand(args, options,
                    {{"dirs", "DIR...", "campaign directories (of one campaign's shards)", true}},
                    &vm)) {
    return kExitOk;
  }
  if (!vm.count("dirs") || !vm.count("out"))
    throw InputError("usage: uavsec campaign merge DIR... --out FILE");
  const MergeReport r =
      MergeCampaign(vm["dirs"].as<std::vector<std::string>>(), vm["out"].as<std::string>());
  if (!vm.count("quiet")) {
    for (const std::string& note : r.notes) std::fprintf(stderr, "merge: %s\n", note.c_str());
    std::fprintf(stderr,
                 "merge: %d of %d jobs merged, %zu missing, %d duplicates, %d failed -> %s\n",
                 r.merged, r.expected, r.missing.size(), r.duplicates, r.failed,
                 vm["out"].as<std::string>().c_str());
    if (!r.missing.empty()) {
      std::string list;
      for (size_t i = 0; i < r.missing.size() && i < 20; ++i) {
        if (i) list += ' ';
        list += std::to_string(r.missing[i]);
      }
      std::fprintf(stderr, "merge: missing jobs: %s%s\n", list.c_str(),
                   r.missing.size() > 20 ? " ..." : "");
    }
  }
  return r.missing.empty() && r.failed == 0 ? kExitOk : kExitJobsFailed;
}

int Compare(const std::vector<std::string>& args) {
  po::options_description options(
      "uavsec campaign compare results.h5 [--csv FILE] [--equivalence-rel R]");
  options.add_options()("help,h", "print this help")("csv", po::value<std::string>(),
                                                     "also write the table as CSV")(
      "equivalence-rel", po::value<double>()->default_value(kDefaultEquivalenceRel),
      "practical-equivalence margin relative to the benchmark's EE (>= 0): a difference whose "
      "95% CI lies within +-R x EE is 'equivalent'; the default 1e-3 is ten times the planner's "
      "stopping threshold epsilon = 1e-4");
  po::variables_map vm;
  if (!ParseCommand(args, options, {{"file", "results.h5", "merged campaign file"}}, &vm)) {
    return kExitOk;
  }
  if (!vm.count("file")) throw InputError("usage: uavsec campaign compare results.h5");
  if (vm.count("csv")) {
    h5::CheckOutputOutsideInputs("--csv", vm["csv"].as<std::string>(),
                                 {vm["file"].as<std::string>()});
  }
  const double equivalence_rel = vm["equivalence-rel"].as<double>();
  if (!(equivalence_rel >= 0.0 && equivalence_rel < 1.0)) {
    throw InputError("--equivalence-rel = " + std::to_string(equivalence_rel) +
                     " must be in [0, 1)");
  }
  const Comparison c = CompareMergedFile(vm["file"].as<std::string>(), equivalence_rel);
  if (vm.count("csv")) h5::WriteTextFileAtomically(vm["csv"].as<std::string>(), c.Csv());
  std::cout << c.Table();
  return kExitOk;
}

}  // namespace

int CampaignCommand(const std::vector<std::string>& args) {
  const std::string usage = "usage: uavsec campaign {run|merge|compare} ... (see --help of each)";
  if (args.empty()) throw InputError(usage);
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "run") return Run(rest);
  if (args[0] == "merge") return Merge(rest);
  if (args[0] == "compare") return Compare(rest);
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << usage << "\n";
    return kExitOk;
  }
  throw InputError("unknown campaign action '" + args[0] + "'; " + usage);
}

}  // namespace uavsec::cli
