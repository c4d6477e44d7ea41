#include "uavsec/campaign/runner.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <new>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "uavsec/campaign/merge.h"
#include "uavsec/campaign/results.h"
#include "uavsec/durable/files.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/h5/atomic_file.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/h5/library.h"
#include "uavsec/h5/verify.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/evaluation_file.h"
#include "uavsec/parallel.h"
#include "uavsec/text.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;

constexpr const char* kIdentityFile = "campaign.txt";

int ParseCount(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || v > 1'000'000) {
    throw InputError(what + " = '" + text + "' must be a whole number in [0, 1000000]");
  }
  return static_cast<int>(v);
}

std::string IdentityText(const Campaign& c) {
  std::ostringstream out;
  out << "hash = " << c.Hash() << "\nname = " << c.name << "\nn_jobs = " << c.NumJobs() << "\n";
  std::istringstream canonical(c.CanonicalText());
  for (std::string line; std::getline(canonical, line);) out << "# " << line << "\n";
  return out.str();
}

// Why dir/jobs could not be created, where the system's reason ("File exists", "Not a
// directory") would not say which path is in the way.
std::string CreateFailure(const std::string& dir, const std::error_code& ec) {
  std::error_code ignored;
  for (const fs::path& p : {fs::path(dir), fs::path(dir) / "jobs"}) {
    const fs::file_status link = fs::symlink_status(p, ignored);
    if (fs::is_symlink(link) && !fs::exists(p, ignored)) {
      return "'" + p.string() + "' is a symbolic link to a missing directory";
    }
    if (fs::exists(p, ignored) && !fs::is_directory(p, ignored)) {
      return "'" + p.string() + "' is not a directory";
    }
  }
  return durable::SystemReason(ec.value());
}

// Creates dir/jobs and the identity file, or checks that an existing one is this campaign's.
void PrepareDirectory(const Campaign& c, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "jobs", ec);
  if (ec)
    throw FileError("cannot create campaign directory '" + dir + "': " + CreateFailure(dir, ec));
  const fs::path identity = fs::path(dir) / kIdentityFile;
  const bool exists = fs::exists(identity, ec);
  if (ec) throw FileError("cannot read '" + identity.string() + "': " + ec.message());
  // Of two first runs into one new directory, one identity wins and the other checks against it.
  if (!exists && durable::WriteTextFileIfAbsent(identity.string(), IdentityText(c))) return;
  const CampaignIdentity existing = ReadCampaignIdentity(dir);
  if (existing.hash != c.Hash()) {
    // An external design's file edited since the directory was started: name it.
    for (const ExternalDesignEntry& d : c.external_designs) {
      for (size_t p = 0; p < d.imports.size(); ++p) {
        const auto it = existing.external_sha256.find({d.label, static_cast<int>(p)});
        if (it == existing.external_sha256.end() || it->second == d.imports[p].source_sha256) {
          continue;
        }
        throw InputError("external design " + d.label + "'s file '" + d.paths[p] +
                         "' (scenario point " + std::to_string(p) + ") has changed since '" + dir +
                         "' was started (SHA-256 " + d.imports[p].source_sha256 + ", was " +
                         it->second + "): restore it, or use another --out directory");
      }
    }
    throw InputError("'" + dir + "' holds results of a different campaign (hash " + existing.hash +
                     ", this campaign " + c.Hash() + "): use another --out directory");
  }
}

// Whether some point in [0, n_points) belongs to both shards.
bool Overlap(const Shard& a, const Shard& b, int n_points) {
  for (int p = a.index - 1; p < n_points; p += a.count) {
    if (b.Owns(p)) return true;
  }
  return false;
}

std::string ErrnoText() { return durable::SystemReason(errno); }

// flock() with a few retries: another run's overlap check holds a shared lock for an instant.
bool TryLock(int fd, int operation) {
  for (int attempt = 0; attempt < 10; ++attempt) {
    if (::flock(fd, operation | LOCK_NB) == 0) return true;
    if (errno != EWOULDBLOCK) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  errno = EWOULDBLOCK;
  return false;
}

// "process PID on HOST", as the lock's holder wrote it into the lock file.
std::string HolderOf(int fd) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    char buffer[256] = {};
    const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
    std::string text(buffer, n > 0 ? static_cast<size_t>(n) : 0);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    if (!text.empty()) return text;
    // The holder writes its name just after taking the lock.
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return "another process";
}

// Holds an exclusive flock on DIR/shard-K-of-M.lock while a shard runs, after checking that no
// live run holds a shard sharing jobs with it. The kernel releases the lock when the process
// ends, however it ends, so a killed run never blocks the next one; the lock files stay.
class ShardLock {
 public:
  ShardLock(const std::string& dir, const Shard& shard, int n_points,
            std::vector<std::string>* warnings) {
    const std::string name =
        "shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".lock";
    const fs::path path = fs::path(dir) / name;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw FileError("cannot create lock file '" + path.string() + "': " + ErrnoText());
    if (!TryLock(fd_, LOCK_EX)) {
      if (errno != EWOULDBLOCK) {
        // NFS without a lock daemon, some FUSE file systems: run, but say nothing guards it.
        warnings->push_back("cannot lock '" + path.string() + "' (" + ErrnoText() +
                            "): nothing stops a second run of this shard into '" + dir + "'");
        Release();
        return;
      }
      const std::string holder = HolderOf(fd_);
      Release();
      throw FileError("shard " + ShardText(shard) + " of '" + dir + "' is in use by " + holder +
                      ": wait for it to finish or stop it, then re-run");
    }
    char host[256] = {};
    if (::gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown");
    const std::string me = "process " + std::to_string(::getpid()) + " on " + host + "\n";
    if (::ftruncate(fd_, 0) != 0 ||
        ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
      const std::string why = ErrnoText();
      Release();
      throw FileError("cannot write lock file '" + path.string() + "': " + why);
    }
    // Another sharding of the same directory (K'/M') may share jobs with this one.
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string other_name = it->path().filename().string();
      const std::optional<Shard> other_shard = ShardOfLockName(other_name);
      if (other_name == name || !other_shard) continue;
      const Shard& other = *other_shard;
      if (other.count < 1 || other.index < 1 || other.index > other.count ||
          !Overlap(shard, other, n_points)) {
        continue;
      }
      const int other_fd = ::open(it->path().c_str(), O_RDONLY | O_CLOEXEC);
      if (other_fd < 0) continue;
      const bool free = ::flock(other_fd, LOCK_SH | LOCK_NB) == 0;
      const std::string holder = free ? "" : HolderOf(other_fd);
      ::close(other_fd);  // also releases the shared lock
      if (!free) {
        Release();
        throw FileError("shard " + ShardText(shard) + " shares jobs with shard " +
                        ShardText(other) + " of '" + dir + "', in use by " + holder +
                        ": wait for it to finish or stop it, then re-run");
      }
    }
    if (ec) {
      Release();
      throw FileError("cannot list '" + dir + "': " + durable::SystemReason(ec.value()));
    }
  }
  ~ShardLock() { Release(); }
  ShardLock(const ShardLock&) = delete;
  ShardLock& operator=(const ShardLock&) = delete;

 private:
  static std::string ShardText(const Shard& s) {
    return std::to_string(s.index) + "/" + std::to_string(s.count);
  }
  void Release() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  int fd_ = -1;
};

// Removes this shard's job temporaries whose writer, a process of this host, is dead: a killed
// run's unfinished jobs. A live writer's temporary, or another host's, is left alone.
// Returns how many were removed.
int DiscardTemporaries(const fs::path& jobs_dir, const Shard& shard, const std::vector<Job>& jobs) {
  int discarded = 0;
  std::error_code ec;
  for (fs::directory_iterator it(jobs_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::optional<std::string> output = durable::DeadLocalTemporaryOf(it->path().filename());
    const std::optional<int> job_id = output ? text::JobIdOf(*output, ".h5") : std::nullopt;
    if (!job_id) continue;
    const int id = *job_id;
    if (id >= static_cast<int>(jobs.size()) || !shard.Owns(jobs[id].scenario_point)) continue;
    std::error_code removed;
    fs::remove(it->path(), removed);
    if (removed) {
      throw FileError("cannot remove temporary '" + it->path().string() +
                      "': " + removed.message());
    }
    ++discarded;
  }
  if (ec) {
    throw FileError("cannot list '" + jobs_dir.string() +
                    "': " + durable::SystemReason(ec.value()));
  }
  return discarded;
}

// Checks a published job file before the run counts it as done; returns its status.
std::string CheckPublishedJob(const Campaign& c, const CampaignIdentity& identity, const Job& job,
                              const fs::path& path, std::string* failure_reason) {
  const std::string where = "job file '" + path.string() + "' ";
  h5::Object f;
  std::string hash, status;
  std::int64_t id = -1;
  try {
    f = h5::OpenFile(path.string(), false);
    h5::VerifyContents(f);  // checksums of every dataset and attribute
    hash = h5::ReadStringAttribute(f, "campaign_hash");
    id = h5::ReadIntAttribute(f, "job_id");
    status = h5::ReadStringAttribute(f, "status");
    *failure_reason = h5::ReadStringAttribute(f, "failure_reason");
  } catch (const FileError& e) {
    throw FileError(where + "is truncated, corrupted or edited (" + e.what() +
                    "): remove it to run the job again");
  }
  if (hash != c.Hash()) {
    throw FileError(where + "belongs to another campaign (hash " + hash + ", this campaign " +
                    c.Hash() + "): remove it or use another --out directory");
  }
  if (id != job.id || (status != "ok" && status != "failed")) {
    throw FileError(where + "is damaged (job_id " + std::to_string(id) + ", status '" + status +
                    "'): remove it to run the job again");
  }
  try {
    // What merge checks: its place in the job list, its contents, and an evaluation made as
    // this campaign evaluates this job (a later `uavsec evaluate` of the file would change what
    // the comparison pairs).
    CheckCampaignJob(f, "job file '" + path.string() + "'", identity, path.stem().string());
    if (status == "ok") {
      const h5::Object g = h5::OpenGroup(f, "evaluation");
      // Under this job's truth model: the evaluation group records the keys that differ from
      // the paper's model (evaluation_file.cc), no more and no fewer.
      const TruthValues truth = MakeTruth(job.truth, MakeScenario(job.values)).values;
      for (const TruthKey& k : kTruthKeys) {
        const std::string name(k.name);
        const bool recorded = h5::HasAttribute(g, name);
        if (recorded != truth.contains(name) ||
            (recorded && h5::ReadDoubleAttribute(g, name) != truth.at(name))) {
          throw FileError(where + "was evaluated under another truth model than this job's (" +
                          name + ")");
        }
      }
    }
  } catch (const FileError& e) {
    throw FileError(std::string(e.what()) + ": remove it to run the job again");
  }
  return status;
}

// Memory and thread limits are the environment's, not a property of a job: they stop the run
// (exit 3) instead of being recorded as the job's failure.
void RethrowIfEnvironmentError(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e) || dynamic_cast<const ResourceError*>(&e)) throw;
}

std::string Describe(const Campaign& c, const Job& job) {
  std::ostringstream out;
  out << "job " << job.id << " " << c.DesignName(job.design);
  for (size_t k = 0; k < c.sweeps.size(); ++k) out << " " << c.sweeps[k].key << "=" << job.sweep[k];
  if (c.HasTruth()) out << " truth model " << job.truth_model;
  if (c.replications > 1) out << " rep " << job.replication;
  return out.str();
}

// The design of one job at one point (an algorithm's plan, or an external design's import), or
// why there is none.
struct PointPlan {
  std::optional<PlanResult> plan;
  const DesignImport* import = nullptr;  // an external design's: its provenance
  std::string error;                     // "error: ..." when planning threw
};

// Plans the algorithms that the point's pending jobs need, each once and in PlanningOrder, every
// algorithm from the plans before it (P&T from the point's benchmark designs, P&T-exact from its
// P&T): the designs of planning each job alone. A prerequisite whose jobs a killed run already
// published is planned again rather than read back, so that a job file edited since can never
// become another design's start.
std::map<DesignSource, PointPlan> PlanPoint(const Campaign& c, const Scenario& s,
                                            const std::vector<Algorithm>& pending,
                                            const PlannerOptions& options) {
  std::vector<Algorithm> needed;
  auto add = [&](auto&& self, Algorithm a) -> void {
    if (std::find(needed.begin(), needed.end(), a) != needed.end()) return;
    needed.push_back(a);
    for (Algorithm p : Info(a).starts_from) {
      if (c.Runs(p)) self(self, p);
    }
  };
  for (Algorithm a : pending) add(add, a);
  std::map<DesignSource, PointPlan> out;
  PlannedDesigns planned;
  for (Algorithm a : PlanningOrder(needed)) {
    PointPlan& p = out[a];
    try {
      p.plan = Plan(s, a, options, planned);
      planned.emplace(a, *p.plan);
    } catch (const std::exception& e) {
      RethrowIfEnvironmentError(e);
      p.error = std::string("error: ") + e.what();
    }
  }
  return out;
}

// The designs of the point's pending jobs: the one place a job's design comes from. An
// algorithm's is planned (PlanPoint); an external design's is its import for the scenario point,
// made when the campaign file was read.
std::map<DesignSource, PointPlan> PointDesigns(const Campaign& c, const Scenario& s,
                                               const std::vector<const Job*>& pending,
                                               const PlannerOptions& options) {
  std::vector<Algorithm> algorithms;
  for (const Job* job : pending) {
    if (const Algorithm* a = std::get_if<Algorithm>(&job->design)) algorithms.push_back(*a);
  }
  std::map<DesignSource, PointPlan> out = PlanPoint(c, s, algorithms, options);
  for (const Job* job : pending) {
    if (const auto* e = std::get_if<ExternalDesignId>(&job->design)) {
      const DesignImport& import = c.external_designs.at(static_cast<size_t>(e->index))
                                       .imports.at(static_cast<size_t>(job->scenario_point));
      out[job->design] = {.plan = ImportedPlan(s, import), .import = &import, .error = {}};
    }
  }
  return out;
}

// Evaluates one job's plan and publishes its file. Returns the failure reason ("" if ok).
std::string PublishJob(const Campaign& c, const Job& job, const std::string& path,
                       const std::string& started, const Scenario& s, const PointPlan& point_plan) {
  std::string reason = point_plan.error;
  h5::AtomicFile file(path);
  const h5::Object& root = file.root();
  WriteProvenance(root, kJobFormat, kDesignFormatVersion);
  const std::string name = c.DesignName(job.design);
  if (!point_plan.plan) {
    h5::WriteAttribute(root, "algorithm", name);
  } else {
    try {
      const PlanResult& plan = *point_plan.plan;
      if (!plan.summary.converged && !point_plan.import) {
        reason = "planner did not converge (" + TerminationName(plan.summary.termination) +
                 "): " + plan.summary.termination_message;
      }
      EvaluationOptions eo = c.evaluation;
      eo.seed = job.seed;
      // Common random numbers: every algorithm, and every truth model, of a scenario point and
      // replication draws from the same seed and stream, as do the points that differ only in
      // planning-only keys (StreamOfPoint).
      eo.stream = static_cast<std::uint32_t>(job.stream);
      eo.threads = 1;
      const Evaluation ev = Evaluate(s, plan.design, eo, MakeTruth(job.truth, s));
      WriteDesignContents(root, s, name, plan);
      if (point_plan.import) WriteImportProvenance(root, *point_plan.import);
      WriteEvaluationGroup(root, ev, eo, CheckFeasibility(s, plan.design));
      // Under a truth model a failing bound is a finding (evaluation/finding_slots_u, _e), not a
      // bug: the job is ok.
      if (!ev.IsTruthModel() && !ev.bound_holds && reason.empty()) {
        reason = "a Jensen bound is violated (see evaluation/)";
      }
      if (!ev.eve_audit_holds && reason.empty()) {
        reason =
            "E's Monte Carlo rate disagrees with its exact value at an audited position "
            "(evaluation/eve_audit_max_abs_z)";
      }
    } catch (const std::exception& e) {
      RethrowIfEnvironmentError(e);
      reason = std::string("error: ") + e.what();
      h5::WriteAttribute(root, "algorithm", name);
    }
  }
  h5::WriteAttribute(root, "job_id", static_cast<std::int64_t>(job.id));
  h5::WriteAttribute(root, "point", static_cast<std::int64_t>(job.point));
  h5::WriteAttribute(root, "replication", static_cast<std::int64_t>(job.replication));
  if (c.HasTruth()) {
    // The truth model as the campaign gave it (the sweep columns of merge and compare; an
    // absent key is the paper's), next to the resolved one in evaluation/.
    h5::WriteAttribute(root, "scenario_point", static_cast<std::int64_t>(job.scenario_point));
    h5::WriteAttribute(root, "truth_model_index", static_cast<std::int64_t>(job.truth_model));
    for (const auto& [key, value] : job.truth) h5::WriteAttribute(root, key, value);
  }
  h5::WriteAttribute(root, "campaign_name", c.name);
  h5::WriteAttribute(root, "campaign_hash", c.Hash());
  h5::WriteAttribute(root, "status", std::string(reason.empty() ? "ok" : "failed"));
  h5::WriteAttribute(root, "failure_reason", reason);
  h5::WriteAttribute(root, "started_utc", started);
  h5::WriteAttribute(root, "finished_utc", UtcTimestamp());
  file.Commit();
  return reason;
}

// Wall time per sample of a truth model's evaluation over the paper's (its kernel draws four gains
// per sample), and of each audited E position under an uncertain E (E's links sampled again, about
// half a paper evaluation each), from bench/sample_bench. The Rician factor, the largest, stands
// for every truth model. For the estimate only: fixed per-slot and per-position costs (the exact
// rates by quadrature, the positions' exact EEs) make runs with few samples slower than estimated.
constexpr double kTruthKernelSlowdown = 2.5;
constexpr double kEveAuditSlowdown = 0.5;

// Predicted seconds of one job from the planning benchmark and the kernel's throughput on one
// core of this machine kind (bench/plan_bench, bench/sample_bench); a rough guide, not a promise.
// A design is planned once per point (replication 0's job carries it), with the prerequisites that
// are not the campaign's own jobs.
double EstimateJobSeconds(const Campaign& c, const Job& job) {
  const Scenario s = MakeScenario(job.values);
  auto planning_ms = [&](auto&& self, Algorithm a) -> double {
    double ms = Info(a).planning_ms_per_slot;
    for (Algorithm p : Info(a).starts_from) {
      if (!c.Runs(p)) ms += self(self, p);
    }
    return ms;
  };
  const Algorithm* algorithm = std::get_if<Algorithm>(&job.design);
  const double ms_per_slot = algorithm && job.replication == 0 && job.truth_model == 0
                                 ? planning_ms(planning_ms, *algorithm)
                                 : 0.0;
  double samples =
      c.evaluation.rel_stderr > 0 ? 1e6 : static_cast<double>(c.evaluation.samples_per_slot);
  if (!job.truth.empty()) {
    // The truth kernel, and E's links sampled again at each of eve_audit_positions positions.
    const Truth truth = MakeTruth(job.truth, s);
    const double per_sample =
        (truth.IsPaperAtNominal() ? 1.0 : kTruthKernelSlowdown) +
        (truth.eve_radius_m > 0 ? kEveAuditSlowdown * c.evaluation.eve_audit_positions : 0.0);
    samples *= per_sample;
  }
  return s.num_slots * (ms_per_slot * 1e-3 + samples / 1e8);
}

// Predicted wall time of the shard's jobs `mine` on `threads` threads: points run in parallel, a
// lone point's jobs do too.
double EstimateShardSeconds(const Campaign& c, const std::vector<const Job*>& mine, int threads) {
  double estimate_s = 0;
  std::set<int> points;
  for (const Job* job : mine) {
    estimate_s += EstimateJobSeconds(c, *job);
    points.insert(job->scenario_point);
  }
  const int parallel =
      points.size() == 1 ? static_cast<int>(mine.size()) : static_cast<int>(points.size());
  return estimate_s / std::max(1, std::min(threads, parallel));
}

// The shard's work, a point at a time: each of its designs is planned once and serves the
// point's jobs of every replication and truth model (planning does not depend on the seed).
struct PointWork {
  int point;
  std::vector<const Job*> pending;
};

// The points of `mine` with jobs still to run. A published job is skipped, after the checks
// merge makes of it (a failed one counts as failed).
std::vector<PointWork> PendingWork(const Campaign& c, const fs::path& jobs_dir,
                                   const std::vector<const Job*>& mine, RunReport* report) {
  std::vector<PointWork> work;
  const CampaignIdentity identity =
      ParseCampaignIdentity(IdentityText(c), "campaign '" + c.name + "'");
  for (const Job* job : mine) {
    if (work.empty() || work.back().point != job->scenario_point) {
      work.push_back({job->scenario_point, {}});
    }
    const fs::path path = jobs_dir / JobFileName(job->id);
    std::error_code ec;
    const bool published = fs::exists(path, ec);
    if (ec) throw FileError("cannot read '" + path.string() + "': " + ec.message());
    if (!published) {
      work.back().pending.push_back(job);
      continue;
    }
    ++report->skipped;
    std::string reason;
    if (CheckPublishedJob(c, identity, *job, path, &reason) != "ok") {
      ++report->failed;
      report->failures.push_back(Describe(c, *job) + ": " + reason);
    }
  }
  std::erase_if(work, [](const PointWork& w) { return w.pending.empty(); });
  return work;
}

// The threads a run may use: one without a thread-safe HDF5 (with a warning).
int RunThreads(int requested, std::vector<std::string>* warnings) {
  const int threads = std::max(1, requested);
  if (threads > 1 && !h5::LibraryIsThreadSafe()) {
    warnings->push_back(
        "this HDF5 library is not thread-safe: running one job at a time, "
        "not " +
        std::to_string(threads) + " (results are the same)");
    return 1;
  }
  return threads;
}

// What the points of a shard's run share.
struct ShardRun {
  const Campaign& c;
  const fs::path& jobs_dir;
  const std::function<void(const RunProgress&)>& progress;
  int inner_threads;  // per point: its planner's starts and its jobs
  std::chrono::steady_clock::time_point t0;
  std::mutex mutex = {};  // guards report and done
  RunReport* report;
  int done;  // jobs of the shard finished, run or skipped
};

// The plans of the point's pending jobs, planned on `threads` threads in scenario `*s`; a point
// that cannot be planned gives each job the error instead.
std::map<DesignSource, PointPlan> PlanWork(const Campaign& c, const PointWork& w, int threads,
                                           Scenario* s) {
  std::map<DesignSource, PointPlan> plans;
  try {
    *s = MakeScenario(w.pending.front()->values);
    PlannerOptions planner;
    planner.max_iterations = c.max_iterations;
    planner.threads = threads;
    plans = PointDesigns(c, *s, w.pending, planner);
  } catch (const std::exception& e) {
    RethrowIfEnvironmentError(e);
    for (const Job* job : w.pending) plans[job->design].error = std::string("error: ") + e.what();
  }
  return plans;
}

// Counts job `job`, published with failure reason `reason` ("" when ok), and reports progress.
void RecordJob(const Job& job, const std::string& reason, ShardRun* run) {
  const std::lock_guard<std::mutex> guard(run->mutex);
  RunReport& report = *run->report;
  ++report.ran;
  ++run->done;
  if (!reason.empty()) {
    ++report.failed;
    report.failures.push_back(Describe(run->c, job) + ": " + reason);
  }
  if (run->progress) {
    run->progress(
        {run->done, report.shard_jobs, Describe(run->c, job),
         std::chrono::duration<double>(std::chrono::steady_clock::now() - run->t0).count()});
  }
}

// Plans one point and publishes its pending jobs, in parallel on the run's inner threads.
void RunPoint(const PointWork& w, ShardRun* run) {
  const std::string started = UtcTimestamp();
  Scenario s;
  const std::map<DesignSource, PointPlan> plans = PlanWork(run->c, w, run->inner_threads, &s);
  ParallelFor(w.pending.size(), run->inner_threads, [&](size_t k) {
    const Job& job = *w.pending[k];
    std::string reason;
    try {
      reason = PublishJob(run->c, job, (run->jobs_dir / JobFileName(job.id)).string(), started, s,
                          plans.at(job.design));
    } catch (const std::exception& e) {
      RethrowIfEnvironmentError(e);
      throw FileError(Describe(run->c, job) + ": " + e.what());
    }
    RecordJob(job, reason, run);
  });
}

}  // namespace

Shard ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) throw InputError("--shard = '" + text + "' must be K/M");
  Shard s{ParseCount(text.substr(0, slash), "shard index K"),
          ParseCount(text.substr(slash + 1), "shard count M")};
  if (s.count < 1 || s.index < 1 || s.index > s.count) {
    throw InputError("--shard = '" + text + "' needs 1 <= K <= M");
  }
  return s;
}

Shard ShardFromEnvironment() {
  const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
  if (!id) return {};
  const auto variable = [&](const char* name) -> std::int64_t {
    const char* value = std::getenv(name);
    if (!value) {
      throw InputError("SLURM_ARRAY_TASK_ID = " + std::string(id) + " is set but " + name +
                       " is not, so the shard is unknown; pass --shard K/M");
    }
    return ParseCount(value, name);
  };
  const std::int64_t task = ParseCount(id, "SLURM_ARRAY_TASK_ID");
  const std::int64_t count = variable("SLURM_ARRAY_TASK_COUNT");
  const std::int64_t first = variable("SLURM_ARRAY_TASK_MIN");
  const std::int64_t step =
      std::getenv("SLURM_ARRAY_TASK_STEP") ? variable("SLURM_ARRAY_TASK_STEP") : 1;
  const std::int64_t last =
      std::getenv("SLURM_ARRAY_TASK_MAX") ? variable("SLURM_ARRAY_TASK_MAX") : first;
  const std::string array = "MIN = " + std::to_string(first) + ", MAX = " + std::to_string(last) +
                            ", STEP = " + std::to_string(step) +
                            ", COUNT = " + std::to_string(count);
  // Only a regular range MIN-MAX:STEP numbers its tasks MIN + (K-1) STEP, K = 1..COUNT.
  const bool regular = count >= 1 && step >= 1 &&
                       (!std::getenv("SLURM_ARRAY_TASK_MAX") || last == first + step * (count - 1));
  if (!regular) {
    throw InputError("the Slurm job array (SLURM_ARRAY_TASK_" + array +
                     ") is not a range MIN-MAX:STEP; use --array=MIN-MAX[:STEP] or --shard K/M");
  }
  if (task < first || (task - first) % step != 0 || (task - first) / step >= count) {
    throw InputError("SLURM_ARRAY_TASK_ID = " + std::string(id) +
                     " is not a task of the Slurm job array (SLURM_ARRAY_TASK_" + array +
                     "); use --array=MIN-MAX[:STEP] or --shard K/M");
  }
  return {static_cast<int>((task - first) / step + 1), static_cast<int>(count)};
}

std::optional<Shard> ShardOfLockName(std::string_view name) {
  std::optional<std::int64_t> index, count;
  if (!text::Consume(name, "shard-") || !(index = text::ConsumeDigits(name, 1, 7)) ||
      !text::Consume(name, "-of-") || !(count = text::ConsumeDigits(name, 1, 7)) ||
      name != ".lock") {
    return std::nullopt;
  }
  return Shard{static_cast<int>(*index), static_cast<int>(*count)};
}

std::string JobFileName(int id) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "job-%06d.h5", id);
  return buffer;
}

CampaignIdentity ReadCampaignIdentity(const std::string& dir) {
  const fs::path path = fs::path(dir) / kIdentityFile;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw FileError("'" + dir + "' is not a campaign directory (no " + kIdentityFile + ")");
  }
  return ParseCampaignIdentity(durable::ReadTextFile(path.string(), "campaign identity"),
                               "'" + path.string() + "'");
}

namespace {

// The `base` line's KEY=VALUE words (Campaign::CanonicalText: 17 significant digits).
std::vector<std::pair<std::string, double>> ParseBaseScenario(
    const std::vector<std::string>& words) {
  std::vector<std::pair<std::string, double>> out;
  for (const std::string& w : words) {
    const size_t eq = w.find('=');
    out.emplace_back(w.substr(0, eq), std::strtod(w.c_str() + std::min(eq + 1, w.size()), nullptr));
  }
  return out;
}

// A canonical text's line of the evaluation settings ("seed 7", "flights 1000", ...) into
// `identity`; false for any other line.
bool ReadEvaluationLine(const std::string& head, const std::string& value,
                        CampaignIdentity* identity) {
  if (head == "seed") {
    identity->seed = std::strtoull(value.c_str(), nullptr, 10);
  } else if (head == "samples_per_slot") {
    identity->samples_per_slot = std::strtoll(value.c_str(), nullptr, 10);
  } else if (head == "rel_stderr") {
    identity->rel_stderr = std::strtod(value.c_str(), nullptr);
  } else if (head == "max_samples_per_slot") {
    identity->max_samples_per_slot = std::strtoll(value.c_str(), nullptr, 10);
  } else if (head == "flights") {
    identity->flights = std::strtoll(value.c_str(), nullptr, 10);
  } else if (head == "kernel_isa") {
    identity->kernel_isa = value;
  } else {
    return false;
  }
  return true;
}

}  // namespace

CampaignIdentity ParseCampaignIdentity(const std::string& text, const std::string& shown_as) {
  std::istringstream in(text);
  const std::string damaged = shown_as + " is damaged or edited: ";
  CampaignIdentity identity;
  std::map<std::string, std::string> fields;
  std::string canonical;
  for (std::string line; std::getline(in, line);) {
    identity.text += line + "\n";
    if (line.rfind("# ", 0) == 0) {
      canonical += line.substr(2) + "\n";
      continue;
    }
    if (line.empty()) continue;
    const auto eq = line.find(" = ");
    if (eq == std::string::npos)
      throw FileError(damaged + "line '" + line + "' is not KEY = VALUE");
    fields[line.substr(0, eq)] = line.substr(eq + 3);
  }
  for (const char* key : {"hash", "name", "n_jobs"}) {
    if (!fields.count(key)) throw FileError(damaged + "it has no '" + key + " = ' line");
  }
  identity.hash = fields["hash"];
  identity.name = fields["name"];
  if (HashText(canonical) != identity.hash) {
    throw FileError(damaged + "its hash " + identity.hash + " is not that of its text (" +
                    HashText(canonical) + ")");
  }
  // The job count and name follow from the canonical text (see Campaign::CanonicalText).
  std::int64_t jobs = 1;
  bool have_algorithms = false, have_replications = false, have_name = false;
  std::vector<std::string> truth_keys;
  std::int64_t truth_models = 0;
  std::istringstream lines(canonical);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::string head;
    words >> head;
    std::vector<std::string> rest;
    for (std::string w; words >> w;) rest.push_back(w);
    if (head == "name") {
      have_name = true;
      const std::string name = line.size() > 5 ? line.substr(5) : "";
      if (name != identity.name) {
        throw FileError(damaged + "name = " + identity.name + ", its text says " + name);
      }
    } else if (head == "sweep" && !rest.empty()) {
      identity.sweep_keys.push_back(rest.front());
      std::vector<double>& values = identity.sweep_values.emplace_back();
      for (size_t k = 1; k < rest.size(); ++k)
        values.push_back(std::strtod(rest[k].c_str(), nullptr));
      jobs *= static_cast<std::int64_t>(rest.size() - 1);
    } else if (head == "base") {
      identity.base_scenario = ParseBaseScenario(rest);
    } else if (head == "truth_keys") {
      truth_keys = rest;  // sweep columns after the scenario sweeps' (campaign.h)
    } else if (head == "truth_model") {
      ++truth_models;
    } else if (head == "algorithms") {
      have_algorithms = true;
      identity.algorithms.insert(identity.algorithms.begin(), rest.begin(), rest.end());
    } else if (head == "external_design" && rest.size() == 1) {
      identity.algorithms.push_back(rest.front());  // after the algorithms (MakeJobs)
      identity.external_labels.push_back(rest.front());
    } else if (head == "external_file" && rest.size() == 3) {
      identity.external_sha256[{rest[0], std::atoi(rest[1].c_str())}] = rest[2];
    } else if (rest.size() == 1 && ReadEvaluationLine(head, rest.front(), &identity)) {
      continue;  // an evaluation setting: no job count in it
    } else if (head == "replications" && rest.size() == 1) {
      have_replications = true;
      const long replications = std::strtol(rest.front().c_str(), nullptr, 10);
      identity.replications = static_cast<int>(std::clamp(replications, 0l, 1'000'000l));
      jobs *= std::max(0l, replications);
    }
    jobs = std::min<std::int64_t>(jobs, kMaxJobs + 1ll);
  }
  jobs = std::min<std::int64_t>(jobs * static_cast<std::int64_t>(identity.algorithms.size()),
                                kMaxJobs + 1ll);
  jobs = std::min<std::int64_t>(jobs * std::max<std::int64_t>(1, truth_models), kMaxJobs + 1ll);
  identity.sweep_keys.insert(identity.sweep_keys.end(), truth_keys.begin(), truth_keys.end());
  identity.truth_models = static_cast<int>(std::clamp<std::int64_t>(truth_models, 1, kMaxJobs));
  if (!have_name || !have_algorithms || !have_replications || jobs < 1 || jobs > kMaxJobs) {
    throw FileError(damaged + "its text does not describe a campaign of 1 to " +
                    std::to_string(kMaxJobs) + " jobs");
  }
  if (fields["n_jobs"] != std::to_string(jobs)) {
    throw FileError(damaged + "n_jobs = " + fields["n_jobs"] + ", its text gives " +
                    std::to_string(jobs));
  }
  identity.n_jobs = static_cast<int>(jobs);
  return identity;
}

RunReport RunCampaign(const Campaign& c, const std::string& dir, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  RunReport report;
  const std::vector<Job> jobs = MakeJobs(c);
  report.total_jobs = static_cast<int>(jobs.size());
  std::vector<const Job*> mine;
  for (const Job& job : jobs) {
    if (options.shard.Owns(job.scenario_point)) mine.push_back(&job);
  }
  report.shard_jobs = static_cast<int>(mine.size());
  if (options.dry_run) {
    report.estimate_s = EstimateShardSeconds(c, mine, options.threads);
    return report;
  }
  PrepareDirectory(c, dir);
  const ShardLock lock(dir, options.shard, c.NumScenarioPoints(), &report.warnings);
  const fs::path jobs_dir = fs::path(dir) / "jobs";
  report.discarded_temporaries = DiscardTemporaries(jobs_dir, options.shard, jobs);
  const std::vector<PointWork> work = PendingWork(c, jobs_dir, mine, &report);
  report.threads = RunThreads(options.threads, &report.warnings);
  // Points run in parallel, one thread each; a lone point gets every thread for its planner's
  // starts and its jobs instead (results do not depend on the thread count). Every evaluation
  // runs on one thread, so a job file is the same however many points were pending.
  const int point_threads = std::min<int>(report.threads, static_cast<int>(work.size()));
  ShardRun run{.c = c,
               .jobs_dir = jobs_dir,
               .progress = options.progress,
               .inner_threads = point_threads > 1 ? 1 : report.threads,
               .t0 = t0,
               .report = &report,
               .done = report.skipped};
  // A job file that cannot be written stops the campaign: the first such error is rethrown.
  ParallelFor(work.size(), point_threads, [&](size_t i) { RunPoint(work[i], &run); });
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace uavsec
