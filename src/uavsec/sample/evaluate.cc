#include "uavsec/sample/evaluate.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "uavsec/error.h"
#include "uavsec/model/rates.h"
#include "uavsec/parallel.h"

namespace uavsec {
namespace {

constexpr std::int64_t kChunkSamples = kEvaluationChunkSamples;

struct MeanError {
  double mean, stderr_;
};

// Mean and standard error from shifted sums (d = x - ref).
MeanError FromSums(double ref, double sum, double sumsq, std::int64_t n) {
  const double nd = static_cast<double>(n);
  const double mean_d = sum / nd;
  const double var = n > 1 ? std::max(0.0, (sumsq - sum * mean_d) / (nd - 1.0)) : 0.0;
  return {ref + mean_d, std::sqrt(var / nd)};
}

double ZScore(double difference, double stderr_, double scale) {
  if (difference == 0.0) return 0.0;  // deterministic slots (no power, no RSI) agree exactly
  const double floor = 1e-12 * std::max(std::abs(scale), 1e-150);
  return difference / std::sqrt(stderr_ * stderr_ + floor * floor);
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = static_cast<size_t>(std::floor(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

bool EvaluationOptions::IsValid(std::string* error) const {
  if (rel_stderr == 0.0 && samples_per_slot < 2) {
    *error = "samples per slot = " + std::to_string(samples_per_slot) + " must be >= 2";
    return false;
  }
  if (!(rel_stderr >= 0.0 && rel_stderr < 1.0)) {
    *error = "relative standard error target must be in (0, 1)";
    return false;
  }
  if (max_samples_per_slot < 2) {
    *error = "maximum samples per slot must be >= 2";
    return false;
  }
  if (threads < 1) {
    *error = "threads must be >= 1";
    return false;
  }
  if (flights < 0 || flights > 100'000'000) {
    *error = "flights must be in [0, 1e8]";
    return false;
  }
  if (!IsaSupported(isa)) {
    *error = std::string("instruction set ") + IsaName(isa) +
             " is not supported by this CPU (best: " + IsaName(BestIsa()) + ")";
    return false;
  }
  return true;
}

Evaluation Evaluate(const Scenario& s, const Design& d, const EvaluationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("evaluation options: " + error);
  const auto t0 = std::chrono::steady_clock::now();
  const int n = d.NumSlots();
  std::vector<SlotLink> links(n);
  std::vector<SlotSampler> samplers(n);
  for (int i = 0; i < n; ++i) {
    links[i] = MakeSlotLink(s, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
    samplers[i] = MakeSlotSampler(links[i]);
  }
  const bool adaptive = options.rel_stderr > 0.0;
  const std::int64_t target = adaptive ? options.max_samples_per_slot : options.samples_per_slot;

  // Rounds of one chunk per unfinished slot, in parallel over slots; every slot's chunks are
  // summed in chunk order, so the result does not depend on the number of threads.
  std::vector<RateMoments> moments(n);
  // Per full chunk and slot: sum of (R_U - R_E) - (ref_u - ref_e), for the batch means.
  const std::int64_t full_chunks = adaptive ? 0 : target / kChunkSamples;
  std::vector<double> chunk_diff(static_cast<size_t>(full_chunks) * n, 0.0);
  std::vector<char> done(n, 0);
  int finished = 0;
  for (std::int64_t first = 0; first < target && finished < n; first += kChunkSamples) {
    const std::int64_t count = std::min(kChunkSamples, target - first);
    ParallelFor(n, options.threads, [&](int i) {
      if (done[i]) return;
      const SampleStream where{options.seed, options.stream, static_cast<std::uint32_t>(i)};
      const RateMoments chunk =
          SampleSlot(samplers[i], where, static_cast<std::uint64_t>(first),
                     static_cast<std::uint64_t>(count), options.precision, options.isa);
      const std::int64_t k = first / kChunkSamples;
      if (k < full_chunks) chunk_diff[static_cast<size_t>(k) * n + i] = chunk.sum_u - chunk.sum_e;
      moments[i].Add(chunk);
    });
    finished = 0;
    for (int i = 0; i < n; ++i) {
      if (!done[i] && adaptive) {
        const SlotSampler& p = samplers[i];
        const RateMoments& m = moments[i];
        const MeanError u = FromSums(p.ref_u, m.sum_u, m.sumsq_u, m.count);
        const MeanError e = FromSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
        if (u.stderr_ <= options.rel_stderr * std::abs(u.mean) &&
            e.stderr_ <= options.rel_stderr * std::abs(e.mean)) {
          done[i] = 1;
        }
      }
      finished += done[i];
    }
    if (options.progress) options.progress(adaptive ? finished : 0, n);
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
  ev.min_z_u = ev.min_z_e = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const SlotSampler& p = samplers[i];
    const RateMoments& m = moments[i];
    const MeanError u = FromSums(p.ref_u, m.sum_u, m.sumsq_u, m.count);
    const MeanError e = FromSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
    const MeanError inst = FromSums(p.ref_s, m.sum_s, m.sumsq_s, m.count);
    ev.rate_u_mc[i] = u.mean, ev.rate_u_stderr[i] = u.stderr_;
    ev.rate_e_mc[i] = e.mean, ev.rate_e_stderr[i] = e.stderr_;
    ev.rate_u_bound[i] = RateUavBound(links[i]), ev.rate_u_exact[i] = p.ref_u;
    ev.rate_e_bound[i] = RateEveBound(links[i]), ev.rate_e_exact[i] = p.ref_e;
    // X and Z are independent, so the two estimates are too.
    const double diff_stderr = std::hypot(u.stderr_, e.stderr_);
    ev.secrecy_ergodic_mc[i] = std::max(0.0, u.mean - e.mean);
    ev.secrecy_ergodic_stderr[i] = diff_stderr;
    ev.secrecy_instant_mc[i] = inst.mean, ev.secrecy_instant_stderr[i] = inst.stderr_;
    ev.z_u[i] = ZScore(u.mean - ev.rate_u_bound[i], u.stderr_, ev.rate_u_bound[i]);
    ev.z_e[i] = ZScore(ev.rate_e_bound[i] - e.mean, e.stderr_, ev.rate_e_bound[i]);
    ev.gap_u[i] = ev.rate_u_exact[i] - ev.rate_u_bound[i];
    ev.gap_e[i] = ev.rate_e_bound[i] - ev.rate_e_exact[i];
    ev.samples[i] = static_cast<double>(m.count);
    ev.min_z_u = std::min(ev.min_z_u, ev.z_u[i]);
    ev.min_z_e = std::min(ev.min_z_e, ev.z_e[i]);
    ev.slots_violating += (ev.z_u[i] < kViolationZ || ev.z_e[i] < kViolationZ);
    sum_ergodic += ev.secrecy_ergodic_mc[i];
    // Delta method; a slot clipped at zero contributes its variance only where it is positive.
    var_ergodic += u.mean > e.mean ? diff_stderr * diff_stderr : 0.0;
    sum_instant += inst.mean;
    var_instant += inst.stderr_ * inst.stderr_;
    sum_exact += std::max(0.0, p.ref_u - p.ref_e);
  }
  ev.bound_holds = ev.slots_violating == 0;
  ev.ee_chunk_bits_per_j.resize(full_chunks);
  for (std::int64_t k = 0; k < full_chunks; ++k) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      if (ev.secrecy_ergodic_mc[i] <= 0.0) continue;
      const SlotSampler& p = samplers[i];
      sum += p.ref_u - p.ref_e + chunk_diff[static_cast<size_t>(k) * n + i] / kChunkSamples;
    }
    ev.ee_chunk_bits_per_j[k] = s.bandwidth_hz * s.slot_s * sum / metrics.energy_j_total;
  }
  const double bits_per_rate = s.bandwidth_hz * s.slot_s;
  const double energy = metrics.energy_j_total;
  ev.ee_ergodic_bits_per_j = bits_per_rate * sum_ergodic / energy;
  ev.ee_ergodic_stderr = bits_per_rate * std::sqrt(var_ergodic) / energy;
  ev.ee_instant_bits_per_j = bits_per_rate * sum_instant / energy;
  ev.ee_instant_stderr = bits_per_rate * std::sqrt(var_instant) / energy;
  ev.ee_exact_bits_per_j = bits_per_rate * sum_exact / energy;
  ev.ee_bound_bits_per_j = metrics.ee_bound_bits_per_j;

  // Secrecy bits per flight with independent fading per slot: flight k takes sample k of every
  // slot. Computed slot by slot (in parallel), summed over slots in slot order.
  const std::int64_t flights = std::min<std::int64_t>(options.flights, target);
  ev.flight_bits = Eigen::VectorXd::Zero(flights);
  if (flights > 0) {
    std::vector<double> per_slot(static_cast<size_t>(flights) * n);
    ParallelFor(n, options.threads, [&](int i) {
      SampleInstantSecrecy(
          samplers[i], SampleStream{options.seed, options.stream, static_cast<std::uint32_t>(i)},
          static_cast<std::uint64_t>(flights), &per_slot[static_cast<size_t>(i) * flights],
          options.isa);
    });
    for (int i = 0; i < n; ++i) {
      for (std::int64_t k = 0; k < flights; ++k) {
        ev.flight_bits[k] += bits_per_rate * per_slot[static_cast<size_t>(i) * flights + k];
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
  ev.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ev;
}

}  // namespace uavsec
