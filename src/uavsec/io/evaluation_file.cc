#include "uavsec/io/evaluation_file.h"

#include <filesystem>

#include "uavsec/error.h"

namespace uavsec {
void WriteEvaluationGroup(const h5::Object& parent, const Evaluation& ev,
                          const EvaluationOptions& options, const FeasibilityReport& feasibility,
                          const std::vector<std::string>& defaulted_scenario_keys) {
  if (h5::Exists(parent, "evaluation")) h5::DeleteLink(parent, "evaluation");
  const h5::Object g = h5::CreateGroup(parent, "evaluation");
  h5::WriteAttribute(g, "format_version", kEvaluationFormatVersion);
  const std::string rate = "bit/s/Hz";
  h5::WriteVector(g, "rate_u_mc", ev.rate_u_mc, rate);
  h5::WriteVector(g, "rate_u_stderr", ev.rate_u_stderr, rate);
  h5::WriteVector(g, "rate_u_bound", ev.rate_u_bound, rate);
  h5::WriteVector(g, "rate_u_exact", ev.rate_u_exact, rate);
  h5::WriteVector(g, "rate_e_mc", ev.rate_e_mc, rate);
  h5::WriteVector(g, "rate_e_stderr", ev.rate_e_stderr, rate);
  h5::WriteVector(g, "rate_e_bound", ev.rate_e_bound, rate);
  h5::WriteVector(g, "rate_e_exact", ev.rate_e_exact, rate);
  h5::WriteVector(g, "secrecy_ergodic_mc", ev.secrecy_ergodic_mc, rate);
  h5::WriteVector(g, "secrecy_ergodic_stderr", ev.secrecy_ergodic_stderr, rate);
  h5::WriteVector(g, "secrecy_instant_mc", ev.secrecy_instant_mc, rate);
  h5::WriteVector(g, "secrecy_instant_stderr", ev.secrecy_instant_stderr, rate);
  h5::WriteVector(g, "z_u", ev.z_u, "1");
  h5::WriteVector(g, "z_e", ev.z_e, "1");
  h5::WriteVector(g, "gap_u", ev.gap_u, rate);
  h5::WriteVector(g, "gap_e", ev.gap_e, rate);
  h5::WriteVector(g, "samples", ev.samples, "1");
  h5::WriteVector(g, "flight_bits", ev.flight_bits, "bit");
  h5::WriteVector(g, "ee_batch_bits_per_j", ev.ee_batch_bits_per_j, "bit/J");
  h5::WriteVector(g, "batch_samples", ev.batch_samples, "1");
  h5::WriteAttribute(g, "chunk_samples", static_cast<std::int64_t>(kEvaluationChunkSamples));
  h5::WriteAttribute(g, "max_batches", static_cast<std::int64_t>(kMaxBatches));
  h5::WriteAttribute(g, "ee_ergodic_bits_per_j", ev.ee_ergodic_bits_per_j);
  h5::WriteAttribute(g, "ee_ergodic_stderr", ev.ee_ergodic_stderr);
  h5::WriteAttribute(g, "ee_ergodic_ci95_low", ev.ee_ergodic_bits_per_j - ev.ee_ergodic_ci95);
  h5::WriteAttribute(g, "ee_ergodic_ci95_high", ev.ee_ergodic_bits_per_j + ev.ee_ergodic_ci95);
  h5::WriteAttribute(g, "ee_instant_bits_per_j", ev.ee_instant_bits_per_j);
  h5::WriteAttribute(g, "ee_instant_stderr", ev.ee_instant_stderr);
  h5::WriteAttribute(g, "ee_exact_bits_per_j", ev.ee_exact_bits_per_j);
  h5::WriteAttribute(g, "ee_bound_bits_per_j", ev.ee_bound_bits_per_j);
  h5::WriteAttribute(g, "ee_bound_gap_rel",
                     (ev.ee_ergodic_bits_per_j - ev.ee_bound_bits_per_j) /
                         std::max(ev.ee_bound_bits_per_j, 1e-300));
  h5::WriteAttribute(g, "bound_holds", static_cast<std::int64_t>(ev.bound_holds ? 1 : 0));
  h5::WriteAttribute(g, "slots_violating", static_cast<std::int64_t>(ev.slots_violating));
  h5::WriteAttribute(g, "min_z_u", ev.min_z_u);
  h5::WriteAttribute(g, "min_z_e", ev.min_z_e);
  h5::WriteAttribute(g, "violation_z", kViolationZ);
  h5::WriteAttribute(g, "deterministic_slots_u",
                     static_cast<std::int64_t>(ev.deterministic_slots_u));
  h5::WriteAttribute(g, "deterministic_slots_e",
                     static_cast<std::int64_t>(ev.deterministic_slots_e));
  h5::WriteAttribute(g, "max_deterministic_residual_u", ev.max_deterministic_residual_u);
  h5::WriteAttribute(g, "max_deterministic_residual_e", ev.max_deterministic_residual_e);
  h5::WriteAttribute(g, "deterministic_tolerance", DeterministicTolerance(options.precision));
  h5::WriteAttribute(g, "audit_applicable", static_cast<std::int64_t>(ev.audit_applicable ? 1 : 0));
  h5::WriteAttribute(g, "audit_note", ev.audit_note);
  h5::WriteAttribute(g, "audit_min_samples", static_cast<std::int64_t>(kAuditMinSamples));
  // Flights take sample k of every slot, so at most samples-per-slot of them: say so if capped.
  h5::WriteAttribute(g, "flights_requested", static_cast<std::int64_t>(options.flights));
  h5::WriteAttribute(g, "flights", ev.flight_bits.size());
  h5::WriteAttribute(g, "flight_bits_mean", ev.flight_bits_mean);
  h5::WriteAttribute(g, "flight_bits_sd", ev.flight_bits_sd);
  h5::WriteAttribute(g, "flight_bits_q01", ev.flight_bits_q01);
  h5::WriteAttribute(g, "flight_bits_q05", ev.flight_bits_q05);
  h5::WriteAttribute(g, "flight_bits_q50", ev.flight_bits_q50);
  h5::WriteAttribute(g, "samples_per_slot", static_cast<std::int64_t>(options.samples_per_slot));
  h5::WriteAttribute(g, "rel_stderr_target", options.rel_stderr);
  h5::WriteAttribute(g, "max_samples_per_slot",
                     static_cast<std::int64_t>(options.max_samples_per_slot));
  h5::WriteAttribute(g, "seed", static_cast<std::uint64_t>(options.seed));
  h5::WriteAttribute(g, "stream", static_cast<std::int64_t>(options.stream));
  h5::WriteAttribute(g, "rng",
                     std::string("Philox4x32-10; key = seed; counter = {sample pair (64 bit), "
                                 "slot, stream}; uniforms (w + 1) 2^-32"));
  h5::WriteAttribute(g, "precision",
                     std::string(options.precision == Precision::kFloat ? "float" : "double"));
  h5::WriteAttribute(g, "kernel_isa", std::string(IsaName(options.isa)));
  h5::WriteAttribute(g, "threads", static_cast<std::int64_t>(options.threads));
  h5::WriteAttribute(g, "wall_time_s", ev.wall_time_s);
  h5::WriteAttribute(g, "design_feasible",
                     static_cast<std::int64_t>(feasibility.Feasible() ? 1 : 0));
  h5::WriteAttribute(g, "n_violations", static_cast<std::int64_t>(feasibility.violations.size()));
  if (!feasibility.Feasible()) {
    std::vector<std::string> constraint;
    std::vector<std::int64_t> slot;
    std::vector<double> value, limit;
    for (const ConstraintViolation& v : feasibility.violations) {
      constraint.push_back(v.constraint);
      slot.push_back(v.slot);
      value.push_back(v.value);
      limit.push_back(v.limit);
    }
    const std::vector<std::uint64_t> dims{constraint.size()};
    h5::WriteStringDataset(g, "violation_constraint", constraint);
    h5::WriteDataset(g, "violation_slot", slot, dims, "");
    h5::WriteDataset(g, "violation_value", value, dims, "");
    h5::WriteDataset(g, "violation_limit", limit, dims, "");
  }
  std::string defaulted;
  for (const std::string& key : defaulted_scenario_keys)
    defaulted += (defaulted.empty() ? "" : " ") + key;
  h5::WriteAttribute(g, "defaulted_scenario_keys", defaulted);
  // The truth model: nothing under the paper's model (absent = the paper's; such files stay as
  // they were before truth models), else its keys (kTruthKeys' names) and the audit's findings.
  if (ev.IsTruthModel()) {
    h5::WriteAttribute(g, "truth_model", ev.truth_model);
    for (const auto& [key, value] : ev.truth_values) h5::WriteAttribute(g, key, value);
    const auto slots = [&](const char* name, const std::vector<std::int64_t>& v) {
      h5::WriteDataset(g, name, v, {v.size()}, "");
    };
    slots("finding_slots_u", ev.finding_slots_u);
    slots("finding_slots_e", ev.finding_slots_e);
    h5::WriteAttribute(g, "ee_bound_excess_bits_per_j", ev.ee_bound_excess_bits_per_j);
    h5::WriteAttribute(g, "ee_bound_excess_ci95", ev.ee_bound_excess_ci95);
    h5::WriteAttribute(g, "ee_bound_excess_u_bits_per_j", ev.ee_bound_excess_u_bits_per_j);
    h5::WriteAttribute(g, "ee_bound_excess_u_ci95", ev.ee_bound_excess_u_ci95);
    h5::WriteAttribute(g, "ee_bound_excess_e_bits_per_j", ev.ee_bound_excess_e_bits_per_j);
    h5::WriteAttribute(g, "ee_bound_excess_e_ci95", ev.ee_bound_excess_e_ci95);
    if (ev.eve_ee_bits_per_j.size() > 0) {
      h5::WriteVector(g, "eve_x_m", ev.eve_x_m, "m");
      h5::WriteVector(g, "eve_y_m", ev.eve_y_m, "m");
      h5::WriteVector(g, "eve_ee_bits_per_j", ev.eve_ee_bits_per_j, "bit/J");
      h5::WriteAttribute(g, "eve_positions", ev.eve_ee_bits_per_j.size());
      h5::WriteAttribute(g, "eve_ee_mean_bits_per_j", ev.eve_ee_mean_bits_per_j);
      h5::WriteAttribute(g, "eve_ee_mean_ci95_low",
                         ev.eve_ee_mean_bits_per_j - ev.eve_ee_mean_ci95);
      h5::WriteAttribute(g, "eve_ee_mean_ci95_high",
                         ev.eve_ee_mean_bits_per_j + ev.eve_ee_mean_ci95);
      for (const auto& [name, q] :
           {std::pair{"q05", ev.eve_ee_q05}, std::pair{"q50", ev.eve_ee_q50}}) {
        const std::string base = std::string("eve_ee_") + name;
        h5::WriteAttribute(g, base + "_bits_per_j", q.estimate);
        h5::WriteAttribute(g, base + "_ci95_low", q.low);
        h5::WriteAttribute(g, base + "_ci95_high", q.high);
      }
    }
  }
}

DesignEvaluationUpdate::DesignEvaluationUpdate(const std::string& path)
    : temp_(path), copied_(h5::CopyFileContents(temp_.final_path(), temp_)) {}

void DesignEvaluationUpdate::Commit(const Evaluation& ev, const EvaluationOptions& options,
                                    const FeasibilityReport& feasibility,
                                    const std::vector<std::string>& defaulted_scenario_keys) {
  h5::MaybeInjectFault("before-flush");
  {
    h5::Object root = h5::OpenFile(temp_.path(), /*writable=*/true, temp_.shown_as());
    WriteEvaluationGroup(root, ev, options, feasibility, defaulted_scenario_keys);
    h5::FlushFile(root);
    h5::CloseFile(root);
  }
  // A script that re-planned under the same name meanwhile: its design must not receive this
  // evaluation, and must not be replaced by the old one.
  if (!(h5::IdentityOf(temp_.final_path()) == copied_)) {
    throw FileError("'" + temp_.shown_as() +
                    "' changed while it was being evaluated; it is left "
                    "as it is now (evaluate it again)");
  }
  temp_.Publish();
}

}  // namespace uavsec
