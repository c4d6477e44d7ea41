#include "uavsec/io/formats.h"

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "uavsec/error.h"
#include "uavsec/h5/seal.h"
#include "uavsec/io/comparison_file.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/evaluation_file.h"
#include "uavsec/io/job_file.h"
#include "uavsec/model/energy.h"
#include "uavsec/model/scenario.h"
#include "uavsec/model/truth.h"
#include "uavsec/text.h"
#include "uavsec/version.h"

namespace uavsec::format {
namespace {

static_assert(kDesignFormatVersion == kDeclaredFormatVersion &&
                  kEvaluationFormatVersion == kDeclaredFormatVersion,
              "the format tables describe another version than the writers write");

constexpr FormatEntry Attr(std::string_view name, std::string_view type, std::string_view units,
                           std::string_view description, bool required = true) {
  return {name, "attribute", "scalar", type, units, description, required};
}
constexpr FormatEntry Data(std::string_view name, std::string_view shape, std::string_view type,
                           std::string_view units, std::string_view description,
                           bool required = true) {
  return {name, "dataset", shape, type, units, description, required};
}
constexpr FormatEntry Group(std::string_view name, std::string_view description,
                            bool required = true) {
  return {name, "group", "", "", "", description, required};
}
constexpr bool kOptional = false;
// An optional attribute of more than one value (all others hold one).
constexpr FormatEntry ListAttr(std::string_view name, std::string_view shape, std::string_view type,
                               std::string_view description) {
  return {name, "attribute", shape, type, "", description, kOptional};
}

// The first attributes of every file (WriteProvenance).
constexpr auto kProvenance = std::to_array<FormatEntry>({
    Attr("format", "string", "",
         "the file kind: `uavsec-design`, `uavsec-job` or `uavsec-campaign`"),
    Attr("format_version", "int64", "", "3; bumped on any incompatible change"),
    Attr("uavsec_version", "string", "", "provenance: the program's version"),
    Attr("git_commit", "string", "", "provenance: the commit it was built from"),
    Attr("created_utc", "string", "", "provenance: when the file was written (ISO 8601, UTC)"),
    Attr("host", "string", "", "provenance: the machine that wrote it"),
    Attr(seal::kSealAttribute, "string", "",
         "the content seal, on every group (version 3 on): SHA-256 of the group's contents, "
         "written last; a reader refuses a group whose contents no longer match it"),
});

using D = DesignRecord;
bool HasStarts(const D& r) { return !r.plan.summary.starts.empty(); }
bool HasEveDisc(const D& r) { return r.plan.summary.eve_disc.has_value(); }
// A column of starts/: `of` of every start the plan ran.
template <class T>
Value OfStarts(const D& r, T (*of)(const StartRecord&)) {
  std::vector<T> out;
  for (const StartRecord& start : r.plan.summary.starts) out.push_back(of(start));
  return out;
}
Value Count(int value) { return static_cast<std::int64_t>(value); }

constexpr auto kDesignTable = std::to_array<Field<D>>({
    {Attr("{scenario key}", "double", "of its name",
          "the resolved scenario: every key of `uavsec scenario show` (an extension of the paper's "
          "model off at its default 0, e.g. `a_max_mps2`, may be absent: files older than it)")},
    {Attr("n_slots", "int64", "", "N = t_s / dt_s"),
     [](const D& r) { return Count(r.scenario.num_slots); }},
    {Attr("algorithm", "string", "",
          "`P&T`, `NJ/T`, `NP/T`, `P/BET` or `P&T-exact`; or an imported design's label "
          "(`design import --name`, a campaign's `[designs]`)"),
     [](const D& r) -> Value { return r.algorithm; }},
    {Attr("initial_trajectory", "string", "", "the start kept"),
     [](const D& r) -> Value { return r.plan.summary.start; }},
    {Attr("hover_power_w", "double", "W", "propulsion power at hover"),
     [](const D& r) -> Value { return HoverPowerW(r.scenario.uav); }},
    {Attr("min_power_speed_mps", "double", "m/s", "speed of least propulsion power"),
     [](const D& r) -> Value { return MinPowerSpeedMps(r.scenario.uav); }},
    {Attr("max_range_speed_mps", "double", "m/s", "speed of least energy per metre"),
     [](const D& r) -> Value { return MaxRangeSpeedMps(r.scenario.uav); }},
    {Data("q_m", "N+1 x 2", "double", "m", "trajectory; row 0 is q0, row N is qF"),
     [](const D& r) -> Value { return Eigen::MatrixXd(r.plan.design.q_m); }},
    {Data("p_s_w", "N", "double", "W", "source power of slots 1..N"),
     [](const D& r) -> Value { return r.plan.design.p_s_w; }},
    {Data("p_u_w", "N", "double", "W", "jamming power of slots 1..N"),
     [](const D& r) -> Value { return r.plan.design.p_u_w; }},
    {Data("speed_mps", "N", "double", "m/s", "slot speed \\|q[n]-q[n-1]\\|/dt"),
     [](const D& r) -> Value { return r.metrics.speed_mps; }},
    {Data("accel_mps2", "N+1", "double", "m/s^2",
          "acceleration \\|q[n+1]-2q[n]+q[n-1]\\|/dt^2 at q[0..N], at rest before q[0] and after "
          "q[N]",
          kOptional),
     [](const D& r) -> Value { return r.metrics.accel_mps2; }},
    {Attr("max_accel_mps2", "double", "m/s^2", "the largest of accel_mps2", kOptional),
     [](const D& r) -> Value { return r.metrics.max_accel_mps2; }},
    {Data("energy_j", "N", "double", "J", "propulsion energy (8) of each slot"),
     [](const D& r) -> Value { return r.metrics.energy_j; }},
    {Data("secrecy_rate_bound_bps_hz", "N", "double", "bit/s/Hz", "eq. (7)"),
     [](const D& r) -> Value { return r.metrics.secrecy_bound; }},
    {Data("secrecy_rate_exact_bps_hz", "N", "double", "bit/s/Hz",
          "[E R_U - E R_E]^+ from the closed forms"),
     [](const D& r) -> Value { return r.metrics.secrecy_exact; }},
    {Data("ee_history_bits_per_j", "iterations+1", "double", "bit/J",
          "objective (9) at the start and after every BCD iteration"),
     [](const D& r) -> Value {
       const std::vector<double>& h = r.plan.summary.ee_history_bits_per_j;
       return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(h.data(), std::ssize(h)));
     }},
    {Attr("ee_bound_bits_per_j", "double", "bit/J", "objective (9) with dt in the numerator"),
     [](const D& r) -> Value { return r.metrics.ee_bound_bits_per_j; }},
    {Attr("ee_exact_bits_per_j", "double", "bit/J", "the same with the exact ergodic rates"),
     [](const D& r) -> Value { return r.metrics.ee_exact_bits_per_j; }},
    // E in the disc of eve_radius_m > 0 (docs/planner.md): what the design guarantees over it and
    // where an independent dense search of the disc finds its lowest bound EE.
    {Attr("ee_bound_worst_bits_per_j", "double", "bit/J",
          "eve_radius_m > 0: guaranteed worst case of (9) over E's disc (E's gains at their worst "
          "slot by slot); P&T, NJ/T and NP/T maximize it, and their ee_history_bits_per_j holds it",
          kOptional),
     [](const D& r) -> Value { return r.plan.summary.eve_disc->ee_bound_worst_bits_per_j; },
     HasEveDisc},
    {Attr("eve_worst_x_m", "double", "m",
          "eve_radius_m > 0: x of the disc's worst position for (9) found by a dense search",
          kOptional),
     [](const D& r) -> Value { return r.plan.summary.eve_disc->worst_m.x(); }, HasEveDisc},
    {Attr("eve_worst_y_m", "double", "m", "eve_radius_m > 0: its y", kOptional),
     [](const D& r) -> Value { return r.plan.summary.eve_disc->worst_m.y(); }, HasEveDisc},
    {Attr("ee_bound_at_worst_bits_per_j", "double", "bit/J",
          "eve_radius_m > 0: (9) with E at that position (never below ee_bound_worst_bits_per_j)",
          kOptional),
     [](const D& r) -> Value { return r.plan.summary.eve_disc->ee_bound_at_worst_bits_per_j; },
     HasEveDisc},
    {Attr("energy_j_total", "double", "J", "propulsion energy of the flight"),
     [](const D& r) -> Value { return r.metrics.energy_j_total; }},
    {Attr("secrecy_bits_bound", "double", "bit", "secrecy bits of the flight, bound (7)"),
     [](const D& r) -> Value { return r.metrics.secrecy_bits_bound; }},
    {Attr("secrecy_bits_exact", "double", "bit", "secrecy bits of the flight, closed forms"),
     [](const D& r) -> Value { return r.metrics.secrecy_bits_exact; }},
    {Attr("iterations", "int64", "", "BCD iterations of the kept start"),
     [](const D& r) { return Count(r.plan.summary.iterations); }},
    {Attr("converged", "int64", "", "1 only if `termination` is `converged`"),
     [](const D& r) { return Count(r.plan.summary.converged ? 1 : 0); }},
    {Attr("termination", "string", "",
          "`converged`, `max_iterations`, `stalled` or `failed`; `imported` for an imported design"),
     [](const D& r) -> Value { return TerminationName(r.plan.summary.termination); }},
    {Attr("termination_message", "string", "", "why the plan ended"),
     [](const D& r) -> Value { return r.plan.summary.termination_message; }},
    {Attr("penalty_stages", "int64", "", "block diagnostics of the kept start"),
     [](const D& r) { return Count(r.plan.summary.penalty_stages); }},
    {Attr("ceres_convergence", "int64", "", "block diagnostics"),
     [](const D& r) { return Count(r.plan.summary.diagnostics.ceres_convergence); }},
    {Attr("ceres_no_convergence", "int64", "", "block diagnostics"),
     [](const D& r) { return Count(r.plan.summary.diagnostics.ceres_no_convergence); }},
    {Attr("ceres_failure", "int64", "", "block diagnostics"),
     [](const D& r) { return Count(r.plan.summary.diagnostics.ceres_failure); }},
    {Attr("jamming_sca_cap_hits", "int64", "", "block diagnostics"),
     [](const D& r) { return Count(r.plan.summary.diagnostics.jamming_sca_cap_hits); }},
    {Attr("multiplier_cap_hits", "int64", "", "block diagnostics"),
     [](const D& r) { return Count(r.plan.summary.diagnostics.multiplier_cap_hits); }},
    {Attr("penalty_stage_cap_hits", "int64", "", "block diagnostics"),
     [](const D& r) { return Count(r.plan.summary.diagnostics.penalty_stage_cap_hits); }},
    {Attr("dinkelbach_cap_hits", "int64", "", "block diagnostics"),
     [](const D& r) { return Count(r.plan.summary.diagnostics.dinkelbach_cap_hits); }},
    {Attr("trajectory_steps_rejected", "int64", "", "block diagnostics"),
     [](const D& r) { return Count(r.plan.summary.diagnostics.trajectory_steps_rejected); }},
    {Attr("max_restoration_blend", "double", "1",
          "largest straight-line weight mixed in to restore mobility (1)"),
     [](const D& r) -> Value { return r.plan.summary.diagnostics.max_restoration_blend; }},
    // Every start the plan ran, and which won: whether P&T's own algorithm or a benchmark's
    // design as a start produced the result.
    {Attr("winning_start", "string", "", "the start kept (planned designs)", kOptional),
     [](const D& r) -> Value { return r.plan.summary.Winner().name; }, HasStarts},
    {Attr("winning_start_kind", "string", "",
          "whether it is P&T's `own` or a `benchmark` design (planned designs)", kOptional),
     [](const D& r) -> Value { return StartKindName(r.plan.summary.Winner().kind); },
     HasStarts},
    {Attr("own_best_ee_bound_bits_per_j", "double", "bit/J",
          "best bound EE over own starts (planned designs)", kOptional),
     [](const D& r) -> Value { return r.plan.summary.BestStartEe(StartKind::kOwn); }, HasStarts},
    {Attr("benchmark_start_best_ee_bound_bits_per_j", "double", "bit/J",
          "best bound EE over benchmark designs as starts (0 if none; planned designs)",
          kOptional),
     [](const D& r) -> Value { return r.plan.summary.BestStartEe(StartKind::kBenchmark); },
     HasStarts},
    {Group("starts", "every start the plan ran, one row each (planned designs)", kOptional)},
    {Data("starts/name", "starts", "string", "", "the start"),
     [](const D& r) { return OfStarts<std::string>(r, [](const StartRecord& s) { return s.name; }); },
     HasStarts},
    {Data("starts/kind", "starts", "string", "", "`own` or `benchmark`"),
     [](const D& r) {
       return OfStarts<std::string>(
           r, [](const StartRecord& s) { return StartKindName(s.kind); });
     },
     HasStarts},
    {Data("starts/ee_bound_bits_per_j", "starts", "double", "bit/J", "objective (9) it reached"),
     [](const D& r) {
       return OfStarts<double>(r, [](const StartRecord& s) { return s.ee_bound_bits_per_j; });
     },
     HasStarts},
    {Data("starts/ee_exact_bits_per_j", "starts", "double", "bit/J", "exact EE it reached"),
     [](const D& r) {
       return OfStarts<double>(r, [](const StartRecord& s) { return s.ee_exact_bits_per_j; });
     },
     HasStarts},
    {Data("starts/iterations", "starts", "int64", "", "its BCD iterations"),
     [](const D& r) {
       return OfStarts<std::int64_t>(
           r, [](const StartRecord& s) { return static_cast<std::int64_t>(s.iterations); });
     },
     HasStarts},
    {Data("starts/termination", "starts", "string", "", "how it ended"),
     [](const D& r) {
       return OfStarts<std::string>(
           r, [](const StartRecord& s) { return TerminationName(s.termination); });
     },
     HasStarts},
    {Data("starts/termination_message", "starts", "string", "", "why"),
     [](const D& r) {
       return OfStarts<std::string>(r,
                                    [](const StartRecord& s) { return s.termination_message; });
     },
     HasStarts},
    {Attr("solve_time_s", "double", "s",
          "cost of the plan: wall time to plan it alone (the recorded times of the designs it "
          "starts from included)"),
     [](const D& r) -> Value { return r.plan.summary.solve_time_s; }},
    {Attr("jamming_sca_iterations", "int64", "", "cost of the plan"),
     [](const D& r) { return Count(r.plan.summary.jamming_sca_iterations); }},
    {Attr("dinkelbach_iterations", "int64", "", "cost of the plan"),
     [](const D& r) { return Count(r.plan.summary.dinkelbach_iterations); }},
    {Attr("ceres_iterations", "int64", "", "cost of the plan"),
     [](const D& r) { return Count(r.plan.summary.ceres_iterations); }},
    {Group("evaluation", "the Monte Carlo evaluation (`uavsec evaluate`)", kOptional)},
});

// Conditions of the evaluation's optional objects.
bool Infeasible(const EvaluationRecord& r) { return !r.feasibility.Feasible(); }
bool TruthModel(const EvaluationRecord& r) { return r.ev.IsTruthModel(); }
bool EveUncertain(const EvaluationRecord& r) {
  return r.ev.IsTruthModel() && r.ev.eve_ee_bits_per_j.size() > 0;
}
// One column of an infeasible design's violations.
template <class Stored, class T>
Value Violations(const EvaluationRecord& r, T ConstraintViolation::*member) {
  std::vector<Stored> out;
  for (const ConstraintViolation& v : r.feasibility.violations) out.push_back(v.*member);
  return out;
}

// The provenance of an imported design (`uavsec design import`), after what plan writes.
using I = DesignImport;
constexpr auto kImportTable = std::to_array<Field<I>>({
    {Attr("origin", "string", "", "`imported`: made outside uavsec (`uavsec design import`)",
          kOptional),
     [](const I&) -> Value { return std::string("imported"); }},
    {Attr("source_file", "string", "",
          "an imported design's file, as given (a campaign job's: its `[designs]` path, "
          "relative to the campaign file)",
          kOptional),
     [](const I& d) -> Value { return d.source_file; }},
    {Attr("source_format", "string", "", "its kind: `CSV`, `MAT 5/7`, `MAT 7.3` or `HDF5`",
          kOptional),
     [](const I& d) -> Value { return ExternalFormatName(d.format); }},
    {Attr("source_sha256", "string", "", "the SHA-256 of the bytes imported", kOptional),
     [](const I& d) -> Value { return d.source_sha256; }},
    {Attr("importer_version", "string", "", "the uavsec version and commit that imported it",
          kOptional),
     [](const I&) -> Value { return std::string(kVersion) + " (" + kGitCommit + ")"; }},
    {Attr("import_violations", "string", "",
          "the constraints it violates (imported with `--allow-infeasible`)", kOptional),
     [](const I& d) -> Value { return d.feasibility.Summary(); },
     [](const I& d) { return !d.feasibility.Feasible(); }},
});

}  // namespace

constexpr FormatEntry kSlotsShortOfTarget =
    Attr("slots_short_of_target", "int64", "",
         "slots that drew max_samples_per_slot before reaching the precision target (with a "
         "target)",
         kOptional);

namespace {

using E = EvaluationRecord;
constexpr auto
    kEvaluationTable =
        std::
            to_array<Field<E>>(
                {
                    {Data("rate_u_mc", "N", "double", "bit/s/Hz",
                          "UAV rate E R_U: Monte Carlo mean"),
                     [](const E& r) -> Value { return r.ev.rate_u_mc; }},
                    {Data("rate_u_stderr", "N", "double", "bit/s/Hz", "its standard error"),
                     [](const E& r) -> Value { return r.ev.rate_u_stderr; }},
                    {Data("rate_u_bound", "N", "double", "bit/s/Hz", "bound (5)"),
                     [](const E& r) -> Value { return r.ev.rate_u_bound; }},
                    {Data("rate_u_exact", "N", "double", "bit/s/Hz", "closed form"),
                     [](const E& r) -> Value { return r.ev.rate_u_exact; }},
                    {Data("rate_e_mc", "N", "double", "bit/s/Hz",
                          "eavesdropper rate E R_E: Monte Carlo mean"),
                     [](const E& r) -> Value { return r.ev.rate_e_mc; }},
                    {Data("rate_e_stderr", "N", "double", "bit/s/Hz", "its standard error"),
                     [](const E& r) -> Value { return r.ev.rate_e_stderr; }},
                    {Data("rate_e_bound", "N", "double", "bit/s/Hz", "bound (6)"),
                     [](const E& r) -> Value { return r.ev.rate_e_bound; }},
                    {Data("rate_e_exact", "N", "double", "bit/s/Hz", "closed form"),
                     [](const E& r) -> Value { return r.ev.rate_e_exact; }},
                    {Data("secrecy_ergodic_mc", "N", "double",
                          "bit/s/Hz", "[E R_U - E R_E]^+ from the MC means"),
                     [](const E& r) -> Value { return r.ev.secrecy_ergodic_mc; }},
                    {Data("secrecy_ergodic_stderr", "N", "double",
                          "bit/s/Hz", "its standard error"),
                     [](const E& r) -> Value { return r.ev.secrecy_ergodic_stderr; }},
                    {Data("secrecy_instant_mc", "N", "double", "bit/s/Hz", "E[R_U - R_E]^+"),
                     [](const E& r) -> Value { return r.ev.secrecy_instant_mc; }},
                    {Data("secrecy_instant_stderr", "N", "double",
                          "bit/s/Hz", "its standard error"),
                     [](const E& r) -> Value { return r.ev.secrecy_instant_stderr; }},
                    {Data("z_u", "N", "double", "1",
                          "(MC - bound)/stderr for the UAV, the difference less the rounding "
                          "allowance "
                          "`deterministic_tolerance` x the rate's scale (0 within it): a valid "
                          "bound gives z >= 0 up "
                          "to noise; the stderr has a floor of 1e-12 of the rate, so a "
                          "deterministic slot's z only "
                          "measures rounding"),
                     [](const E& r) -> Value { return r.ev.z_u; }},
                    {Data("z_e", "N", "double", "1", "(bound - MC)/stderr for E, the same way"),
                     [](const E& r) -> Value { return r.ev.z_e; }},
                    {Data("gap_u", "N", "double",
                          "bit/s/Hz", "tightness exact - bound (UAV), >= 0"),
                     [](const E& r) -> Value { return r.ev.gap_u; }},
                    {Data("gap_e", "N", "double", "bit/s/Hz", "tightness bound - exact (E), >= 0"),
                     [](const E& r) -> Value { return r.ev.gap_e; }},
                    {Data("samples", "N", "double", "1", "samples drawn per slot"),
                     [](const E& r) -> Value { return r.ev.samples; }},
                    {Data("flight_bits", "flights", "double",
                          "bit", "secrecy bits of simulated flights (fading independent per slot)"),
                     [](const E& r) -> Value { return r.ev.flight_bits; }},
                    {Data("ee_batch_bits_per_j", "B <= 64", "double",
                          "bit/J", "EE from each batch alone (empty with `--rel-stderr`)"),
                     [](const E& r) -> Value { return r.ev.ee_batch_bits_per_j; }},
                    {Data("batch_samples", "B <= 64", "double",
                          "1", "samples per slot in each batch"),
                     [](const E& r) -> Value { return r.ev.batch_samples; }},
                    {Data("violation_constraint", "violations", "string",
                          "", "an infeasible design's violated constraints", kOptional),
                     [](const E& r) -> Value {
                       return Violations<std::string>(r, &ConstraintViolation::constraint);
                     },
                     Infeasible},
                    {Data("violation_slot", "violations", "int64", "", "their slots", kOptional),
                     [](const E& r) -> Value {
                       return Violations<std::int64_t>(r, &ConstraintViolation::slot);
                     },
                     Infeasible},
                    {Data("violation_value", "violations", "double", "", "their values", kOptional),
                     [](const E& r) -> Value {
                       return Violations<double>(r, &ConstraintViolation::value);
                     },
                     Infeasible},
                    {Data("violation_limit", "violations", "double", "", "their limits", kOptional),
                     [](const E& r) -> Value {
                       return Violations<double>(r, &ConstraintViolation::limit);
                     },
                     Infeasible},
                    {Attr("format_version", "int64", "", "the evaluation group's format version"),
                     [](const E&) -> Value { return kEvaluationFormatVersion; }},
                    {Attr(
                         "chunk_samples", "int64",
                         "", "samples per chunk (the unit of work and of batches)"),
                     [](const E&) -> Value {
                       return static_cast<std::int64_t>(kEvaluationChunkSamples);
                     }},
                    {Attr("max_batches", "int64", "", "most batches per slot (64)"),
                     [](const E&) -> Value { return static_cast<std::int64_t>(kMaxBatches); }},
                    {Attr("ee_ergodic_bits_per_j", "double",
                          "bit/J", "true ergodic EE, B dt sum [E R_U - E R_E]^+ / sum E_p"),
                     [](const E& r) -> Value { return r.ev.ee_ergodic_bits_per_j; }},
                    {Attr("ee_ergodic_stderr", "double", "bit/J", "its standard error"),
                     [](const E& r) -> Value { return r.ev.ee_ergodic_stderr; }},
                    {Attr("ee_ergodic_ci95_low", "double", "bit/J", "its 95% CI, lower end"),
                     [](const E& r) -> Value {
                       return r.ev.ee_ergodic_bits_per_j - r.ev.ee_ergodic_ci95;
                     }},
                    {Attr("ee_ergodic_ci95_high", "double", "bit/J", "its 95% CI, upper end"),
                     [](const E& r) -> Value {
                       return r.ev.ee_ergodic_bits_per_j + r.ev.ee_ergodic_ci95;
                     }},
                    {Attr("ee_instant_bits_per_j", "double",
                          "bit/J", "the same with E[R_U - R_E]^+"),
                     [](const E& r) -> Value { return r.ev.ee_instant_bits_per_j; }},
                    {Attr("ee_instant_stderr", "double", "bit/J", "its standard error"),
                     [](const E& r) -> Value { return r.ev.ee_instant_stderr; }},
                    {Attr("ee_exact_bits_per_j", "double", "bit/J", "closed form"),
                     [](const E& r) -> Value { return r.ev.ee_exact_bits_per_j; }},
                    {Attr("ee_bound_bits_per_j", "double", "bit/J", "objective (9)"),
                     [](const E& r) -> Value { return r.ev.ee_bound_bits_per_j; }},
                    {Attr("ee_bound_gap_rel", "double", "1", "(MC - bound)/bound"),
                     [](const E& r) -> Value {
                       return (r.ev.ee_ergodic_bits_per_j - r.ev.ee_bound_bits_per_j) /
                              std::max(r.ev.ee_bound_bits_per_j, 1e-300);
                     }},
                    {Attr("bound_holds", "int64", "", "1 when no slot violates either bound"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.ev.bound_holds ? 1 : 0);
                     }},
                    {Attr("slots_violating", "int64", "", "slots violating a bound"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.ev.slots_violating);
                     }},
                    {Attr("min_z_u", "double",
                          "1", "smallest z_u over random slots (+inf if none)"),
                     [](const E& r) -> Value { return r.ev.min_z_u; }},
                    {Attr("min_z_e", "double",
                          "1", "smallest z_e over random slots (+inf if none)"),
                     [](const E& r) -> Value { return r.ev.min_z_e; }},
                    {Attr("violation_z", "double", "1",
                          "a z below it (-5 standard errors) is a violation, reported loudly on "
                          "stderr"),
                     [](const E&) -> Value { return kViolationZ; }},
                    {Attr("deterministic_slots_u", "int64", "", "slots whose R_U is deterministic"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.ev.deterministic_slots_u);
                     }},
                    {Attr("deterministic_slots_e", "int64", "", "slots whose R_E is deterministic"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.ev.deterministic_slots_e);
                     }},
                    {Attr("max_deterministic_residual_u", "double",
                          "1", "their largest \\|MC - bound\\| / \\|bound\\|"),
                     [](const E& r) -> Value { return r.ev.max_deterministic_residual_u; }},
                    {Attr("max_deterministic_residual_e", "double", "1", "the same for E"),
                     [](const E& r) -> Value { return r.ev.max_deterministic_residual_e; }},
                    {Attr("deterministic_tolerance", "double", "1",
                          "a residual beyond it is a violation; relative to a rate's scale, the "
                          "rounding z_u and "
                          "z_e allow"),
                     [](const E& r) -> Value {
                       return DeterministicTolerance(r.options.precision);
                     }},
                    {Attr("audit_applicable", "int64", "", "whether the z test applied"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.ev.audit_applicable ? 1 : 0);
                     }},
                    {Attr("audit_note", "string", "", "why not (empty when it did)"),
                     [](const E& r) -> Value { return r.ev.audit_note; }},
                    {Attr("audit_min_samples", "int64", "", "samples per slot the z test needs"),
                     [](const E&) -> Value { return static_cast<std::int64_t>(kAuditMinSamples); }},
                    {Attr("flights_requested", "int64", "", "flights asked for (`--flights`)"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.options.flights);
                     }},
                    {Attr("flights", "int64", "",
                          "flights simulated: at most `--flights`, 1e7 and the samples per slot "
                          "(flight k takes "
                          "sample k of every slot)"),
                     [](const E& r) -> Value { return std::int64_t{r.ev.flight_bits.size()}; }},
                    {Attr("flight_bits_mean", "double", "bit", "secrecy bits per flight: mean"),
                     [](const E& r) -> Value { return r.ev.flight_bits_mean; }},
                    {Attr("flight_bits_sd", "double", "bit", "standard deviation"),
                     [](const E& r) -> Value { return r.ev.flight_bits_sd; }},
                    {Attr("flight_bits_q01", "double", "bit", "1% quantile"),
                     [](const E& r) -> Value { return r.ev.flight_bits_q01; }},
                    {Attr("flight_bits_q05", "double", "bit", "5% quantile"),
                     [](const E& r) -> Value { return r.ev.flight_bits_q05; }},
                    {Attr("flight_bits_q50", "double", "bit", "median"),
                     [](const E& r) -> Value { return r.ev.flight_bits_q50; }},
                    {Attr("samples_per_slot",
                          "int64", "", "input: samples per slot (0 with a precision target)"),
                     [](const E& r) -> Value {
                       return r.options.rel_stderr > 0.0 ? std::int64_t{0}
                                                         : r.options.samples_per_slot;
                     }},
                    {Attr("rel_stderr_target", "double",
                          "1", "input: precision target (0 for none)"),
                     [](const E& r) -> Value { return r.options.rel_stderr; }},
                    {Attr("max_samples_per_slot",
                          "int64", "", "input: cap of the precision target"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.options.max_samples_per_slot);
                     }},
                    {kSlotsShortOfTarget,
                     [](const E& r) -> Value { return Count(r.ev.slots_short_of_target); },
                     [](const E& r) { return r.options.rel_stderr > 0.0; }},
                    {Attr("seed", "uint64", "", "input: the seed"),
                     [](const E& r) -> Value { return std::uint64_t{r.options.seed}; }},
                    {Attr("stream", "int64", "", "input: the stream"),
                     [](const E& r)
                         -> Value { return static_cast<std::int64_t>(r.options.stream); }},
                    {Attr("rng", "string", "", "the generator and its counter layout"),
                     [](const E&) -> Value {
                       return std::string(
                           "Philox4x32-10; key = seed; counter = {sample pair (64 bit), slot, "
                           "stream}; uniforms (w + 1) 2^-32");
                     }},
                    {Attr("precision", "string", "", "`double` or `float`"),
                     [](const E& r) -> Value {
                       return std::string(r.options.precision == Precision::kFloat ? "float"
                                                                                   : "double");
                     }},
                    {Attr("kernel_isa", "string", "", "the kernel build that ran"),
                     [](const E& r) -> Value { return std::string(IsaName(r.options.isa)); }},
                    {Attr("threads", "int64", "", "threads used"),
                     [](const E& r) -> Value { return Count(r.ev.threads); }},
                    {Attr("wall_time_s", "double", "s", "wall time"),
                     [](const E& r) -> Value { return r.ev.wall_time_s; }},
                    {Attr("design_feasible", "int64", "",
                          "1 when the design meets constraints (1)-(4)"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.feasibility.Feasible() ? 1 : 0);
                     }},
                    {Attr("n_violations", "int64", "", "how many constraints it violates"),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.feasibility.violations.size());
                     }},
                    {Attr("defaulted_scenario_keys", "string", "",
                          "scenario keys the design file did not set, space-separated"),
                     [](const E& r) -> Value { return r.defaulted_scenario_keys; }},
                    {Attr("truth_model", "string", "",
                          "the truth model the fading was drawn from, e.g. `S-U Rician K = 10 dB`; "
                          "absent: the "
                          "paper's model (and then none of the truth objects below is written)",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.truth_model; }, TruthModel},
                    {Attr("{truth key}", "double", "of its name",
                          "a key of the truth model (`uavsec evaluate --KEY`, see "
                          "docs/evaluation.md) that differs "
                          "from the paper's model",
                          kOptional),
                     nullptr, TruthModel},
                    {Data("finding_slots_u", "findings", "int64", "",
                          "truth model: slots (1..N) where bound (5) exceeds the true E R_U by "
                          "more than 5 "
                          "standard errors (a finding, not a bug)",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.finding_slots_u; }, TruthModel},
                    {Data("finding_slots_e", "findings", "int64", "",
                          "truth model: slots where bound (6) falls below the true E R_E by more "
                          "than 5 standard "
                          "errors",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.finding_slots_e; }, TruthModel},
                    {Attr("ee_bound_excess_bits_per_j", "double", "bit/J",
                          "truth model: bound EE - true ergodic EE (> 0: the bound EE overstates "
                          "it)",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.ee_bound_excess_bits_per_j; },
                     TruthModel},
                    {Attr("ee_bound_excess_ci95", "double", "bit/J", "its 95% CI half-width",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.ee_bound_excess_ci95; }, TruthModel},
                    {Attr("ee_bound_excess_u_bits_per_j", "double", "bit/J",
                          "truth model: bound EE - the EE with bound (5) alone replaced by the MC "
                          "rate",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.ee_bound_excess_u_bits_per_j; },
                     TruthModel},
                    {Attr("ee_bound_excess_u_ci95", "double", "bit/J", "its 95% CI half-width",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.ee_bound_excess_u_ci95; }, TruthModel},
                    {Attr("ee_bound_excess_e_bits_per_j", "double", "bit/J",
                          "truth model: bound EE - the EE with bound (6) alone replaced by the MC "
                          "rate",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.ee_bound_excess_e_bits_per_j; },
                     TruthModel},
                    {Attr("ee_bound_excess_e_ci95", "double", "bit/J", "its 95% CI half-width",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.ee_bound_excess_e_ci95; }, TruthModel},
                    {Data("eve_x_m", "positions", "double", "m",
                          "truth_eve_radius_m > 0: E's position draws (one per flight), x",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.eve_x_m; }, EveUncertain},
                    {Data("eve_y_m", "positions", "double", "m", "the same, y", kOptional),
                     [](const E& r) -> Value { return r.ev.eve_y_m; }, EveUncertain},
                    {Data("eve_ee_bits_per_j", "positions", "double", "bit/J",
                          "exact ergodic EE conditional on each position (E R_U and E R_E at it "
                          "by closed form or quadrature; in files without "
                          "eve_ee_worst_bits_per_j: E R_U of the slots above, E R_E drawn at it)",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_bits_per_j; }, EveUncertain},
                    {Attr("eve_positions", "int64", "", "how many positions were drawn", kOptional),
                     [](const E& r) -> Value {
                       return std::int64_t{r.ev.eve_ee_bits_per_j.size()};
                     },
                     EveUncertain},
                    {Attr("eve_ee_mean_bits_per_j", "double", "bit/J",
                          "mean of the EE over positions", kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_mean_bits_per_j; }, EveUncertain},
                    {Attr("eve_ee_mean_ci95_low", "double", "bit/J",
                          "its 95% CI (the spread over positions, Student t; in files without "
                          "eve_ee_worst_bits_per_j, whose EEs were drawn, plus the Monte Carlo "
                          "error they share, Welch-Satterthwaite dof), lower end",
                          kOptional),
                     [](const E& r) -> Value {
                       return r.ev.eve_ee_mean_bits_per_j - r.ev.eve_ee_mean_ci95;
                     },
                     EveUncertain},
                    {Attr("eve_ee_mean_ci95_high", "double", "bit/J", "upper end", kOptional),
                     [](const E& r) -> Value {
                       return r.ev.eve_ee_mean_bits_per_j + r.ev.eve_ee_mean_ci95;
                     },
                     EveUncertain},
                    {Attr("eve_ee_q05_bits_per_j", "double", "bit/J",
                          "5% quantile of the EE over positions", kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_q05.estimate; }, EveUncertain},
                    {Attr("eve_ee_q05_ci95_low", "double", "bit/J",
                          "its 95% CI (order statistics, exact binomial; -inf: too few positions), "
                          "lower end",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_q05.low; }, EveUncertain},
                    {Attr("eve_ee_q05_ci95_high", "double", "bit/J", "upper end", kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_q05.high; }, EveUncertain},
                    {Attr("eve_ee_q50_bits_per_j", "double", "bit/J",
                          "median of the EE over positions", kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_q50.estimate; }, EveUncertain},
                    {Attr("eve_ee_q50_ci95_low", "double", "bit/J", "its 95% CI, lower end",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_q50.low; }, EveUncertain},
                    {Attr("eve_ee_q50_ci95_high", "double", "bit/J", "upper end", kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_q50.high; }, EveUncertain},
                    {Attr("eve_ee_worst_bits_per_j", "double", "bit/J",
                          "lowest EE over the disc (a dense search: polar grid and compass "
                          "search; at most the lowest drawn position's)",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_worst_bits_per_j; },
                     EveUncertain},
                    {Attr("eve_ee_worst_x_m", "double", "m", "where: E's position, x", kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_worst_x_m; }, EveUncertain},
                    {Attr("eve_ee_worst_y_m", "double", "m", "the same, y", kOptional),
                     [](const E& r) -> Value { return r.ev.eve_ee_worst_y_m; }, EveUncertain},
                    {Attr("eve_audited_positions", "int64", "",
                          "positions (the first drawn) whose exact E rates were checked against "
                          "Monte Carlo",
                          kOptional),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.ev.eve_audit_positions);
                     },
                     EveUncertain},
                    {Attr("eve_audit_max_abs_z", "double", "",
                          "largest |MC - exact| / stderr of E's rate over those positions and the "
                          "slots",
                          kOptional),
                     [](const E& r) -> Value { return r.ev.eve_audit_max_abs_z; }, EveUncertain},
                    {Attr("eve_audit_holds", "int64", "",
                          "1 when that |z| is at most 5 (or the audit is not applicable); 0 is a "
                          "bug",
                          kOptional),
                     [](const E& r) -> Value {
                       return static_cast<std::int64_t>(r.ev.eve_audit_holds ? 1 : 0);
                     },
                     EveUncertain},
                });

constexpr auto kJob = std::to_array<FormatEntry>({
    Attr("job_id", "int64", "", "position in the campaign's job list"),
    Attr("point", "int64", "",
         "point: scenario point x truth models + truth model (without truth models the scenario "
         "point, also the evaluation stream)"),
    Attr("replication", "int64", "", "replication (its seed follows from the campaign seed)"),
    Attr("scenario_point", "int64", "",
         "campaigns with truth models: the scenario point (planned once; the evaluation stream)",
         kOptional),
    Attr("truth_model_index", "int64", "",
         "campaigns with truth models: the truth model's position in the campaign's list",
         kOptional),
    Attr("{truth key}", "double", "of its name",
         "campaigns with truth models: a key of the job's truth model as the campaign gave it "
         "(absent: the paper's)",
         kOptional),
    Attr("campaign_name", "string", "", "the campaign's name"),
    Attr("campaign_hash", "string", "", "the campaign's hash"),
    Attr("status", "string", "", "`ok` or `failed`"),
    Attr("failure_reason", "string", "", "why it failed (empty when ok)"),
    Attr("started_utc", "string", "", "when the job started"),
    Attr("finished_utc", "string", "", "when it finished"),
});

constexpr auto kCampaignRoot = std::to_array<FormatEntry>({
    Attr("campaign_name", "string", "", "the campaign's name"),
    Attr("campaign_hash", "string", "", "the campaign's hash"),
    Attr("campaign_identity", "string", "", "the campaign's canonical text (`campaign.txt`)"),
    Attr("n_jobs", "int64", "", "jobs of the campaign"),
    Attr("n_merged", "int64", "", "jobs merged"),
    Attr("n_missing", "int64", "", "jobs missing"),
    Attr("n_failed", "int64", "", "jobs merged with status `failed`"),
    // Not required: files merged before they existed lack them.
    Attr(
        "job_builds", "string", "",
        "the uavsec builds the jobs come from: `uavsec VERSION (commit C): N jobs`, `; `-separated",
        false),
    Attr("provenance_warning", "string", "",
         "empty, or the warning that the jobs come from more than one build", false),
    Data("sweep_keys", "keys", "string", "",
         "the sweep's scenario keys, then the truth keys of the campaign's truth models"),
    Data("missing_jobs", "missing", "int64", "", "ids of the jobs missing"),
    Group("algorithms", "the algorithm registry the file was merged with, one row per algorithm"),
    Data("algorithms/name", "algorithms", "string", "", "algorithm name"),
    Data("algorithms/description", "algorithms", "string", "", "what it does"),
    Data("algorithms/role", "algorithms", "string", "",
         "`reference` or `benchmark` in comparisons"),
    Data("algorithms/compared_with", "algorithms", "string", "",
         "a reference's benchmarks, space-separated"),
    Data("algorithms/source_power_block", "algorithms", "int64", "", "1: optimizes p_S by (10)"),
    Data("algorithms/jamming_block", "algorithms", "int64", "", "1: optimizes p_U by (14)"),
    Data("algorithms/trajectory_block", "algorithms", "int64", "", "1: optimizes the trajectory"),
    Group("jobs", "one group per merged job"),
    Group("jobs/job-NNNNNN", "a copy of the job file (the job file's tables)"),
    Group("summary", "columns over the merged jobs in job-id order"),
});

using Job = JobRecord;

// The number the evaluation of `job` stores as `name` (0 for a job not evaluated).
template <Literal name>
double Evaluated(const Job& job) {
  return Number(job.evaluation, name.view());
}
// A summary column of the evaluation's `name`.
template <Literal name>
Cell EvaluatedColumn(const Job& job) {
  return Evaluated<name>(job);
}
// Whether the audit's z test applied to `job`'s evaluation (files before it: always).
bool AuditApplies(const Job& job) { return Number(job.evaluation, "audit_applicable", 1.0) != 0; }
constexpr double kNone = std::numeric_limits<double>::infinity();  // a minimum's "no value"

constexpr bool kInFile = true;

constexpr auto kSummary = std::to_array<Column<Job>>({
    {Data("summary/job_id", "jobs", "int64", "", "job id; the dimension scale of the columns"),
     Of<&Job::id>},
    {Data("summary/point", "jobs", "int64", "", "scenario point"), Of<&Job::point>},
    {Data("summary/replication", "jobs", "int64", "", "replication"), Of<&Job::replication>},
    {Data("summary/algorithm", "jobs", "string", "", "algorithm, or an imported design's label"),
     Of<&Job::algorithm>},
    {Data("summary/status", "jobs", "string", "", "`ok` or `failed`"), Of<&Job::status>},
    {Data("summary/{sweep key}", "jobs", "double", kSweepKeyUnit,
          "the sweep's value at the job's point (a truth key: NaN where the model leaves it "
          "absent)")},
    {Data("summary/ee_bound_bits_per_j", "jobs", "double", "bit/J", "objective (9)"),
     Of<&Job::ee_bound>},
    {Data("summary/ee_exact_bits_per_j", "jobs", "double", "bit/J", "exact EE"),
     Of<&Job::ee_exact>},
    {Data("summary/ee_ergodic_bits_per_j", "jobs", "double", "bit/J", "true ergodic EE (MC)"),
     Of<&Job::ee_ergodic>},
    {Data("summary/ee_ergodic_stderr", "jobs", "double", "bit/J", "its standard error"),
     Of<&Job::ee_ergodic_stderr>},
    // Not required: files merged before they existed lack them.
    {Data("summary/ee_ergodic_ci95_low_bits_per_j", "jobs", "double", "bit/J",
          "95% CI of the ergodic EE, lower end, as its evaluation recorded it (NaN: not "
          "evaluated)",
          kOptional),
     Of<&Job::ee_ergodic_ci95_low>},
    {Data("summary/ee_ergodic_ci95_high_bits_per_j", "jobs", "double", "bit/J",
          "95% CI of the ergodic EE, upper end, as its evaluation recorded it", kOptional),
     Of<&Job::ee_ergodic_ci95_high>},
    {Data("summary/solve_time_s", "jobs", "double", "s",
          "the design's planning time (`solve_time_s`; NaN: not planned; differs between runs)",
          kOptional),
     Of<&Job::solve_time_s>},
    {Data("summary/iterations", "jobs", "int64", "",
          "BCD iterations of the kept start (-1: no plan)", kOptional),
     Of<&Job::iterations>},
    {Data("summary/termination", "jobs", "string", "",
          "how the plan ended (`converged`, ...; empty: no plan)", kOptional),
     Of<&Job::termination>},
    {Data("summary/failure_reason", "jobs", "string", "", "why the job failed (empty when ok)",
          kOptional),
     Of<&Job::failure_reason>},
    {Data("summary/energy_j_total", "jobs", "double", "J", "propulsion energy"),
     Of<&Job::energy_j>},
    {Data("summary/min_z_u", "jobs", "double", "1", "bound audit, UAV"),
     EvaluatedColumn<"min_z_u">},
    {Data("summary/min_z_e", "jobs", "double", "1", "bound audit, E"), EvaluatedColumn<"min_z_e">},
    {Data("summary/converged", "jobs", "int64", "", "1 when the plan converged"),
     Of<&Job::converged>},
    {Data("summary/slots_violating", "jobs", "int64", "", "slots violating a bound"),
     EvaluatedColumn<"slots_violating">},
    {Data("summary/slots_short_of_target", "jobs", "int64", "",
          "slots that reached max_samples_per_slot before the precision target (0 without one)",
          kOptional),
     EvaluatedColumn<"slots_short_of_target">},
});

constexpr auto kCampaignTail = std::to_array<FormatEntry>({
    Group("comparison", "the statistical comparison (`uavsec campaign compare`)"),
});

}  // namespace

constexpr FormatEntry kEquivalenceRel = Attr(
    "equivalence_rel", "double", "1", "practical-equivalence margin relative to the benchmark");
constexpr FormatEntry kJobsNotCompared =
    Attr("jobs_not_compared", "int64", "", "jobs failed or not evaluated");
constexpr FormatEntry kComparisonTable =
    Attr("table", "string", "", "the comparison as text (`uavsec campaign compare`)");
constexpr FormatEntry kComparisonCsv = Attr("csv", "string", "", "the comparison as CSV (`--csv`)");
constexpr FormatEntry kTruthFindingsGroup = Group(
    "truth_findings",
    "campaigns with truth models: the audit's findings per truth model (never bugs)", kOptional);

namespace {

using Row = ComparisonRow;

constexpr auto kComparisonRows = std::to_array<Column<Row>>({
    // Not required: files merged before it existed lack it.
    {Data("row", "rows", "int64", "", "row number 0, 1, ...; the dimension scale of the columns",
          kOptional)},
    {Data("point", "rows", "int64", "", "scenario point"), Of<&Row::point>, 1},
    {Data("reference", "rows", "string", "", "the reference algorithm (`P&T`, `P&T-exact`)"),
     Of<&Row::reference>, 3},
    {Data("benchmark", "rows", "string", "", "the algorithm it is compared against"),
     Of<&Row::benchmark>, 4},
    {Data("{sweep key}", "rows", "double", kSweepKeyUnit, "the sweep's value at the point"),
     nullptr, 2},
    {Data("replications", "rows", "double", "", "replications with both evaluated"),
     Of<&Row::replications>, 5},
    {Data("ee_reference_bits_per_j", "rows", "double", "bit/J",
          "reference's mean true EE (uncertain E: over E's positions)"),
     Of<&Row::ee_reference>, 6},
    {Data("ee_reference_ci95", "rows", "double", "bit/J", "its 95% CI half-width"),
     Of<&Row::ee_reference_ci>, 7},
    {Data("ee_benchmark_bits_per_j", "rows", "double", "bit/J",
          "benchmark's mean true EE (uncertain E: over E's positions)"),
     Of<&Row::ee_benchmark>, 8},
    {Data("ee_benchmark_ci95", "rows", "double", "bit/J", "its 95% CI half-width"),
     Of<&Row::ee_benchmark_ci>, 9},
    {Data("diff_bits_per_j", "rows", "double", "bit/J", "paired difference reference - benchmark"),
     Of<&Row::diff>, 10},
    {Data("diff_ci95", "rows", "double", "bit/J", "its 95% CI half-width"), Of<&Row::diff_ci>, 11},
    {Data("diff_method", "rows", "string", "",
          "`batch means`, `independent`, `replications` or, with one replication under an "
          "uncertain E, `positions`"),
     Of<&Row::diff_method>, 15},
    {Data("diff_dof", "rows", "double", "", "degrees of freedom of diff_ci95"), Of<&Row::diff_dof>,
     16},
    {Data("gain_rel", "rows", "double", "1", "diff / benchmark EE (NaN when that is 0)"),
     Of<&Row::gain_rel>, 12},
    {Data("gain_rel_ci95", "rows", "double", "1",
          "its 95% CI half-width, by the delta method with the pairing's covariance (the "
          "benchmark's EE is uncertain too; under an uncertain E its spread over positions)"),
     Of<&Row::gain_rel_ci>, 13},
    {Data("significant", "rows", "double", "", "1 when the CI of the difference excludes 0"),
     Of<&Row::significant>, 14},
    {kEquivalenceRel, Of<&Row::equivalence_rel>, 17, !kInFile},
    {Data("equivalence_margin_bits_per_j", "rows", "double", "bit/J",
          "m = equivalence_rel x \\|benchmark EE\\|"),
     Of<&Row::margin>, 18},
    {Data("verdict", "rows", "string", "", "`better`, `worse`, `equivalent` or `inconclusive`"),
     Of<&Row::verdict>, 19},
    {Data("reference_winning_start", "rows", "string", "",
          "which start won the reference's plan: `own`, `benchmark`, `mixed` or empty"),
     Of<&Row::reference_winning_start>, 20},
    {Data("reference_own_over_best", "rows", "double", "1",
          "smallest best-own-start / kept bound EE over replications"),
     Of<&Row::reference_own_over_best>, 21},
});

using Findings = TruthFindings;
constexpr auto kTruthFindings = std::to_array<Column<Findings>>({
    {Data("truth_findings/truth_model", "truth models", "string", "",
          "the truth model (evaluation/truth_model)", kOptional),
     Of<&Findings::truth_model>},
    {Data("truth_findings/designs", "truth models", "int64", "", "designs evaluated under it",
          kOptional),
     Of<&Findings::designs>},
    {Data("truth_findings/designs_with_findings", "truth models", "int64", "",
          "of them, designs with a finding slot or a position below the bound EE", kOptional),
     Of<&Findings::designs_with_findings>},
    {Data("truth_findings/slots", "truth models", "int64", "", "slots of those designs", kOptional),
     Of<&Findings::slots>},
    {Data("truth_findings/finding_slots_u", "truth models", "int64", "",
          "slots where bound (5) exceeds the true UAV rate (5 standard errors)", kOptional),
     Of<&Findings::finding_slots_u>},
    {Data("truth_findings/finding_slots_e", "truth models", "int64", "",
          "slots where bound (6) falls below the true E rate", kOptional),
     Of<&Findings::finding_slots_e>},
    {Data("truth_findings/mean_ee_bound_excess_bits_per_j", "truth models", "double", "bit/J",
          "mean over designs of bound EE - true EE (> 0: the bound overstates)", kOptional),
     Of<&Findings::mean_ee_bound_excess>},
    {Data("truth_findings/max_ee_bound_excess_bits_per_j", "truth models", "double", "bit/J",
          "its largest value", kOptional),
     Of<&Findings::max_ee_bound_excess>},
    {Data("truth_findings/eve_uncertain", "truth models", "int64", "",
          "1: E's position uncertain (the findings above at its nominal position)", kOptional),
     Of<&Findings::eve_uncertain>},
    {Data("truth_findings/positions", "truth models", "int64", "",
          "E's drawn positions over those designs (0 when E is known)", kOptional),
     Of<&Findings::positions>},
    {Data("truth_findings/positions_below_bound", "truth models", "int64", "",
          "of them, positions whose exact EE is below the design's bound EE (9) (drawn EEs of "
          "older files: by more than 5 standard errors, ee_ergodic_stderr)",
          kOptional),
     Of<&Findings::positions_below_bound>},
});

// The JSON's `audit` object names them without the `audit_` prefix (or by `json`).
constexpr auto kAudit = std::to_array<AuditColumn>({
    {Attr("audit_designs", "int64", "",
          "bound audit: designs evaluated under the paper's model (0: its extremes below are "
          "NaN)"),
     [](const Job&) { return 1.0; }, Over::kSum},
    {Attr("audit_designs_bound_below_truth", "int64", "",
          "designs whose bound EE is below the true EE + 5 standard errors"),
     [](const Job& j) -> double {
       return j.ee_bound <= j.ee_ergodic + kAuditSigmas * j.ee_ergodic_stderr;
     },
     Over::kSum},
    {Attr("audit_slots", "int64", "", "slots checked"),
     [](const Job& j) -> double { return j.slots; }, Over::kSum},
    {Attr("audit_slots_violating", "int64", "", "slots violating"), Evaluated<"slots_violating">,
     Over::kSum},
    // Too few samples: the z scores test nothing.
    {Attr("audit_min_z_u", "double", "1", "smallest z_u over random slots"),
     [](const Job& j) { return AuditApplies(j) ? Evaluated<"min_z_u">(j) : kNone; }, Over::kMin},
    {Attr("audit_min_z_e", "double", "1", "smallest z_e over random slots"),
     [](const Job& j) { return AuditApplies(j) ? Evaluated<"min_z_e">(j) : kNone; }, Over::kMin},
    {Attr("audit_max_gap_u", "double", "bit/s/Hz", "largest gap_u"),
     [](const Job& j) { return j.max_gap_u; }, Over::kMax, "max_gap_u_bps_per_hz"},
    {Attr("audit_max_gap_e", "double", "bit/s/Hz", "largest gap_e"),
     [](const Job& j) { return j.max_gap_e; }, Over::kMax, "max_gap_e_bps_per_hz"},
    {Attr("audit_min_truth_over_bound", "double", "1", "smallest true / bound EE"),
     [](const Job& j) { return j.ee_bound > 0 ? j.ee_ergodic / j.ee_bound : kNone; }, Over::kMin},
    {Attr("audit_deterministic_slots_u", "int64", "", "deterministic slots, UAV"),
     Evaluated<"deterministic_slots_u">, Over::kSum},
    {Attr("audit_deterministic_slots_e", "int64", "", "deterministic slots, E"),
     Evaluated<"deterministic_slots_e">, Over::kSum},
    {Attr("audit_max_deterministic_residual", "double", "1", "their largest rounding residual"),
     [](const Job& j) {
       return std::max(Evaluated<"max_deterministic_residual_u">(j),
                       Evaluated<"max_deterministic_residual_e">(j));
     },
     Over::kMax},
    {Attr("audit_designs_not_applicable", "int64", "", "designs too few samples for the z test"),
     [](const Job& j) -> double { return !AuditApplies(j); }, Over::kSum,
     "designs_audit_not_applicable"},
});

template <class Row>
std::vector<FormatEntry> EntriesOf(std::span<const Column<Row>> columns) {
  std::vector<FormatEntry> out;
  for (const Column<Row>& c : columns) {
    if (c.in_file) out.push_back(c.entry);
  }
  return out;
}

template <class Record>
std::vector<FormatEntry> EntriesOf(std::span<const Field<Record>> fields) {
  std::vector<FormatEntry> out;
  for (const Field<Record>& f : fields) out.push_back(f.entry);
  return out;
}

std::vector<FormatEntry> EntriesOf(std::span<const AuditColumn> rows) {
  std::vector<FormatEntry> out;
  for (const AuditColumn& r : rows) out.push_back(r.entry);
  return out;
}

std::vector<FormatEntry> Concat(std::initializer_list<std::vector<FormatEntry>> parts) {
  std::vector<FormatEntry> out;
  for (const auto& part : parts) out.insert(out.end(), part.begin(), part.end());
  return out;
}

// A design file: what plan writes, then the provenance of an imported design.
const std::vector<FormatEntry> kDesign =
    Concat({EntriesOf<D>(kDesignTable), EntriesOf<DesignImport>(kImportTable)});
const std::vector<FormatEntry> kEvaluation = EntriesOf<E>(kEvaluationTable);

const std::vector<FormatEntry> kCampaign = Concat({{kCampaignRoot.begin(), kCampaignRoot.end()},
                                                   EntriesOf<Job>(kSummary),
                                                   {kCampaignTail.begin(), kCampaignTail.end()}});

const std::vector<FormatEntry> kComparison = Concat({EntriesOf<Row>(kComparisonRows),
                                                     {kTruthFindingsGroup},
                                                     EntriesOf<Findings>(kTruthFindings),
                                                     {kEquivalenceRel, kJobsNotCompared},
                                                     EntriesOf(kAudit),
                                                     {kComparisonTable, kComparisonCsv}});

// The HDF5 dimension scales (H5DS) of the column groups of a merged file, through which netCDF
// readers (xarray with h5netcdf) see one dimension named after the scale. Not required: files
// merged before they existed lack them.
constexpr auto kDimensionScales = std::to_array<FormatEntry>({
    Attr("summary/job_id/CLASS", "string", "",
         "`DIMENSION_SCALE`: `job_id` is the dimension of `summary/`", kOptional),
    Attr("summary/job_id/NAME", "string", "", "`job_id`, the dimension's name", kOptional),
    ListAttr("summary/job_id/REFERENCE_LIST", "columns", "other", "the columns that use it"),
    Attr("summary/{column}/DIMENSION_LIST", "other", "",
         "every other column of `summary/`: its dimension scale, `job_id`", kOptional),
    Attr("comparison/row/CLASS", "string", "",
         "`DIMENSION_SCALE`: `row` is the dimension of `comparison/`", kOptional),
    Attr("comparison/row/NAME", "string", "", "`row`, the dimension's name", kOptional),
    ListAttr("comparison/row/REFERENCE_LIST", "columns", "other", "the columns that use it"),
    Attr("comparison/{column}/DIMENSION_LIST", "other", "",
         "every other column of `comparison/`: its dimension scale, `row`", kOptional),
});

}  // namespace

const std::span<const FormatEntry> kDesignFormat(kDesign);
const std::span<const Field<DesignRecord>> kDesignFields(kDesignTable);
const std::span<const Field<DesignImport>> kImportFields(kImportTable);
// The field merge checks of an external design's campaign job.
static_assert(kImportTable[3].entry.name == "source_sha256");
const Field<DesignImport>& kImportSourceSha256 = kImportTable[3];
const std::span<const FormatEntry> kEvaluationFormat(kEvaluation);
const std::span<const FormatEntry> kJobFormat(kJob);
const std::span<const FormatEntry> kCampaignFormat(kCampaign);
const std::span<const FormatEntry> kComparisonFormat(kComparison);
const std::span<const Field<EvaluationRecord>> kEvaluationFields(kEvaluationTable);
const std::span<const Column<JobRecord>> kSummaryColumns(kSummary);
const std::span<const Column<ComparisonRow>> kComparisonColumns(kComparisonRows);
const std::span<const Column<TruthFindings>> kTruthFindingsColumns(kTruthFindings);
const std::span<const AuditColumn> kAuditAttributes(kAudit);

std::string_view Leaf(std::string_view path) { return path.substr(path.rfind('/') + 1); }

void WriteCells(const h5::Object& group, const FormatEntry& entry, const std::vector<Cell>& cells) {
  const std::string name(Leaf(entry.name)), units(entry.units);
  const std::vector<std::uint64_t> dims{cells.size()};
  const auto number = [](const Cell& c) {
    return std::visit(
        [](const auto& v) -> double {
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) {
            throw std::logic_error("a text cell in a numeric column");
          } else {
            return static_cast<double>(v);
          }
        },
        c);
  };
  if (entry.type == "string") {
    std::vector<std::string> v;
    for (const Cell& c : cells) v.push_back(std::get<std::string>(c));
    h5::WriteStringDataset(group, name, v);
  } else if (entry.type == "int64") {
    std::vector<std::int64_t> v;
    for (const Cell& c : cells) v.push_back(static_cast<std::int64_t>(number(c)));
    h5::WriteDataset(group, name, v, dims, units);
  } else {
    std::vector<double> v;
    for (const Cell& c : cells) v.push_back(number(c));
    h5::WriteDataset(group, name, v, dims, units);
  }
}

void WriteValue(const h5::Object& parent, const FormatEntry& entry, const Value& value) {
  const std::string name(Leaf(entry.name)), units(entry.units);
  const auto write = [&](const h5::Object& group) {
    std::visit(
        [&](const auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, Eigen::MatrixXd>) {
            h5::WriteMatrix(group, name, v, units);
          } else if constexpr (std::is_same_v<V, Eigen::VectorXd>) {
            h5::WriteVector(group, name, v, units);
          } else if constexpr (std::is_same_v<V, std::vector<std::string>>) {
            h5::WriteStringDataset(group, name, v);
          } else if constexpr (std::is_same_v<V, std::vector<std::int64_t>> ||
                               std::is_same_v<V, std::vector<double>>) {
            h5::WriteDataset(group, name, v, {v.size()}, units);
          } else {
            h5::WriteAttribute(group, name, v);
          }
        },
        value);
  };
  const size_t slash = entry.name.rfind('/');
  if (slash == std::string_view::npos) return write(parent);
  const std::string subgroup(entry.name.substr(0, slash));
  write(h5::Exists(parent, subgroup) ? h5::OpenGroup(parent, subgroup)
                                     : h5::CreateGroup(parent, subgroup));
}

Values ReadAttributes(const h5::Object& group, std::span<const FormatEntry> entries) {
  Values out;
  for (const FormatEntry& e : entries) {
    const std::string name(e.name);
    if (e.kind != "attribute" || name.find('{') != std::string::npos ||
        !h5::HasAttribute(group, name)) {
      continue;
    }
    if (e.type == "string") {
      out[name] = h5::ReadStringAttribute(group, name);
    } else if (e.type == "int64") {
      out[name] = h5::ReadIntAttribute(group, name);
    } else if (e.type == "uint64") {
      out[name] = h5::ReadUint64Attribute(group, name);
    } else {
      out[name] = h5::ReadDoubleAttribute(group, name);
    }
  }
  return out;
}

double Number(const Values& values, std::string_view name, double absent) {
  const auto it = values.find(name);
  if (it == values.end()) return absent;
  return std::visit(
      [](const auto& v) -> double {
        if constexpr (std::is_arithmetic_v<std::decay_t<decltype(v)>>) {
          return static_cast<double>(v);
        } else {
          throw std::logic_error("a number read from an object that is not one");
        }
      },
      it->second);
}

Cell AuditCell(const AuditSummary& audit, size_t row) {
  const double value = audit.values.at(row);
  if (kAudit[row].entry.type == "int64") return static_cast<std::int64_t>(value);
  return value;
}

void WriteAudit(const h5::Object& group, const AuditSummary& audit) {
  for (size_t i = 0; i < kAudit.size(); ++i) WriteCell(group, kAudit[i].entry, AuditCell(audit, i));
}

void WriteCell(const h5::Object& group, const FormatEntry& entry, const Cell& cell) {
  const std::string name(Leaf(entry.name));
  if (entry.type == "string") {
    h5::WriteAttribute(group, name, std::get<std::string>(cell));
  } else if (entry.type == "int64") {
    h5::WriteAttribute(group, name, std::get<std::int64_t>(cell));
  } else {
    h5::WriteAttribute(group, name, std::get<double>(cell));
  }
}

namespace {

constexpr std::string_view kJobGroup = "job-NNNNNN";

// A table placed at `prefix`; its required entries are required only when `present_if` (below
// the prefix; "" for always) exists: a job that failed before planning has no design.
struct Placed {
  std::string prefix;
  std::span<const FormatEntry> entries;
  std::string_view present_if;
};

std::vector<Placed> Layout(std::string_view format) {
  if (format == "uavsec-design") {
    return {{"", kProvenance, ""}, {"", kDesign, ""}, {"evaluation/", kEvaluation, ""}};
  }
  std::vector<Placed> job = {{"", kProvenance, ""},
                             {"", kJob, ""},
                             {"", kDesign, "q_m"},
                             {"evaluation/", kEvaluation, ""}};
  if (format == "uavsec-job") return job;
  if (format != "uavsec-campaign") return {};
  std::vector<Placed> out = {{"", kProvenance, ""}, {"", kCampaign, ""}};
  for (Placed& p : job) {
    p.prefix = "jobs/" + std::string(kJobGroup) + "/" + p.prefix;
    out.push_back(std::move(p));
  }
  out.push_back({"comparison/", kComparison, ""});
  out.push_back({"", kDimensionScales, ""});
  return out;
}

std::vector<std::string_view> Split(std::string_view path) {
  std::vector<std::string_view> out;
  for (size_t start = 0;;) {
    const size_t slash = path.find('/', start);
    out.push_back(path.substr(start, slash - start));
    if (slash == std::string_view::npos) return out;
    start = slash + 1;
  }
}

bool IsScenarioKey(std::string_view name) { return FindScenarioKey(name) != nullptr; }

// A key extending the paper's model, off at its default: files written before it lack it.
bool IsExtensionKey(std::string_view name) {
  const ScenarioKey* key = FindScenarioKey(name);
  return key && key->off_at_default;
}

bool SegmentMatches(std::string_view pattern, std::string_view segment,
                    const std::vector<std::string>& sweep_keys) {
  if (pattern == "{scenario key}") return IsScenarioKey(segment);
  if (pattern == "{truth key}") return IsTruthKey(segment);
  if (pattern == "{sweep key}") {
    return std::find(sweep_keys.begin(), sweep_keys.end(), segment) != sweep_keys.end();
  }
  if (pattern == kJobGroup) return text::JobIdOf(segment, "").has_value();
  if (pattern == "{column}") return true;
  return pattern == segment;
}

bool Matches(std::string_view pattern, std::string_view path,
             const std::vector<std::string>& sweep_keys) {
  const std::vector<std::string_view> p = Split(pattern), s = Split(path);
  if (p.size() != s.size()) return false;
  for (size_t i = 0; i < p.size(); ++i) {
    if (!SegmentMatches(p[i], s[i], sweep_keys)) return false;
  }
  return true;
}

std::string Parent(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}
std::string Leaf(const std::string& path) { return path.substr(path.rfind('/') + 1); }

// The group at `path` ("" the root itself), or nullopt when it is absent or not a group.
std::optional<h5::Object> OpenPath(const h5::Object& root, const std::string& path) {
  std::optional<h5::Object> at;
  for (std::string_view part : Split(path)) {
    if (part.empty()) continue;
    const h5::Object& parent = at ? *at : root;
    const std::string name(part);
    if (!h5::Exists(parent, name) || !h5::DescribeChild(parent, name).is_group) return std::nullopt;
    at = h5::OpenGroup(parent, name);
  }
  if (!at) at = h5::OpenObject(root, ".");
  return at;
}

// Whether `path` (a group, dataset or attribute of its parent) exists below `root`.
bool PathExists(const h5::Object& root, const std::string& path, bool attribute) {
  const std::optional<h5::Object> parent = OpenPath(root, Parent(path));
  if (!parent) return false;
  return attribute ? h5::HasAttribute(*parent, Leaf(path)) : h5::Exists(*parent, Leaf(path));
}

// The concrete paths a pattern stands for in this file: placeholders expanded over the scenario
// keys, the sweep keys and the file's job groups.
std::vector<std::string> Expand(const h5::Object& root, std::string_view pattern,
                                const std::vector<std::string>& sweep_keys) {
  std::vector<std::string> out = {""};
  for (std::string_view segment : Split(pattern)) {
    std::vector<std::string> next;
    for (const std::string& head : out) {
      std::vector<std::string> names;
      if (segment == "{scenario key}") {
        for (const ScenarioKey& k : kScenarioKeys) names.emplace_back(k.name);
      } else if (segment == "{truth key}") {
        for (const TruthKey& k : kTruthKeys) names.emplace_back(k.name);
      } else if (segment == "{sweep key}") {
        names = sweep_keys;
      } else if (segment == kJobGroup) {
        if (const auto group = OpenPath(root, head)) {
          for (const std::string& child : h5::ListChildren(*group)) {
            if (SegmentMatches(kJobGroup, child, sweep_keys)) names.push_back(child);
          }
        }
      } else {
        names.emplace_back(segment);
      }
      for (const std::string& n : names) next.push_back(head + n + "/");
    }
    out = std::move(next);
  }
  for (std::string& p : out) p.pop_back();
  return out;
}

struct Checker {
  const std::string format;
  std::vector<std::string> sweep_keys;
  std::vector<std::string> problems;

  void Problem(const std::string& path, const std::string& what) {
    problems.push_back("'" + path + "' " + what);
  }

  void CheckType(const std::string& path, const FormatEntry& e, h5::TypeClass actual) {
    if (e.type != h5::TypeName(actual)) {
      Problem(path,
              "is " + std::string(h5::TypeName(actual)) + ", declared " + std::string(e.type));
    }
  }

  void Walk(const h5::Object& group, const std::string& prefix, std::int64_t n_slots) {
    if (h5::HasAttribute(group, "n_slots")) n_slots = h5::ReadIntAttribute(group, "n_slots");
    // A job's or an evaluation's group of another version than the file's (the root's is
    // checked before the walk).
    if (!prefix.empty() && h5::HasAttribute(group, "format_version")) {
      RequireKnownFormatVersion(group);
      const std::int64_t version = h5::ReadIntAttribute(group, "format_version");
      if (version != kDeclaredFormatVersion) {
        Problem(prefix + "format_version", "is " + std::to_string(version) +
                                               "; the declared tables are of version " +
                                               std::to_string(kDeclaredFormatVersion));
      }
    }
    for (const std::string& name : h5::ListAttributes(group)) {
      if (name == seal::kSealAttribute) continue;  // declared once, with the provenance
      const std::string path = prefix + name;
      const FormatEntry* e = Find(format, path, sweep_keys);
      if (!e || e->kind != "attribute") {
        Problem(path, "is an attribute no table declares");
        continue;
      }
      CheckType(path, *e, h5::AttributeType(group, name));
    }
    for (const std::string& name : h5::ListChildren(group)) {
      const std::string path = prefix + name;
      const h5::ChildInfo info = h5::DescribeChild(group, name);
      const FormatEntry* e = Find(format, path, sweep_keys);
      if (!e || (e->kind == "group") != info.is_group) {
        Problem(path, std::string("is a ") + (info.is_group ? "group" : "dataset") +
                          " no table declares");
        continue;
      }
      if (info.is_group) {
        Walk(h5::OpenGroup(group, name), path + "/", n_slots);
        continue;
      }
      CheckType(path, *e, info.type);
      CheckShape(path, *e, info.dims, n_slots);
      const h5::Object set = h5::OpenObject(group, name);
      std::string units;
      for (const std::string& attribute : h5::ListAttributes(set)) {
        if (attribute == "units") {
          units = h5::ReadStringAttribute(set, "units");
          continue;
        }
        const FormatEntry* a = Find(format, path + "/" + attribute, sweep_keys);
        if (a && a->kind == "attribute") {
          CheckType(path + "/" + attribute, *a,
                    h5::AttributeType(set, attribute, a->shape == "scalar"));
        } else {
          Problem(path + "/" + attribute, "is a dataset attribute no table declares");
        }
      }
      std::string declared(e->units);
      if (declared == kSweepKeyUnit) declared = SweepKeyUnit(name);
      if (units != declared) {
        Problem(path, "has units '" + units + "', declared '" + declared + "'");
      }
    }
  }

  void CheckShape(const std::string& path, const FormatEntry& e,
                  const std::vector<std::uint64_t>& dims, std::int64_t n_slots) {
    const size_t rank = 1 + static_cast<size_t>(std::count(e.shape.begin(), e.shape.end(), 'x'));
    std::vector<std::uint64_t> expected;
    const auto n = static_cast<std::uint64_t>(n_slots);
    if (e.shape == "N" && n_slots >= 0) expected = {n};
    if (e.shape == "N+1 x 2" && n_slots >= 0) expected = {n + 1, 2};
    if (dims.size() != rank || (!expected.empty() && dims != expected)) {
      std::string shape;
      for (size_t i = 0; i < dims.size(); ++i) shape += (i ? " x " : "") + std::to_string(dims[i]);
      Problem(path, "has shape [" + shape + "], declared " + std::string(e.shape));
    }
  }

  void CheckRequired(const h5::Object& root) {
    for (const Placed& p : Layout(format)) {
      const std::vector<std::string> bases =
          p.prefix.empty() ? std::vector<std::string>{""}
                           : Expand(root, p.prefix.substr(0, p.prefix.size() - 1), sweep_keys);
      for (const std::string& base : bases) {
        const std::string head = base.empty() ? "" : base + "/";
        // A part is required only where its group exists (evaluation/ is optional) and, for a
        // job's design, where the job was planned.
        if (!base.empty() && !OpenPath(root, base)) continue;
        if (!p.present_if.empty() && !PathExists(root, head + std::string(p.present_if), false)) {
          continue;
        }
        for (const FormatEntry& e : p.entries) {
          if (!e.required) continue;
          for (const std::string& name : Expand(root, e.name, sweep_keys)) {
            const std::string path = head + name;
            if (!OpenPath(root, Parent(path))) continue;  // its group is missing (checked itself)
            if (e.name.ends_with("{scenario key}") && IsExtensionKey(Split(path).back())) continue;
            if (!PathExists(root, path, e.kind == "attribute")) Problem(path, "is missing");
          }
        }
      }
    }
  }
};

}  // namespace

std::vector<Part> PartsOf(std::string_view format) {
  std::vector<Part> out;
  for (const Placed& p : Layout(format)) out.push_back({p.prefix, p.entries});
  return out;
}

const FormatEntry* Find(std::string_view format, std::string_view path,
                        const std::vector<std::string>& sweep_keys) {
  for (const Placed& p : Layout(format)) {
    for (const FormatEntry& e : p.entries) {
      if (Matches(p.prefix + std::string(e.name), path, sweep_keys)) return &e;
    }
  }
  return nullptr;
}

bool EveEesAreExact(const h5::Object& g) { return h5::HasAttribute(g, "eve_ee_worst_bits_per_j"); }

void RequireKnownFormatVersion(const h5::Object& obj) {
  const std::string known = "; this uavsec reads versions " + std::to_string(kOldestFormatVersion) +
                            " to " + std::to_string(kDeclaredFormatVersion);
  if (!h5::HasAttribute(obj, "format_version")) {
    throw FileError("'" + obj.path() + "' has no format_version" + known);
  }
  const std::int64_t version = h5::ReadIntAttribute(obj, "format_version");
  if (version < kOldestFormatVersion || version > kDeclaredFormatVersion) {
    throw FileError("'" + obj.path() + "' has format version " + std::to_string(version) + known);
  }
}

std::vector<std::string> CheckConformance(const h5::Object& root) {
  if (!h5::HasAttribute(root, "format")) return {"the file has no 'format' attribute"};
  Checker c{h5::ReadStringAttribute(root, "format"), {}, {}};
  if (Layout(c.format).empty()) return {"unknown format '" + c.format + "'"};
  RequireKnownFormatVersion(root);
  const std::int64_t version = h5::ReadIntAttribute(root, "format_version");
  if (version != kDeclaredFormatVersion) {
    return {"is of format version " + std::to_string(version) + "; the declared tables are of " +
            "version " + std::to_string(kDeclaredFormatVersion) +
            " (older files are read, not checked)"};
  }
  if (c.format == "uavsec-campaign" && h5::Exists(root, "sweep_keys")) {
    c.sweep_keys = h5::ReadStringDataset(root, "sweep_keys");
  }
  c.Walk(root, "", -1);
  c.CheckRequired(root);
  return c.problems;
}

std::string FormatsMarkdown() {
  const struct {
    std::string_view title;
    std::span<const FormatEntry> entries;
  } tables[] = {
      {"Every file (first attributes)", kProvenance},
      {"Design file (`uavsec plan`, `uavsec design import`; `uavsec-design`)", kDesign},
      {"`evaluation/` group (`uavsec evaluate`; in design and job files)", kEvaluation},
      {"Job file (`uavsec-job`): a design file with an `evaluation/` group, plus", kJob},
      {"Merged campaign file (`uavsec campaign merge`; `uavsec-campaign`)", kCampaign},
      {"`comparison/` group of a merged file (`uavsec campaign compare`)", kComparison},
      {"Dimension scales of a merged file (HDF5 DS API: xarray, netCDF)", kDimensionScales},
  };
  std::ostringstream out;
  for (const auto& t : tables) {
    out << "**" << t.title << "**\n\n";
    out << "| object | kind | shape | type | units | meaning |\n";
    out << "| --- | --- | --- | --- | --- | --- |\n";
    for (const FormatEntry& e : t.entries) {
      out << "| `" << e.name << (e.kind == "group" ? "/" : "") << "` | " << e.kind
          << (e.required ? "" : " (optional)") << " | " << e.shape << " | " << e.type << " | "
          << e.units << " | " << e.description << " |\n";
    }
    out << "\n";
  }
  std::string text = out.str();
  text.pop_back();  // one newline at the end
  return text;
}

}  // namespace uavsec::format
