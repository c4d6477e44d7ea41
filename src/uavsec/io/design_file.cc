#include "uavsec/io/design_file.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <ctime>

#include "uavsec/error.h"
#include "uavsec/h5/atomic_file.h"
#include "uavsec/h5/verify.h"
#include "uavsec/io/formats.h"
#include "uavsec/model/energy.h"
#include "uavsec/version.h"

namespace uavsec {

std::string UtcTimestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  ::gmtime_r(&now, &utc);  // reentrant: campaign jobs call this from several threads
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

namespace {

std::string HostName() {
  char buffer[256] = {};
  if (::gethostname(buffer, sizeof buffer - 1) != 0) return "unknown";
  return buffer;
}

Eigen::VectorXd ReadVector(const h5::Object& root, const std::string& name,
                           const std::string& path) {
  const h5::DoubleArray a = h5::ReadDoubleDataset(root, name);
  if (a.dims.size() != 1) {
    throw InputError("'" + path + "': dataset '" + name + "' must be one-dimensional");
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data.data(), static_cast<Eigen::Index>(a.data.size()));
}

}  // namespace

void WriteProvenance(const h5::Object& root, const std::string& format, std::int64_t version) {
  h5::WriteAttribute(root, "format", format);
  h5::WriteAttribute(root, "format_version", version);
  h5::WriteAttribute(root, "uavsec_version", std::string(kVersion));
  h5::WriteAttribute(root, "git_commit", std::string(kGitCommit));
  h5::WriteAttribute(root, "created_utc", UtcTimestamp());
  h5::WriteAttribute(root, "host", HostName());
}

void WriteScenarioAttributes(const h5::Object& obj, const Scenario& s) {
  for (const ScenarioKey& key : kScenarioKeys) {
    h5::WriteAttribute(obj, std::string(key.name), s.values.at(std::string(key.name)));
  }
  h5::WriteAttribute(obj, "n_slots", static_cast<std::int64_t>(s.num_slots));
}

Scenario ReadScenarioAttributes(const h5::Object& obj, std::vector<std::string>* defaulted) {
  ScenarioValues values;
  for (const ScenarioKey& key : kScenarioKeys) {
    const std::string name(key.name);
    if (h5::HasAttribute(obj, name)) {
      values[name] = h5::ReadDoubleAttribute(obj, name);
    } else if (defaulted && !key.off_at_default) {
      // An absent extension key (off_at_default) is simply off: nothing to warn about.
      defaulted->push_back(name);
    }
  }
  try {
    return MakeScenario(values);
  } catch (const InputError& e) {
    throw InputError("'" + obj.path() + "': " + e.what());
  }
}

void WriteDesignFile(const std::string& path, const Scenario& s, const std::string& algorithm,
                     const PlanResult& plan) {
  h5::AtomicFile file(path);
  WriteProvenance(file.root(), kDesignFormat, kDesignFormatVersion);
  WriteDesignContents(file.root(), s, algorithm, plan);
  file.Commit();
}

namespace {

// The plan record of a design uavsec did not plan: no iterations, its bound EE the only history.
PlanResult ImportedPlan(const Scenario& s, const DesignImport& d) {
  PlanResult plan;
  plan.design = d.design;
  PlanSummary& summary = plan.summary;
  summary.termination = Termination::kImported;
  summary.termination_message =
      "designed outside uavsec: " + ExternalFormatName(d.format) + " file '" + d.source_file + "'";
  summary.converged = false;
  summary.start = "imported";
  summary.ee_history_bits_per_j = {ComputeMetrics(s, d.design).ee_bound_bits_per_j};
  return plan;
}

}  // namespace

void WriteImportProvenance(const h5::Object& root, const DesignImport& d) {
  format::WriteFields(root, format::kImportFields, d);
}

bool IsImportedDesign(const h5::Object& root) {
  const std::string origin(format::kImportFields.front().entry.name);  // the first field
  if (!h5::HasAttribute(root, origin)) return false;
  if (h5::ReadStringAttribute(root, origin) != "imported") {
    throw FileError("'" + root.path() + "' is damaged or edited: its " + origin +
                    " is not 'imported'");
  }
  return true;
}

void WriteImportedDesignFile(const std::string& path, const Scenario& s, const DesignImport& d) {
  h5::AtomicFile file(path);
  WriteProvenance(file.root(), kDesignFormat, kDesignFormatVersion);
  WriteDesignContents(file.root(), s, d.label, ImportedPlan(s, d));
  WriteImportProvenance(file.root(), d);
  file.Commit();
}

void WriteDesignContents(const h5::Object& root, const Scenario& s, const std::string& algorithm,
                         const PlanResult& plan) {
  const DesignMetrics m = ComputeMetrics(s, plan.design);
  const PlanSummary& summary = plan.summary;
  WriteScenarioAttributes(root, s);
  h5::WriteAttribute(root, "algorithm", algorithm);
  h5::WriteAttribute(root, "initial_trajectory", summary.start);
  h5::WriteMatrix(root, "q_m", plan.design.q_m, "m");
  h5::WriteVector(root, "p_s_w", plan.design.p_s_w, "W");
  h5::WriteVector(root, "p_u_w", plan.design.p_u_w, "W");
  h5::WriteVector(root, "speed_mps", m.speed_mps, "m/s");
  h5::WriteVector(root, "accel_mps2", m.accel_mps2, "m/s^2");
  h5::WriteAttribute(root, "max_accel_mps2", m.max_accel_mps2);
  h5::WriteVector(root, "energy_j", m.energy_j, "J");
  h5::WriteVector(root, "secrecy_rate_bound_bps_hz", m.secrecy_bound, "bit/s/Hz");
  h5::WriteVector(root, "secrecy_rate_exact_bps_hz", m.secrecy_exact, "bit/s/Hz");
  h5::WriteVector(root, "ee_history_bits_per_j", summary.ee_history_bits_per_j, "bit/J");
  // Reference speeds of the propulsion model, for plots (Fig. 3(b)).
  h5::WriteAttribute(root, "hover_power_w", HoverPowerW(s.uav));
  h5::WriteAttribute(root, "min_power_speed_mps", MinPowerSpeedMps(s.uav));
  h5::WriteAttribute(root, "max_range_speed_mps", MaxRangeSpeedMps(s.uav));
  h5::WriteAttribute(root, "ee_bound_bits_per_j", m.ee_bound_bits_per_j);
  h5::WriteAttribute(root, "ee_exact_bits_per_j", m.ee_exact_bits_per_j);
  h5::WriteAttribute(root, "energy_j_total", m.energy_j_total);
  h5::WriteAttribute(root, "secrecy_bits_bound", m.secrecy_bits_bound);
  h5::WriteAttribute(root, "secrecy_bits_exact", m.secrecy_bits_exact);
  h5::WriteAttribute(root, "iterations", static_cast<std::int64_t>(summary.iterations));
  h5::WriteAttribute(root, "converged", static_cast<std::int64_t>(summary.converged ? 1 : 0));
  h5::WriteAttribute(root, "solve_time_s", summary.solve_time_s);
  h5::WriteAttribute(root, "jamming_sca_iterations",
                     static_cast<std::int64_t>(summary.jamming_sca_iterations));
  h5::WriteAttribute(root, "dinkelbach_iterations",
                     static_cast<std::int64_t>(summary.dinkelbach_iterations));
  h5::WriteAttribute(root, "ceres_iterations", static_cast<std::int64_t>(summary.ceres_iterations));
  WritePlanDiagnostics(root, summary);
}

void WritePlanDiagnostics(const h5::Object& root, const PlanSummary& summary) {
  auto write_int = [&](const char* name, int value) {
    h5::WriteAttribute(root, name, static_cast<std::int64_t>(value));
  };
  h5::WriteAttribute(root, "termination", TerminationName(summary.termination));
  h5::WriteAttribute(root, "termination_message", summary.termination_message);
  const BlockDiagnostics& d = summary.diagnostics;
  write_int("penalty_stages", summary.penalty_stages);
  write_int("ceres_convergence", d.ceres_convergence);
  write_int("ceres_no_convergence", d.ceres_no_convergence);
  write_int("ceres_failure", d.ceres_failure);
  write_int("jamming_sca_cap_hits", d.jamming_sca_cap_hits);
  write_int("multiplier_cap_hits", d.multiplier_cap_hits);
  write_int("penalty_stage_cap_hits", d.penalty_stage_cap_hits);
  write_int("dinkelbach_cap_hits", d.dinkelbach_cap_hits);
  write_int("trajectory_steps_rejected", d.trajectory_steps_rejected);
  h5::WriteAttribute(root, "max_restoration_blend", d.max_restoration_blend);
  if (summary.starts.empty()) return;
  // Every start the plan ran, and which won: whether P&T's own algorithm or a benchmark's design
  // as a start produced the result.
  const StartRecord& winner = summary.Winner();
  h5::WriteAttribute(root, "winning_start", winner.name);
  h5::WriteAttribute(root, "winning_start_kind", StartKindName(winner.kind));
  h5::WriteAttribute(root, "own_best_ee_bound_bits_per_j", summary.BestStartEe(StartKind::kOwn));
  h5::WriteAttribute(root, "benchmark_start_best_ee_bound_bits_per_j",
                     summary.BestStartEe(StartKind::kBenchmark));
  const h5::Object group = h5::CreateGroup(root, "starts");
  std::vector<std::string> name, kind, termination, message;
  std::vector<double> ee_bound, ee_exact;
  std::vector<std::int64_t> iterations;
  for (const StartRecord& r : summary.starts) {
    name.push_back(r.name);
    kind.push_back(StartKindName(r.kind));
    termination.push_back(TerminationName(r.termination));
    message.push_back(r.termination_message);
    ee_bound.push_back(r.ee_bound_bits_per_j);
    ee_exact.push_back(r.ee_exact_bits_per_j);
    iterations.push_back(r.iterations);
  }
  const std::vector<std::uint64_t> dims{summary.starts.size()};
  h5::WriteStringDataset(group, "name", name);
  h5::WriteStringDataset(group, "kind", kind);
  h5::WriteStringDataset(group, "termination", termination);
  h5::WriteStringDataset(group, "termination_message", message);
  h5::WriteDataset(group, "ee_bound_bits_per_j", ee_bound, dims, "bit/J");
  h5::WriteDataset(group, "ee_exact_bits_per_j", ee_exact, dims, "bit/J");
  h5::WriteDataset(group, "iterations", iterations, dims, "");
}

DesignFile ReadDesignFile(const std::string& file_path, const std::string& shown_as) {
  const h5::Object root =
      h5::OpenFile(file_path, /*writable=*/false, shown_as.empty() ? file_path : shown_as);
  h5::VerifyContents(root);
  return ReadDesign(root);
}

DesignFile ReadDesign(const h5::Object& root) {
  const std::string& path = root.path();
  if (h5::HasAttribute(root, "format")) {
    const std::string format = h5::ReadStringAttribute(root, "format");
    if (format != kDesignFormat && format != kJobFormat) {
      throw FileError("'" + path + "' is a '" + format + "' file, not a uavsec design");
    }
    format::RequireKnownFormatVersion(root);
  }
  for (const char* name : {"q_m", "p_s_w", "p_u_w"}) {
    if (!h5::Exists(root, name)) {
      throw FileError("'" + path + "' is not a uavsec design: no dataset '" + name + "'");
    }
  }
  // N = t_s / dt_s fixes the shape of every dataset: neither may take its default.
  for (const auto& [name, what] :
       {std::pair<const char*, const char*>{"t_s", "flight time, s"}, {"dt_s", "slot length, s"}}) {
    if (!h5::HasAttribute(root, name)) {
      throw FileError("'" + path + "' has no attribute '" + name + "' (" + what +
                      "): cannot tell its number of slots");
    }
  }
  DesignFile out;
  out.scenario = ReadScenarioAttributes(root, &out.defaulted);
  if (h5::HasAttribute(root, "algorithm"))
    out.algorithm = h5::ReadStringAttribute(root, "algorithm");
  const int n = out.scenario.num_slots;
  const h5::DoubleArray q = h5::ReadDoubleDataset(root, "q_m");
  if (q.dims.size() != 2 || q.dims[0] != static_cast<std::uint64_t>(n + 1) || q.dims[1] != 2) {
    throw InputError("'" + path + "': dataset 'q_m' must be " + std::to_string(n + 1) +
                     " x 2 (N + 1 rows for N = t_s / dt_s = " + std::to_string(n) + ")");
  }
  out.design.q_m.resize(n + 1, 2);
  for (int i = 0; i <= n; ++i)
    out.design.q_m(i, 0) = q.data[2 * i], out.design.q_m(i, 1) = q.data[2 * i + 1];
  out.design.p_s_w = ReadVector(root, "p_s_w", path);
  out.design.p_u_w = ReadVector(root, "p_u_w", path);
  for (const auto& [name, v] :
       {std::pair<const char*, const Eigen::VectorXd*>{"p_s_w", &out.design.p_s_w},
        {"p_u_w", &out.design.p_u_w}}) {
    if (v->size() != n) {
      throw InputError("'" + path + "': dataset '" + name + "' must have N = " + std::to_string(n) +
                       " entries, has " + std::to_string(v->size()));
    }
    if (!v->allFinite()) throw InputError("'" + path + "': dataset '" + name + "' has NaN or inf");
  }
  if (!out.design.q_m.allFinite()) throw InputError("'" + path + "': dataset 'q_m' has NaN or inf");
  return out;
}

}  // namespace uavsec
