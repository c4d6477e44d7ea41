#include <algorithm>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <span>
#include <variant>

#include "cli.h"
#include "progress.h"
#include "uavsec/campaign/campaign.h"
#include "uavsec/campaign/results.h"
#include "uavsec/campaign/runner.h"
#include "uavsec/campaign/runner_options.h"
#include "uavsec/campaign/status.h"
#include "uavsec/durable/files.h"
#include "uavsec/error.h"
#include "uavsec/io/formats.h"
#include "uavsec/model/truth.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/printable.h"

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
    std::fprintf(stderr, "campaign: warning: %s\n", text::Printable(w).c_str());
  if (o.dry_run) {
    // Without truth models the line is as it always was.
    const std::string points = c.HasTruth()
                                   ? std::to_string(c.NumScenarioPoints()) +
                                         " scenario points (each planned "
                                         "once) x " +
                                         std::to_string(c.NumTruthModels()) + " truth models"
                                   : std::to_string(c.NumPoints()) + " points";
    // Without [designs] the line is as it always was.
    const std::string designs =
        std::to_string(c.algorithms.size()) + " algorithms" +
        (c.external_designs.empty()
             ? ""
             : " + " + std::to_string(c.external_designs.size()) + " external designs");
    std::printf(
        "campaign '%s' (hash %s): %s x %d replications x %s = %d jobs; "
        "shard %d/%d runs %d of them; estimated %s on %d thread(s)\n",
        c.name.c_str(), c.Hash().c_str(), points.c_str(), c.replications, designs.c_str(),
        r.total_jobs, o.shard.index, o.shard.count, r.shard_jobs, Duration(r.estimate_s).c_str(),
        o.threads);
    return kExitOk;
  }
  if (!quiet) {
    std::fprintf(stderr,
                 "campaign '%s': shard %d/%d, %d jobs: %d run, %d already done (%d temporaries "
                 "discarded), %d failed, in %s -> %s\n",
                 c.name.c_str(), o.shard.index, o.shard.count, r.shard_jobs, r.ran, r.skipped,
                 r.discarded_temporaries, r.failed, Duration(r.wall_s).c_str(),
                 text::Printable(dir).c_str());
  }
  for (const std::string& f : r.failures) {
    std::fprintf(stderr, "campaign: failed: %s\n", text::Printable(f).c_str());
  }
  return r.failed ? kExitJobsFailed : kExitOk;
}

int Merge(const std::vector<std::string>& args) {
  po::options_description options("uavsec campaign merge DIR... --out results.h5");
  options.add_options()("help,h", "print this help")("out", po::value<std::string>(),
                                                     "merged file (HDF5)")(
      "quiet,q", "no report on stderr (warnings are still printed)");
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
  for (const std::string& w : r.warnings) {
    std::fprintf(stderr, "merge: warning: %s\n", text::Printable(w).c_str());
  }
  if (!vm.count("quiet")) {
    for (const std::string& note : r.notes) {
      std::fprintf(stderr, "merge: %s\n", text::Printable(note).c_str());
    }
    std::fprintf(stderr,
                 "merge: %d of %d jobs merged, %zu missing, %d duplicates, %d failed -> %s\n",
                 r.merged, r.expected, r.missing.size(), r.duplicates, r.failed,
                 text::Printable(vm["out"].as<std::string>()).c_str());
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

nlohmann::ordered_json CellJson(const format::Cell& cell) {
  // NaN (e.g. a gain without benchmark secrecy) is written as null.
  return std::visit([](const auto& v) { return nlohmann::ordered_json(v); }, cell);
}

// Every column of `row` that is an object of the file, in the CSV's order (a sweep value: the
// key's name, null for a truth key the model leaves absent).
template <class Row>
nlohmann::ordered_json RowJson(std::span<const format::Column<Row>> columns, const Row& row,
                               const std::vector<std::string>& sweep_keys) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const format::Column<Row>* c : format::CsvOrder(columns)) {
    if (!c->in_file) continue;
    if constexpr (requires { row.sweep; }) {
      if (!c->get) {
        for (size_t k = 0; k < sweep_keys.size(); ++k) out[sweep_keys[k]] = row.sweep[k];
        continue;
      }
    }
    out[std::string(format::Leaf(c->entry.name))] = CellJson(c->get(row));
  }
  return out;
}

// One JSON object of the columns of a record (the JSON key: `json`, else `name` without
// `strip`).
template <class Row>
nlohmann::ordered_json RecordJson(std::span<const format::Column<Row>> columns, const Row& row) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const format::Column<Row>& c : columns) {
    const std::string_view name = format::Leaf(c.entry.name);
    out[std::string(c.json.empty() ? name : c.json)] = CellJson(c.get(row));
  }
  return out;
}

// The bound audit, each row named without the attribute's `audit_` prefix (or by its `json`).
nlohmann::ordered_json AuditJson(const AuditSummary& audit) {
  constexpr std::string_view kPrefix = "audit_";
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (size_t i = 0; i < format::kAuditAttributes.size(); ++i) {
    const format::AuditColumn& row = format::kAuditAttributes[i];
    std::string_view name = format::Leaf(row.entry.name);
    if (name.starts_with(kPrefix)) name.remove_prefix(kPrefix.size());
    out[std::string(row.json.empty() ? name : row.json)] = CellJson(format::AuditCell(audit, i));
  }
  return out;
}

// The comparison as one JSON object: the CSV's columns per row, with their units (grouped by
// unit, in the order the units first appear).
nlohmann::ordered_json ComparisonJson(const Comparison& c) {
  using nlohmann::ordered_json;
  ordered_json units = ordered_json::object();
  for (const std::string& k : c.sweep_keys) units[k] = std::string(SweepKeyUnit(k));
  const auto columns = format::CsvOrder(format::kComparisonColumns);
  std::vector<std::string_view> seen;
  for (const format::Column<ComparisonRow>* unit : columns) {
    const std::string_view u = unit->entry.units;
    if (!unit->in_file || !unit->get || u.empty() || std::ranges::count(seen, u)) continue;
    seen.push_back(u);
    for (const format::Column<ComparisonRow>* column : columns) {
      if (column->in_file && column->get && column->entry.units == u) {
        units[std::string(format::Leaf(column->entry.name))] = std::string(u);
      }
    }
  }
  ordered_json rows = ordered_json::array();
  for (const ComparisonRow& r : c.rows) {
    rows.push_back(RowJson(format::kComparisonColumns, r, c.sweep_keys));
  }
  ordered_json findings = ordered_json::array();
  for (const TruthFindings& f : c.findings) {
    findings.push_back(RecordJson(format::kTruthFindingsColumns, f));
  }
  ordered_json out = {{"format", "uavsec-comparison"},
                      {"format_version", 1},
                      {"sweep_keys", c.sweep_keys},
                      {std::string(format::kEquivalenceRel.name), c.equivalence_rel},
                      {"units", units},
                      {"rows", rows},
                      {"audit", AuditJson(c.audit)},
                      {std::string(format::kJobsNotCompared.name), c.jobs_not_compared}};
  // Only with truth models: a campaign without them prints what it printed before.
  if (c.truth_models)
    out[std::string(format::kTruthFindingsGroup.name)] = findings;  // [] if --where kept none
  return out;
}

int Compare(const std::vector<std::string>& args) {
  po::options_description options(
      "uavsec campaign compare results.h5 [--json | --summary] [--csv FILE|-] [--where "
      "KEY=VALUE]... [--equivalence-rel R]");
  options.add_options()("help,h", "print this help")(
      "csv", po::value<std::string>(), "also write the table as CSV ('-': to stdout, instead)")(
      "json", "print the comparison as JSON (the CSV's columns, with units) instead of the table")(
      "summary", "print one line per scenario point and reference instead of the table")(
      "where", po::value<std::vector<std::string>>()->composing(),
      "keep the rows with KEY=VALUE (repeatable): KEY a sweep key or 'algorithm'")(
      "equivalence-rel", po::value<double>()->default_value(kDefaultEquivalenceRel),
      "practical-equivalence margin relative to the benchmark's EE (>= 0): a difference whose "
      "95% CI lies within +-R x EE is 'equivalent'; the default 1e-3 is ten times the planner's "
      "stopping threshold epsilon = 1e-4");
  po::variables_map vm;
  if (!ParseCommand(args, options, {{"file", "results.h5", "merged campaign file"}}, &vm)) {
    return kExitOk;
  }
  if (!vm.count("file")) throw InputError("usage: uavsec campaign compare results.h5");
  const bool json = vm.count("json") > 0, summary = vm.count("summary") > 0;
  const bool csv_stdout = vm.count("csv") && vm["csv"].as<std::string>() == "-";
  if (json + summary + csv_stdout > 1) {
    throw InputError("--json, --summary and --csv - each print to stdout: give one of them");
  }
  if (vm.count("csv") && !csv_stdout) {
    durable::CheckOutputOutsideInputs("--csv", vm["csv"].as<std::string>(),
                                      {vm["file"].as<std::string>()});
  }
  const double equivalence_rel = vm["equivalence-rel"].as<double>();
  if (!(equivalence_rel >= 0.0 && equivalence_rel < 1.0)) {
    throw InputError("--equivalence-rel = " + std::to_string(equivalence_rel) +
                     " must be in [0, 1)");
  }
  const Comparison c = SelectRows(
      CompareMergedFile(vm["file"].as<std::string>(), equivalence_rel),
      vm.count("where") ? vm["where"].as<std::vector<std::string>>() : std::vector<std::string>{});
  // An empty table is not a comparison: say what pairs would have been compared.
  if (c.rows.empty()) {
    std::string pairs;
    for (const AlgorithmInfo& a : Algorithms()) {
      if (a.compared_with.empty()) continue;
      std::string with;
      for (Algorithm b : a.compared_with) with += (with.empty() ? "" : ", ") + AlgorithmName(b);
      pairs += (pairs.empty() ? "" : "; ") + a.name + " with " + with;
    }
    throw InputError("'" + vm["file"].as<std::string>() +
                     "' has nothing to compare: no scenario point has evaluated jobs of a "
                     "reference and a benchmark it is compared with (" +
                     pairs + ")");
  }
  if (vm.count("csv") && !csv_stdout) {
    durable::WriteTextFileAtomically(vm["csv"].as<std::string>(), c.Csv());
  }
  if (json) {
    std::cout << JsonText(ComparisonJson(c), 2) << "\n";
  } else if (summary) {
    std::cout << c.Summary();
  } else if (csv_stdout) {
    std::cout << c.Csv();
  } else {
    std::cout << c.Table();
  }
  return kExitOk;
}

std::string ShardLine(const ShardStatus& s) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "%d jobs: %d done, %d failed, %d damaged, %d in flight, %d abandoned, %d missing",
                s.jobs, s.done, s.failed, s.damaged, s.in_flight, s.abandoned, s.missing);
  std::string line = buffer;
  if (s.eta_s == 0 && s.damaged > 0) {
    line += "; nothing left to run, but merge and --resume refuse the damaged jobs";
  } else if (s.eta_s == 0) {
    line += "; finished";
  } else if (s.eta_s > 0) {
    line += "; ETA " + Duration(s.eta_s) + " at its pace so far";
  } else {
    line += "; ETA unknown (no job published yet)";
  }
  if (!s.running.empty()) line += "; running: " + text::Printable(s.running);
  return line;
}

nlohmann::ordered_json ShardJson(const ShardStatus& s) {
  nlohmann::ordered_json j = {
      {"shard", std::to_string(s.shard.index) + "/" + std::to_string(s.shard.count)},
      {"jobs", s.jobs},
      {"done", s.done},
      {"failed", s.failed},
      {"damaged", s.damaged},
      {"in_flight", s.in_flight},
      {"abandoned", s.abandoned},
      {"missing", s.missing},
      {"busy_s", s.busy_s}};
  j["eta_s"] = s.eta_s >= 0 ? nlohmann::ordered_json(s.eta_s) : nlohmann::ordered_json();
  j["running"] = s.running.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(s.running);
  return j;
}

int Status(const std::vector<std::string>& args) {
  po::options_description options("uavsec campaign status DIR [--json]");
  options.add_options()("help,h", "print this help")("json", "print the status as JSON");
  po::variables_map vm;
  if (!ParseCommand(args, options, {{"dir", "DIR", "campaign directory (only read)"}}, &vm)) {
    return kExitOk;
  }
  if (!vm.count("dir")) throw InputError("usage: uavsec campaign status DIR [--json]");
  const CampaignStatus s = ReadCampaignStatus(vm["dir"].as<std::string>());
  if (vm.count("json")) {
    nlohmann::ordered_json j = {{"format", "uavsec-campaign-status"},
                                {"format_version", 1},
                                {"dir", s.dir},
                                {"name", s.name},
                                {"hash", s.hash},
                                {"n_jobs", s.n_jobs},
                                {"total", ShardJson(s.total)},
                                {"shards", nlohmann::ordered_json::array()},
                                {"jobs_not_done", nlohmann::ordered_json::array()},
                                {"abandoned_temporaries", s.abandoned_temporaries}};
    for (const ShardStatus& shard : s.shards) j["shards"].push_back(ShardJson(shard));
    for (const JobState& job : s.not_done) {
      nlohmann::ordered_json row = {{"id", job.id},
                                    {"algorithm", job.algorithm},
                                    {"state", job.state},
                                    {"reason", job.reason}};
      row["pid"] = job.pid ? nlohmann::ordered_json(job.pid) : nlohmann::ordered_json();
      j["jobs_not_done"].push_back(row);
    }
    std::cout << JsonText(std::move(j), 2) << "\n";
    return kExitOk;
  }
  std::printf("campaign '%s' (hash %s) in %s: %s\n", text::Printable(s.name).c_str(),
              text::Printable(s.hash).c_str(), text::Printable(s.dir).c_str(),
              ShardLine(s.total).c_str());
  if (s.shards.size() > 1 || !s.shards.front().running.empty()) {
    for (const ShardStatus& shard : s.shards) {
      std::printf("  shard %d/%d: %s\n", shard.shard.index, shard.shard.count,
                  ShardLine(shard).c_str());
    }
  }
  // Missing jobs as one list; every other job not done on a line of its own (the first 50).
  std::string missing;
  int n_missing = 0, n_listed = 0, n_unlisted = 0;
  for (const JobState& job : s.not_done) {
    if (job.state == "missing") {
      if (++n_missing <= 20) missing.append(" ").append(std::to_string(job.id));
      continue;
    }
    if (++n_listed > 50) {
      ++n_unlisted;
      continue;
    }
    std::string line = "  ";
    line.append(job.state == "in_flight" ? "in flight" : job.state)
        .append(": job ")
        .append(std::to_string(job.id))
        .append(" ");
    line.append(text::Printable(job.algorithm));
    if (job.pid) line.append(", process ").append(std::to_string(job.pid));
    if (!job.reason.empty()) line.append(": ").append(text::Printable(job.reason));
    std::printf("%s\n", line.c_str());
  }
  if (n_unlisted) std::printf("  ... %d more (see --json)\n", n_unlisted);
  if (n_missing) std::printf("  missing:%s%s\n", missing.c_str(), n_missing > 20 ? " ..." : "");
  if (s.abandoned_temporaries) {
    std::printf("  %d temporaries of dead processes: a resumed run discards them\n",
                s.abandoned_temporaries);
  }
  return kExitOk;
}

}  // namespace

int CampaignCommand(const std::vector<std::string>& args) {
  const std::string usage =
      "usage: uavsec campaign {run|status|merge|compare} ... (see --help of each)";
  if (args.empty()) throw InputError(usage);
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "run") return Run(rest);
  if (args[0] == "status") return Status(rest);
  if (args[0] == "merge") return Merge(rest);
  if (args[0] == "compare") return Compare(rest);
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << usage << "\n";
    return kExitOk;
  }
  throw InputError("unknown campaign action '" + args[0] + "'; " + usage);
}

}  // namespace uavsec::cli
