#include "uavsec/campaign/status.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "uavsec/campaign/merge.h"
#include "uavsec/campaign/runner.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/h5/verify.h"
#include "uavsec/text.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;

// "%Y-%m-%dT%H:%M:%SZ" (UtcTimestamp) as seconds since the epoch; nullopt if it is not one.
std::optional<std::int64_t> ParseUtc(const std::string& text) {
  std::tm t{};
  char z = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &t.tm_year, &t.tm_mon, &t.tm_mday,
                  &t.tm_hour, &t.tm_min, &t.tm_sec, &z) != 7 ||
      z != 'Z') {
    return std::nullopt;
  }
  t.tm_year -= 1900;
  t.tm_mon -= 1;
  return std::int64_t{::timegm(&t)};
}

// Total length of the union of half-open intervals.
double UnionLength(std::vector<std::pair<std::int64_t, std::int64_t>> intervals) {
  std::sort(intervals.begin(), intervals.end());
  double total = 0;
  std::int64_t start = 0, end = 0;
  bool open = false;
  for (const auto& [a, b] : intervals) {
    if (open && a <= end) {
      end = std::max(end, b);
      continue;
    }
    if (open) total += static_cast<double>(end - start);
    start = a;
    end = b;
    open = true;
  }
  if (open) total += static_cast<double>(end - start);
  return total;
}

// Who holds the shard lock `path`: "" when nobody does (or it cannot be opened). Probes with a
// shared non-blocking flock, released at once; a running shard holds an exclusive one.
std::string LockHolder(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  std::string holder;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
    char buffer[256] = {};
    const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
    holder.assign(buffer, n > 0 ? static_cast<size_t>(n) : 0);
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    if (holder.empty()) holder = "a process starting up";
  }
  ::close(fd);  // also releases a shared lock taken
  return holder;
}

struct PublishedJob {
  std::string state, reason;
  std::optional<std::pair<std::int64_t, std::int64_t>> interval;
};

PublishedJob ReadPublished(const fs::path& path, const CampaignIdentity& identity, int id) {
  PublishedJob p;
  try {
    const h5::Object f = h5::OpenFile(path.string(), false);
    const std::string hash = h5::ReadStringAttribute(f, "campaign_hash");
    const std::int64_t job_id = h5::ReadIntAttribute(f, "job_id");
    const std::string status = h5::ReadStringAttribute(f, "status");
    if (hash != identity.hash) {
      p.state = "damaged";
      p.reason = "belongs to another campaign (hash " + hash + ")";
      return p;
    }
    if (job_id != id || (status != "ok" && status != "failed")) {
      p.state = "damaged";
      p.reason = "holds job_id " + std::to_string(job_id) + " with status '" + status + "'";
      return p;
    }
    try {
      h5::VerifyContents(f);  // checksums and seals, as merge and resume
      CheckCampaignJob(f, "it", identity, path.stem().string());  // what merge and resume check
    } catch (const FileError& e) {
      p.state = "damaged";
      p.reason = e.what();
      return p;
    }
    p.state = status == "ok" ? "done" : "failed";
    if (status == "failed") p.reason = h5::ReadStringAttribute(f, "failure_reason");
    if (h5::HasAttribute(f, "started_utc") && h5::HasAttribute(f, "finished_utc")) {
      const auto a = ParseUtc(h5::ReadStringAttribute(f, "started_utc"));
      const auto b = ParseUtc(h5::ReadStringAttribute(f, "finished_utc"));
      // Whole seconds: a timestamp's second counts, so that sub-second jobs take time.
      if (a && b && *b >= *a) p.interval = std::make_pair(*a, *b + 1);
    }
  } catch (const FileError& e) {
    p.state = "damaged";
    p.reason = std::string("does not open: ") + e.what();
  }
  return p;
}

using Interval = std::pair<std::int64_t, std::int64_t>;  // [started, finished + 1) in seconds

// The shardings runs have used, from their lock files, and who holds each lock.
struct ShardLocks {
  std::set<int> counts;                                // M of every K/M seen (1 if none)
  std::map<std::pair<int, int>, std::string> holders;  // {K, M}: LockHolder
};

ShardLocks ReadShardLocks(const std::string& dir) {
  ShardLocks locks;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::optional<Shard> lock = ShardOfLockName(name);
    if (!lock) continue;
    const int k = lock->index, count = lock->count;
    if (count < 1 || k < 1 || k > count) continue;
    locks.counts.insert(count);
    locks.holders[{k, count}] = LockHolder(it->path());
  }
  if (ec) throw FileError("cannot list '" + dir + "': " + ec.message());
  if (locks.counts.empty()) locks.counts.insert(1);
  return locks;
}

// Every shard of every sharding in `locks`, with the process running it.
std::vector<ShardStatus> ListShards(const ShardLocks& locks) {
  std::vector<ShardStatus> shards;
  for (int count : locks.counts) {
    for (int k = 1; k <= count; ++k) {
      ShardStatus shard;
      shard.shard = {k, count};
      const auto holder = locks.holders.find({k, count});
      shard.running = holder != locks.holders.end() ? holder->second : "";
      shards.push_back(shard);
    }
  }
  return shards;
}

// The published files and temporaries under jobs/, by job id.
struct JobFiles {
  std::set<int> published;
  std::map<int, std::vector<durable::TemporaryInfo>> temporaries;
  int abandoned_temporaries = 0;  // this host's, of dead writers
};

JobFiles ListJobFiles(const fs::path& jobs_dir) {
  JobFiles files;
  std::error_code ec;
  if (fs::exists(jobs_dir, ec)) {
    for (fs::directory_iterator it(jobs_dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (const std::optional<int> id = text::JobIdOf(name, ".h5")) {
        files.published.insert(*id);
        continue;
      }
      const std::optional<durable::TemporaryInfo> t = durable::ParseTemporaryName(name);
      const std::optional<int> id = t ? text::JobIdOf(t->output, ".h5") : std::nullopt;
      if (!id) continue;
      files.temporaries[*id].push_back(*t);
      if (t->local && !t->alive) ++files.abandoned_temporaries;
    }
  }
  if (ec) throw FileError("cannot list '" + jobs_dir.string() + "': " + ec.message());
  return files;
}

// Job `id`'s state from its files, and the interval it was worked on when it is published.
JobState StateOfJob(int id, const CampaignIdentity& identity, const fs::path& jobs_dir,
                    const JobFiles& files, std::optional<Interval>* interval) {
  JobState job;
  job.id = id;
  if (!identity.algorithms.empty()) {
    job.algorithm = identity.algorithms[id % identity.algorithms.size()];
  }
  const auto temporaries = files.temporaries.find(id);
  if (files.published.count(id)) {
    PublishedJob p = ReadPublished(jobs_dir / JobFileName(id), identity, id);
    job.state = p.state;
    job.reason = p.reason;
    *interval = p.interval;
  } else if (temporaries != files.temporaries.end()) {
    job.state = "abandoned";
    for (const durable::TemporaryInfo& t : temporaries->second) {
      job.pid = t.pid;
      if (t.alive) {
        job.state = "in_flight";
        if (!t.local) job.reason = "written on another host (tag " + t.host_tag + ")";
        break;
      }
    }
  } else {
    job.state = "missing";
  }
  return job;
}

void CountJob(const JobState& job, ShardStatus* shard) {
  ++shard->jobs;
  if (job.state == "done") ++shard->done;
  if (job.state == "failed") ++shard->failed;
  if (job.state == "damaged") ++shard->damaged;
  if (job.state == "in_flight") ++shard->in_flight;
  if (job.state == "abandoned") ++shard->abandoned;
  if (job.state == "missing") ++shard->missing;
}

// The shard's busy time and the ETA of its unpublished jobs at that pace (ShardStatus).
void SetEta(const std::vector<Interval>& intervals, ShardStatus* shard) {
  shard->busy_s = UnionLength(intervals);
  const int remaining = shard->jobs - shard->Published();
  if (remaining == 0) {
    shard->eta_s = 0;
  } else if (!intervals.empty()) {
    shard->eta_s = shard->busy_s / static_cast<double>(intervals.size()) * remaining;
  }
}

}  // namespace

CampaignStatus ReadCampaignStatus(const std::string& dir) {
  const CampaignIdentity identity = ReadCampaignIdentity(dir);
  CampaignStatus s;
  s.dir = dir;
  s.name = identity.name;
  s.hash = identity.hash;
  s.n_jobs = identity.n_jobs;
  // Shards own scenario points, each with its jobs of every truth model.
  const int jobs_per_point =
      std::max(1, identity.replications * static_cast<int>(identity.algorithms.size()) *
                      identity.truth_models);
  const fs::path jobs_dir = fs::path(dir) / "jobs";
  const ShardLocks locks = ReadShardLocks(dir);
  const JobFiles files = ListJobFiles(jobs_dir);
  s.abandoned_temporaries = files.abandoned_temporaries;
  s.shards = ListShards(locks);
  std::vector<std::vector<Interval>> intervals(s.shards.size());
  std::vector<Interval> all_intervals;
  for (int id = 0; id < s.n_jobs; ++id) {
    std::optional<Interval> interval;
    const JobState job = StateOfJob(id, identity, jobs_dir, files, &interval);
    const int point = id / jobs_per_point;
    CountJob(job, &s.total);
    if (interval) all_intervals.push_back(*interval);
    for (size_t i = 0; i < s.shards.size(); ++i) {
      if (!s.shards[i].shard.Owns(point)) continue;
      CountJob(job, &s.shards[i]);
      if (interval) intervals[i].push_back(*interval);
    }
    if (job.state != "done") s.not_done.push_back(job);
  }
  for (size_t i = 0; i < s.shards.size(); ++i) SetEta(intervals[i], &s.shards[i]);
  SetEta(all_intervals, &s.total);
  return s;
}

}  // namespace uavsec
