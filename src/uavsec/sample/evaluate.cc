#include "uavsec/sample/evaluate.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "uavsec/error.h"
#include "uavsec/model/rates.h"
#include "uavsec/parallel.h"
#include "uavsec/sample/eve_positions.h"
#include "uavsec/sample/truth_kernel.h"

namespace uavsec {
namespace {

constexpr std::int64_t kChunkSamples = kEvaluationChunkSamples;

// Slot i's link (its state and powers) in scenario `s`.
SlotLink LinkOf(const Scenario& s, const Design& d, int i) {
  return MakeSlotLink(s, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
}

// The scales the kernel's rounding of each rate is relative to (evaluate.h: AuditZ): R_U's value
// without RSI log2(1 + a/c), its largest; R_E's bound (6), above its mean.
struct RateScales {
  double scale_u, scale_e;
};
RateScales ScalesOf(const SlotLink& l) {
  SlotLink without_rsi = l;
  without_rsi.rsi_u_w = 0.0;
  return {RateUavBound(without_rsi), RateEveBound(l)};
}

// Whether the kernel draws anything for R_U, R_E of this slot (kernel.cc: R_U is the fixed
// log2(1 + a/c) when b = 0 and log1p(0) = 0 when a = 0; R_E is log1p(0) = 0 when t = 0), in the
// arithmetic of `precision`.
template <typename Real>
bool Positive(double x) {
  return static_cast<Real>(x) > Real(0);
}
bool UavRateVaries(const SlotSampler& p, Precision precision) {
  return precision == Precision::kFloat ? Positive<float>(p.a) && Positive<float>(p.b)
                                        : Positive<double>(p.a) && Positive<double>(p.b);
}
bool EveRateVaries(const SlotSampler& p, Precision precision) {
  return precision == Precision::kFloat ? Positive<float>(p.t) : Positive<double>(p.t);
}

// What the estimators need of a slot's sampler, on either path.
struct SlotShifts {
  double ref_u, ref_e, ref_s;  // the shifts of the sums (the exact rates)
  bool u_varies, e_varies;     // whether R_U, R_E are random (else audited as rounding)
};

double RelativeResidual(double mc, double bound) {
  return std::abs(mc - bound) / std::max(std::abs(bound), 1e-300);
}

}  // namespace

double DeterministicTolerance(Precision precision) {
  return 64.0 * (precision == Precision::kFloat
                     ? static_cast<double>(std::numeric_limits<float>::epsilon())
                     : std::numeric_limits<double>::epsilon());
}

double AuditZ(double difference, double stderr_, double bound, double rounding) {
  const double beyond = std::max(0.0, std::abs(difference) - rounding);
  if (beyond == 0.0) return 0.0;  // rounding, or a deterministic slot that agrees exactly
  const double floor = 1e-12 * std::max(std::abs(bound), 1e-150);
  return std::copysign(beyond, difference) / std::sqrt(stderr_ * stderr_ + floor * floor);
}

std::vector<double> BatchSamples(std::int64_t samples_per_slot) {
  const std::int64_t chunks = (samples_per_slot + kChunkSamples - 1) / kChunkSamples;
  std::vector<double> samples(NumBatches(chunks), 0.0);
  for (std::int64_t k = 0; k < chunks; ++k) {
    samples[BatchOfChunk(k, chunks)] +=
        static_cast<double>(std::min(kChunkSamples, samples_per_slot - k * kChunkSamples));
  }
  return samples;
}

double ErgodicEeDof(const Eigen::VectorXd& samples_per_slot) {
  return samples_per_slot.size() > 0 ? samples_per_slot.minCoeff() - 1.0
                                     : std::numeric_limits<double>::infinity();
}

FloatWindow FloatRsiToNoiseWindow(double samples_per_slot, double rate_without_rsi) {
  const double root_n = std::sqrt(samples_per_slot);
  return {.min = 2.6e-6 * root_n * std::max(1.0, rate_without_rsi / 40.0),
          .max = samples_per_slot <= 6.9e7 ? std::numeric_limits<double>::infinity()
                                           : 2.8e14 / samples_per_slot};
}

void CheckPrecisionResolvesRates(const Scenario& s, const Design& d,
                                 const EvaluationOptions& options, const std::string& what) {
  if (options.precision != Precision::kFloat) return;
  const double samples = static_cast<double>(options.rel_stderr > 0.0 ? options.max_samples_per_slot
                                                                      : options.samples_per_slot);
  for (int i = 0; i < d.NumSlots(); ++i) {
    const SlotLink l = LinkOf(s, d, i);
    if (!(l.signal_u_w > 0.0 && l.rsi_u_w > 0.0)) continue;  // R_U is not drawn
    const double ratio = l.rsi_u_w / l.noise_w;
    const FloatWindow w = FloatRsiToNoiseWindow(samples, ScalesOf(l).scale_u);
    if (ratio >= w.min && ratio <= w.max) continue;
    char text[400];
    std::snprintf(text, sizeof text,
                  " float cannot resolve the UAV's rate in slot %d at %.6g samples per slot: its "
                  "RSI-to-noise ratio p_U sigma_RSI^2 / noise = %.3g is %s %.3g, where float's %s "
                  "may bias R_U by more than a fifth of its standard error; use double",
                  i + 1, samples, ratio, ratio < w.min ? "below" : "above",
                  ratio < w.min ? w.min : w.max,
                  ratio < w.min ? "rounding (6e-8 of the rate)"
                                : "exponential draws (resolved to 6e-8 near 0)");
    throw InputError(what + text);
  }
}

bool EvaluationOptions::IsValid(std::string* error) const {
  if (!OptionsInRange(kEvaluationKeys, *this, error)) return false;
  if (eve_audit_positions > eve_positions) {
    *error = "eve_audit_positions = " + std::to_string(eve_audit_positions) +
             " must be at most eve_positions = " + std::to_string(eve_positions);
    return false;
  }
  if (!IsaSupported(isa)) {
    *error = std::string("instruction set ") + IsaName(isa) +
             " is not supported by this CPU (best: " + IsaName(BestIsa()) + ")";
    return false;
  }
  return true;
}

std::string SampleCountConflict(const std::function<bool(std::string_view)>& given,
                                const std::function<std::string(std::string_view)>& spelled) {
  if (given("samples_per_slot") && given("rel_stderr")) {
    return spelled("samples_per_slot") + " and " + spelled("rel_stderr") +
           " are alternatives (a fixed count or a precision target): give one";
  }
  if (given("max_samples_per_slot") && !given("rel_stderr")) {
    return spelled("max_samples_per_slot") + " caps a precision target: give it with " +
           spelled("rel_stderr");
  }
  return "";
}

namespace evaluation_keys {

std::string PrecisionWord(const EvaluationOptions& o) {
  return o.precision == Precision::kFloat ? "float" : "double";
}

void SetPrecisionWord(EvaluationOptions* o, const std::string& what, const std::string& word) {
  if (word != "double" && word != "float") {
    throw InputError(what + " = '" + word + "' must be double or float");
  }
  o->precision = word == "float" ? Precision::kFloat : Precision::kDouble;
}

std::string IsaWord(const EvaluationOptions& o) { return IsaName(o.isa); }

void SetIsaWord(EvaluationOptions* o, const std::string& what, const std::string& word) {
  o->isa = ResolveIsa(what, word);
}

}  // namespace evaluation_keys

namespace {

// What every phase of an evaluation reads.
struct EvaluationInput {
  const Scenario& s;
  const Design& d;
  const EvaluationOptions& options;
  const Truth& truth;
  std::vector<SlotLink> links;  // the paper's: its bounds, and its draws under the paper's model
  int num_slots;
  bool adaptive;                // a precision target (rel_stderr > 0)
  std::int64_t target_samples;  // per slot: samples_per_slot, or a precision target's cap
};

SampleStream StreamOf(const EvaluationOptions& o, int i) {
  return {o.seed, o.stream, static_cast<std::uint32_t>(i)};
}

// The options' ranges, and an arithmetic that the model's kernel has and that resolves the rates.
void CheckInputs(const Scenario& s, const Design& d, const EvaluationOptions& options,
                 const Truth& truth) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("evaluation options: " + error);
  if (!truth.IsPaper() && options.precision == Precision::kFloat) {
    throw InputError("precision = float is not available under a truth model (" + truth.Describe() +
                     "): its kernel computes in double");
  }
  CheckPrecisionResolvesRates(s, d, options, "precision =");
}

EvaluationInput MakeInput(const Scenario& s, const Design& d, const EvaluationOptions& options,
                          const Truth& truth) {
  const bool adaptive = options.rel_stderr > 0.0;
  EvaluationInput in{
      .s = s,
      .d = d,
      .options = options,
      .truth = truth,
      .links = {},
      .num_slots = d.NumSlots(),
      .adaptive = adaptive,
      .target_samples = adaptive ? options.max_samples_per_slot : options.samples_per_slot};
  for (int i = 0; i < in.num_slots; ++i) in.links.push_back(LinkOf(s, d, i));
  return in;
}

// The EE of a sum of slot rates (bit/s/Hz): bits_per_rate x rates / energy_j.
struct EeScale {
  double bits_per_rate;  // B dt: the bits of one slot at 1 bit/s/Hz
  double energy_j;       // the design's total energy
  double Of(double rates) const { return bits_per_rate * rates / energy_j; }
};

// The two models' kernels under one set of names, so that the phases below are written once over
// them: the paper's (kernel.h) and a truth model's (truth_kernel.h, double only).
SlotShifts ShiftsOf(const SlotSampler& p, Precision precision) {
  return {p.ref_u, p.ref_e, p.ref_s, UavRateVaries(p, precision), EveRateVaries(p, precision)};
}
SlotShifts ShiftsOf(const TruthSlotSampler& p, Precision) {
  return {p.ref_u, p.ref_e, p.ref_s, p.u_varies, p.e_varies};
}
RateMoments SampleChunk(const SlotSampler& p, const SampleStream& where, std::int64_t first,
                        std::int64_t count, const EvaluationOptions& o) {
  return SampleSlot(p, where, static_cast<std::uint64_t>(first), static_cast<std::uint64_t>(count),
                    o.precision, o.isa);
}
RateMoments SampleChunk(const TruthSlotSampler& p, const SampleStream& where, std::int64_t first,
                        std::int64_t count, const EvaluationOptions& o) {
  return SampleSlotTruth(p, where, static_cast<std::uint64_t>(first),
                         static_cast<std::uint64_t>(count), o.isa);
}
void SampleFlights(const SlotSampler& p, const SampleStream& where, std::int64_t flights,
                   double* out, Isa isa) {
  SampleInstantSecrecy(p, where, static_cast<std::uint64_t>(flights), out, isa);
}
void SampleFlights(const TruthSlotSampler& p, const SampleStream& where, std::int64_t flights,
                   double* out, Isa isa) {
  SampleInstantSecrecyTruth(p, where, static_cast<std::uint64_t>(flights), out, isa);
}

// Each slot's sampler under one model, and what the estimators need of it.
template <typename Sampler>
struct SlotModels {
  std::vector<Sampler> samplers;
  std::vector<SlotShifts> shifts;
};

// Phase 1, samplers. The paper's model draws on the paper's links.
SlotModels<SlotSampler> PaperSamplers(const EvaluationInput& in) {
  SlotModels<SlotSampler> m;
  for (const SlotLink& link : in.links) {
    m.samplers.push_back(MakeSlotSampler(link));
    m.shifts.push_back(ShiftsOf(m.samplers.back(), in.options.precision));
  }
  return m;
}

// A truth model draws on the world's links: the truth's kappa at E's true position. Its
// references are quadratures, so the slots are made in parallel.
SlotModels<TruthSlotSampler> TruthSamplers(const EvaluationInput& in) {
  const Scenario world = TrueScenario(in.s, in.truth, in.s.eve_m);
  SlotModels<TruthSlotSampler> m{std::vector<TruthSlotSampler>(in.num_slots),
                                 std::vector<SlotShifts>(in.num_slots)};
  ParallelFor(in.num_slots, in.options.threads, [&](int i) {
    m.samplers[i] = MakeTruthSlotSampler(LinkOf(world, in.d, i), in.truth);
    m.shifts[i] = ShiftsOf(m.samplers[i], in.options.precision);
  });
  return m;
}

// Batch means (evaluate.h; fixed sample count only): per batch and slot, the sum of
// (R_U - R_E) - (ref_u - ref_e) over the batch's draws.
struct BatchSums {
  int num_slots = 0;
  std::int64_t chunks = 0;
  std::vector<double> samples = {};  // per batch: samples per slot (BatchSamples)
  std::vector<double> diff = {};     // entry b x N + slot

  void Add(std::int64_t chunk_index, int slot, const RateMoments& chunk) {
    if (samples.empty()) return;
    const int b = BatchOfChunk(chunk_index, chunks);
    diff[static_cast<size_t>(b) * num_slots + slot] += chunk.sum_u - chunk.sum_e;
  }
};

BatchSums MakeBatchSums(const EvaluationInput& in) {
  if (in.adaptive) return {.num_slots = in.num_slots};
  BatchSums b{.num_slots = in.num_slots,
              .chunks = (in.target_samples + kChunkSamples - 1) / kChunkSamples,
              .samples = BatchSamples(in.target_samples)};
  b.diff.assign(b.samples.size() * in.num_slots, 0.0);
  return b;
}

// What the rounds drew.
struct SlotSums {
  std::vector<RateMoments> moments;  // per slot, its chunks summed in chunk order
  BatchSums batches;
  int slots_short_of_target = 0;  // a precision target's slots that reached the cap first
};

bool AtPrecisionTarget(const SlotShifts& p, const RateMoments& m, double rel_stderr) {
  const MeanError u = FromShiftedSums(p.ref_u, m.sum_u, m.sumsq_u, m.count);
  const MeanError e = FromShiftedSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
  return u.stderr_ <= rel_stderr * std::abs(u.mean) && e.stderr_ <= rel_stderr * std::abs(e.mean);
}

// Marks the slots at their precision target (a precision target only) done; returns how many
// slots are.
int MarkFinished(const EvaluationInput& in, const std::vector<SlotShifts>& shifts,
                 const std::vector<RateMoments>& moments, std::vector<char>* done) {
  int finished = 0;
  for (int i = 0; i < in.num_slots; ++i) {
    char& slot_done = (*done)[i];
    if (!slot_done && in.adaptive) {
      slot_done = AtPrecisionTarget(shifts[i], moments[i], in.options.rel_stderr);
    }
    finished += slot_done;
  }
  return finished;
}

EvaluationProgress ProgressAfterRound(const EvaluationInput& in,
                                      const std::vector<RateMoments>& moments,
                                      const std::vector<char>& done, int finished,
                                      std::int64_t per_slot) {
  EvaluationProgress p;
  p.precision_target = in.adaptive;
  p.slots_total = in.num_slots;
  if (!in.adaptive) {
    p.slots_done = per_slot >= in.target_samples ? in.num_slots : 0;
    p.samples_per_slot_done = per_slot;
    p.samples_per_slot_target = in.target_samples;
  } else {
    p.slots_done = finished;
  }
  for (int i = 0; i < in.num_slots; ++i) {
    p.samples_drawn += moments[i].count;
    if (!done[i]) p.samples_left_max += in.target_samples - moments[i].count;
  }
  return p;
}

// Phase 2, rounds of one chunk per unfinished slot, in parallel over slots; every slot's chunks
// are summed in chunk order, so the result does not depend on the number of threads.
template <typename Sampler>
SlotSums DrawRounds(const EvaluationInput& in, const SlotModels<Sampler>& models) {
  const int n = in.num_slots;
  SlotSums sums{std::vector<RateMoments>(n), MakeBatchSums(in)};
  std::vector<char> done(n, 0);
  int finished = 0;
  for (std::int64_t first = 0; first < in.target_samples && finished < n; first += kChunkSamples) {
    const std::int64_t count = std::min(kChunkSamples, in.target_samples - first);
    ParallelFor(n, in.options.threads, [&](int i) {
      if (done[i]) return;
      const RateMoments chunk =
          SampleChunk(models.samplers[i], StreamOf(in.options, i), first, count, in.options);
      sums.batches.Add(first / kChunkSamples, i, chunk);
      sums.moments[i].Add(chunk);
    });
    finished = MarkFinished(in, models.shifts, sums.moments, &done);
    if (in.options.progress) {
      in.options.progress(ProgressAfterRound(in, sums.moments, done, finished, first + count));
    }
  }
  if (in.adaptive) sums.slots_short_of_target = n - finished;
  return sums;
}

// Phase 3a: each slot's Monte Carlo estimates beside its bounds and exact rates, and the audit's
// z scores.
void EstimateSlots(const EvaluationInput& in, const std::vector<SlotShifts>& shifts,
                   const std::vector<RateMoments>& moments, Evaluation* ev) {
  for (Eigen::VectorXd* v :
       {&ev->rate_u_mc, &ev->rate_u_stderr, &ev->rate_u_bound, &ev->rate_u_exact, &ev->rate_e_mc,
        &ev->rate_e_stderr, &ev->rate_e_bound, &ev->rate_e_exact, &ev->secrecy_ergodic_mc,
        &ev->secrecy_ergodic_stderr, &ev->secrecy_instant_mc, &ev->secrecy_instant_stderr, &ev->z_u,
        &ev->z_e, &ev->gap_u, &ev->gap_e, &ev->samples}) {
    v->resize(in.num_slots);
  }
  const double tolerance = DeterministicTolerance(in.options.precision);
  for (int i = 0; i < in.num_slots; ++i) {
    const SlotShifts& p = shifts[i];
    const RateMoments& m = moments[i];
    const MeanError u = FromShiftedSums(p.ref_u, m.sum_u, m.sumsq_u, m.count);
    const MeanError e = FromShiftedSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
    const MeanError inst = FromShiftedSums(p.ref_s, m.sum_s, m.sumsq_s, m.count);
    ev->rate_u_mc[i] = u.mean, ev->rate_u_stderr[i] = u.stderr_;
    ev->rate_e_mc[i] = e.mean, ev->rate_e_stderr[i] = e.stderr_;
    ev->rate_u_bound[i] = RateUavBound(in.links[i]), ev->rate_u_exact[i] = p.ref_u;
    ev->rate_e_bound[i] = RateEveBound(in.links[i]), ev->rate_e_exact[i] = p.ref_e;
    // X and Z are independent, so the two estimates are too.
    ev->secrecy_ergodic_mc[i] = std::max(0.0, u.mean - e.mean);
    ev->secrecy_ergodic_stderr[i] = std::hypot(u.stderr_, e.stderr_);
    ev->secrecy_instant_mc[i] = inst.mean, ev->secrecy_instant_stderr[i] = inst.stderr_;
    // The kernel's rounding is relative to each rate's scale (at least its estimate).
    const RateScales scales = ScalesOf(in.links[i]);
    const double rounding_u = tolerance * std::max(scales.scale_u, std::abs(u.mean));
    const double rounding_e = tolerance * std::max(scales.scale_e, std::abs(e.mean));
    ev->z_u[i] = AuditZ(u.mean - ev->rate_u_bound[i], u.stderr_, ev->rate_u_bound[i], rounding_u);
    ev->z_e[i] = AuditZ(ev->rate_e_bound[i] - e.mean, e.stderr_, ev->rate_e_bound[i], rounding_e);
    ev->gap_u[i] = ev->rate_u_exact[i] - ev->rate_u_bound[i];
    ev->gap_e[i] = ev->rate_e_bound[i] - ev->rate_e_exact[i];
    ev->samples[i] = static_cast<double>(m.count);
  }
}

// The audit of one rate (R_U or R_E) over the slots: a random rate by its z score, a
// deterministic one by its rounding residual.
struct RateAudit {
  bool applicable;   // whether the z test means anything (kAuditMinSamples)
  double tolerance;  // DeterministicTolerance
  double min_z = std::numeric_limits<double>::infinity();
  int deterministic_slots = 0;
  double max_residual = 0;
  std::vector<std::int64_t> random_beyond = {};  // slots (1..N) of random rates beyond the bound

  // Whether slot `i`'s rate, random when `varies`, violates its bound.
  bool Violates(int i, bool varies, double z, double mc_mean, double bound) {
    if (varies) {
      min_z = std::min(min_z, z);
      const bool beyond = applicable && z < kViolationZ;
      if (beyond) random_beyond.push_back(i + 1);
      return beyond;
    }
    ++deterministic_slots;
    const double r = RelativeResidual(mc_mean, bound);
    max_residual = std::max(max_residual, r);
    return r > tolerance;
  }
};

// The random slots beyond each bound: under a truth model, findings about the paper's model.
struct BoundBreaches {
  std::vector<std::int64_t> u, e;
};

// Phase 3b, the bound audit (Evaluation: min_z_u to slots_violating).
BoundBreaches AuditSlots(const EvaluationInput& in, const std::vector<SlotShifts>& shifts,
                         const std::vector<RateMoments>& moments, Evaluation* ev) {
  std::int64_t min_samples = std::numeric_limits<std::int64_t>::max();
  for (const RateMoments& m : moments) min_samples = std::min(min_samples, m.count);
  ev->audit_applicable = min_samples >= kAuditMinSamples;
  if (!ev->audit_applicable) {
    ev->audit_note = "the z test needs at least " + std::to_string(kAuditMinSamples) +
                     " samples per slot, this evaluation drew " + std::to_string(min_samples) +
                     ": random slots were not tested";
  }
  const double tolerance = DeterministicTolerance(in.options.precision);
  RateAudit u{.applicable = ev->audit_applicable, .tolerance = tolerance};
  RateAudit e{.applicable = ev->audit_applicable, .tolerance = tolerance};
  for (int i = 0; i < in.num_slots; ++i) {
    const bool violating_u =
        u.Violates(i, shifts[i].u_varies, ev->z_u[i], ev->rate_u_mc[i], ev->rate_u_bound[i]);
    const bool violating_e =
        e.Violates(i, shifts[i].e_varies, ev->z_e[i], ev->rate_e_mc[i], ev->rate_e_bound[i]);
    ev->slots_violating += violating_u || violating_e;
  }
  ev->bound_holds = ev->slots_violating == 0;
  ev->min_z_u = u.min_z, ev->min_z_e = e.min_z;
  ev->deterministic_slots_u = u.deterministic_slots,
  ev->deterministic_slots_e = e.deterministic_slots;
  ev->max_deterministic_residual_u = u.max_residual;
  ev->max_deterministic_residual_e = e.max_residual;
  return {std::move(u.random_beyond), std::move(e.random_beyond)};
}

// Phase 3c: the design's EEs from its slots' estimates.
void EstimateEe(const EeScale& scale, const std::vector<SlotShifts>& shifts, Evaluation* ev) {
  double sum_ergodic = 0, var_ergodic = 0, sum_instant = 0, var_instant = 0, sum_exact = 0;
  for (size_t i = 0; i < shifts.size(); ++i) {
    const double diff_stderr = ev->secrecy_ergodic_stderr[i];
    sum_ergodic += ev->secrecy_ergodic_mc[i];
    // Delta method; a slot clipped at zero contributes its variance only where it is positive.
    var_ergodic += ev->rate_u_mc[i] > ev->rate_e_mc[i] ? diff_stderr * diff_stderr : 0.0;
    sum_instant += ev->secrecy_instant_mc[i];
    var_instant += ev->secrecy_instant_stderr[i] * ev->secrecy_instant_stderr[i];
    sum_exact += std::max(0.0, shifts[i].ref_u - shifts[i].ref_e);
  }
  ev->ee_ergodic_bits_per_j = scale.Of(sum_ergodic);
  ev->ee_ergodic_stderr = scale.Of(std::sqrt(var_ergodic));
  ev->ee_ergodic_ci95 = HalfWidth95(ev->ee_ergodic_stderr, ErgodicEeDof(ev->samples));
  ev->ee_instant_bits_per_j = scale.Of(sum_instant);
  ev->ee_instant_stderr = scale.Of(std::sqrt(var_instant));
  ev->ee_exact_bits_per_j = scale.Of(sum_exact);
}

// Phase 4, batch means: the ergodic EE of each batch alone, linearized over the slots whose
// ergodic secrecy rate is positive.
void EstimateBatchEe(const EeScale& scale, const std::vector<SlotShifts>& shifts,
                     const BatchSums& batches, Evaluation* ev) {
  const int count = static_cast<int>(batches.samples.size());
  ev->ee_batch_bits_per_j.resize(count);
  ev->batch_samples = Eigen::Map<const Eigen::VectorXd>(batches.samples.data(), count);
  for (int b = 0; b < count; ++b) {
    double sum = 0.0;
    for (int i = 0; i < batches.num_slots; ++i) {
      if (ev->secrecy_ergodic_mc[i] <= 0.0) continue;
      const SlotShifts& p = shifts[i];
      sum += p.ref_u - p.ref_e +
             batches.diff[static_cast<size_t>(b) * batches.num_slots + i] / batches.samples[b];
    }
    ev->ee_batch_bits_per_j[b] = scale.Of(sum);
  }
}

// Under a truth model, where a failing bound is a finding about the paper's model: the model,
// the findings, and how far the bound EE is from the true EE (Evaluation::ee_bound_excess_*).
void RecordTruthFindings(const Truth& truth, BoundBreaches breaches, const EeScale& scale,
                         Evaluation* ev) {
  ev->truth_values = truth.values;
  ev->truth_model = truth.Describe();
  ev->finding_slots_u = std::move(breaches.u);
  ev->finding_slots_e = std::move(breaches.e);
  // The EE with bound (5) alone, resp. (6) alone, replaced by the MC rate.
  double sum_true_u = 0, var_true_u = 0, sum_true_e = 0, var_true_e = 0;
  for (Eigen::Index i = 0; i < ev->rate_u_mc.size(); ++i) {
    const double u_only = ev->rate_u_mc[i] - ev->rate_e_bound[i];
    const double e_only = ev->rate_u_bound[i] - ev->rate_e_mc[i];
    sum_true_u += std::max(0.0, u_only);
    var_true_u += u_only > 0.0 ? ev->rate_u_stderr[i] * ev->rate_u_stderr[i] : 0.0;
    sum_true_e += std::max(0.0, e_only);
    var_true_e += e_only > 0.0 ? ev->rate_e_stderr[i] * ev->rate_e_stderr[i] : 0.0;
  }
  const double dof = ErgodicEeDof(ev->samples);
  ev->ee_bound_excess_bits_per_j = ev->ee_bound_bits_per_j - ev->ee_ergodic_bits_per_j;
  ev->ee_bound_excess_ci95 = ev->ee_ergodic_ci95;
  ev->ee_bound_excess_u_bits_per_j = ev->ee_bound_bits_per_j - scale.Of(sum_true_u);
  ev->ee_bound_excess_u_ci95 = HalfWidth95(scale.Of(std::sqrt(var_true_u)), dof);
  ev->ee_bound_excess_e_bits_per_j = ev->ee_bound_bits_per_j - scale.Of(sum_true_e);
  ev->ee_bound_excess_e_ci95 = HalfWidth95(scale.Of(std::sqrt(var_true_e)), dof);
}

void SummarizeFlights(Evaluation* ev) {
  const Eigen::VectorXd& f = ev->flight_bits;
  const std::vector<double> bits(f.data(), f.data() + f.size());
  ev->flight_bits_mean = f.mean();
  ev->flight_bits_sd = f.size() > 1 ? std::sqrt((f.array() - ev->flight_bits_mean).square().sum() /
                                                static_cast<double>(f.size() - 1))
                                    : 0.0;
  ev->flight_bits_q01 = Quantile(bits, 0.01);
  ev->flight_bits_q05 = Quantile(bits, 0.05);
  ev->flight_bits_q50 = Quantile(bits, 0.50);
}

// Phase 5, flights: secrecy bits per flight with independent fading per slot; flight k takes
// sample k of every slot. Slots are drawn a block at a time (in parallel) and summed in slot
// order, so memory is flights x (block + 1) doubles whatever N, and the sums do not depend on the
// threads.
template <typename Sampler>
void SimulateFlights(const EvaluationInput& in, const std::vector<Sampler>& samplers,
                     const EeScale& scale, Evaluation* ev) {
  const std::int64_t flights = std::min<std::int64_t>(in.options.flights, in.target_samples);
  ev->flight_bits = Eigen::VectorXd::Zero(flights);
  if (flights <= 0) return;
  const int block = std::min(in.num_slots, kFlightSlotBlock);
  std::vector<double> per_slot(static_cast<size_t>(flights) * block);
  for (int first = 0; first < in.num_slots; first += block) {
    const int count = std::min(block, in.num_slots - first);
    ParallelFor(count, in.options.threads, [&](int j) {
      SampleFlights(samplers[first + j], StreamOf(in.options, first + j), flights,
                    &per_slot[static_cast<size_t>(j) * flights], in.options.isa);
    });
    for (int j = 0; j < count; ++j) {
      for (std::int64_t k = 0; k < flights; ++k) {
        ev->flight_bits[k] += scale.bits_per_rate * per_slot[static_cast<size_t>(j) * flights + k];
      }
    }
  }
  SummarizeFlights(ev);
}

// E's rate in each slot at position draw `w` (at `at`) by Monte Carlo, from draws of its own, in
// parallel over slots (each slot's sums in chunk order), as many per slot as the slot drew at E's
// nominal position.
std::vector<MeanError> EveRatesAt(const EvaluationInput& in,
                                  const std::vector<RateMoments>& moments,
                                  const Eigen::Vector2d& at, int w) {
  const Scenario world = TrueScenario(in.s, in.truth, at);
  std::vector<MeanError> rate_e(in.num_slots);
  ParallelFor(in.num_slots, in.options.threads, [&](int i) {
    const TruthSlotSampler p = MakeEveSlotSampler(LinkOf(world, in.d, i), in.truth, w);
    const std::int64_t samples = moments[i].count;
    RateMoments m;
    for (std::int64_t first = 0; first < samples; first += kChunkSamples) {
      m.Add(SampleEveRateTruth(p, StreamOf(in.options, i), static_cast<std::uint64_t>(first),
                               static_cast<std::uint64_t>(std::min(kChunkSamples, samples - first)),
                               in.options.isa));
    }
    rate_e[i] = FromShiftedSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
  });
  return rate_e;
}

// The Monte Carlo audit of the exact EEs over positions (Evaluation::eve_audit_*): E's rate drawn
// at each of the first eve_audit_positions positions against its exact value.
void AuditEvePositions(const EvaluationInput& in, const std::vector<RateMoments>& moments,
                       const ExactEveEe& exact, const std::vector<Eigen::Vector2d>& positions,
                       Evaluation* ev) {
  const double tolerance = DeterministicTolerance(Precision::kDouble);
  ev->eve_audit_positions = in.options.eve_audit_positions;
  for (int w = 0; w < in.options.eve_audit_positions; ++w) {
    const std::vector<MeanError> mc = EveRatesAt(in, moments, positions[w], w);
    const std::vector<double> rate_e = exact.EveRates(positions[w]);
    const std::span<const double> p_s_w(in.d.p_s_w.data(), static_cast<size_t>(in.num_slots));
    ev->eve_audit_max_abs_z =
        std::max(ev->eve_audit_max_abs_z, EveAuditMaxAbsZ(mc, rate_e, p_s_w, tolerance));
  }
  ev->eve_audit_holds = !ev->audit_applicable || ev->eve_audit_max_abs_z <= kAuditSigmas;
}

// Phase 6, E's positions (an uncertain E): the exact ergodic EE at each position draw, its
// distribution over them, the worst position of the disc, and the Monte Carlo audit.
void EvaluateEvePositions(const EvaluationInput& in, const std::vector<SlotShifts>& shifts,
                          const std::vector<RateMoments>& moments, const EeScale& scale,
                          Evaluation* ev) {
  const int count = in.options.eve_positions;
  std::vector<Eigen::Vector2d> positions(count);
  for (int w = 0; w < count; ++w) {
    positions[w] = DrawEvePosition(in.truth, in.s.eve_m, in.options.seed, in.options.stream, w);
  }
  std::vector<double> rate_u;
  for (const SlotShifts& p : shifts) rate_u.push_back(p.ref_u);
  const ExactEveEe exact(in.s, in.d, in.truth, std::move(rate_u), scale.bits_per_rate,
                         scale.energy_j);
  const std::vector<double> ee = exact.At(positions, in.options.threads);
  ev->eve_x_m.resize(count), ev->eve_y_m.resize(count);
  for (int w = 0; w < count; ++w)
    ev->eve_x_m[w] = positions[w].x(), ev->eve_y_m[w] = positions[w].y();
  ev->eve_ee_bits_per_j = Eigen::Map<const Eigen::VectorXd>(ee.data(), count);
  ev->eve_ee_mean_bits_per_j = Mean(ee);
  // Exact EEs: the CI is the position sample's alone.
  ev->eve_ee_mean_ci95 = PositionsMeanCi95(ee, 0.0, std::numeric_limits<double>::infinity());
  ev->eve_ee_q05 = OrderStatisticInterval(ee, 0.05);
  ev->eve_ee_q50 = OrderStatisticInterval(ee, 0.50);
  const WorstEvePosition worst = FindWorstEvePosition(exact, in.s.eve_m, in.truth.eve_radius_m,
                                                      positions, ee, in.options.threads);
  ev->eve_ee_worst_bits_per_j = worst.ee_bits_per_j;
  ev->eve_ee_worst_x_m = worst.at_m.x(), ev->eve_ee_worst_y_m = worst.at_m.y();
  AuditEvePositions(in, moments, exact, positions, ev);
}

// The phases, one path over either model's samplers.
template <typename Sampler>
Evaluation EvaluateWith(const EvaluationInput& in, const SlotModels<Sampler>& models) {
  const SlotSums sums = DrawRounds(in, models);
  Evaluation ev;
  const DesignMetrics metrics = ComputeMetrics(in.s, in.d);
  const EeScale scale{in.s.bandwidth_hz * in.s.slot_s, metrics.energy_j_total};
  ev.ee_bound_bits_per_j = metrics.ee_bound_bits_per_j;
  ev.slots_short_of_target = sums.slots_short_of_target;
  EstimateSlots(in, models.shifts, sums.moments, &ev);
  BoundBreaches breaches = AuditSlots(in, models.shifts, sums.moments, &ev);
  EstimateEe(scale, models.shifts, &ev);
  EstimateBatchEe(scale, models.shifts, sums.batches, &ev);
  if (!in.truth.IsPaper()) RecordTruthFindings(in.truth, std::move(breaches), scale, &ev);
  SimulateFlights(in, models.samplers, scale, &ev);
  if (in.truth.eve_radius_m > 0.0)
    EvaluateEvePositions(in, models.shifts, sums.moments, scale, &ev);
  return ev;
}

}  // namespace

Evaluation Evaluate(const Scenario& s, const Design& d, const EvaluationOptions& options) {
  return Evaluate(s, d, options, MakeTruth({}, s));
}

Evaluation Evaluate(const Scenario& s, const Design& d, const EvaluationOptions& options,
                    const Truth& truth) {
  CheckInputs(s, d, options, truth);
  const auto t0 = std::chrono::steady_clock::now();
  const EvaluationInput in = MakeInput(s, d, options, truth);
  // Where only E's position is uncertain, the model at E's nominal position is the paper's: its
  // kernel draws there (the same draws as without the radius).
  Evaluation ev = truth.IsPaperAtNominal() ? EvaluateWith(in, PaperSamplers(in))
                                           : EvaluateWith(in, TruthSamplers(in));
  ev.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ev.threads = ThreadsGranted(options.threads);
  return ev;
}

}  // namespace uavsec
