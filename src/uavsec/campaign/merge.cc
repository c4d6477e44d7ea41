#include "uavsec/campaign/merge.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <span>

#include "uavsec/campaign/compare.h"
#include "uavsec/campaign/report.h"
#include "uavsec/campaign/runner.h"
#include "uavsec/durable/files.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/h5/atomic_file.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/h5/verify.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/formats.h"
#include "uavsec/io/job_file.h"
#include "uavsec/model/truth.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/text.h"

namespace uavsec {
namespace {

// The algorithm registry as group `algorithms/` of a merged file, one row per algorithm in
// registry order: what readers (analysis/) take the algorithm list, roles and pairings from.
void WriteAlgorithmTable(const h5::Object& root) {
  const h5::Object g = h5::CreateGroup(root, "algorithms");
  std::vector<std::string> name, description, role, compared_with;
  std::vector<std::int64_t> source_power, jamming, trajectory;
  for (const AlgorithmInfo& a : Algorithms()) {
    name.push_back(a.name);
    description.push_back(a.description);
    role.push_back(a.role == ComparisonRole::kReference ? "reference" : "benchmark");
    std::string against;
    for (Algorithm b : a.compared_with) {
      if (!against.empty()) against += ' ';
      against += AlgorithmName(b);
    }
    compared_with.push_back(against);
    source_power.push_back(a.source_power_block);
    jamming.push_back(a.jamming_block);
    trajectory.push_back(a.trajectory_block);
  }
  const std::vector<std::uint64_t> dims{name.size()};
  h5::WriteStringDataset(g, "name", name);
  h5::WriteStringDataset(g, "description", description);
  h5::WriteStringDataset(g, "role", role);
  h5::WriteStringDataset(g, "compared_with", compared_with);
  h5::WriteDataset(g, "source_power_block", source_power, dims, "");
  h5::WriteDataset(g, "jamming_block", jamming, dims, "");
  h5::WriteDataset(g, "trajectory_block", trajectory, dims, "");
}

namespace fs = std::filesystem;

static_assert(kCampaignFormatVersion == format::kDeclaredFormatVersion,
              "io/formats.cc describes another campaign format version than the merge writes");

// "uavsec VERSION (commit C)": the build that wrote a job file.
std::string BuildOf(const h5::Object& f) {
  const auto text = [&](const char* name) {
    return h5::HasAttribute(f, name) ? h5::ReadStringAttribute(f, name) : "unknown";
  };
  return "uavsec " + text("uavsec_version") + " (commit " + text("git_commit") + ")";
}

// Of identical copies of a job, the one kept is the one whose build, creation time and host sort
// first: the merge does not depend on the order of the directories.
std::string CopyOrder(const h5::Object& f) {
  const auto text = [&](const char* name) {
    return h5::HasAttribute(f, name) ? h5::ReadStringAttribute(f, name) : "";
  };
  return BuildOf(f) + "\n" + text("created_utc") + "\n" + text("host");
}

// How two copies of one job compare. The design (planner output) must be bit-identical. The
// evaluation must be too, unless the copies ran different kernel builds (kernel_isa: "auto" on
// machines that differ), whose vector logarithms differ in the last bits; then each value must
// agree to kIsaTolerance relative.
enum class Sameness { kIdentical, kSameUpToKernelRounding, kDifferent };
constexpr double kIsaTolerance = 1e-9;

std::string KernelIsaOf(const h5::Object& evaluation) {
  return h5::HasAttribute(evaluation, "kernel_isa")
             ? h5::ReadStringAttribute(evaluation, "kernel_isa")
             : std::string();
}

bool AgreeWithin(const std::vector<double>& a, const std::vector<double>& b, double rel) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) continue;  // also equal infinities
    if (!(std::abs(a[i] - b[i]) <= rel * std::max(std::abs(a[i]), std::abs(b[i])))) return false;
  }
  return true;
}

Sameness CompareCopies(const h5::Object& a, const h5::Object& b) {
  for (const char* name : {"q_m", "p_s_w", "p_u_w"}) {
    if (h5::Exists(a, name) != h5::Exists(b, name)) return Sameness::kDifferent;
    if (h5::Exists(a, name) &&
        h5::ReadDoubleDataset(a, name).data != h5::ReadDoubleDataset(b, name).data) {
      return Sameness::kDifferent;
    }
  }
  if (h5::Exists(a, "evaluation") != h5::Exists(b, "evaluation")) return Sameness::kDifferent;
  if (!h5::Exists(a, "evaluation")) return Sameness::kIdentical;
  const h5::Object ga = h5::OpenGroup(a, "evaluation"), gb = h5::OpenGroup(b, "evaluation");
  const bool same_isa = KernelIsaOf(ga) == KernelIsaOf(gb);
  Sameness result = Sameness::kIdentical;
  for (const std::string& name : h5::ListChildren(ga)) {
    if (!h5::Exists(gb, name)) return Sameness::kDifferent;
    const std::vector<double> da = h5::ReadDoubleDataset(ga, name).data,
                              db = h5::ReadDoubleDataset(gb, name).data;
    if (da == db) continue;
    if (same_isa || !AgreeWithin(da, db, kIsaTolerance)) return Sameness::kDifferent;
    result = Sameness::kSameUpToKernelRounding;
  }
  return result;
}

// An evaluation setting `name` of `g` against the campaign's `expected` (both as text).
void RequireCampaignSetting(const std::string& where, const char* name, const std::string& found,
                            const std::string& expected) {
  if (found != expected) {
    throw FileError(where +
                    " was evaluated with other settings than its campaign's (re-evaluated "
                    "by hand?): evaluation/" +
                    name + " is " + found + ", the campaign's " + expected);
  }
}

// The settings besides seed, stream and sample count that change an evaluation's numbers:
// precision (campaigns evaluate in double), flights, the precision target and its cap, and a
// pinned kernel build.
void CheckEvaluationSettings(const h5::Object& g, const std::string& where,
                             const CampaignIdentity& identity) {
  RequireCampaignSetting(where, "precision", h5::ReadStringAttribute(g, "precision"), "double");
  const auto integer = [&](const char* name) {
    return std::to_string(h5::ReadIntAttribute(g, name));
  };
  if (identity.flights && h5::HasAttribute(g, "flights_requested")) {  // older jobs lack it
    RequireCampaignSetting(where, "flights_requested", integer("flights_requested"),
                           std::to_string(*identity.flights));
  }
  if (identity.max_samples_per_slot) {
    RequireCampaignSetting(where, "max_samples_per_slot", integer("max_samples_per_slot"),
                           std::to_string(*identity.max_samples_per_slot));
  }
  if (identity.rel_stderr) {
    RequireCampaignSetting(where, "rel_stderr_target",
                           text::ShortNumber(h5::ReadDoubleAttribute(g, "rel_stderr_target")),
                           text::ShortNumber(*identity.rel_stderr));
  }
  if (identity.kernel_isa != "auto") {
    RequireCampaignSetting(where, "kernel_isa", KernelIsaOf(g), identity.kernel_isa);
  }
}

// A job's recorded samples per slot: the campaign's count, or 0 under its precision target
// (files of format version 2 recorded the unused count there).
bool SampleCountAsCampaign(std::int64_t recorded, const CampaignIdentity& identity) {
  if (identity.samples_per_slot <= 0) return true;
  if (identity.rel_stderr && *identity.rel_stderr > 0.0 && recorded == 0) return true;
  return recorded == identity.samples_per_slot;
}

// Jobs whose slots reached max_samples_per_slot before the precision target: their standard
// errors exceed it (summary/slots_short_of_target says which).
void WarnOfMissedPrecisionTargets(const std::vector<JobRecord>& records, MergeReport* report) {
  std::int64_t slots = 0, jobs = 0;
  for (const JobRecord& r : records) {
    const double short_slots = format::Number(r.evaluation, format::kSlotsShortOfTarget.name);
    slots += static_cast<std::int64_t>(short_slots);
    jobs += short_slots > 0;
  }
  if (slots == 0) return;
  report->warnings.push_back(std::to_string(slots) + " slots of " + std::to_string(jobs) +
                             " jobs reached max_samples_per_slot before the precision target: "
                             "their standard errors exceed it (summary/" +
                             std::string(format::kSlotsShortOfTarget.name) + ")");
}

// The stream the campaign gives the jobs of scenario point `point` (StreamOfPoint).
std::int64_t CampaignStream(const CampaignIdentity& identity, std::int64_t point) {
  std::vector<int> sizes;
  for (const std::vector<double>& values : identity.sweep_values) {
    sizes.push_back(static_cast<int>(values.size()));
  }
  return StreamOfPoint(std::span(identity.sweep_keys).first(sizes.size()), sizes,
                       static_cast<int>(point));
}

// The evaluation `g` of `job` was made as its campaign evaluates every job: with its
// replication's seed, on its scenario point's stream, with the campaign's sample count and under
// the job's own truth model. A file evaluated again by hand would pair unlike with unlike.
void CheckEvaluatedAsCampaign(const h5::Object& job, const h5::Object& g, const std::string& where,
                              const CampaignIdentity& identity) {
  const char* point = h5::HasAttribute(job, "scenario_point") ? "scenario_point" : "point";
  const auto replication = static_cast<int>(h5::ReadIntAttribute(job, "replication"));
  if (h5::ReadIntAttribute(g, "stream") !=
          CampaignStream(identity, h5::ReadIntAttribute(job, point)) ||
      (identity.seed &&
       h5::ReadUint64Attribute(g, "seed") != ReplicationSeed(*identity.seed, replication)) ||
      !SampleCountAsCampaign(h5::ReadIntAttribute(g, "samples_per_slot"), identity)) {
    throw FileError(where +
                    " was evaluated with another seed, stream or sample count than its "
                    "campaign's (re-evaluated by hand, or by a uavsec before planning radii shared "
                    "streams?)");
  }
  CheckEvaluationSettings(g, where, identity);
  // The truth keys the job gives at its root (none outside campaigns with truth models),
  // resolved as the runner resolves them (MakeTruth), are those its evaluation records.
  TruthValues given;
  for (const TruthKey& k : kTruthKeys) {
    const std::string name(k.name);
    if (h5::HasAttribute(job, name)) given.emplace(name, h5::ReadDoubleAttribute(job, name));
  }
  const TruthValues expected = MakeTruth(given, ReadScenarioAttributes(job)).values;
  for (const TruthKey& k : kTruthKeys) {
    const std::string name(k.name);
    const bool recorded = h5::HasAttribute(g, name);
    if (recorded != expected.contains(name) ||
        (recorded && h5::ReadDoubleAttribute(g, name) != expected.at(name))) {
      throw FileError(where +
                      " was evaluated under another truth model than its campaign's "
                      "(re-evaluated by hand?): " +
                      name);
    }
  }
}

// A job's attribute against the job list's value for it (`expected`): both printed as text.
void RequireJobListValue(const std::string& where, int id, const std::string& attribute,
                         const std::string& found, const std::string& expected) {
  if (found != expected) {
    throw FileError(where + " is damaged or edited: its " + attribute + " is " + found + ", job " +
                    std::to_string(id) + " of the campaign's job list has " + expected);
  }
}

// The attributes a job carries of its place in the job list (MakeJobs' order: scenario points,
// the last sweep fastest, then truth models, replications, algorithms) are those of job `id`:
// a job relabelled by hand would be compared as another algorithm, point or replication.
void CheckJobListPlace(const h5::Object& job, const std::string& where,
                       const CampaignIdentity& identity, int id) {
  const int algorithms = static_cast<int>(identity.algorithms.size());
  const int point = id / (algorithms * identity.replications);
  const auto as_int = [&](const char* name) {
    return std::to_string(h5::ReadIntAttribute(job, name));
  };
  // Appended, not operator+ of a literal: GCC 12 warns falsely on that once inlined.
  const auto quoted = [](std::string text) {
    text.insert(text.begin(), '\'');
    text.push_back('\'');
    return text;
  };
  RequireJobListValue(where, id, "algorithm", quoted(h5::ReadStringAttribute(job, "algorithm")),
                      quoted(identity.algorithms[static_cast<size_t>(id % algorithms)]));
  RequireJobListValue(where, id, "replication", as_int("replication"),
                      std::to_string(id / algorithms % identity.replications));
  RequireJobListValue(where, id, "point", as_int("point"), std::to_string(point));
  int scenario_point = point / identity.truth_models;
  if (h5::HasAttribute(job, "scenario_point")) {
    RequireJobListValue(where, id, "scenario_point", as_int("scenario_point"),
                        std::to_string(scenario_point));
  }
  for (size_t k = identity.sweep_values.size(); k-- > 0;) {
    const std::vector<double>& values = identity.sweep_values[k];
    const double expected = values[static_cast<size_t>(scenario_point) % values.size()];
    scenario_point /= static_cast<int>(values.size());
    const std::string& key = identity.sweep_keys[k];
    if (!h5::HasAttribute(job, key)) continue;  // a job that failed before planning
    RequireJobListValue(where, id, key, text::ShortNumber(h5::ReadDoubleAttribute(job, key)),
                        text::ShortNumber(expected));
  }
}

// An external design's job was evaluated from the file of the campaign's identity (its
// external_file line): a job of an edited file is never mixed with the others.
void CheckExternalSource(const h5::Object& job, const std::string& where,
                         const CampaignIdentity& identity, int id) {
  const std::string label = h5::ReadStringAttribute(job, "algorithm");
  const int scenario_point = id /
                             static_cast<int>(identity.algorithms.size() * identity.replications) /
                             identity.truth_models;
  const auto it = identity.external_sha256.find({label, scenario_point});
  if (it == identity.external_sha256.end() || h5::ReadStringAttribute(job, "status") != "ok") {
    return;
  }
  const std::string found = ImportedSourceSha256(job);
  if (found != it->second) {
    throw FileError(where + " was evaluated from another file of external design " + label +
                    " (SHA-256 " + (found.empty() ? std::string("none") : found) +
                    ") than its campaign's (" + it->second + ")");
  }
}

// A job's scenario is the campaign's base scenario with the job's sweep values (its sweep keys are
// checked above): a job of another campaign given this one's campaign_hash differs in a key.
void CheckBaseScenario(const h5::Object& job, const std::string& where,
                       const CampaignIdentity& identity, int id) {
  if (!h5::Exists(job, "q_m")) return;  // a job that failed before planning holds no scenario
  for (const auto& [key, value] : identity.base_scenario) {
    if (std::find(identity.sweep_keys.begin(), identity.sweep_keys.end(), key) !=
        identity.sweep_keys.end()) {
      continue;
    }
    const std::string found = h5::HasAttribute(job, key)
                                  ? text::ShortNumber(h5::ReadDoubleAttribute(job, key))
                                  : std::string("missing");
    if (!h5::HasAttribute(job, key) || h5::ReadDoubleAttribute(job, key) != value) {
      RequireJobListValue(where, id, key, found,
                          text::ShortNumber(value) + " (campaign.txt's base)");
    }
  }
}

}  // namespace

void CheckCampaignJob(const h5::Object& job, const std::string& where,
                      const CampaignIdentity& identity, const std::string& name) {
  const std::string hash = h5::ReadStringAttribute(job, "campaign_hash");
  if (hash != identity.hash) {
    throw FileError(where + " belongs to another campaign (hash " + hash + ", this campaign " +
                    identity.hash + ")");
  }
  const std::int64_t id = h5::ReadIntAttribute(job, "job_id");
  if (id < 0 || id >= identity.n_jobs || name + ".h5" != JobFileName(static_cast<int>(id))) {
    throw FileError(where + " is damaged: it holds job id " + std::to_string(id) + " of [0, " +
                    std::to_string(identity.n_jobs) + ")");
  }
  CheckJobListPlace(job, where, identity, static_cast<int>(id));
  CheckExternalSource(job, where, identity, static_cast<int>(id));
  CheckBaseScenario(job, where, identity, static_cast<int>(id));
  CheckJobContents(job, where);
  if (h5::Exists(job, "evaluation")) {
    CheckEvaluatedAsCampaign(job, h5::OpenGroup(job, "evaluation"), where, identity);
  }
}

namespace {

// The campaign of `dirs` (every shard's directory of one campaign), from their identity files.
CampaignIdentity ReadShardsIdentity(const std::vector<std::string>& dirs) {
  CampaignIdentity identity;
  for (const std::string& dir : dirs) {
    CampaignIdentity other = ReadCampaignIdentity(dir);
    if (identity.hash.empty()) {
      identity = std::move(other);
    } else if (other.hash != identity.hash) {
      std::string why;
      for (const auto& [key, sha256] : identity.external_sha256) {
        const auto it = other.external_sha256.find(key);
        if (why.empty() && it != other.external_sha256.end() && it->second != sha256) {
          why = ": external design " + key.first + "'s file of scenario point " +
                std::to_string(key.second) + " changed between the runs (SHA-256 " + sha256 +
                " in '" + dirs.front() + "', " + it->second + " in '" + dir + "')";
        }
      }
      throw InputError("'" + dir + "' holds a different campaign (hash " + other.hash + ") than '" +
                       dirs.front() + "' (hash " + identity.hash + ")" + why);
    }
  }
  return identity;
}

// Job id -> file over the shards' jobs/ directories, refusing broken files and differing
// duplicates (a duplicate kept once, noted in `report`); `builds_read` gets the build of every
// job file read, duplicates included.
std::map<int, std::string> CollectJobFiles(const std::vector<std::string>& dirs,
                                           const CampaignIdentity& identity, MergeReport& report,
                                           std::set<std::string>& builds_read) {
  std::map<int, std::string> files;
  for (const std::string& dir : dirs) {
    const fs::path jobs_dir = fs::path(dir) / "jobs";
    std::vector<fs::path> paths;
    std::error_code ec;
    if (!fs::is_directory(jobs_dir, ec)) {
      throw FileError("campaign directory '" + dir + "' has no jobs/ directory (damaged)");
    }
    for (fs::directory_iterator it(jobs_dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (text::JobIdOf(it->path().filename().string(), ".h5")) paths.push_back(it->path());
    }
    if (ec) {
      throw FileError("cannot list '" + jobs_dir.string() +
                      "': " + durable::SystemReason(ec.value()));
    }
    std::sort(paths.begin(), paths.end());
    for (const fs::path& path : paths) {
      h5::Object f;
      try {
        f = h5::OpenFile(path.string(), false);
        h5::VerifyContents(f);  // checksums of every dataset and attribute
      } catch (const FileError& e) {
        throw FileError("job file '" + path.string() +
                        "' is truncated, corrupted or edited: " + e.what());
      }
      CheckCampaignJob(f, "job file '" + path.string() + "'", identity, path.stem().string());
      const auto id = static_cast<int>(h5::ReadIntAttribute(f, "job_id"));
      builds_read.insert(BuildOf(f));
      const auto [it, inserted] = files.emplace(id, path.string());
      if (!inserted) {
        const h5::Object first = h5::OpenFile(it->second, false);
        const Sameness same = CompareCopies(first, f);
        if (same == Sameness::kDifferent) {
          throw InputError("job " + std::to_string(id) + " appears in '" + it->second + "' and '" +
                           path.string() + "' with different results");
        }
        ++report.duplicates;
        if (same == Sameness::kIdentical) {
          report.notes.push_back("job " + std::to_string(id) + " is in both '" + it->second +
                                 "' and '" + path.string() + "' (identical; kept once)");
          if (CopyOrder(f) < CopyOrder(first)) it->second = path.string();
        } else {
          // Keep the copy whose kernel build sorts first, so the merge stays independent of the
          // order of the directories.
          const std::string isa_first = KernelIsaOf(h5::OpenGroup(first, "evaluation")),
                            isa_this = KernelIsaOf(h5::OpenGroup(f, "evaluation"));
          report.notes.push_back("job " + std::to_string(id) + " is in both '" + it->second +
                                 "' (kernel " + isa_first + ") and '" + path.string() +
                                 "' (kernel " + isa_this + "), equal to rounding; kept the " +
                                 std::min(isa_first, isa_this) + " copy");
          if (isa_this < isa_first) it->second = path.string();
        }
      }
    }
  }
  return files;
}

}  // namespace

MergeReport MergeCampaign(const std::vector<std::string>& dirs, const std::string& out) {
  if (dirs.empty()) throw InputError("campaign merge needs at least one directory");
  durable::CheckOutputOutsideInputs("--out", out, dirs);
  durable::CheckWritableDestination(out);
  MergeReport report;
  const CampaignIdentity identity = ReadShardsIdentity(dirs);
  report.expected = identity.n_jobs;
  const std::string& hash = identity.hash;
  const std::vector<std::string>& sweep_keys = identity.sweep_keys;
  std::set<std::string> builds_read;  // of every job file read, duplicates included
  const std::map<int, std::string> files = CollectJobFiles(dirs, identity, report, builds_read);
  for (int id = 0; id < report.expected; ++id) {
    if (!files.count(id)) report.missing.push_back(id);
  }
  // libhdf5 1.10 crashes inside H5Ocopy when the disk fills during the copy, so the space the
  // merged file needs (about the jobs' size) is checked first.
  std::uint64_t job_bytes = 0;
  for (const auto& [id, path] : files) {
    std::error_code ec;
    job_bytes += fs::file_size(path, ec);
  }
  durable::RequireFreeSpace(out, job_bytes + job_bytes / 4 + (1 << 20));

  h5::AtomicFile file(out);
  const h5::Object& root = file.root();
  WriteProvenance(root, kCampaignFormat, kCampaignFormatVersion);
  h5::WriteAttribute(root, "campaign_name", identity.name);
  h5::WriteAttribute(root, "campaign_hash", hash);
  h5::WriteAttribute(root, "campaign_identity", identity.text);
  h5::WriteAttribute(root, "n_jobs", static_cast<std::int64_t>(report.expected));
  h5::WriteStringDataset(root, "sweep_keys", sweep_keys);
  WriteAlgorithmTable(root);
  std::vector<JobRecord> records;
  // "uavsec VERSION (commit C)" -> jobs: results of different builds may differ.
  std::map<std::string, int> builds;
  {
    const h5::Object jobs = h5::CreateGroup(root, "jobs");
    for (const auto& [id, path] : files) {
      const h5::Object f = h5::OpenFile(path, false);
      ++builds[BuildOf(f)];
      h5::CopyObject(f, ".", jobs, fs::path(JobFileName(id)).stem().string());
      records.push_back(ReadJobRecord(f, sweep_keys));
      if (records.back().status != "ok") {
        ++report.failed;
        report.notes.push_back("job " + std::to_string(id) +
                               " failed: " + records.back().failure_reason);
      }
    }
  }
  report.merged = static_cast<int>(records.size());
  std::vector<std::int64_t> missing(report.missing.begin(), report.missing.end());
  h5::WriteDataset(root, "missing_jobs", missing, {missing.size()}, "");
  h5::WriteAttribute(root, "n_merged", static_cast<std::int64_t>(report.merged));
  h5::WriteAttribute(root, "n_missing", static_cast<std::int64_t>(missing.size()));
  h5::WriteAttribute(root, "n_failed", static_cast<std::int64_t>(report.failed));
  std::string provenance;
  for (const auto& [build, count] : builds) {
    provenance += (provenance.empty() ? "" : "; ") + build + ": " + std::to_string(count) +
                  (count == 1 ? " job" : " jobs");
  }
  h5::WriteAttribute(root, "job_builds", provenance);
  if (builds_read.size() > 1) {
    report.warnings.push_back("the job files come from " + std::to_string(builds_read.size()) +
                              " different uavsec builds (merged: " + provenance +
                              "): their results may not be comparable");
  }
  h5::WriteAttribute(root, "provenance_warning",
                     report.warnings.empty() ? std::string() : report.warnings.front());
  WarnOfMissedPrecisionTargets(records, &report);
  {
    // Columns over the merged jobs in job-id order, for h5py / pandas.
    const h5::Object summary = h5::CreateGroup(root, "summary");
    format::WriteColumns(summary, format::kSummaryColumns, records, sweep_keys);
    h5::AttachDimensionScale(summary,
                             std::string(format::Leaf(format::kSummaryColumns.front().entry.name)));
  }
  WriteComparison(root, CompareJobs(records, sweep_keys));
  file.Commit();
  return report;
}

}  // namespace uavsec
