#include "uavsec/campaign/results.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <span>
#include <sstream>

#include "uavsec/campaign/runner.h"
#include "uavsec/error.h"
#include "uavsec/io/design_file.h"
#include "uavsec/model/design.h"
#include "uavsec/model/feasibility.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/sample/statistics.h"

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

std::vector<double> Column(const std::vector<JobRecord>& jobs, double JobRecord::*field) {
  std::vector<double> out;
  for (const JobRecord& j : jobs) out.push_back(j.*field);
  return out;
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

// Shapes of a job's datasets against its own n_slots (a job that failed before planning has
// none): q_m N+1 x 2, every per-slot dataset N.
void CheckJobShapes(const h5::Object& job) {
  if (!h5::Exists(job, "q_m")) return;
  const std::int64_t n = h5::ReadIntAttribute(job, "n_slots");
  const auto expect = [&](const h5::Object& g, const std::string& name,
                          const std::vector<std::uint64_t>& dims) {
    if (h5::ReadDoubleDataset(g, name).dims != dims) {
      throw FileError("dataset '" + name + "' of " + g.path() + " does not have the shape of " +
                      std::to_string(n) + " slots");
    }
  };
  const auto slots = static_cast<std::uint64_t>(n);
  expect(job, "q_m", {slots + 1, 2});
  for (const char* name : {"p_s_w", "p_u_w", "speed_mps", "energy_j"}) expect(job, name, {slots});
  if (!h5::Exists(job, "evaluation")) return;
  const h5::Object g = h5::OpenGroup(job, "evaluation");
  // Design-level datasets: flights, (format 2) one EE and one sample count per batch, and the
  // violations of an infeasible design (CheckJobContents refuses such a job).
  const std::set<std::string> design_level = {"flight_bits", "ee_chunk_bits_per_j",
                                              "ee_batch_bits_per_j", "batch_samples"};
  for (const std::string& name : h5::ListChildren(g)) {
    if (!design_level.count(name) && name.rfind("violation_", 0) != 0) expect(g, name, {slots});
  }
  if (h5::Exists(g, "batch_samples")) {
    const auto batches = h5::ReadDoubleDataset(g, "batch_samples").dims;
    if (batches.size() != 1 || batches[0] < 1 || batches[0] > kMaxBatches ||
        h5::ReadDoubleDataset(g, "ee_batch_bits_per_j").dims != batches) {
      throw FileError("datasets 'batch_samples' and 'ee_batch_bits_per_j' of " + g.path() +
                      " are not one value per batch for at most " + std::to_string(kMaxBatches) +
                      " batches");
    }
  }
}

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

}  // namespace

void CheckJobContents(const h5::Object& f, const std::string& path) {
  if (!h5::Exists(f, "q_m")) return;  // a job that failed before planning
  const std::string where = "job file '" + path + "' ";
  DesignFile d;
  try {
    d = ReadDesignFile(path);
  } catch (const InputError& e) {
    throw FileError(where + "holds an unreadable design: " + e.what());
  }
  // Every job's design passed the planner's feasibility check when it was written, so a
  // violation of constraints (1)-(4) here means the file was corrupted or edited.
  const FeasibilityReport report = CheckFeasibility(d.scenario, d.design);
  if (!report.Feasible()) {
    throw FileError(where +
                    "holds an infeasible design (corrupted or edited): " + report.Summary());
  }
  // The stored results must follow from the file's own design and samples: checksums cannot
  // tell an edit made through the HDF5 library.
  const auto agree = [](double stored, double recomputed) {
    return std::abs(stored - recomputed) <= 1e-12 * std::max(std::abs(recomputed), 1e-300);
  };
  const auto require = [&](bool ok, const std::string& what) {
    if (!ok) throw FileError(where + "is damaged or edited: " + what);
  };
  const DesignMetrics m = ComputeMetrics(d.scenario, d.design);
  require(agree(h5::ReadDoubleAttribute(f, "ee_bound_bits_per_j"), m.ee_bound_bits_per_j),
          "ee_bound_bits_per_j does not follow from its design");
  require(agree(h5::ReadDoubleAttribute(f, "ee_exact_bits_per_j"), m.ee_exact_bits_per_j),
          "ee_exact_bits_per_j does not follow from its design");
  require(agree(h5::ReadDoubleAttribute(f, "energy_j_total"), m.energy_j_total),
          "energy_j_total does not follow from its design");
  const bool ok = h5::ReadStringAttribute(f, "status") == "ok";
  if (!h5::Exists(f, "evaluation")) {
    require(!ok, "status ok without its evaluation group");
    return;
  }
  const h5::Object g = h5::OpenGroup(f, "evaluation");
  const auto u = h5::ReadDoubleDataset(g, "rate_u_mc").data;
  const auto e = h5::ReadDoubleDataset(g, "rate_e_mc").data;
  const auto secrecy = h5::ReadDoubleDataset(g, "secrecy_ergodic_mc").data;
  double sum = 0.0;
  for (size_t i = 0; i < secrecy.size(); ++i) {
    require(secrecy[i] == std::max(0.0, u[i] - e[i]), "secrecy_ergodic_mc of slot " +
                                                          std::to_string(i + 1) +
                                                          " is not [rate_u_mc - rate_e_mc]^+");
    sum += secrecy[i];
  }
  const double ee = d.scenario.bandwidth_hz * d.scenario.slot_s * sum / m.energy_j_total;
  require(agree(h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j"), ee),
          "evaluation/ee_ergodic_bits_per_j does not follow from its per-slot rates");
}

JobRecord ReadJobRecord(const h5::Object& obj, const std::vector<std::string>& sweep_keys) {
  JobRecord r;
  r.id = static_cast<int>(h5::ReadIntAttribute(obj, "job_id"));
  r.point = static_cast<int>(h5::ReadIntAttribute(obj, "point"));
  r.replication = static_cast<int>(h5::ReadIntAttribute(obj, "replication"));
  r.algorithm = h5::ReadStringAttribute(obj, "algorithm");
  r.status = h5::ReadStringAttribute(obj, "status");
  r.failure_reason = h5::ReadStringAttribute(obj, "failure_reason");
  r.campaign_hash = h5::ReadStringAttribute(obj, "campaign_hash");
  for (const std::string& key : sweep_keys) {
    r.sweep.push_back(h5::HasAttribute(obj, key) ? h5::ReadDoubleAttribute(obj, key)
                                                 : std::nan(""));
  }
  if (!h5::Exists(obj, "evaluation")) return r;
  r.evaluated = true;
  const h5::Object g = h5::OpenGroup(obj, "evaluation");
  r.ee_bound = h5::ReadDoubleAttribute(obj, "ee_bound_bits_per_j");
  r.ee_exact = h5::ReadDoubleAttribute(obj, "ee_exact_bits_per_j");
  r.energy_j = h5::ReadDoubleAttribute(obj, "energy_j_total");
  r.converged = static_cast<int>(h5::ReadIntAttribute(obj, "converged"));
  if (h5::HasAttribute(obj, "winning_start_kind")) {
    r.winning_start_kind = h5::ReadStringAttribute(obj, "winning_start_kind");
    // Over the best of all starts (for P&T the kept design; for P&T-exact, whose kept design
    // maximizes the exact EE instead, the best bound EE among its P&T starts).
    const double own = h5::ReadDoubleAttribute(obj, "own_best_ee_bound_bits_per_j");
    const double best =
        std::max(own, h5::ReadDoubleAttribute(obj, "benchmark_start_best_ee_bound_bits_per_j"));
    if (best > 0) r.own_start_over_best = own / best;
  }
  r.ee_ergodic = h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j");
  r.ee_ergodic_stderr = h5::ReadDoubleAttribute(g, "ee_ergodic_stderr");
  r.min_z_u = h5::ReadDoubleAttribute(g, "min_z_u");
  r.min_z_e = h5::ReadDoubleAttribute(g, "min_z_e");
  r.slots_violating = static_cast<int>(h5::ReadIntAttribute(g, "slots_violating"));
  const auto gap_u = h5::ReadDoubleDataset(g, "gap_u").data,
             gap_e = h5::ReadDoubleDataset(g, "gap_e").data;
  r.slots = static_cast<int>(gap_u.size());
  r.max_gap_u = gap_u.empty() ? 0.0 : *std::max_element(gap_u.begin(), gap_u.end());
  r.max_gap_e = gap_e.empty() ? 0.0 : *std::max_element(gap_e.begin(), gap_e.end());
  auto to_vector = [](const std::vector<double>& v) {
    return Eigen::VectorXd(
        Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
  };
  if (h5::Exists(g, "ee_batch_bits_per_j")) {
    r.ee_batches = to_vector(h5::ReadDoubleDataset(g, "ee_batch_bits_per_j").data);
    r.batch_samples = to_vector(h5::ReadDoubleDataset(g, "batch_samples").data);
  } else if (h5::Exists(g, "ee_chunk_bits_per_j")) {
    // Format 1: one entry per full chunk of chunk_samples.
    r.ee_batches = to_vector(h5::ReadDoubleDataset(g, "ee_chunk_bits_per_j").data);
    r.batch_samples = Eigen::VectorXd::Constant(
        r.ee_batches.size(), static_cast<double>(h5::ReadIntAttribute(g, "chunk_samples")));
  }
  if (h5::HasAttribute(g, "deterministic_slots_u")) {
    r.deterministic_slots_u = static_cast<int>(h5::ReadIntAttribute(g, "deterministic_slots_u"));
    r.deterministic_slots_e = static_cast<int>(h5::ReadIntAttribute(g, "deterministic_slots_e"));
    r.max_deterministic_residual =
        std::max(h5::ReadDoubleAttribute(g, "max_deterministic_residual_u"),
                 h5::ReadDoubleAttribute(g, "max_deterministic_residual_e"));
    r.audit_applicable = h5::ReadIntAttribute(g, "audit_applicable") != 0;
  }
  return r;
}

MergeReport MergeCampaign(const std::vector<std::string>& dirs, const std::string& out) {
  if (dirs.empty()) throw InputError("campaign merge needs at least one directory");
  h5::CheckOutputOutsideInputs("--out", out, dirs);
  h5::CheckWritableDestination(out);
  MergeReport report;
  CampaignIdentity identity;
  for (const std::string& dir : dirs) {
    CampaignIdentity other = ReadCampaignIdentity(dir);
    if (identity.hash.empty()) {
      identity = std::move(other);
      report.expected = identity.n_jobs;
    } else if (other.hash != identity.hash) {
      throw InputError("'" + dir + "' holds a different campaign (hash " + other.hash + ") than '" +
                       dirs.front() + "' (hash " + identity.hash + ")");
    }
  }
  const std::string& hash = identity.hash;
  const std::vector<std::string>& sweep_keys = identity.sweep_keys;
  // Job id -> file, refusing broken files and differing duplicates.
  static const std::regex kJobName(R"(job-(\d{6,7})\.h5)");
  std::map<int, std::string> files;
  for (const std::string& dir : dirs) {
    const fs::path jobs_dir = fs::path(dir) / "jobs";
    std::vector<fs::path> paths;
    std::error_code ec;
    if (!fs::is_directory(jobs_dir, ec)) {
      throw FileError("campaign directory '" + dir + "' has no jobs/ directory (damaged)");
    }
    for (fs::directory_iterator it(jobs_dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (std::regex_match(it->path().filename().string(), kJobName)) paths.push_back(it->path());
    }
    if (ec) throw FileError("cannot list '" + jobs_dir.string() + "': " + ec.message());
    std::sort(paths.begin(), paths.end());
    for (const fs::path& path : paths) {
      h5::Object f;
      std::int64_t id = -1;
      std::string job_hash;
      try {
        f = h5::OpenFile(path.string(), false);
        h5::VerifyContents(f);  // checksums of every dataset and attribute
        CheckJobShapes(f);
        id = h5::ReadIntAttribute(f, "job_id");
        job_hash = h5::ReadStringAttribute(f, "campaign_hash");
      } catch (const FileError& e) {
        throw FileError("job file '" + path.string() + "' is truncated or corrupted: " + e.what());
      }
      if (job_hash != hash) {
        throw FileError("job file '" + path.string() + "' belongs to another campaign (hash " +
                        job_hash + ", '" + dir + "' is campaign " + hash + ")");
      }
      if (path.filename().string() != JobFileName(static_cast<int>(id)) || id < 0 ||
          id >= report.expected) {
        throw FileError("job file '" + path.string() + "' is damaged: it holds job id " +
                        std::to_string(id) + " of [0, " + std::to_string(report.expected) + ")");
      }
      CheckJobContents(f, path.string());
      if (h5::Exists(f, "evaluation")) {
        // Every job of a campaign is evaluated alike, on its point's stream: a file evaluated
        // again by hand would pair unlike with unlike.
        const h5::Object g = h5::OpenGroup(f, "evaluation");
        if (h5::ReadIntAttribute(g, "stream") != h5::ReadIntAttribute(f, "point") ||
            (identity.samples_per_slot > 0 &&
             h5::ReadIntAttribute(g, "samples_per_slot") != identity.samples_per_slot)) {
          throw FileError("job file '" + path.string() +
                          "' was evaluated with another stream or sample count than its "
                          "campaign's (re-evaluated by hand?)");
        }
      }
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
  h5::RequireFreeSpace(out, job_bytes + job_bytes / 4 + (1 << 20));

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
  {
    const h5::Object jobs = h5::CreateGroup(root, "jobs");
    for (const auto& [id, path] : files) {
      const h5::Object f = h5::OpenFile(path, false);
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
  {
    // Columns over the merged jobs in job-id order, for h5py / pandas.
    const h5::Object summary = h5::CreateGroup(root, "summary");
    const std::uint64_t n = records.size();
    auto ints = [&](int JobRecord::*field) {
      std::vector<std::int64_t> v;
      for (const JobRecord& j : records) v.push_back(j.*field);
      return v;
    };
    h5::WriteDataset(summary, "job_id", ints(&JobRecord::id), {n}, "");
    h5::WriteDataset(summary, "point", ints(&JobRecord::point), {n}, "");
    h5::WriteDataset(summary, "replication", ints(&JobRecord::replication), {n}, "");
    std::vector<std::string> algorithms, status;
    for (const JobRecord& j : records)
      algorithms.push_back(j.algorithm), status.push_back(j.status);
    h5::WriteStringDataset(summary, "algorithm", algorithms);
    h5::WriteStringDataset(summary, "status", status);
    for (size_t k = 0; k < sweep_keys.size(); ++k) {
      std::vector<double> v;
      for (const JobRecord& j : records) v.push_back(j.sweep[k]);
      h5::WriteDataset(summary, sweep_keys[k], v, {n}, "");
    }
    h5::WriteDataset(summary, "ee_bound_bits_per_j", Column(records, &JobRecord::ee_bound), {n},
                     "bit/J");
    h5::WriteDataset(summary, "ee_exact_bits_per_j", Column(records, &JobRecord::ee_exact), {n},
                     "bit/J");
    h5::WriteDataset(summary, "ee_ergodic_bits_per_j", Column(records, &JobRecord::ee_ergodic), {n},
                     "bit/J");
    h5::WriteDataset(summary, "ee_ergodic_stderr", Column(records, &JobRecord::ee_ergodic_stderr),
                     {n}, "bit/J");
    h5::WriteDataset(summary, "energy_j_total", Column(records, &JobRecord::energy_j), {n}, "J");
    h5::WriteDataset(summary, "min_z_u", Column(records, &JobRecord::min_z_u), {n}, "1");
    h5::WriteDataset(summary, "min_z_e", Column(records, &JobRecord::min_z_e), {n}, "1");
    h5::WriteDataset(summary, "converged", ints(&JobRecord::converged), {n}, "");
    h5::WriteDataset(summary, "slots_violating", ints(&JobRecord::slots_violating), {n}, "");
  }
  WriteComparison(root, CompareJobs(records, sweep_keys));
  file.Commit();
  return report;
}

namespace {

// The paired standard error of x - y from their batch means, when both designs share one batch
// layout; nullopt otherwise. Campaign jobs of one point and replication share seed and stream
// (common random numbers), and the layout follows from the sample count.
std::optional<BatchMeansEstimate> PairedBatchMeans(const JobRecord& x, const JobRecord& y) {
  if (x.ee_batches.size() < 2 || x.ee_batches.size() != y.ee_batches.size() ||
      x.batch_samples.size() != x.ee_batches.size() || x.batch_samples != y.batch_samples) {
    return std::nullopt;
  }
  const Eigen::VectorXd d = x.ee_batches - y.ee_batches;
  return BatchMeans(
      std::span<const double>(d.data(), static_cast<size_t>(d.size())),
      std::span<const double>(x.batch_samples.data(), static_cast<size_t>(x.batch_samples.size())));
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
  for (const JobRecord& j : jobs) {
    if (!j.evaluated) continue;
    AuditSummary& a = c.audit;
    if (a.designs == 0) {
      a.min_z_u = a.min_z_e = std::numeric_limits<double>::infinity();
      a.min_truth_over_bound = std::numeric_limits<double>::infinity();
    }
    ++a.designs;
    a.designs_bound_below_truth += j.ee_bound <= j.ee_ergodic - kViolationZ * j.ee_ergodic_stderr;
    a.slots += j.slots;
    a.slots_violating += j.slots_violating;
    if (j.audit_applicable) {  // too few samples: the z scores test nothing
      a.min_z_u = std::min(a.min_z_u, j.min_z_u);
      a.min_z_e = std::min(a.min_z_e, j.min_z_e);
    }
    a.max_gap_u = std::max(a.max_gap_u, j.max_gap_u);
    a.max_gap_e = std::max(a.max_gap_e, j.max_gap_e);
    a.deterministic_slots_u += j.deterministic_slots_u;
    a.deterministic_slots_e += j.deterministic_slots_e;
    a.max_deterministic_residual =
        std::max(a.max_deterministic_residual, j.max_deterministic_residual);
    a.designs_audit_not_applicable += !j.audit_applicable;
    if (j.ee_bound > 0)
      a.min_truth_over_bound = std::min(a.min_truth_over_bound, j.ee_ergodic / j.ee_bound);
  }
  // Each reference of the registry against its benchmarks (AlgorithmInfo::compared_with).
  for (const AlgorithmInfo& info : Algorithms()) {
    const std::string& reference = info.name;
    if (info.role != ComparisonRole::kReference ||
        std::find(algorithms.begin(), algorithms.end(), reference) == algorithms.end()) {
      continue;
    }
    for (const auto& [point, replications] : replications_of) {
      for (const std::string& benchmark : algorithms) {
        if (std::none_of(info.compared_with.begin(), info.compared_with.end(),
                         [&](Algorithm b) { return AlgorithmName(b) == benchmark; })) {
          continue;
        }
        std::vector<double> ee_ref, ee_b, diffs, se_ref, se_b;
        std::vector<std::optional<BatchMeansEstimate>> paired;
        const JobRecord* any = nullptr;
        for (int r : replications) {
          const auto a = by_key.find({point, r, reference});
          const auto b = by_key.find({point, r, benchmark});
          if (a == by_key.end() || b == by_key.end()) continue;
          any = a->second;
          const JobRecord &x = *a->second, &y = *b->second;
          ee_ref.push_back(x.ee_ergodic), ee_b.push_back(y.ee_ergodic);
          se_ref.push_back(x.ee_ergodic_stderr), se_b.push_back(y.ee_ergodic_stderr);
          diffs.push_back(x.ee_ergodic - y.ee_ergodic);
          paired.push_back(PairedBatchMeans(x, y));
        }
        if (!any) continue;
        ComparisonRow row;
        row.point = point;
        row.sweep = any->sweep;
        row.reference = reference;
        row.benchmark = benchmark;
        row.replications = static_cast<int>(diffs.size());
        row.ee_reference = Mean(ee_ref);
        row.ee_benchmark = Mean(ee_b);
        row.diff = Mean(diffs);
        row.ee_reference_sd_seeds = SampleSd(ee_ref);
        row.ee_benchmark_sd_seeds = SampleSd(ee_b);
        if (diffs.size() == 1) {
          // One seed: the designs' own CIs (the per-sample stderr has ~samples - 1 degrees of
          // freedom, so the normal quantile) and the paired batch-means CI of the difference.
          const double z = StudentT95(std::numeric_limits<double>::infinity());
          row.ee_reference_ci = z * se_ref[0];
          row.ee_benchmark_ci = z * se_b[0];
          if (paired[0]) {
            row.diff_method = "batch means";
            row.diff_dof = paired[0]->dof;
            row.diff_ci = StudentT95(row.diff_dof) * paired[0]->stderr_;
          } else {
            row.diff_method = "independent";
            row.diff_dof = std::numeric_limits<double>::infinity();
            row.diff_ci = z * std::hypot(se_ref[0], se_b[0]);
          }
        } else {
          const double t = StudentT95(static_cast<double>(diffs.size() - 1));
          const double root_n = std::sqrt(static_cast<double>(diffs.size()));
          row.ee_reference_ci = t * SampleSd(ee_ref) / root_n;
          row.ee_benchmark_ci = t * SampleSd(ee_b) / root_n;
          row.diff_ci = t * SampleSd(diffs) / root_n;
          row.diff_method = "replications";
          row.diff_dof = static_cast<double>(diffs.size() - 1);
        }
        // Relative to a benchmark with no secrecy at all a gain is undefined (NaN), not 0.
        const double nan = std::numeric_limits<double>::quiet_NaN();
        row.gain_rel = row.ee_benchmark > 0 ? row.diff / row.ee_benchmark : nan;
        row.gain_rel_ci = row.ee_benchmark > 0 ? row.diff_ci / row.ee_benchmark : nan;
        // A difference below 1e-9 of the EE is rounding between (nearly) identical designs.
        row.significant =
            std::abs(row.diff) > std::max(row.diff_ci, 1e-9 * std::abs(row.ee_benchmark));
        row.margin = equivalence_rel * std::abs(row.ee_benchmark);
        row.verdict = VerdictName(Classify(row.diff, row.diff_ci, row.margin));
        DescribeWinningStarts(by_key, point, reference, &row);
        c.rows.push_back(row);
      }
    }
  }
  return c;
}

std::string Comparison::Table() const {
  std::ostringstream out;
  char line[512];
  std::string head;
  for (const std::string& k : sweep_keys) {
    std::snprintf(line, sizeof line, "%15s ", k.c_str());
    head += line;
  }
  std::snprintf(line, sizeof line, "%-10s %-6s %4s %22s %22s %20s %17s %4s %-12s %9s %8s\n",
                "reference", "vs", "reps", "EE ref (bit/J, 95%)", "EE bench (bit/J, 95%)",
                "diff (bit/J, 95%)", "gain % (95%)", "sig", "verdict", "ref start", "own/best");
  out << head << line;
  for (const ComparisonRow& r : rows) {
    for (double v : r.sweep) {
      std::snprintf(line, sizeof line, "%15.6g ", v);
      out << line;
    }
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
                "m = %.3g x EE bench. sig: the CI excludes 0 (Monte Carlo noise only).\n",
                equivalence_rel);
  out << line;
  const AuditSummary& a = audit;
  std::snprintf(
      line, sizeof line,
      "bound audit: %d designs, %d with the bound EE below the true ergodic EE; %d slots "
      "checked, %d violating (z < %.0f); over random slots min z_u %.2f, min z_e %.2f; "
      "deterministic slots UAV %d, E %d, largest rounding residual %.3g; max gap UAV %.4g, E %.4g "
      "bps/Hz; true/bound EE >= %.4f\n",
      a.designs, a.designs_bound_below_truth, a.slots, a.slots_violating, kViolationZ, a.min_z_u,
      a.min_z_e, a.deterministic_slots_u, a.deterministic_slots_e, a.max_deterministic_residual,
      a.max_gap_u, a.max_gap_e, a.min_truth_over_bound);
  out << line;
  if (!jobs_not_compared.empty()) {
    std::string ids;
    for (size_t i = 0; i < jobs_not_compared.size() && i < 20; ++i) {
      ids += (i ? ", " : "") + std::to_string(jobs_not_compared[i]);
    }
    if (jobs_not_compared.size() > 20) ids += ", ...";
    out << "not compared: " << jobs_not_compared.size()
        << " jobs failed or were not evaluated (job ids " << ids << ")\n";
  }
  if (a.designs_audit_not_applicable > 0) {
    std::snprintf(line, sizeof line,
                  "bound audit: %d designs had fewer than %lld samples per slot: their random "
                  "slots were not tested\n",
                  a.designs_audit_not_applicable, static_cast<long long>(kAuditMinSamples));
    out << line;
  }
  return out.str();
}

std::string Comparison::Csv() const {
  std::ostringstream out;
  out << "point";
  for (const std::string& k : sweep_keys) out << "," << k;
  out << ",reference,benchmark,replications,ee_reference_bits_per_j,ee_reference_ci95,"
         "ee_benchmark_bits_per_j,ee_benchmark_ci95,diff_bits_per_j,diff_ci95,gain_rel,gain_rel_"
         "ci95,"
         "significant,diff_method,diff_dof,equivalence_rel,equivalence_margin_bits_per_j,"
         "verdict,reference_winning_start,reference_own_over_best\n";
  out.precision(10);
  for (const ComparisonRow& r : rows) {
    out << r.point;
    for (double v : r.sweep) out << "," << v;
    out << "," << r.reference << "," << r.benchmark << "," << r.replications << ","
        << r.ee_reference << "," << r.ee_reference_ci << "," << r.ee_benchmark << ","
        << r.ee_benchmark_ci << "," << r.diff << "," << r.diff_ci << "," << r.gain_rel << ","
        << r.gain_rel_ci << "," << (r.significant ? 1 : 0) << "," << r.diff_method << ","
        << r.diff_dof << "," << equivalence_rel << "," << r.margin << "," << r.verdict << ","
        << r.reference_winning_start << "," << r.reference_own_over_best << "\n";
  }
  return out.str();
}

void WriteComparison(const h5::Object& parent, const Comparison& c) {
  if (h5::Exists(parent, "comparison")) h5::DeleteLink(parent, "comparison");
  const h5::Object g = h5::CreateGroup(parent, "comparison");
  const std::uint64_t n = c.rows.size();
  auto col = [&](const char* name, auto field, const char* units) {
    std::vector<double> v;
    for (const ComparisonRow& r : c.rows) v.push_back(static_cast<double>(r.*field));
    h5::WriteDataset(g, name, v, {n}, units);
  };
  std::vector<std::int64_t> points;
  std::vector<std::string> refs, benches;
  for (const ComparisonRow& r : c.rows)
    points.push_back(r.point), refs.push_back(r.reference), benches.push_back(r.benchmark);
  h5::WriteDataset(g, "point", points, {n}, "");
  h5::WriteStringDataset(g, "reference", refs);
  h5::WriteStringDataset(g, "benchmark", benches);
  for (size_t k = 0; k < c.sweep_keys.size(); ++k) {
    std::vector<double> v;
    for (const ComparisonRow& r : c.rows) v.push_back(r.sweep[k]);
    h5::WriteDataset(g, c.sweep_keys[k], v, {n}, "");
  }
  col("replications", &ComparisonRow::replications, "");
  col("ee_reference_bits_per_j", &ComparisonRow::ee_reference, "bit/J");
  col("ee_reference_ci95", &ComparisonRow::ee_reference_ci, "bit/J");
  col("ee_benchmark_bits_per_j", &ComparisonRow::ee_benchmark, "bit/J");
  col("ee_benchmark_ci95", &ComparisonRow::ee_benchmark_ci, "bit/J");
  col("diff_bits_per_j", &ComparisonRow::diff, "bit/J");
  col("diff_ci95", &ComparisonRow::diff_ci, "bit/J");
  col("gain_rel", &ComparisonRow::gain_rel, "1");
  col("gain_rel_ci95", &ComparisonRow::gain_rel_ci, "1");
  col("significant", &ComparisonRow::significant, "");
  col("diff_dof", &ComparisonRow::diff_dof, "");
  col("equivalence_margin_bits_per_j", &ComparisonRow::margin, "bit/J");
  col("reference_own_over_best", &ComparisonRow::reference_own_over_best, "1");
  {
    std::vector<std::string> methods, verdicts, won;
    for (const ComparisonRow& r : c.rows) {
      methods.push_back(r.diff_method), verdicts.push_back(r.verdict);
      won.push_back(r.reference_winning_start);
    }
    h5::WriteStringDataset(g, "diff_method", methods);
    h5::WriteStringDataset(g, "verdict", verdicts);
    h5::WriteStringDataset(g, "reference_winning_start", won);
  }
  h5::WriteAttribute(g, "equivalence_rel", c.equivalence_rel);
  h5::WriteAttribute(g, "jobs_not_compared", static_cast<std::int64_t>(c.jobs_not_compared.size()));
  const AuditSummary& a = c.audit;
  h5::WriteAttribute(g, "audit_designs", static_cast<std::int64_t>(a.designs));
  h5::WriteAttribute(g, "audit_designs_bound_below_truth",
                     static_cast<std::int64_t>(a.designs_bound_below_truth));
  h5::WriteAttribute(g, "audit_slots", static_cast<std::int64_t>(a.slots));
  h5::WriteAttribute(g, "audit_slots_violating", static_cast<std::int64_t>(a.slots_violating));
  h5::WriteAttribute(g, "audit_min_z_u", a.min_z_u);
  h5::WriteAttribute(g, "audit_min_z_e", a.min_z_e);
  h5::WriteAttribute(g, "audit_max_gap_u", a.max_gap_u);
  h5::WriteAttribute(g, "audit_max_gap_e", a.max_gap_e);
  h5::WriteAttribute(g, "audit_min_truth_over_bound", a.min_truth_over_bound);
  h5::WriteAttribute(g, "audit_deterministic_slots_u",
                     static_cast<std::int64_t>(a.deterministic_slots_u));
  h5::WriteAttribute(g, "audit_deterministic_slots_e",
                     static_cast<std::int64_t>(a.deterministic_slots_e));
  h5::WriteAttribute(g, "audit_max_deterministic_residual", a.max_deterministic_residual);
  h5::WriteAttribute(g, "audit_designs_not_applicable",
                     static_cast<std::int64_t>(a.designs_audit_not_applicable));
  h5::WriteAttribute(g, "table", c.Table());
  h5::WriteAttribute(g, "csv", c.Csv());
}

Comparison CompareMergedFile(const std::string& path, double equivalence_rel) {
  const h5::Object root = h5::OpenFile(path, false);
  h5::VerifyContents(root);
  if (!h5::HasAttribute(root, "format") ||
      h5::ReadStringAttribute(root, "format") != kCampaignFormat) {
    throw FileError("'" + path + "' is not a merged uavsec campaign file (uavsec campaign merge)");
  }
  const std::vector<std::string> keys = h5::ReadStringDataset(root, "sweep_keys");
  const h5::Object jobs = h5::OpenGroup(root, "jobs");
  std::vector<JobRecord> records;
  for (const std::string& name : h5::ListChildren(jobs)) {
    records.push_back(ReadJobRecord(h5::OpenGroup(jobs, name), keys));
  }
  return CompareJobs(records, keys, equivalence_rel);
}

}  // namespace uavsec
