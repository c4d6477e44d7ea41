#include "uavsec/campaign/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "uavsec/campaign/merge.h"
#include "uavsec/error.h"
#include "uavsec/h5/verify.h"
#include "uavsec/io/formats.h"
#include "uavsec/model/scenario.h"
#include "uavsec/model/truth.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/sample/statistics.h"
#include "uavsec/text.h"

namespace uavsec {
namespace {

// Fills the row's reference_winning_start and reference_own_over_best from the reference's jobs at
// `point` (every replication).
void DescribeWinningStarts(
    const std::map<std::tuple<int, int, std::string>, const JobRecord*>& by_key, int point,
    const std::string& reference, ComparisonRow* row) {
  for (const auto& [key, job] : by_key) {
    if (std::get<0>(key) != point || std::get<2>(key) != reference) continue;
    if (job->winning_start_kind.empty()) continue;
    if (row->reference_winning_start.empty()) {
      row->reference_winning_start = job->winning_start_kind;
    } else if (row->reference_winning_start != job->winning_start_kind) {
      row->reference_winning_start = "mixed";
    }
    if (!(row->reference_own_over_best <= job->own_start_over_best)) {
      row->reference_own_over_best = job->own_start_over_best;
    }
  }
}

std::span<const double> Span(const Eigen::VectorXd& v) {
  return {v.data(), static_cast<size_t>(v.size())};
}

// The paired standard error of x - y from their batch means, when both designs share one batch
// layout; nullopt otherwise. Campaign jobs of one point and replication share seed and stream
// (common random numbers), and the layout follows from the sample count.
std::optional<BatchMeansEstimate> PairedBatchMeans(const JobRecord& x, const JobRecord& y) {
  return uavsec::PairedBatchMeans(Span(x.ee_batches), Span(x.batch_samples), Span(y.ee_batches),
                                  Span(y.batch_samples));
}

// One replication's pair of known-E designs: their EEs, stderrs and paired batch means of the
// difference and of the gain.
PairedReplication Pair(const JobRecord& x, const JobRecord& y) {
  return {.x = x.ee_ergodic,
          .x_stderr = x.ee_ergodic_stderr,
          .y = y.ee_ergodic,
          .y_stderr = y.ee_ergodic_stderr,
          .paired = PairedBatchMeans(x, y),
          .x_dof = x.ee_ergodic_dof,
          .y_dof = y.ee_ergodic_dof,
          .paired_gain = PairedBatchGain(Span(x.ee_batches), Span(x.batch_samples),
                                         Span(y.ee_batches), Span(y.batch_samples))};
}

// Under an uncertain E (truth_eve_radius_m > 0) the pairs of one replication are E's drawn
// positions: jobs `x` and `y` of one scenario point, truth model and replication draw the same
// positions (DrawEvePosition depends on the seed, the stream = the scenario point, the truth and
// the nominal position, never on the design) and, at each, the same fading (common random
// numbers), so EE_x(w) - EE_y(w) pairs position by position. The EEs are exact (no Monte Carlo
// error); in older files, whose EEs were drawn, the error the positions share is that at E's
// nominal position (PositionsDifference). A FileError when the jobs' positions differ (the
// pairing would be void: jobs of another campaign or edited files).
PositionReplication PositionPairs(const JobRecord& x, const JobRecord& y) {
  const auto where = [&] {
    return "jobs " + std::to_string(x.id) + " (" + x.algorithm + ") and " + std::to_string(y.id) +
           " (" + y.algorithm + ") of point " + std::to_string(x.point) + ", replication " +
           std::to_string(x.replication);
  };
  if (!x.eve_uncertain || !y.eve_uncertain) {
    throw FileError(where() +
                    " do not both hold E's position draws (evaluation/eve_ee_bits_per_j)"
                    ": they were evaluated under different truth models");
  }
  if (x.eve_ee.size() < 2 || x.eve_x_m.size() != x.eve_ee.size() ||
      x.eve_y_m.size() != x.eve_ee.size() || y.eve_x_m.size() != x.eve_x_m.size() ||
      y.eve_y_m.size() != x.eve_y_m.size() || y.eve_ee.size() != x.eve_ee.size() ||
      x.eve_x_m != y.eve_x_m || x.eve_y_m != y.eve_y_m) {
    throw FileError(where() + " drew E's positions differently (evaluation/eve_x_m, eve_y_m): " +
                    "common random numbers are broken and the EEs over E's positions cannot be "
                    "paired");
  }
  const bool drawn = x.eve_ee_shared_stderr > 0.0 || y.eve_ee_shared_stderr > 0.0;
  return {.x = Span(x.eve_ee),
          .y = Span(y.eve_ee),
          .x_stderr = x.eve_ee_shared_stderr,
          .y_stderr = y.eve_ee_shared_stderr,
          .paired = drawn ? PairedBatchMeans(x, y) : std::nullopt,
          .x_dof = x.ee_ergodic_dof,
          .y_dof = y.ee_ergodic_dof};
}

}  // namespace

std::vector<std::string> ReferenceAlgorithms() {
  std::vector<std::string> out;
  for (const AlgorithmInfo& a : Algorithms()) {
    if (a.role == ComparisonRole::kReference) out.push_back(a.name);
  }
  return out;
}

bool IsComparedPair(const std::string& reference, const std::string& benchmark) {
  const auto& registry = Algorithms();
  // A name the registry does not hold is an imported design's label (the job checks allow no
  // other).
  const bool imported = std::none_of(registry.begin(), registry.end(),
                                     [&](const AlgorithmInfo& a) { return a.name == benchmark; });
  for (const AlgorithmInfo& a : registry) {
    if (a.name != reference) continue;
    if (imported) return a.compared_with_imported;
    return std::any_of(a.compared_with.begin(), a.compared_with.end(),
                       [&](Algorithm b) { return AlgorithmName(b) == benchmark; });
  }
  return false;
}

namespace {

// The audit's findings per truth model over the evaluated jobs under one (in job order).
std::vector<TruthFindings> FindingsPerTruthModel(const std::vector<JobRecord>& jobs) {
  std::vector<TruthFindings> findings;
  for (const JobRecord& j : jobs) {
    // Failed jobs are in no row: nor in the findings.
    if (j.status != "ok" || !j.evaluated || !j.IsTruthModel()) continue;
    auto f = std::find_if(findings.begin(), findings.end(),
                          [&](const TruthFindings& x) { return x.truth_model == j.truth_model; });
    if (f == findings.end()) {
      findings.push_back({.truth_model = j.truth_model, .eve_uncertain = j.eve_uncertain});
      f = findings.end() - 1;
      f->max_ee_bound_excess = -std::numeric_limits<double>::infinity();
    }
    ++f->designs;
    f->slots += j.slots;
    f->finding_slots_u += j.finding_slots_u;
    f->finding_slots_e += j.finding_slots_e;
    f->mean_ee_bound_excess += j.ee_bound_excess;
    f->max_ee_bound_excess = std::max(f->max_ee_bound_excess, j.ee_bound_excess);
    f->positions += static_cast<int>(j.eve_ee.size());
    int below = 0;
    for (double ee : j.eve_ee) below += j.ee_bound - ee > kAuditSigmas * j.eve_ee_shared_stderr;
    f->positions_below_bound += below;
    f->designs_with_findings += j.finding_slots_u + j.finding_slots_e + below > 0;
  }
  for (TruthFindings& f : findings) f.mean_ee_bound_excess /= f.designs;
  return findings;
}

// The bound audit over the jobs evaluated under the paper's model: each row of its table
// combines the values of those designs as the row declares.
AuditSummary AuditPaperDesigns(const std::vector<JobRecord>& jobs) {
  const auto rows = format::kAuditAttributes;
  AuditSummary a;
  for (const format::AuditColumn& row : rows) {
    a.values.push_back(row.over == format::Over::kMin ? std::numeric_limits<double>::infinity()
                                                      : 0.0);
  }
  int designs = 0;
  for (const JobRecord& j : jobs) {
    // Under a truth model a failing bound is a finding (above), not a bug.
    if (!j.evaluated || j.IsTruthModel()) continue;
    ++designs;
    for (size_t i = 0; i < rows.size(); ++i) {
      const double value = rows[i].of(j);
      double& total = a.values[i];
      switch (rows[i].over) {
        case format::Over::kSum:
          total += value;
          break;
        case format::Over::kMin:
          total = std::min(total, value);
          break;
        case format::Over::kMax:
          total = std::max(total, value);
          break;
      }
    }
  }
  for (size_t i = 0; i < rows.size() && designs == 0; ++i) {
    // No paper-model design: the extremes are undefined, not 0.
    if (rows[i].over != format::Over::kSum) a.values[i] = std::numeric_limits<double>::quiet_NaN();
  }
  return a;
}

}  // namespace

Comparison CompareJobs(const std::vector<JobRecord>& jobs,
                       const std::vector<std::string>& sweep_keys, double equivalence_rel) {
  if (!(equivalence_rel >= 0.0 && std::isfinite(equivalence_rel))) {
    throw InputError("equivalence margin = " + std::to_string(equivalence_rel) +
                     " must be a finite value >= 0 (relative to the benchmark's EE)");
  }
  Comparison c;
  c.sweep_keys = sweep_keys;
  c.equivalence_rel = equivalence_rel;
  std::map<std::tuple<int, int, std::string>, const JobRecord*> by_key;
  std::map<int, std::set<int>> replications_of;  // point -> replications with an evaluated job
  std::vector<std::string> algorithms;
  for (const JobRecord& j : jobs) {
    if (j.status != "ok" || !j.evaluated) {
      c.jobs_not_compared.push_back(j.id);
      continue;
    }
    by_key[{j.point, j.replication, j.algorithm}] = &j;
    replications_of[j.point].insert(j.replication);
    if (std::find(algorithms.begin(), algorithms.end(), j.algorithm) == algorithms.end()) {
      algorithms.push_back(j.algorithm);
    }
  }
  c.findings = FindingsPerTruthModel(jobs);
  c.truth_models = !c.findings.empty();
  c.audit = AuditPaperDesigns(jobs);
  for (const std::string& reference : ReferenceAlgorithms()) {
    if (std::find(algorithms.begin(), algorithms.end(), reference) == algorithms.end()) continue;
    for (const auto& [point, replications] : replications_of) {
      for (const std::string& benchmark : algorithms) {
        if (!IsComparedPair(reference, benchmark)) continue;
        std::vector<PairedReplication> pairs;
        std::vector<PositionReplication> positions;  // under an uncertain E
        const JobRecord* any = nullptr;
        for (int r : replications) {
          const auto a = by_key.find({point, r, reference});
          const auto b = by_key.find({point, r, benchmark});
          if (a == by_key.end() || b == by_key.end()) continue;
          any = a->second;
          const JobRecord &x = *a->second, &y = *b->second;
          if (x.eve_uncertain || y.eve_uncertain) {
            positions.push_back(PositionPairs(x, y));
            continue;
          }
          pairs.push_back(Pair(x, y));
        }
        if (!any) continue;
        if (!positions.empty() && !pairs.empty()) {
          throw FileError("point " + std::to_string(point) + ": " + reference + " and " +
                          benchmark + " jobs mix known and uncertain eavesdroppers");
        }
        const PairedInterval p =
            positions.empty() ? PairedDifference(pairs) : PositionsDifference(positions);
        ComparisonRow row;
        row.point = point;
        row.sweep = any->sweep;
        row.truth_model = any->truth_model;
        row.reference = reference;
        row.benchmark = benchmark;
        row.ee_reference = p.x, row.ee_reference_ci = p.x_ci;
        row.ee_benchmark = p.y, row.ee_benchmark_ci = p.y_ci;
        row.diff = p.diff, row.diff_ci = p.diff_ci;
        row.diff_dof = p.dof;
        row.replications = p.replications;
        row.diff_method = PairedMethodName(p.method);
        row.ee_reference_sd_seeds = p.sd_x;
        row.ee_benchmark_sd_seeds = p.sd_y;
        // The delta method with the pairing's covariance: the benchmark's EE is uncertain too.
        // Relative to a benchmark with no secrecy at all a gain is undefined (NaN), not 0.
        row.gain_rel = p.gain_rel, row.gain_rel_ci = p.gain_rel_ci;
        // The verdicts are on the difference and its CI (the margin is in bit/J), not on the gain.
        // A difference below 1e-9 of the EE is rounding between (nearly) identical designs.
        row.significant = Significant(row.diff, row.diff_ci, 1e-9 * std::abs(row.ee_benchmark));
        row.equivalence_rel = equivalence_rel;
        row.margin = equivalence_rel * std::abs(row.ee_benchmark);
        row.verdict = VerdictName(Classify(row.diff, row.diff_ci, row.margin));
        DescribeWinningStarts(by_key, point, reference, &row);
        c.rows.push_back(row);
      }
    }
  }
  return c;
}

namespace {

// The campaign a merged file holds, from its own record of it (campaign_identity), refused when
// the file's hash or sweep keys contradict it.
CampaignIdentity MergedIdentity(const h5::Object& root) {
  const std::string where = "'" + root.path() + "'";
  CampaignIdentity identity = ParseCampaignIdentity(
      h5::ReadStringAttribute(root, "campaign_identity"), where + " (campaign_identity)");
  if (h5::ReadStringAttribute(root, "campaign_hash") != identity.hash ||
      h5::ReadStringDataset(root, "sweep_keys") != identity.sweep_keys) {
    throw FileError(where + " is damaged or edited: its campaign_hash or sweep_keys are not " +
                    "those of its campaign_identity");
  }
  return identity;
}

// The merged jobs and the missing ones are the campaign's jobs, each once, as the file's counts
// say: a job deleted from a merged file would silently leave the comparison.
void CheckJobCounts(const h5::Object& root, const std::vector<std::string>& names,
                    const CampaignIdentity& identity) {
  const std::vector<std::int64_t> missing = h5::ReadIntDataset(root, "missing_jobs");
  std::set<std::int64_t> ids(missing.begin(), missing.end());
  for (const std::string& name : names) {
    if (const std::optional<int> id = text::JobIdOf(name, "")) ids.insert(*id);
  }
  const auto n_jobs = static_cast<std::int64_t>(identity.n_jobs);
  if (h5::ReadIntAttribute(root, "n_merged") != static_cast<std::int64_t>(names.size()) ||
      h5::ReadIntAttribute(root, "n_missing") != static_cast<std::int64_t>(missing.size()) ||
      static_cast<std::int64_t>(ids.size()) != n_jobs ||
      static_cast<std::int64_t>(names.size() + missing.size()) != n_jobs ||
      (!ids.empty() && (*ids.begin() != 0 || *ids.rbegin() != n_jobs - 1))) {
    throw FileError("'" + root.path() + "' is damaged or edited: its " +
                    std::to_string(names.size()) + " jobs and " + std::to_string(missing.size()) +
                    " missing_jobs are not the campaign's " + std::to_string(n_jobs) +
                    " jobs as n_merged and n_missing count them");
  }
}

}  // namespace

Comparison CompareMergedFile(const std::string& path, double equivalence_rel) {
  const h5::Object root = h5::OpenFile(path, false);
  h5::VerifyContents(root);
  if (!h5::HasAttribute(root, "format") ||
      h5::ReadStringAttribute(root, "format") != kCampaignFormat) {
    throw FileError("'" + path + "' is not a merged uavsec campaign file (uavsec campaign merge)");
  }
  format::RequireKnownFormatVersion(root);
  const CampaignIdentity identity = MergedIdentity(root);
  const h5::Object jobs = h5::OpenGroup(root, "jobs");
  const std::vector<std::string> names = h5::ListChildren(jobs);
  CheckJobCounts(root, names, identity);
  std::vector<JobRecord> records;
  for (const std::string& name : names) {
    const h5::Object job = h5::OpenGroup(jobs, name);
    // Checked as merge checks a job file: an edit through HDF5 keeps the checksums.
    CheckCampaignJob(job, "job '" + job.path() + "'", identity, name);
    records.push_back(ReadJobRecord(job, identity.sweep_keys));
  }
  return CompareJobs(records, identity.sweep_keys, equivalence_rel);
}

Comparison SelectRows(const Comparison& c, const std::vector<std::string>& where) {
  Comparison out = c;
  for (const std::string& term : where) {
    const auto eq = term.find('=');
    std::string allowed = "algorithm";
    for (const std::string& k : c.sweep_keys) allowed += ", " + k;
    if (eq == std::string::npos || eq == 0 || eq + 1 == term.size()) {
      throw InputError("--where = '" + term + "' must be KEY=VALUE with KEY one of " + allowed);
    }
    const std::string key = term.substr(0, eq), value = term.substr(eq + 1);
    std::vector<ComparisonRow> kept;
    std::set<std::string> values;  // the key's values in the whole comparison, for the message
    if (key == "algorithm") {
      for (const ComparisonRow& r : c.rows) {
        values.insert(r.reference);
        values.insert(r.benchmark);
      }
      for (const ComparisonRow& r : out.rows) {
        if (r.reference == value || r.benchmark == value) kept.push_back(r);
      }
    } else {
      const auto k = std::find(c.sweep_keys.begin(), c.sweep_keys.end(), key);
      if (k == c.sweep_keys.end()) {
        throw InputError("--where key '" + key + "' is not one of " + allowed);
      }
      const size_t index = static_cast<size_t>(k - c.sweep_keys.begin());
      char* end = nullptr;
      const bool paper = IsTruthKey(key) && IsPaperWord(FindTruthKey(key), value);
      const double v = paper ? 0.0 : std::strtod(value.c_str(), &end);
      if (!paper && (*end != '\0' || !std::isfinite(v))) {
        throw InputError("--where " + key + " = '" + value + "' must be a number" +
                         (IsTruthKey(key) ? " or " + PaperWordsText(FindTruthKey(key)) : ""));
      }
      for (const ComparisonRow& r : c.rows) {
        char text[32];
        std::snprintf(text, sizeof text, "%.10g", r.sweep[index]);
        values.insert(std::isnan(r.sweep[index]) ? "paper" : text);
      }
      for (const ComparisonRow& r : out.rows) {
        const bool match = paper
                               ? std::isnan(r.sweep[index])
                               : std::abs(r.sweep[index] - v) <= 1e-9 * std::max(1.0, std::abs(v));
        if (match) kept.push_back(r);
      }
    }
    if (kept.empty()) {
      std::string list;
      for (const std::string& x : values) list += (list.empty() ? "" : ", ") + x;
      const bool narrowed = out.rows.size() != c.rows.size();
      throw InputError("--where " + key + " = " + value + " matches no row" +
                       (narrowed ? " left by the --where terms before it" : "") +
                       (list.empty() ? std::string(" (the comparison has no rows)")
                                     : "; the comparison has " + key + " in {" + list + "}"));
    }
    out.rows = std::move(kept);
  }
  if (!where.empty()) {
    out.selected = true;
    std::erase_if(out.findings, [&](const TruthFindings& f) {
      return std::none_of(out.rows.begin(), out.rows.end(),
                          [&](const ComparisonRow& r) { return r.truth_model == f.truth_model; });
    });
  }
  return out;
}

}  // namespace uavsec
