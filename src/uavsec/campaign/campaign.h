#ifndef UAVSEC_CAMPAIGN_CAMPAIGN_H_
#define UAVSEC_CAMPAIGN_CAMPAIGN_H_

#include <compare>
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "uavsec/io/design_import.h"
#include "uavsec/model/scenario.h"
#include "uavsec/model/truth.h"
#include "uavsec/options.h"
#include "uavsec/plan/planner.h"
#include "uavsec/plan/planner_options.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {

// One swept scenario key and its values, in file order.
struct Sweep {
  std::string key;
  std::vector<double> values;
};

// A design made outside uavsec, named in the campaign file's [designs] section: `label = pattern`,
// the pattern a path (relative to the campaign file) with {KEY} for a scenario sweep key's value
// at the point. The file of every scenario point is imported (ImportDesign, feasible only) when the
// campaign file is read, before any work; its SHA-256 enters the campaign's identity.
struct ExternalDesignEntry {
  std::string label;    // its `algorithm` in every file and comparison
  std::string pattern;  // as written
  // One per scenario point: the import (source_file the pattern's path as written, relative to the
  // campaign file, so job files do not depend on the working directory) and the path it was read
  // from.
  std::vector<DesignImport> imports;
  std::vector<std::string> paths;
};

// What a job evaluates: the design of one of uavsec's algorithms, planned at the job's scenario
// point, or the campaign's external design `index` (Campaign::external_designs), imported for it.
struct ExternalDesignId {
  int index = 0;
  auto operator<=>(const ExternalDesignId&) const = default;
};
using DesignSource = std::variant<Algorithm, ExternalDesignId>;

// A campaign file, resolved: the base scenario (file + overrides), the sweeps, the algorithms,
// the Monte Carlo settings and the replications. See data/campaigns/ and docs/campaigns.md.
struct Campaign {
  std::string name;
  std::string source_path;  // the campaign file
  ScenarioValues base;      // base scenario file values with [scenario] overrides applied
  std::vector<Sweep> sweeps;
  std::vector<Algorithm> algorithms;
  // [designs], in file order: after the algorithms in the job list, compared like benchmarks.
  std::vector<ExternalDesignEntry> external_designs;
  int replications = 1;
  std::uint64_t seed = 1;
  EvaluationOptions evaluation;  // seed and stream are set per job
  // Kernel instruction set as written ("auto" or a pinned one, resolved into evaluation.isa on
  // the machine reading the file); a pinned one is part of the identity hash.
  std::string kernel_isa = "auto";
  // The planner option campaigns set (kPlannerKeys' file keys); every job plans with it.
  int max_iterations = PlannerOptions{}.max_iterations;
  // The truth models every design is evaluated under (model/truth.h), in job-list order: the
  // [truth] section's keys, with the truth keys of [sweep] swept over them, as a product of the
  // truth sweeps (truth_sweep = product, the default) or one sweep at a time with the other keys
  // at their [truth] values (truth_sweep = union; a model met twice is kept once). A key that is
  // absent from a model is the paper's (the sweep word "paper", or the key's own word for it:
  // "LoS", "Rayleigh"). Empty when the file has neither: one model, the paper's, and the campaign
  // (hash, job list, job files) is that of a campaign file without truth models.
  std::vector<TruthValues> truth_models;
  std::string truth_sweep = "product";
  // The truth keys given in any model (kTruthKeys order): sweep columns of merge and compare,
  // NaN where a model leaves the key absent.
  std::vector<std::string> truth_keys;

  // Canonical text of everything that determines the results (not threads, not paths), and its
  // FNV-1a 64-bit hash: two campaign files with the same hash produce the same job files.
  std::string CanonicalText() const;
  std::string Hash() const;
  // Scenario points (the product of the scenario sweeps: each is planned once per algorithm),
  // truth models (at least 1) and points = scenario points x truth models (what compare pairs in).
  int NumScenarioPoints() const;
  int NumTruthModels() const {
    return truth_models.empty() ? 1 : static_cast<int>(truth_models.size());
  }
  int NumPoints() const { return NumScenarioPoints() * NumTruthModels(); }
  int NumJobs() const {
    return NumPoints() * replications * static_cast<int>(DesignSources().size());
  }
  bool HasTruth() const { return !truth_models.empty(); }
  // Whether `a` is one of the campaign's algorithms (has jobs of its own).
  bool Runs(Algorithm a) const;
  // The designs of each point and replication, in job-list order: the algorithms, then the
  // external designs.
  std::vector<DesignSource> DesignSources() const;
  // The design's name in files and comparisons: the algorithm's, or the external design's label.
  std::string DesignName(const DesignSource& d) const;
};

// The numeric keys of a campaign file's [campaign] section that belong to the campaign itself;
// besides them the section has name, scenario and algorithms (text), and the file keys of
// kEvaluationKeys and kPlannerKeys.
inline constexpr OptionTable<Campaign, 2> kCampaignKeys{{
    {.name = "replications",
     .key = "replications",
     .member = &Campaign::replications,
     .range = {1, 100000},
     .help = "independent Monte Carlo seeds, derived from seed"},
    {.name = "seed",
     .key = "seed",
     .member = &Campaign::seed,
     .help = "campaign seed: replication r evaluates with ReplicationSeed(seed, r)"},
}};

// The most jobs a campaign may have (job files are named job-NNNNNN.h5, and the job list is held
// in memory).
inline constexpr int kMaxJobs = 1'000'000;

// FNV-1a 64-bit hash of `text` as 16 hex digits: the campaign hash of a canonical text.
std::string HashText(const std::string& text);

// Reads and validates a campaign file (INI, Boost.Program_options format). The base scenario
// path is relative to the campaign file. Every point of the sweep is validated as a scenario
// before this returns: a bad point is an InputError naming the key and the point, and a campaign of
// more than kMaxJobs jobs is an InputError. The base scenario is not validated on its own: a swept
// key's base value is used by no job.
Campaign ReadCampaignFile(const std::string& path);

// One job: one scenario point x truth model x replication x design; plan (once per scenario
// point and algorithm) or import (when the campaign file is read), then evaluate under the truth
// model.
struct Job {
  int id;           // position in the job list
  int point;        // scenario_point x truth models + truth_model: what compare pairs within
  int replication;  // 0-based
  DesignSource design;
  ScenarioValues values;      // the point's scenario
  std::vector<double> sweep;  // the point's value of each sweep key, then of each truth key
  std::uint64_t seed;         // Monte Carlo seed of the replication
  // The scenario point (also the common-random-number stream, the same under every truth model,
  // so that a paper truth model's jobs are those of a campaign without truth models) and the
  // truth model (index into Campaign::truth_models; 0 without), and its keys.
  int scenario_point = 0;
  int truth_model = 0;
  TruthValues truth;
  // The Monte Carlo stream: StreamOfPoint of the scenario point.
  int stream = 0;
};

// The job list in its documented order: scenario points in lexicographic order of the scenario
// sweep values (first sweep key slowest, last fastest), then truth models, then replications,
// then algorithms in file order, then external designs in file order.
std::vector<Job> MakeJobs(const Campaign& c);

// The common-random-number stream of scenario point `point` of the sweeps `keys` (in file order,
// the first slowest) of `sizes` values each: the index of the point with every planning-only key
// (ScenarioKey::plan_only) at its first value. Points that differ only in what is planned, such as
// designs for an uncertain and for a known E, so draw the same fading and E positions and pair;
// without such a sweep the stream is the point.
int StreamOfPoint(std::span<const std::string> keys, std::span<const int> sizes, int point);

// The Monte Carlo seed of replication r, derived from the campaign seed (SplitMix64).
std::uint64_t ReplicationSeed(std::uint64_t campaign_seed, int replication);

}  // namespace uavsec

#endif  // UAVSEC_CAMPAIGN_CAMPAIGN_H_
