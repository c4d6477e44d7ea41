#include "uavsec/io/job_file.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <set>

#include "uavsec/error.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/design_import.h"
#include "uavsec/io/formats.h"
#include "uavsec/model/design.h"
#include "uavsec/model/feasibility.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/plan/planner.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/sample/statistics.h"

namespace uavsec {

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
  if (h5::Exists(job, "accel_mps2")) expect(job, "accel_mps2", {slots + 1});
  if (!h5::Exists(job, "evaluation")) return;
  const h5::Object g = h5::OpenGroup(job, "evaluation");
  // Design-level datasets: flights, (format 2) one EE and one sample count per batch, and the
  // violations of an infeasible design (CheckJobContents refuses such a job).
  // Under a truth model also the finding slots (numbers 1..N, checked below) and, under an
  // uncertain E, one value per E position.
  const std::set<std::string> design_level = {"flight_bits",
                                              "ee_chunk_bits_per_j",
                                              "ee_batch_bits_per_j",
                                              "batch_samples",
                                              "finding_slots_u",
                                              "finding_slots_e",
                                              "eve_x_m",
                                              "eve_y_m",
                                              "eve_ee_bits_per_j"};
  for (const std::string& name : h5::ListChildren(g)) {
    if (!design_level.count(name) && name.rfind("violation_", 0) != 0) expect(g, name, {slots});
  }
  for (const char* name : {"finding_slots_u", "finding_slots_e"}) {
    if (!h5::Exists(g, name)) continue;
    const std::vector<std::int64_t> v = h5::ReadIntDataset(g, name);
    if (v.size() > slots ||
        std::any_of(v.begin(), v.end(), [&](std::int64_t k) { return k < 1 || k > n; })) {
      throw FileError("dataset '" + std::string(name) + "' of " + g.path() +
                      " is not a list of slots in [1, " + std::to_string(n) + "]");
    }
  }
  if (h5::Exists(g, "eve_ee_bits_per_j")) {
    const auto positions = h5::ReadDoubleDataset(g, "eve_ee_bits_per_j").dims;
    for (const char* name : {"eve_x_m", "eve_y_m"}) {
      if (positions.size() != 1 || h5::ReadDoubleDataset(g, name).dims != positions) {
        throw FileError("dataset '" + std::string(name) + "' of " + g.path() +
                        " is not one value per E position");
      }
    }
  }
  if (h5::Exists(g, "batch_samples")) {
    const auto batches = h5::ReadDoubleDataset(g, "batch_samples").dims;
    // A precision target stops each slot at its own count: no batch spans every slot.
    const std::uint64_t fewest = h5::ReadDoubleAttribute(g, "rel_stderr_target") > 0.0 ? 0 : 1;
    if (batches.size() != 1 || batches[0] < fewest || batches[0] > kMaxBatches ||
        h5::ReadDoubleDataset(g, "ee_batch_bits_per_j").dims != batches) {
      throw FileError("datasets 'batch_samples' and 'ee_batch_bits_per_j' of " + g.path() +
                      " are not one value per batch for at most " + std::to_string(kMaxBatches) +
                      " batches");
    }
  }
}

namespace {

// A stored value against its recomputation: equal but for the rounding of another summation
// order. Checksums cannot tell an edit made through the HDF5 library; this can.
bool AgreesToRounding(double stored, double recomputed) {
  return std::abs(stored - recomputed) <= 1e-12 * std::max(std::abs(recomputed), 1e-300);
}

// The design's feasibility and the EEs and energy the job stores beside it (DesignMetrics).
DesignMetrics CheckDesignOfJob(const h5::Object& job, const std::string& where,
                               DesignFile* design) {
  try {
    *design = ReadDesign(job);
  } catch (const InputError& e) {
    throw FileError(where + " holds an unreadable design: " + e.what());
  }
  // Every job's design passed the planner's feasibility check when it was written, so a
  // violation of constraints (1)-(4) here means the file was corrupted or edited.
  const FeasibilityReport report = CheckFeasibility(design->scenario, design->design);
  if (!report.Feasible()) {
    throw FileError(where +
                    " holds an infeasible design (corrupted or edited): " + report.Summary());
  }
  return CheckStoredDesignMetrics(job, *design, where, /*required=*/true);
}

using Require = std::function<void(bool ok, const std::string& what)>;

// The EE's standard error and CI as Evaluate derives them (delta method): each slot's
// [R_U - R_E]^+ stderr is hypot of the rates' stderrs, and the slots with a positive ergodic
// secrecy rate add their variances.
void CheckErgodicStderr(const h5::Object& g, const Require& require, double ee_per_rate) {
  const auto stderr_u = h5::ReadDoubleDataset(g, "rate_u_stderr").data;
  const auto stderr_e = h5::ReadDoubleDataset(g, "rate_e_stderr").data;
  const auto secrecy = h5::ReadDoubleDataset(g, "secrecy_ergodic_mc").data;
  const auto stderr_secrecy = h5::ReadDoubleDataset(g, "secrecy_ergodic_stderr").data;
  double variance = 0.0;
  for (size_t i = 0; i < secrecy.size(); ++i) {
    require(stderr_secrecy[i] == std::hypot(stderr_u[i], stderr_e[i]),
            "secrecy_ergodic_stderr of slot " + std::to_string(i + 1) +
                " is not the hypot of rate_u_stderr and rate_e_stderr");
    if (secrecy[i] > 0.0) variance += stderr_secrecy[i] * stderr_secrecy[i];
  }
  const double stderr_ = ee_per_rate * std::sqrt(variance);
  require(AgreesToRounding(h5::ReadDoubleAttribute(g, "ee_ergodic_stderr"), stderr_),
          "evaluation/ee_ergodic_stderr does not follow from its per-slot standard errors");
  const double ee = h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j");
  const double half_width = HalfWidth95(stderr_, ErgodicEeDof(h5::ReadVector(g, "samples")));
  require(AgreesToRounding(h5::ReadDoubleAttribute(g, "ee_ergodic_ci95_low"), ee - half_width) &&
              AgreesToRounding(h5::ReadDoubleAttribute(g, "ee_ergodic_ci95_high"), ee + half_width),
          "evaluation/ee_ergodic_ci95_low and _high are not its EE -+ the 95% half-width of its "
          "stderr");
}

// A fixed-count evaluation (no precision target) drew samples_per_slot in every slot, cut into
// the batches BatchSamples gives.
void CheckSampleCounts(const h5::Object& g, const Require& require) {
  if (h5::ReadDoubleAttribute(g, "rel_stderr_target") > 0.0) return;
  const std::int64_t per_slot = h5::ReadIntAttribute(g, "samples_per_slot");
  const Eigen::VectorXd samples = h5::ReadVector(g, "samples");
  require((samples.array() == static_cast<double>(per_slot)).all(),
          "evaluation/samples is not samples_per_slot = " + std::to_string(per_slot) +
              " in every slot");
  if (!h5::Exists(g, "batch_samples")) return;  // format 1: chunks, not batches
  require(h5::ReadDoubleDataset(g, "batch_samples").data == BatchSamples(per_slot),
          "evaluation/batch_samples is not the batch layout of " + std::to_string(per_slot) +
              " samples per slot");
}

// The audit's summaries follow from its per-slot z scores (Evaluate): each minimum is over the
// random slots (all of them when no slot is deterministic, some otherwise), a random slot
// violates when the audit is applicable and a z is below kViolationZ, deterministic slots may
// add violations of their own, and the bound holds when no slot violates.
void CheckAudit(const h5::Object& g, const Require& require) {
  const auto z_u = h5::ReadDoubleDataset(g, "z_u").data, z_e = h5::ReadDoubleDataset(g, "z_e").data;
  const bool applicable =
      !h5::HasAttribute(g, "audit_applicable") || h5::ReadIntAttribute(g, "audit_applicable") != 0;
  bool all_random = true;
  for (const auto& [link, z] : {std::pair{"u", &z_u}, std::pair{"e", &z_e}}) {
    const std::string name = std::string("min_z_") + link,
                      deterministic = std::string("deterministic_slots_") + link;
    const bool random =
        h5::HasAttribute(g, deterministic) && h5::ReadIntAttribute(g, deterministic) == 0;
    all_random = all_random && random;
    const double min_z = h5::ReadDoubleAttribute(g, name);
    const double min_all = z->empty() ? std::numeric_limits<double>::infinity()
                                      : *std::min_element(z->begin(), z->end());
    const bool of_a_slot =
        (std::isinf(min_z) && min_z > 0) || std::find(z->begin(), z->end(), min_z) != z->end();
    require(random ? min_z == min_all : of_a_slot && min_z >= min_all,
            "evaluation/" + name + " is not the smallest z_" + link + " of its random slots");
  }
  std::int64_t random_violating = 0;  // of the slots where every rate is random
  for (size_t i = 0; i < z_u.size(); ++i) {
    random_violating += applicable && (z_u[i] < kViolationZ || z_e[i] < kViolationZ);
  }
  const auto slots_violating = h5::ReadIntAttribute(g, "slots_violating");
  const bool some_violate = applicable && (h5::ReadDoubleAttribute(g, "min_z_u") < kViolationZ ||
                                           h5::ReadDoubleAttribute(g, "min_z_e") < kViolationZ);
  require(all_random ? slots_violating == random_violating
                     : slots_violating >= (some_violate ? 1 : 0) &&
                           slots_violating <= static_cast<std::int64_t>(z_u.size()),
          "evaluation/slots_violating does not follow from its z scores");
  require(h5::ReadIntAttribute(g, "bound_holds") == (slots_violating == 0 ? 1 : 0),
          "evaluation/bound_holds is not whether slots_violating is 0");
}

// The ergodic EE from the per-slot rates of the evaluation `g` of `design`.
void CheckEvaluationOfJob(const h5::Object& g, const std::string& where, const DesignFile& design,
                          const DesignMetrics& m) {
  const Require require = [&](bool ok, const std::string& what) {
    if (!ok) throw FileError(where + " is damaged or edited: " + what);
  };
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
  const double bits_per_rate = design.scenario.bandwidth_hz * design.scenario.slot_s;
  const double ee = bits_per_rate * sum / m.energy_j_total;
  require(AgreesToRounding(h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j"), ee),
          "evaluation/ee_ergodic_bits_per_j does not follow from its per-slot rates");
  CheckErgodicStderr(g, require, bits_per_rate / m.energy_j_total);
  CheckSampleCounts(g, require);
  CheckAudit(g, require);
}

}  // namespace

DesignMetrics CheckStoredDesignMetrics(const h5::Object& obj, const DesignFile& design,
                                       const std::string& where, bool required) {
  const DesignMetrics m = ComputeMetrics(design.scenario, design.design);
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"ee_bound_bits_per_j", m.ee_bound_bits_per_j},
        {"ee_exact_bits_per_j", m.ee_exact_bits_per_j},
        {"energy_j_total", m.energy_j_total}}) {
    if (!required && !h5::HasAttribute(obj, name)) continue;
    if (!AgreesToRounding(h5::ReadDoubleAttribute(obj, name), value)) {
      throw FileError(where + " is damaged or edited: " + name +
                      " does not follow from its design");
    }
  }
  return m;
}

void CheckDesignAttributes(const h5::Object& job, const std::string& where) {
  const auto require = [&](bool ok, const std::string& what) {
    if (!ok) throw FileError(where + " is damaged or edited: " + what);
  };
  const std::string algorithm = h5::ReadStringAttribute(job, "algorithm");
  // A design imported from another tool is named by its label; every other by an algorithm.
  const bool imported = IsImportedDesign(job);
  if (imported) {
    try {
      CheckDesignLabel(algorithm);
    } catch (const InputError&) {
      require(false, "its label '" + algorithm + "' cannot name an imported design");
    }
  } else {
    try {
      ParseAlgorithm(algorithm);
    } catch (const InputError&) {
      require(false, "its algorithm '" + algorithm + "' is not a registered algorithm");
    }
  }
  if (h5::HasAttribute(job, "termination")) {
    const std::string termination = h5::ReadStringAttribute(job, "termination");
    bool known = false;
    for (Termination t : {Termination::kConverged, Termination::kMaxIterations,
                          Termination::kStalled, Termination::kFailed}) {
      known = known || termination == TerminationName(t);
    }
    require(imported ? termination == TerminationName(Termination::kImported) : known,
            "its termination '" + termination + "' is not " +
                (imported ? "'imported'" : "a termination name"));
  }
  if (h5::HasAttribute(job, "converged")) {
    const std::int64_t converged = h5::ReadIntAttribute(job, "converged");
    require(converged == 0 || converged == 1,
            "its converged is " + std::to_string(converged) + ", not 0 or 1");
  }
}

void CheckJobContents(const h5::Object& job, const std::string& where) {
  format::RequireKnownFormatVersion(job);
  const std::string kind = h5::ReadStringAttribute(job, "format");
  if (kind != kJobFormat) {
    throw FileError(where + " is damaged or edited: its format is '" + kind + "', not '" +
                    kJobFormat + "'");
  }
  CheckDesignAttributes(job, where);
  CheckJobShapes(job);  // the per-slot datasets below have N entries each
  const bool ok = h5::ReadStringAttribute(job, "status") == "ok";
  const bool evaluated = h5::Exists(job, "evaluation");
  if (evaluated) format::RequireKnownFormatVersion(h5::OpenGroup(job, "evaluation"));
  if (!h5::Exists(job, "q_m")) {  // a job that failed before planning
    if (ok || evaluated) {
      throw FileError(where +
                      " is damaged or edited: status ok or an evaluation without its "
                      "design (q_m)");
    }
    return;
  }
  DesignFile design;
  const DesignMetrics m = CheckDesignOfJob(job, where, &design);
  if (!evaluated) {
    if (ok) {
      throw FileError(where + " is damaged or edited: status ok without its evaluation group");
    }
    return;
  }
  CheckEvaluationOfJob(h5::OpenGroup(job, "evaluation"), where, design, m);
}

namespace {

// A sweep key's value at job `obj`: its attribute; a scenario key that the files leave out at its
// default (ScenarioKey::stored_at_default) is that default in a job whose scenario is written;
// NaN where the job holds no value (a truth key its model leaves absent, a job that failed before
// planning).
double SweepValueOfJob(const h5::Object& obj, const std::string& key) {
  if (h5::HasAttribute(obj, key)) return h5::ReadDoubleAttribute(obj, key);
  const ScenarioKey* k = FindScenarioKey(key);
  const bool scenario_written = h5::HasAttribute(obj, std::string(kScenarioKeys.front().name));
  return k && !k->stored_at_default && scenario_written ? k->default_value : std::nan("");
}

}  // namespace

JobRecord ReadJobRecord(const h5::Object& obj, const std::vector<std::string>& sweep_keys) {
  JobRecord r;
  r.id = static_cast<int>(h5::ReadIntAttribute(obj, "job_id"));
  r.point = static_cast<int>(h5::ReadIntAttribute(obj, "point"));
  r.replication = static_cast<int>(h5::ReadIntAttribute(obj, "replication"));
  r.algorithm = h5::ReadStringAttribute(obj, "algorithm");
  r.status = h5::ReadStringAttribute(obj, "status");
  r.failure_reason = h5::ReadStringAttribute(obj, "failure_reason");
  r.campaign_hash = h5::ReadStringAttribute(obj, "campaign_hash");
  for (const std::string& key : sweep_keys) r.sweep.push_back(SweepValueOfJob(obj, key));
  if (h5::HasAttribute(obj, "iterations")) {
    r.iterations = static_cast<int>(h5::ReadIntAttribute(obj, "iterations"));
  }
  if (h5::HasAttribute(obj, "termination")) {
    r.termination = h5::ReadStringAttribute(obj, "termination");
  }
  if (h5::HasAttribute(obj, "solve_time_s")) {
    r.solve_time_s = h5::ReadDoubleAttribute(obj, "solve_time_s");
  }
  if (!h5::Exists(obj, "evaluation")) return r;
  r.evaluated = true;
  const h5::Object g = h5::OpenGroup(obj, "evaluation");
  r.evaluation = format::ReadAttributes(g, format::kEvaluationFormat);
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
  r.ee_ergodic_dof = ErgodicEeDof(h5::ReadVector(g, "samples"));
  r.ee_ergodic_ci95_low = h5::ReadDoubleAttribute(g, "ee_ergodic_ci95_low");
  r.ee_ergodic_ci95_high = h5::ReadDoubleAttribute(g, "ee_ergodic_ci95_high");
  const auto gap_u = h5::ReadDoubleDataset(g, "gap_u").data,
             gap_e = h5::ReadDoubleDataset(g, "gap_e").data;
  r.slots = static_cast<int>(gap_u.size());
  r.max_gap_u = gap_u.empty() ? 0.0 : *std::max_element(gap_u.begin(), gap_u.end());
  r.max_gap_e = gap_e.empty() ? 0.0 : *std::max_element(gap_e.begin(), gap_e.end());
  if (h5::Exists(g, "ee_batch_bits_per_j")) {
    r.ee_batches = h5::ReadVector(g, "ee_batch_bits_per_j");
    r.batch_samples = h5::ReadVector(g, "batch_samples");
  } else if (h5::Exists(g, "ee_chunk_bits_per_j")) {
    // Format 1: one entry per full chunk of chunk_samples.
    r.ee_batches = h5::ReadVector(g, "ee_chunk_bits_per_j");
    r.batch_samples = Eigen::VectorXd::Constant(
        r.ee_batches.size(), static_cast<double>(h5::ReadIntAttribute(g, "chunk_samples")));
  }
  if (h5::HasAttribute(g, "truth_model")) {
    r.truth_model = h5::ReadStringAttribute(g, "truth_model");
    r.finding_slots_u = static_cast<int>(h5::ReadIntDataset(g, "finding_slots_u").size());
    r.finding_slots_e = static_cast<int>(h5::ReadIntDataset(g, "finding_slots_e").size());
    r.ee_bound_excess = h5::ReadDoubleAttribute(g, "ee_bound_excess_bits_per_j");
    r.eve_uncertain = h5::HasAttribute(g, "eve_ee_mean_bits_per_j");
    if (r.eve_uncertain) {
      r.eve_x_m = h5::ReadVector(g, "eve_x_m");
      r.eve_y_m = h5::ReadVector(g, "eve_y_m");
      r.eve_ee = h5::ReadVector(g, "eve_ee_bits_per_j");
      r.eve_ee_shared_stderr = format::EveEesAreExact(g) ? 0.0 : r.ee_ergodic_stderr;
      // Each position's EE is a finite non-negative number, and their mean is the one recorded
      // (an edited or corrupted value would otherwise go into compare's means unnoticed).
      const double mean = h5::ReadDoubleAttribute(g, "eve_ee_mean_bits_per_j");
      if (!r.eve_ee.allFinite() || (r.eve_ee.array() < 0).any() || !r.eve_x_m.allFinite() ||
          !r.eve_y_m.allFinite() || r.eve_ee.size() == 0 ||
          !(std::abs(r.eve_ee.mean() - mean) <= 1e-9 * std::abs(mean) + 1e-9)) {
        throw FileError("datasets 'eve_ee_bits_per_j', 'eve_x_m' and 'eve_y_m' of " + g.path() +
                        " are not finite positions with non-negative EEs whose mean is "
                        "eve_ee_mean_bits_per_j");
      }
    }
  }
  return r;
}

}  // namespace uavsec
