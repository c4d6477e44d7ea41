#ifndef UAVSEC_SAMPLE_EVALUATE_H_
#define UAVSEC_SAMPLE_EVALUATE_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"
#include "uavsec/model/truth.h"
#include "uavsec/options.h"
#include "uavsec/sample/isa.h"
#include "uavsec/sample/kernel.h"
#include "uavsec/sample/statistics.h"

namespace uavsec {

// Where an evaluation stands, after every round of one chunk per unfinished slot.
struct EvaluationProgress {
  bool precision_target = false;  // rel_stderr > 0
  int slots_done = 0;             // at their precision target or their full sample count
  int slots_total = 0;
  std::int64_t samples_per_slot_done = 0;    // fixed count: drawn in each slot so far
  std::int64_t samples_per_slot_target = 0;  // fixed count: samples_per_slot
  std::int64_t samples_drawn = 0;            // over all slots
  // Still to draw: exact for a fixed count, an upper bound (every unfinished slot reaching
  // max_samples_per_slot) for a precision target.
  std::int64_t samples_left_max = 0;
};

struct EvaluationOptions {
  // Fixed sample count per slot (used when rel_stderr is 0): costs N x samples kernel draws; the
  // standard errors fall as 1 / sqrt(samples).
  std::int64_t samples_per_slot = 1'000'000;
  // Precision target: sample each slot in chunks until the standard errors of R_U and R_E are at
  // most rel_stderr times their means (or max_samples_per_slot is reached). 0 = off.
  double rel_stderr = 0.0;
  // Cap of the precision target's sampling per slot (bounds its time).
  std::int64_t max_samples_per_slot = 100'000'000;
  std::uint64_t seed = 1;
  // Names the fading realization: designs evaluated with the same seed and stream see the same
  // draws slot by slot (common random numbers for paired comparisons).
  std::uint32_t stream = 0;
  int threads = 1;  // results do not depend on it
  // Flights drawn for the distribution of secrecy bits per flight (each slot's fading drawn
  // independently; flight k uses sample k of every slot); memory: see kMaxFlights.
  std::int64_t flights = 10'000;
  // E's position draws under an uncertain E (truth_eve_radius_m > 0; unused otherwise): each costs
  // E's exact rate in every slot (N closed forms, or N quadratures under a fading truth model of
  // E's links), no Monte Carlo; memory 3 doubles each.
  int eve_positions = 100;
  // Of those, the first K are audited (truth_eve_radius_m > 0): E's rate sampled at each by Monte
  // Carlo in every slot (N x samples draws of the E links) and checked against its exact value.
  int eve_audit_positions = 1;
  // Arithmetic of the kernel (kernel.h).
  Precision precision = Precision::kDouble;
  // Compiled variant of the kernel (isa.h); must be supported by this CPU.
  Isa isa = BestIsa();
  // Called on the calling thread after every round; never changes the results.
  std::function<void(const EvaluationProgress&)> progress;

  // The ranges of kEvaluationKeys, and an instruction set this CPU has.
  bool IsValid(std::string* error) const;
};

// Per-slot results (N entries each) and design-level summaries of one evaluation.
struct Evaluation {
  Eigen::VectorXd rate_u_mc, rate_u_stderr, rate_u_bound, rate_u_exact;  // bps/Hz
  Eigen::VectorXd rate_e_mc, rate_e_stderr, rate_e_bound, rate_e_exact;
  Eigen::VectorXd secrecy_ergodic_mc, secrecy_ergodic_stderr;  // [R_U - R_E]^+ of the MC means
  Eigen::VectorXd secrecy_instant_mc, secrecy_instant_stderr;  // E [R_U - R_E]^+
  // Bound audit, oriented so that a valid bound gives z >= 0 up to noise: z_u = D / stderr with
  // D = MC - bound for the UAV's lower bound (5), z_e the same with D = bound - MC for E's upper
  // bound (6), where D first loses the kernel's rounding allowance DeterministicTolerance x the
  // rate's scale (R_U's value without RSI, its largest; R_E's bound (6), above its mean): |D|
  // within it is rounding, z = 0. The stderr used has a floor of 1e-12 of the bound, so a
  // deterministic slot (see below) has a finite z that only measures rounding; the audit's minima
  // skip those slots.
  Eigen::VectorXd z_u, z_e;
  Eigen::VectorXd gap_u, gap_e;  // tightness: exact - bound (>= 0) and bound - exact (>= 0)
  Eigen::VectorXd samples;       // samples drawn per slot
  int threads = 1;               // that ran (OMP_THREAD_LIMIT may grant fewer than options.threads)
  // Under a precision target: the slots that drew max_samples_per_slot before reaching it.
  int slots_short_of_target = 0;
  Eigen::VectorXd flight_bits;  // secrecy bits of each simulated flight
  // Batch means for paired comparisons (statistics.h: BatchOfChunk): the samples of every slot
  // are cut into NumBatches(chunks) batches of whole chunks of kEvaluationChunkSamples (the last
  // one possibly partial); entry b is the ergodic EE estimated from batch b alone (linearized
  // over the slots whose ergodic secrecy rate is positive) and batch_samples[b] the samples per
  // slot in it. Batch b of slot n holds the same draws in every design evaluated with the same
  // seed, stream and sample count, so differences of these entries between two designs estimate
  // the variance of their paired EE difference. Memory is O(kMaxBatches x N) whatever the sample
  // count. Empty with a precision target (slots then differ in their sample counts).
  Eigen::VectorXd ee_batch_bits_per_j, batch_samples;

  double ee_ergodic_bits_per_j = 0, ee_ergodic_stderr = 0;  // B dt sum [R_U - R_E]^+ / E, MC
  // Half-width of the 95% CI of ee_ergodic_bits_per_j: HalfWidth95 of the stderr (delta method
  // over the slots' independent per-sample estimates) on ErgodicEeDof(samples) dof.
  double ee_ergodic_ci95 = 0;
  double ee_instant_bits_per_j = 0, ee_instant_stderr = 0;  // B dt sum E[.]^+ / E, MC
  double ee_exact_bits_per_j = 0;                           // closed form
  double ee_bound_bits_per_j = 0;                           // objective (9)
  // Audit of the slots whose rates are random (the z test): the smallest z over them (+inf when
  // there is none). A rate is deterministic when the kernel draws nothing for it: R_U without
  // RSI (p_U sigma_RSI^2 = 0) or without signal (p_S = 0), R_E without signal (p_S = 0). Those
  // slots are counted apart, with their largest |MC - bound| / max(|bound|, 1e-300): rounding
  // only, a violation beyond kDeterministicTolerance(precision).
  double min_z_u = 0, min_z_e = 0;
  int deterministic_slots_u = 0, deterministic_slots_e = 0;
  double max_deterministic_residual_u = 0, max_deterministic_residual_e = 0;
  // Whether the z test means anything: it needs at least kAuditMinSamples samples in every slot.
  // When not, random slots never count as violating and audit_note says why.
  bool audit_applicable = true;
  std::string audit_note;
  bool bound_holds = true;  // no slot violates either bound (z < kViolationZ, or rounding)
  int slots_violating = 0;
  double flight_bits_mean = 0, flight_bits_sd = 0;
  double flight_bits_q01 = 0, flight_bits_q05 = 0, flight_bits_q50 = 0;
  double wall_time_s = 0;

  // The truth model drawn from (model/truth.h): the keys that differ from the paper's model
  // (empty: the paper's model, whose evaluation is bit for bit the one without a truth model) and
  // Truth::Describe(). Under a truth model the exact rates are the truth's, by numerical
  // integration (fading_reference.h), so gap_u, gap_e may be negative.
  TruthValues truth_values;
  std::string truth_model = "paper";
  // The audit under a truth model, where a failing bound is a finding about the paper's model,
  // not a bug (empty under the paper's model): the slots (1..N) of random rates whose bound (5)
  // exceeds the true E R_U (z_u < kViolationZ), and whose bound (6) falls below the true E R_E
  // (z_e < kViolationZ). Only when audit_applicable.
  std::vector<std::int64_t> finding_slots_u, finding_slots_e;
  // How far the bound EE, objective (9), is from the true ergodic EE, with 95% CI half-widths
  // (the bound is a number, so the CI is ee_ergodic's, HalfWidth95 on ErgodicEeDof):
  // ee_bound - ee_ergodic (> 0: the bound EE overstates the true EE), and the part of each bound:
  // ee_bound minus the EE with bound (5) alone, resp. (6) alone, replaced by the MC rate.
  double ee_bound_excess_bits_per_j = 0, ee_bound_excess_ci95 = 0;
  double ee_bound_excess_u_bits_per_j = 0, ee_bound_excess_u_ci95 = 0;
  double ee_bound_excess_e_bits_per_j = 0, ee_bound_excess_e_ci95 = 0;
  // Under an uncertain E position (truth_eve_radius_m > 0; else empty): E's position draws (one
  // per flight, eve_positions of them), the exact ergodic EE conditional on each,
  // B dt sum_n [E R_U,n - E R_E,n(w)]^+ / E (E R_U,n the slot's exact rate rate_u_exact, E R_E,n(w)
  // exact at w: model/truth.h EveRateExact), so it carries no Monte Carlo error; and that EE's
  // distribution over positions: the mean with its CI from the position sample (Student t on
  // P - 1 dof; PositionsMeanCi95 without a shared error), and the 5% and 50% quantiles with
  // distribution-free order-statistic CIs (statistics.h: OrderStatisticInterval). The worst
  // position is the lowest EE a dense search of the disc finds (eve_positions.h:
  // FindWorstEvePosition), at most the lowest drawn one. The per-slot results above are at E's
  // nominal position.
  Eigen::VectorXd eve_x_m, eve_y_m, eve_ee_bits_per_j;
  double eve_ee_mean_bits_per_j = 0, eve_ee_mean_ci95 = 0;
  QuantileInterval eve_ee_q05, eve_ee_q50;
  double eve_ee_worst_bits_per_j = 0, eve_ee_worst_x_m = 0, eve_ee_worst_y_m = 0;
  // The Monte Carlo audit of the exact per-position EEs: at each of the first
  // eve_audit_positions drawn positions, E's rate in every slot drawn from sub-streams of its own
  // (random.h) against its exact value; z = (MC - exact) / stderr (AuditZ), two-sided. The
  // largest |z| over the audited positions and the slots where E's rate is random, and whether it
  // stays within kAuditSigmas (when audit_applicable): a disagreement is a bug, as a violated bound
  // under the paper's model.
  int eve_audit_positions = 0;
  double eve_audit_max_abs_z = 0;
  bool eve_audit_holds = true;
  bool IsTruthModel() const { return !truth_values.empty(); }
};

// Samples per chunk: the unit of work, of the precision check and of the batch means.
inline constexpr std::int64_t kEvaluationChunkSamples = 64 * kBatchSamples;

// The z test of the audit needs this many samples per slot: below it the sample variance (and
// the normal tail of the mean at 5 standard errors, with rates skewed like log2(1 + tZ)) is not
// trustworthy. 4096 samples: the stderr is known to about 1/sqrt(2 n) = 1.1%, and the skewness of
// the mean (about 2/sqrt(n) = 0.03) moves its 5-sigma tail by well under one standard error.
inline constexpr std::int64_t kAuditMinSamples = 4096;
// Flights simulated at most (EvaluationOptions::flights), and how many slots' flight samples are
// held at once: the flight distribution needs flights x (kFlightSlotBlock + 2) doubles, at most
// 1.4 GB, whatever the number of slots.
inline constexpr std::int64_t kMaxFlights = 10'000'000;
inline constexpr int kFlightSlotBlock = 16;

namespace evaluation_keys {
std::string PrecisionWord(const EvaluationOptions& o);  // "double", "float"
void SetPrecisionWord(EvaluationOptions* o, const std::string& what, const std::string& word);
std::string IsaWord(const EvaluationOptions& o);  // IsaName()
// "auto" (= BestIsa()) or an IsaName() this CPU supports (ResolveIsa).
void SetIsaWord(EvaluationOptions* o, const std::string& what, const std::string& word);
}  // namespace evaluation_keys

// Every option of EvaluationOptions: its flag of `uavsec evaluate`, its key in a campaign file's
// [campaign] section (campaigns derive the seed and stream of each job, and run each job on one
// thread), its range and help. The defaults are EvaluationOptions' own.
// E's position draws at most (EvaluationOptions::eve_positions): 24 MB of positions and EEs.
inline constexpr int kMaxEvePositionDraws = 1'000'000;

inline constexpr OptionTable<EvaluationOptions, 11> kEvaluationKeys{{
    {.name = "samples_per_slot",
     .flag = "samples-per-slot",
     .key = "samples_per_slot",
     .member = &EvaluationOptions::samples_per_slot,
     .range = {2, 1e12},
     .unit = "samples",
     .help = "Monte Carlo samples per slot"},
    {.name = "rel_stderr",
     .flag = "rel-stderr",
     .key = "rel_stderr",
     .member = &EvaluationOptions::rel_stderr,
     .range = {0, 1, true, true},
     .zero_is_off = true,
     .help = "instead: sample each slot until stderr <= R x mean for R_U and R_E"},
    {.name = "max_samples_per_slot",
     .flag = "max-samples-per-slot",
     .key = "max_samples_per_slot",
     .member = &EvaluationOptions::max_samples_per_slot,
     .range = {2, 1e12},
     .unit = "samples",
     .help = "cap of the samples per slot for --rel-stderr"},
    {.name = "seed", .flag = "seed", .member = &EvaluationOptions::seed, .help = "random seed"},
    {.name = "stream",
     .flag = "stream",
     .member = &EvaluationOptions::stream,
     .help = "fading realization id (same seed + stream = same draws: common random numbers)"},
    {.name = "threads",
     .flag = "threads",
     .member = &EvaluationOptions::threads,
     .range = {1, kMaxThreads},
     .help = "threads (results do not depend on it)"},
    {.name = "flights",
     .flag = "flights",
     .key = "flights",
     .member = &EvaluationOptions::flights,
     .range = {0, static_cast<double>(kMaxFlights)},
     .help = "flights simulated for the distribution of secrecy bits per flight"},
    {.name = "eve_positions",
     .flag = "eve-positions",
     .member = &EvaluationOptions::eve_positions,
     .range = {2, static_cast<double>(kMaxEvePositionDraws)},
     .help = "E's positions drawn (one per flight) when --truth_eve_radius_m > 0; the EE at each "
             "is exact"},
    {.name = "eve_audit_positions",
     .flag = "eve-audit-positions",
     .member = &EvaluationOptions::eve_audit_positions,
     .range = {0, static_cast<double>(kMaxEvePositions)},
     .help = "of those, how many are audited by Monte Carlo against their exact E rates (at most "
             "--eve-positions)"},
    {.name = "precision",
     .flag = "precision",
     .help = "double or float",
     .get_word = evaluation_keys::PrecisionWord,
     .set_word = evaluation_keys::SetPrecisionWord},
    {.name = "isa",
     .flag = "isa",
     .key = "kernel_isa",
     .help = "kernel instruction set: auto (the best this CPU has), baseline, avx2 or avx512; pin "
             "one to get bit-identical results on machines that differ",
     .get_word = evaluation_keys::IsaWord,
     .set_word = evaluation_keys::SetIsaWord},
}};

// A fixed sample count and a precision target are alternatives, and the cap belongs to the
// target: the problem with the options given ("" if none). `given(name)` says whether the
// option of that kEvaluationKeys name was set, `spelled(name)` how the user wrote it.
std::string SampleCountConflict(const std::function<bool(std::string_view)>& given,
                                const std::function<std::string(std::string_view)>& spelled);

// Largest relative |MC - bound| of a deterministic rate that is rounding: 64 units in the last
// place of the arithmetic the kernel used (the fixed rate is rounded once to float in float
// precision, and the sums add a few ulps). The z test allows as much rounding, relative to the
// rate's scale (Evaluation::z_u).
double DeterministicTolerance(Precision precision);

// The audit's z of one rate (Evaluation::z_u): `difference` (oriented, >= 0 for a valid bound)
// less the rounding allowance `rounding` (a difference within it is rounding: 0), over the
// stderr floored at 1e-12 of the bound. A bound is violated when z < kViolationZ: beyond both the
// Monte Carlo error and the rounding.
double AuditZ(double difference, double stderr_, double bound, double rounding);

// The samples per slot of each batch of a fixed-count evaluation of `samples_per_slot` samples
// (Evaluation::batch_samples): whole chunks, NumBatches of them, the last chunk possibly partial.
std::vector<double> BatchSamples(std::int64_t samples_per_slot);

// Degrees of freedom of ee_ergodic_stderr: the fewest samples of any slot - 1 (each slot's
// variance comes from its own samples; the fewest give the widest t). +inf when empty.
double ErgodicEeDof(const Eigen::VectorXd& samples_per_slot);

// The RSI-to-noise ratios r = p_U sigma_RSI^2 / noise of the slots whose UAV rate float resolves
// at `samples_per_slot`: the bias of float's mean of R_U (against double, same draws) stays within
// a fifth of its standard error. Fitted to its measured bias over a/c from 1e-3 to 1e12 and r
// from 1e-9 to 1e10 with a margin of 2 (at the edges the worst measured is a tenth;
// EvaluateAudit.FloatWindowAgreesWithTheKernelsMeasuredBias):
//   weak RSI: R_U's spread shrinks with r below float's rounding (6e-8 of the rate), the bias
//     in standard errors grows as sqrt(n) / r: min = 2.6e-6 sqrt(n) max(1, R0 / 40 bit/s/Hz),
//     R0 = log2(1 + a/c) (R_U without RSI);
//   strong RSI: R_U changes at X ~ 1/r, below the 6e-8 to which float's uniforms resolve
//     X = -ln u near 0; the bias saturates near 0.012 standard errors at 2^20 samples for
//     r >= 1e7 and grows as sqrt(n): max = 2.8e14 / n beyond n = 6.9e7, else unbounded.
// The paper's defaults (r ~ 10) are inside up to 1e12 samples per slot.
struct FloatWindow {
  double min, max;
};
FloatWindow FloatRsiToNoiseWindow(double samples_per_slot, double rate_without_rsi);

// InputError naming `what` (the flag or key), the slot and the window when `options` asks for
// float and a slot whose UAV rate is random lies outside FloatRsiToNoiseWindow at the most
// samples a slot may draw (max_samples_per_slot under a precision target). Nothing for double.
// E's rate is not checked: over the same links its float bias stayed below 6e-5 standard errors
// at 65,536 samples (growing as sqrt(n): 0.2 at 1e12).
void CheckPrecisionResolvesRates(const Scenario& s, const Design& d,
                                 const EvaluationOptions& options, const std::string& what);

Evaluation Evaluate(const Scenario& s, const Design& d, const EvaluationOptions& options);
// The same under the truth model `truth` (MakeTruth against `s`): the design and the bounds are
// those of `s`, the draws the truth's. A paper's truth (IsPaper()) gives the evaluation above bit
// for bit; any other runs the truth kernel (truth_kernel.h), in double precision only (InputError
// for --precision float).
Evaluation Evaluate(const Scenario& s, const Design& d, const EvaluationOptions& options,
                    const Truth& truth);

}  // namespace uavsec

#endif  // UAVSEC_SAMPLE_EVALUATE_H_
