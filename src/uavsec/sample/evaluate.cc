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
#include "uavsec/sample/truth_kernel.h"

namespace uavsec {
namespace {

constexpr std::int64_t kChunkSamples = kEvaluationChunkSamples;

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
    const SlotLink l = MakeSlotLink(s, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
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
  if (!IsaSupported(isa)) {
    *error = std::string("instruction set ") + IsaName(isa) +
             " is not supported by this CPU (best: " + IsaName(BestIsa()) + ")";
    return false;
  }
  return true;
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

Evaluation Evaluate(const Scenario& s, const Design& d, const EvaluationOptions& options) {
  return Evaluate(s, d, options, MakeTruth({}, s));
}

Evaluation Evaluate(const Scenario& s, const Design& d, const EvaluationOptions& options,
                    const Truth& truth) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("evaluation options: " + error);
  const bool truth_path = !truth.IsPaper();
  if (truth_path && options.precision == Precision::kFloat) {
    throw InputError("precision = float is not available under a truth model (" + truth.Describe() +
                     "): its kernel computes in double");
  }
  CheckPrecisionResolvesRates(s, d, options, "precision =");
  const auto t0 = std::chrono::steady_clock::now();
  const int n = d.NumSlots();
  // The paper's links (its bounds, and its draws on the paper's path) and, under a truth model,
  // the world's: the truth's kappa at E's true position.
  std::vector<SlotLink> links(n);
  std::vector<SlotSampler> samplers(truth_path ? 0 : n);
  std::vector<TruthSlotSampler> truth_samplers(truth_path ? n : 0);
  std::vector<SlotShifts> shifts(n);
  const Scenario world = TrueScenario(s, truth, s.eve_m);
  for (int i = 0; i < n; ++i) {
    links[i] = MakeSlotLink(s, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
    if (!truth_path) {
      samplers[i] = MakeSlotSampler(links[i]);
      const SlotSampler& p = samplers[i];
      shifts[i] = {p.ref_u, p.ref_e, p.ref_s, UavRateVaries(p, options.precision),
                   EveRateVaries(p, options.precision)};
    }
  }
  if (truth_path) {
    // The references are quadratures (about a millisecond each): in parallel, one slot each.
    ParallelFor(n, options.threads, [&](int i) {
      const SlotLink world_link =
          MakeSlotLink(world, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
      truth_samplers[i] = MakeTruthSlotSampler(world_link, truth);
      const TruthSlotSampler& p = truth_samplers[i];
      shifts[i] = {p.ref_u, p.ref_e, p.ref_s, p.u_varies, p.e_varies};
    });
  }
  const bool adaptive = options.rel_stderr > 0.0;
  const std::int64_t target = adaptive ? options.max_samples_per_slot : options.samples_per_slot;

  // Rounds of one chunk per unfinished slot, in parallel over slots; every slot's chunks are
  // summed in chunk order, so the result does not depend on the number of threads.
  std::vector<RateMoments> moments(n);
  // Batch means (evaluate.h): per batch and slot, sum of (R_U - R_E) - (ref_u - ref_e).
  const std::int64_t chunks = adaptive ? 0 : (target + kChunkSamples - 1) / kChunkSamples;
  const std::vector<double> batch_samples = adaptive ? std::vector<double>() : BatchSamples(target);
  const int batches = static_cast<int>(batch_samples.size());
  std::vector<double> batch_diff(static_cast<size_t>(batches) * n, 0.0);
  std::vector<char> done(n, 0);
  int finished = 0;
  for (std::int64_t first = 0; first < target && finished < n; first += kChunkSamples) {
    const std::int64_t count = std::min(kChunkSamples, target - first);
    ParallelFor(n, options.threads, [&](int i) {
      if (done[i]) return;
      const SampleStream where{options.seed, options.stream, static_cast<std::uint32_t>(i)};
      const RateMoments chunk =
          truth_path
              ? SampleSlotTruth(truth_samplers[i], where, static_cast<std::uint64_t>(first),
                                static_cast<std::uint64_t>(count), options.isa)
              : SampleSlot(samplers[i], where, static_cast<std::uint64_t>(first),
                           static_cast<std::uint64_t>(count), options.precision, options.isa);
      if (batches > 0) {
        const int b = BatchOfChunk(first / kChunkSamples, chunks);
        batch_diff[static_cast<size_t>(b) * n + i] += chunk.sum_u - chunk.sum_e;
      }
      moments[i].Add(chunk);
    });
    finished = 0;
    for (int i = 0; i < n; ++i) {
      if (!done[i] && adaptive) {
        const SlotShifts& p = shifts[i];
        const RateMoments& m = moments[i];
        const MeanError u = FromShiftedSums(p.ref_u, m.sum_u, m.sumsq_u, m.count);
        const MeanError e = FromShiftedSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
        if (u.stderr_ <= options.rel_stderr * std::abs(u.mean) &&
            e.stderr_ <= options.rel_stderr * std::abs(e.mean)) {
          done[i] = 1;
        }
      }
      finished += done[i];
    }
    if (options.progress) {
      EvaluationProgress p;
      p.precision_target = adaptive;
      p.slots_total = n;
      const std::int64_t per_slot = first + count;
      if (!adaptive) {
        p.slots_done = per_slot >= target ? n : 0;
        p.samples_per_slot_done = per_slot;
        p.samples_per_slot_target = target;
      } else {
        p.slots_done = finished;
      }
      for (int i = 0; i < n; ++i) {
        p.samples_drawn += moments[i].count;
        if (!done[i]) p.samples_left_max += target - moments[i].count;
      }
      options.progress(p);
    }
  }

  Evaluation ev;
  for (Eigen::VectorXd* v :
       {&ev.rate_u_mc, &ev.rate_u_stderr, &ev.rate_u_bound, &ev.rate_u_exact, &ev.rate_e_mc,
        &ev.rate_e_stderr, &ev.rate_e_bound, &ev.rate_e_exact, &ev.secrecy_ergodic_mc,
        &ev.secrecy_ergodic_stderr, &ev.secrecy_instant_mc, &ev.secrecy_instant_stderr, &ev.z_u,
        &ev.z_e, &ev.gap_u, &ev.gap_e, &ev.samples}) {
    v->resize(n);
  }
  const DesignMetrics metrics = ComputeMetrics(s, d);
  double sum_ergodic = 0, var_ergodic = 0, sum_instant = 0, var_instant = 0, sum_exact = 0;
  // Under a truth model: the EE with bound (5) alone, resp. (6) alone, replaced by the MC rate.
  double sum_true_u = 0, var_true_u = 0, sum_true_e = 0, var_true_e = 0;
  ev.min_z_u = ev.min_z_e = std::numeric_limits<double>::infinity();
  std::int64_t min_samples = std::numeric_limits<std::int64_t>::max();
  for (int i = 0; i < n; ++i) min_samples = std::min(min_samples, moments[i].count);
  ev.audit_applicable = min_samples >= kAuditMinSamples;
  if (!ev.audit_applicable) {
    ev.audit_note = "the z test needs at least " + std::to_string(kAuditMinSamples) +
                    " samples per slot, this evaluation drew " + std::to_string(min_samples) +
                    ": random slots were not tested";
  }
  const double tolerance = DeterministicTolerance(options.precision);
  for (int i = 0; i < n; ++i) {
    const SlotShifts& p = shifts[i];
    const RateMoments& m = moments[i];
    const MeanError u = FromShiftedSums(p.ref_u, m.sum_u, m.sumsq_u, m.count);
    const MeanError e = FromShiftedSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
    const MeanError inst = FromShiftedSums(p.ref_s, m.sum_s, m.sumsq_s, m.count);
    ev.rate_u_mc[i] = u.mean, ev.rate_u_stderr[i] = u.stderr_;
    ev.rate_e_mc[i] = e.mean, ev.rate_e_stderr[i] = e.stderr_;
    ev.rate_u_bound[i] = RateUavBound(links[i]), ev.rate_u_exact[i] = p.ref_u;
    ev.rate_e_bound[i] = RateEveBound(links[i]), ev.rate_e_exact[i] = p.ref_e;
    // X and Z are independent, so the two estimates are too.
    const double diff_stderr = std::hypot(u.stderr_, e.stderr_);
    ev.secrecy_ergodic_mc[i] = std::max(0.0, u.mean - e.mean);
    ev.secrecy_ergodic_stderr[i] = diff_stderr;
    ev.secrecy_instant_mc[i] = inst.mean, ev.secrecy_instant_stderr[i] = inst.stderr_;
    // The kernel's rounding is relative to each rate's scale (at least its estimate).
    const RateScales scales = ScalesOf(links[i]);
    const double rounding_u = tolerance * std::max(scales.scale_u, std::abs(u.mean));
    const double rounding_e = tolerance * std::max(scales.scale_e, std::abs(e.mean));
    ev.z_u[i] = AuditZ(u.mean - ev.rate_u_bound[i], u.stderr_, ev.rate_u_bound[i], rounding_u);
    ev.z_e[i] = AuditZ(ev.rate_e_bound[i] - e.mean, e.stderr_, ev.rate_e_bound[i], rounding_e);
    ev.gap_u[i] = ev.rate_u_exact[i] - ev.rate_u_bound[i];
    ev.gap_e[i] = ev.rate_e_bound[i] - ev.rate_e_exact[i];
    ev.samples[i] = static_cast<double>(m.count);
    // A random rate is audited by its z score, a deterministic one by its rounding residual.
    const auto audit = [&](bool varies, double z, double mc_mean, double bound, double* min_z,
                           auto* deterministic_slots, double* max_residual) {
      if (varies) {
        *min_z = std::min(*min_z, z);
        return ev.audit_applicable && z < kViolationZ;
      }
      ++*deterministic_slots;
      const double r = RelativeResidual(mc_mean, bound);
      *max_residual = std::max(*max_residual, r);
      return r > tolerance;
    };
    const bool violating_u = audit(p.u_varies, ev.z_u[i], u.mean, ev.rate_u_bound[i], &ev.min_z_u,
                                   &ev.deterministic_slots_u, &ev.max_deterministic_residual_u);
    const bool violating_e = audit(p.e_varies, ev.z_e[i], e.mean, ev.rate_e_bound[i], &ev.min_z_e,
                                   &ev.deterministic_slots_e, &ev.max_deterministic_residual_e);
    if (truth_path) {
      // A random rate beyond its bound is a finding about the paper's model (a deterministic one
      // beyond rounding stays a bug: the audit above counts it).
      if (violating_u && p.u_varies) ev.finding_slots_u.push_back(i + 1);
      if (violating_e && p.e_varies) ev.finding_slots_e.push_back(i + 1);
      const double u_only = u.mean - ev.rate_e_bound[i], e_only = ev.rate_u_bound[i] - e.mean;
      sum_true_u += std::max(0.0, u_only);
      var_true_u += u_only > 0.0 ? u.stderr_ * u.stderr_ : 0.0;
      sum_true_e += std::max(0.0, e_only);
      var_true_e += e_only > 0.0 ? e.stderr_ * e.stderr_ : 0.0;
    }
    const bool violating = violating_u || violating_e;
    ev.slots_violating += violating;
    sum_ergodic += ev.secrecy_ergodic_mc[i];
    // Delta method; a slot clipped at zero contributes its variance only where it is positive.
    var_ergodic += u.mean > e.mean ? diff_stderr * diff_stderr : 0.0;
    sum_instant += inst.mean;
    var_instant += inst.stderr_ * inst.stderr_;
    sum_exact += std::max(0.0, p.ref_u - p.ref_e);
  }
  ev.bound_holds = ev.slots_violating == 0;
  ev.ee_batch_bits_per_j.resize(batches);
  ev.batch_samples = Eigen::Map<const Eigen::VectorXd>(batch_samples.data(), batches);
  for (int b = 0; b < batches; ++b) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      if (ev.secrecy_ergodic_mc[i] <= 0.0) continue;
      const SlotShifts& p = shifts[i];
      sum += p.ref_u - p.ref_e + batch_diff[static_cast<size_t>(b) * n + i] / batch_samples[b];
    }
    ev.ee_batch_bits_per_j[b] = s.bandwidth_hz * s.slot_s * sum / metrics.energy_j_total;
  }
  const double bits_per_rate = s.bandwidth_hz * s.slot_s;
  const double energy = metrics.energy_j_total;
  ev.ee_ergodic_bits_per_j = bits_per_rate * sum_ergodic / energy;
  ev.ee_ergodic_stderr = bits_per_rate * std::sqrt(var_ergodic) / energy;
  const double ee_dof = ErgodicEeDof(ev.samples);
  ev.ee_ergodic_ci95 = HalfWidth95(ev.ee_ergodic_stderr, ee_dof);
  ev.ee_instant_bits_per_j = bits_per_rate * sum_instant / energy;
  ev.ee_instant_stderr = bits_per_rate * std::sqrt(var_instant) / energy;
  ev.ee_exact_bits_per_j = bits_per_rate * sum_exact / energy;
  ev.ee_bound_bits_per_j = metrics.ee_bound_bits_per_j;
  if (truth_path) {
    ev.truth_values = truth.values;
    ev.truth_model = truth.Describe();
    ev.ee_bound_excess_bits_per_j = ev.ee_bound_bits_per_j - ev.ee_ergodic_bits_per_j;
    ev.ee_bound_excess_ci95 = ev.ee_ergodic_ci95;
    ev.ee_bound_excess_u_bits_per_j = ev.ee_bound_bits_per_j - bits_per_rate * sum_true_u / energy;
    ev.ee_bound_excess_u_ci95 = HalfWidth95(bits_per_rate * std::sqrt(var_true_u) / energy, ee_dof);
    ev.ee_bound_excess_e_bits_per_j = ev.ee_bound_bits_per_j - bits_per_rate * sum_true_e / energy;
    ev.ee_bound_excess_e_ci95 = HalfWidth95(bits_per_rate * std::sqrt(var_true_e) / energy, ee_dof);
  }

  // Secrecy bits per flight with independent fading per slot: flight k takes sample k of every
  // slot. Slots are drawn a block at a time (in parallel) and summed in slot order, so memory is
  // flights x (block + 1) doubles whatever N, and the sums do not depend on the threads.
  const std::int64_t flights = std::min<std::int64_t>(options.flights, target);
  ev.flight_bits = Eigen::VectorXd::Zero(flights);
  if (flights > 0) {
    const int block = std::min(n, kFlightSlotBlock);
    std::vector<double> per_slot(static_cast<size_t>(flights) * block);
    for (int first = 0; first < n; first += block) {
      const int count = std::min(block, n - first);
      ParallelFor(count, options.threads, [&](int j) {
        const int i = first + j;
        const SampleStream where{options.seed, options.stream, static_cast<std::uint32_t>(i)};
        double* out = &per_slot[static_cast<size_t>(j) * flights];
        if (truth_path) {
          SampleInstantSecrecyTruth(truth_samplers[i], where, static_cast<std::uint64_t>(flights),
                                    out, options.isa);
        } else {
          SampleInstantSecrecy(samplers[i], where, static_cast<std::uint64_t>(flights), out,
                               options.isa);
        }
      });
      for (int j = 0; j < count; ++j) {
        for (std::int64_t k = 0; k < flights; ++k) {
          ev.flight_bits[k] += bits_per_rate * per_slot[static_cast<size_t>(j) * flights + k];
        }
      }
    }
    const std::vector<double> bits(ev.flight_bits.data(), ev.flight_bits.data() + flights);
    ev.flight_bits_mean = ev.flight_bits.mean();
    ev.flight_bits_sd =
        flights > 1 ? std::sqrt((ev.flight_bits.array() - ev.flight_bits_mean).square().sum() /
                                static_cast<double>(flights - 1))
                    : 0.0;
    ev.flight_bits_q01 = Quantile(bits, 0.01);
    ev.flight_bits_q05 = Quantile(bits, 0.05);
    ev.flight_bits_q50 = Quantile(bits, 0.50);
  }
  if (truth.eve_radius_m > 0.0) {
    // E's rate at each position draw, in parallel over slots (each slot's sums in chunk order).
    const int positions = options.eve_positions;
    ev.eve_x_m.resize(positions), ev.eve_y_m.resize(positions);
    ev.eve_ee_bits_per_j.resize(positions);
    std::vector<double> rate_e(n);
    for (int w = 0; w < positions; ++w) {
      const Eigen::Vector2d at = DrawEvePosition(truth, s.eve_m, options.seed, options.stream, w);
      ev.eve_x_m[w] = at.x(), ev.eve_y_m[w] = at.y();
      const Scenario world_w = TrueScenario(s, truth, at);
      ParallelFor(n, options.threads, [&](int i) {
        const TruthSlotSampler p = MakeEveSlotSampler(
            MakeSlotLink(world_w, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]), truth, w);
        const SampleStream where{options.seed, options.stream, static_cast<std::uint32_t>(i)};
        RateMoments m;
        for (std::int64_t first = 0; first < moments[i].count; first += kChunkSamples) {
          m.Add(SampleEveRateTruth(
              p, where, static_cast<std::uint64_t>(first),
              static_cast<std::uint64_t>(std::min(kChunkSamples, moments[i].count - first)),
              options.isa));
        }
        rate_e[i] = FromShiftedSums(p.ref_e, m.sum_e, m.sumsq_e, m.count).mean;
      });
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += std::max(0.0, ev.rate_u_mc[i] - rate_e[i]);
      ev.eve_ee_bits_per_j[w] = bits_per_rate * sum / energy;
    }
    const std::vector<double> ee(ev.eve_ee_bits_per_j.data(),
                                 ev.eve_ee_bits_per_j.data() + positions);
    ev.eve_ee_mean_bits_per_j = Mean(ee);
    // The positions share the UAV's rate estimate (and each its Monte Carlo error): the CI counts
    // that error, as the nominal position's (on its dof), beside the spread over positions.
    ev.eve_ee_mean_ci95 = PositionsMeanCi95(ee, ev.ee_ergodic_stderr, ee_dof);
    ev.eve_ee_q05 = OrderStatisticInterval(ee, 0.05);
    ev.eve_ee_q50 = OrderStatisticInterval(ee, 0.50);
  }
  ev.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ev;
}

}  // namespace uavsec
