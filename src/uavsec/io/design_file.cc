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
    const double value = s.values.at(std::string(key.name));
    if (!key.stored_at_default && value == key.default_value) continue;
    h5::WriteAttribute(obj, std::string(key.name), value);
  }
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
  if (s.HasEveUncertainty()) summary.eve_disc = AssessEveDisc(s, d.design);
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
  WriteScenarioAttributes(root, s);
  format::WriteFields(root, format::kDesignFields,
                      DesignRecord{s, algorithm, plan, ComputeMetrics(s, plan.design)});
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
