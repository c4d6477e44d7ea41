#include "uavsec/campaign/runner.h"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "uavsec/error.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/evaluation_file.h"
#include "uavsec/io/hdf5_interface.h"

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

// Creates dir/jobs and the identity file, or checks that an existing one is this campaign's.
void PrepareDirectory(const Campaign& c, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "jobs", ec);
  if (ec) throw FileError("cannot create campaign directory '" + dir + "': " + ec.message());
  const fs::path identity = fs::path(dir) / kIdentityFile;
  if (fs::exists(identity)) {
    const auto existing = ReadCampaignIdentity(dir);
    const auto it = existing.find("hash");
    if (it == existing.end() || it->second != c.Hash()) {
      throw InputError("'" + dir + "' holds results of a different campaign (hash " +
                       (it == existing.end() ? "none" : it->second) + ", this campaign " +
                       c.Hash() + "): use another --out directory");
    }
    return;
  }
  const std::string temp = identity.string() + "." + std::to_string(::getpid()) + h5::kTempSuffix;
  {
    std::ofstream out(temp);
    out << IdentityText(c);
    if (!out) throw FileError("cannot write '" + temp + "'");
  }
  h5::SyncPath(temp);
  fs::rename(temp, identity, ec);
  if (ec) throw FileError("cannot publish '" + identity.string() + "': " + ec.message());
  h5::SyncDirectoryOf(identity.string());
}

std::string Describe(const Campaign& c, const Job& job) {
  std::ostringstream out;
  out << "job " << job.id << " " << AlgorithmName(job.algorithm);
  for (size_t k = 0; k < c.sweeps.size(); ++k) out << " " << c.sweeps[k].key << "=" << job.sweep[k];
  if (c.replications > 1) out << " rep " << job.replication;
  return out.str();
}

// Plans and evaluates one job and publishes its file. Returns the failure reason ("" if ok).
std::string RunJob(const Campaign& c, const Job& job, const std::string& path) {
  const std::string started = UtcTimestamp();
  std::string reason;
  h5::AtomicFile file(path);
  const h5::Object& root = file.root();
  WriteProvenance(root, kJobFormat, kDesignFormatVersion);
  try {
    const Scenario s = MakeScenario(job.values);
    PlannerOptions planner;
    planner.max_iterations = c.max_iterations;
    const PlanResult plan = Plan(s, job.algorithm, planner);
    if (!plan.summary.converged) {
      reason = "planner did not converge (" + TerminationName(plan.summary.termination) +
               "): " + plan.summary.termination_message;
    }
    EvaluationOptions eo = c.evaluation;
    eo.seed = job.seed;
    eo.stream = static_cast<std::uint32_t>(job.point);
    eo.threads = 1;
    const Evaluation ev = Evaluate(s, plan.design, eo);
    WriteDesignContents(root, s, AlgorithmName(job.algorithm), plan);
    WriteEvaluationGroup(root, ev, eo, CheckFeasibility(s, plan.design));
    if (!ev.bound_holds && reason.empty()) reason = "a Jensen bound is violated (see evaluation/)";
  } catch (const std::exception& e) {
    reason = std::string("error: ") + e.what();
    h5::WriteAttribute(root, "algorithm", AlgorithmName(job.algorithm));
  }
  h5::WriteAttribute(root, "job_id", static_cast<std::int64_t>(job.id));
  h5::WriteAttribute(root, "point", static_cast<std::int64_t>(job.point));
  h5::WriteAttribute(root, "replication", static_cast<std::int64_t>(job.replication));
  h5::WriteAttribute(root, "campaign_name", c.name);
  h5::WriteAttribute(root, "campaign_hash", c.Hash());
  h5::WriteAttribute(root, "status", std::string(reason.empty() ? "ok" : "failed"));
  h5::WriteAttribute(root, "failure_reason", reason);
  h5::WriteAttribute(root, "started_utc", started);
  h5::WriteAttribute(root, "finished_utc", UtcTimestamp());
  file.Commit();
  return reason;
}

// Predicted seconds of one job from the planning benchmark and the kernel's throughput on one
// core of this machine kind (see README); a rough guide, not a promise.
double EstimateJobSeconds(const Campaign& c, const Job& job) {
  const Scenario s = MakeScenario(job.values);
  const double ms_per_slot = job.algorithm == Algorithm::kPowerAndTrajectory ? 3.5
                             : job.algorithm == Algorithm::kPowerBestEffort  ? 0.1
                                                                             : 0.8;
  const double samples =
      c.evaluation.rel_stderr > 0 ? 1e6 : static_cast<double>(c.evaluation.samples_per_slot);
  return s.num_slots * (ms_per_slot * 1e-3 + samples / 1e8);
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
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (!id || !count) return {};
  const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
  const int first = min ? ParseCount(min, "SLURM_ARRAY_TASK_MIN") : 0;
  const int k = ParseCount(id, "SLURM_ARRAY_TASK_ID") - first + 1;
  const int m = ParseCount(count, "SLURM_ARRAY_TASK_COUNT");
  if (m < 1 || k < 1 || k > m) {
    throw InputError("SLURM_ARRAY_TASK_ID = " + std::string(id) + " is outside the array of " +
                     std::string(count) + " tasks (SLURM_ARRAY_TASK_MIN = " +
                     std::to_string(first) + "); use a contiguous --array range");
  }
  return {k, m};
}

std::string JobFileName(int id) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "job-%06d.h5", id);
  return buffer;
}

std::map<std::string, std::string> ReadCampaignIdentity(const std::string& dir) {
  const fs::path path = fs::path(dir) / kIdentityFile;
  std::ifstream in(path);
  if (!in) throw FileError("'" + dir + "' is not a campaign directory (no " + kIdentityFile + ")");
  std::map<std::string, std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) out[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return out;
}

RunReport RunCampaign(const Campaign& c, const std::string& dir, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  RunReport report;
  const std::vector<Job> jobs = MakeJobs(c);
  report.total_jobs = static_cast<int>(jobs.size());
  std::vector<const Job*> mine;
  for (const Job& job : jobs) {
    if (options.shard.Owns(job.id)) mine.push_back(&job);
  }
  report.shard_jobs = static_cast<int>(mine.size());
  if (options.dry_run) {
    for (const Job* job : mine) report.estimate_s += EstimateJobSeconds(c, *job);
    report.estimate_s /= std::max(1, std::min(options.threads, report.shard_jobs));
    return report;
  }
  PrepareDirectory(c, dir);
  const fs::path jobs_dir = fs::path(dir) / "jobs";
  // Discard this shard's temporaries: a killed run's unfinished jobs.
  for (const auto& entry : fs::directory_iterator(jobs_dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 10 || name.rfind("job-", 0) != 0 ||
        name.find(h5::kTempSuffix) == std::string::npos) {
      continue;
    }
    const int id = std::atoi(name.substr(4, 6).c_str());
    if (options.shard.Owns(id)) {
      fs::remove(entry.path());
      ++report.discarded_temporaries;
    }
  }
  std::vector<const Job*> pending;
  for (const Job* job : mine) {
    const fs::path path = jobs_dir / JobFileName(job->id);
    if (!fs::exists(path)) {
      pending.push_back(job);
      continue;
    }
    ++report.skipped;
    const h5::Object f = h5::OpenFile(path.string(), false);
    if (h5::ReadStringAttribute(f, "status") != "ok") {
      ++report.failed;
      report.failures.push_back(Describe(c, *job) + ": " +
                                h5::ReadStringAttribute(f, "failure_reason"));
    }
  }
  std::mutex mutex;
  int done = report.skipped;
  std::string io_error;  // a job file that cannot be written stops the campaign
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, options.threads))
  for (size_t i = 0; i < pending.size(); ++i) {
    const Job& job = *pending[i];
    std::string reason;
    try {
      reason = RunJob(c, job, (jobs_dir / JobFileName(job.id)).string());
    } catch (const std::exception& e) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (io_error.empty()) io_error = Describe(c, job) + ": " + e.what();
      continue;
    }
    const std::lock_guard<std::mutex> lock(mutex);
    ++report.ran;
    ++done;
    if (!reason.empty()) {
      ++report.failed;
      report.failures.push_back(Describe(c, job) + ": " + reason);
    }
    if (options.progress) {
      options.progress(
          {done, report.shard_jobs, Describe(c, job),
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()});
    }
  }
  if (!io_error.empty()) throw FileError(io_error);
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace uavsec
