#include "uavsec/campaign/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <variant>

#include "uavsec/io/formats.h"
#include "uavsec/model/truth.h"
#include "uavsec/printable.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/sample/statistics.h"

namespace uavsec {
namespace {

// A sweep value as a table cell of `width`: empty for a truth key the row's model leaves absent
// (NaN: the paper's model, as the campaign file writes it, e.g. "LoS").
std::string SweepCell(double v, int width) {
  char cell[64];
  if (std::isnan(v)) {
    std::snprintf(cell, sizeof cell, "%*s ", width, "");
  } else {
    std::snprintf(cell, sizeof cell, "%*.6g ", width, v);
  }
  return cell;
}

// "truth_su_k_db (LoS), truth_kappa (the scenario's kappa)" for the sweep keys whose value is
// absent (NaN) in some row; empty when none is.
std::string AbsentKeys(const std::vector<std::string>& keys,
                       const std::vector<ComparisonRow>& rows) {
  std::string out;
  for (size_t k = 0; k < keys.size(); ++k) {
    if (!IsTruthKey(keys[k]) || std::none_of(rows.begin(), rows.end(), [&](const ComparisonRow& r) {
          return k < r.sweep.size() && std::isnan(r.sweep[k]);
        })) {
      continue;
    }
    out += (out.empty() ? "" : ", ") + keys[k] + " (" + std::string(FindTruthKey(keys[k]).absent) +
           ")";
  }
  return out;
}

// A sweep key's column: as wide as its name, at least `min`.
int KeyWidth(const std::string& key, int min) {
  return std::max(min, static_cast<int>(key.size()));
}

std::string SweepHead(const std::vector<std::string>& keys, int min) {
  std::string head;
  char cell[64];
  for (const std::string& k : keys) {
    std::snprintf(cell, sizeof cell, "%*s ", KeyWidth(k, min), k.c_str());
    head += cell;
  }
  return head;
}

std::string SweepCells(const std::vector<std::string>& keys, const std::vector<double>& sweep,
                       int min) {
  std::string cells;
  for (size_t k = 0; k < sweep.size(); ++k) cells += SweepCell(sweep[k], KeyWidth(keys[k], min));
  return cells;
}

// What the table's cells mean beyond their headers: the absent truth keys, which EEs are over
// E's positions, and what --where left out of the audit and findings.
std::string Legend(const Comparison& c, bool with_audit) {
  std::string out;
  if (const std::string absent = AbsentKeys(c.sweep_keys, c.rows); !absent.empty()) {
    out += "an empty truth key cell: the key is absent, the paper's model: " + absent + "\n";
  }
  for (const TruthFindings& f : c.findings) {
    if (!f.eve_uncertain) continue;
    out += "under " + text::Printable(f.truth_model) +
           ": the EEs are the means over E's drawn positions of the exact EE conditional on "
           "each position (evaluation/eve_ee_bits_per_j), the diffs and gains paired position by "
           "position (every algorithm draws the same positions); the CIs are Student t over the "
           "replications' position means, or, with one replication (diff method 'positions'), "
           "over the positions (plus, for files whose EEs at the positions were drawn, the Monte "
           "Carlo error they share)\n";
  }
  if (c.selected && with_audit) {
    out +=
        "--where: the bound audit below counts every design of the file under the paper's "
        "model, the truth findings every design under each kept row's truth model, at every "
        "scenario point\n";
  }
  return out;
}

bool AnyEveUncertain(const Comparison& c) {
  return std::any_of(c.findings.begin(), c.findings.end(),
                     [](const TruthFindings& f) { return f.eve_uncertain; });
}

}  // namespace

std::string Comparison::Table() const {
  std::ostringstream out;
  char line[512];
  const std::string head = SweepHead(sweep_keys, 15);
  std::snprintf(line, sizeof line, "%-10s %-6s %4s %22s %22s %20s %17s %4s %-12s %9s %8s\n",
                "reference", "vs", "reps", "EE ref (bit/J, 95%)", "EE bench (bit/J, 95%)",
                "diff (bit/J, 95%)", "gain % (95%)", "sig", "verdict", "ref start", "own/best");
  out << head << line;
  for (const ComparisonRow& r : rows) {
    out << SweepCells(sweep_keys, r.sweep, 15);
    std::snprintf(
        line, sizeof line,
        "%-10s %-6s %4d %12.2f +- %7.2f %12.2f +- %7.2f %10.2f +- %7.2f %8.2f +- %6.2f %4s %-12s "
        "%9s %8.5f\n",
        r.reference.c_str(), r.benchmark.c_str(), r.replications, r.ee_reference, r.ee_reference_ci,
        r.ee_benchmark, r.ee_benchmark_ci, r.diff, r.diff_ci, 100 * r.gain_rel, 100 * r.gain_rel_ci,
        r.significant ? "yes" : "no", r.verdict.c_str(),
        r.reference_winning_start.empty() ? "-" : r.reference_winning_start.c_str(),
        r.reference_own_over_best);
    out << line;
  }
  std::snprintf(line, sizeof line,
                "\nverdict: the 95%% CI of the difference lies above +m (better), below -m "
                "(worse), within [-m, +m] (equivalent), or none of these (inconclusive); "
                "m = %.3g x EE bench. sig: the CI excludes 0 (Monte Carlo noise%s).\n",
                equivalence_rel,
                AnyEveUncertain(*this) ? "; under an uncertain E also the spread over E's positions"
                                       : " only");
  out << line << Legend(*this, true);
  const AuditSummary& a = audit;
  if (a.Count(AuditRow::kDesigns) == 0) {
    out << "bound audit: no design was evaluated under the paper's model (every job is under a "
           "truth model: see the truth findings)\n";
  } else {
    std::snprintf(
        line, sizeof line,
        "bound audit: %d designs, %d with the bound EE below the true ergodic EE; %d slots "
        "checked, %d violating (z < %.0f); over random slots min z_u %.2f, min z_e %.2f; "
        "deterministic slots UAV %d, E %d, largest rounding residual %.3g; max gap UAV %.4g, E "
        "%.4g "
        "bps/Hz; true/bound EE >= %.4f\n",
        a.Count(AuditRow::kDesigns), a.Count(AuditRow::kDesignsBoundBelowTruth),
        a.Count(AuditRow::kSlots), a.Count(AuditRow::kSlotsViolating), kViolationZ,
        a[AuditRow::kMinZU], a[AuditRow::kMinZE], a.Count(AuditRow::kDeterministicSlotsU),
        a.Count(AuditRow::kDeterministicSlotsE), a[AuditRow::kMaxDeterministicResidual],
        a[AuditRow::kMaxGapU], a[AuditRow::kMaxGapE], a[AuditRow::kMinTruthOverBound]);
    out << line;
  }
  for (const TruthFindings& f : findings) {
    // Under a truth model a bound that fails is what the campaign measures, not a bug.
    // The truth model's text comes from the file: of any length, and shown printable.
    const std::string model = text::Printable(f.truth_model);
    std::snprintf(line, sizeof line,
                  "): %d designs, %d with findings; of %d slots, bound (5) above the true UAV "
                  "rate in %d, bound (6) below the true E rate in %d; bound EE - true EE mean "
                  "%.4g, max %.4g bit/J\n",
                  f.designs, f.designs_with_findings, f.slots, f.finding_slots_u, f.finding_slots_e,
                  f.mean_ee_bound_excess, f.max_ee_bound_excess);
    out << "truth findings (" << model << line;
    if (f.eve_uncertain) {
      std::snprintf(line, sizeof line,
                    ": these findings are at E's nominal position; over E's %d drawn "
                    "positions, the EE at the position is below the bound EE (9) in %d)\n",
                    f.positions, f.positions_below_bound);
      out << "  (" << model << line;
    }
  }
  if (!jobs_not_compared.empty()) {
    std::string ids;
    for (size_t i = 0; i < jobs_not_compared.size() && i < 20; ++i) {
      ids += (i ? ", " : "") + std::to_string(jobs_not_compared[i]);
    }
    if (jobs_not_compared.size() > 20) ids += ", ...";
    out << "not compared: " << jobs_not_compared.size()
        << " jobs failed or were not evaluated (job ids " << ids << ")\n";
  }
  if (a.Count(AuditRow::kDesignsNotApplicable) > 0) {
    std::snprintf(line, sizeof line,
                  "bound audit: %d designs had fewer than %lld samples per slot: their random "
                  "slots were not tested\n",
                  a.Count(AuditRow::kDesignsNotApplicable),
                  static_cast<long long>(kAuditMinSamples));
    out << line;
  }
  return out.str();
}

std::string Comparison::Csv() const {
  const auto columns = format::CsvOrder(format::kComparisonColumns);
  std::ostringstream out;
  const char* separator = "";
  for (const format::Column<ComparisonRow>* c : columns) {
    if (c->get) {
      out << separator << format::Leaf(c->entry.name);
    } else {
      for (const std::string& k : sweep_keys) out << separator << k, separator = ",";
    }
    separator = ",";
  }
  out << "\n";
  out.precision(10);
  for (const ComparisonRow& r : rows) {
    separator = "";
    for (const format::Column<ComparisonRow>* c : columns) {
      if (!c->get) {
        for (double v : r.sweep) {
          out << separator;
          if (!std::isnan(v)) out << v;  // absent truth key (the paper's model): empty
          separator = ",";
        }
        continue;
      }
      out << separator;
      std::visit([&](const auto& v) { out << v; }, c->get(r));
      separator = ",";
    }
    out << "\n";
  }
  return out.str();
}

std::string Comparison::Summary() const {
  std::ostringstream out;
  char cell[256];
  out << SweepHead(sweep_keys, 12);
  std::snprintf(cell, sizeof cell, "%-10s %14s  %s\n", "reference", "EE (bit/J)",
                "gain % (95% CI) and verdict against each benchmark");
  out << cell;
  for (size_t i = 0; i < rows.size();) {
    const ComparisonRow& first = rows[i];
    out << SweepCells(sweep_keys, first.sweep, 12);
    std::snprintf(cell, sizeof cell, "%-10s %14.2f ", first.reference.c_str(), first.ee_reference);
    out << cell;
    for (; i < rows.size() && rows[i].point == first.point && rows[i].reference == first.reference;
         ++i) {
      const ComparisonRow& r = rows[i];
      std::snprintf(cell, sizeof cell, " %s %+.2f +- %.2f %s;", r.benchmark.c_str(),
                    100 * r.gain_rel, 100 * r.gain_rel_ci, r.verdict.c_str());
      out << cell;
    }
    out << "\n";
  }
  out << Legend(*this, false);
  return out.str();
}

void WriteComparison(const h5::Object& parent, const Comparison& c) {
  if (h5::Exists(parent, "comparison")) h5::DeleteLink(parent, "comparison");
  const h5::Object g = h5::CreateGroup(parent, "comparison");
  format::WriteColumns(g, format::kComparisonColumns, c.rows, c.sweep_keys);
  // A row number as the dimension scale: no column is unique per row.
  const std::uint64_t n = c.rows.size();
  std::vector<std::int64_t> row(n);
  for (std::uint64_t i = 0; i < n; ++i) row[i] = static_cast<std::int64_t>(i);
  const std::string scale(format::kComparisonColumns.front().entry.name);
  h5::WriteDataset(g, scale, row, {n}, "");
  h5::AttachDimensionScale(g, scale);
  format::WriteCell(g, format::kEquivalenceRel, c.equivalence_rel);
  format::WriteCell(g, format::kJobsNotCompared,
                    static_cast<std::int64_t>(c.jobs_not_compared.size()));
  format::WriteAudit(g, c.audit);
  format::WriteCell(g, format::kComparisonTable, c.Table());
  format::WriteCell(g, format::kComparisonCsv, c.Csv());
  if (c.findings.empty()) return;  // no truth model: the group is as it was
  // The audit's findings per truth model (apart from the bound audit above, which is over the
  // designs evaluated under the paper's model only).
  const h5::Object t = h5::CreateGroup(g, std::string(format::kTruthFindingsGroup.name));
  format::WriteColumns(t, format::kTruthFindingsColumns, c.findings);
}

}  // namespace uavsec
