#include "uavsec/plan/power.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "uavsec/model/rates.h"
#include "uavsec/plan/jamming_allocation.h"
#include "uavsec/plan/multiplier.h"

namespace uavsec {
namespace {

using std::numbers::ln2;

// Newton's method on one slot's jamming subproblem stops after at most this many steps.
constexpr int kJammingNewtonIterations = 200;

// Maximizes Surrogate(p; pk) - lambda p / ln2 over [0, p_max]: the surrogate's derivative,
// (b0/(b0 p + 1 + c) + e/(e p + 1) - k) / ln 2, is convex and decreasing in p, so Newton's method
// from the left end climbs monotonically to the root without overshooting.
double MaximizeJammingSlot(const JammingSlot& j, const JammingStep& step, double lambda,
                           double p_max) {
  const double k = step.tangents + lambda;
  if (step.slope_zero - k <= 0.0) return 0.0;
  if (step.slope_max - k >= 0.0) return p_max;
  double p = 0.0;
  for (int i = 0; i < kJammingNewtonIterations; ++i) {
    const double u = j.beta0 * p + 1.0 + j.c, w = j.e * p + 1.0;
    const double f = j.beta0 / u + j.e / w - k;
    const double df = -j.beta0 * j.beta0 / (u * u) - j.e * j.e / (w * w);
    const double next = std::min(p - f / df, p_max);
    if (!(next > p)) break;  // converged (or rounding stalled): f(p) >= 0 and p is at the root
    p = next;
  }
  return p;
}

// MaximizeJammingSlot for slots i..i+3, lane by lane the same operations (AVX2 without FMA, so
// nothing is contracted): a lane leaves Newton's loop where the scalar loop would break.
__attribute__((target("avx2"))) void MaximizeFourJammingSlots(const JammingSlot* j,
                                                              const JammingStep* st, double lambda,
                                                              double p_max, double* x) {
  // Slot fields lane by lane: beta0, c, e, tangents, slope_zero, slope_max.
  alignas(32) double in[6][4];
  for (int l = 0; l < 4; ++l) {
    in[0][l] = j[l].beta0, in[1][l] = j[l].c, in[2][l] = j[l].e;
    in[3][l] = st[l].tangents, in[4][l] = st[l].slope_zero, in[5][l] = st[l].slope_max;
  }
  const __m256d b0 = _mm256_load_pd(in[0]), c = _mm256_load_pd(in[1]), e = _mm256_load_pd(in[2]);
  const __m256d k = _mm256_add_pd(_mm256_load_pd(in[3]), _mm256_set1_pd(lambda));
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d p_max_v = _mm256_set1_pd(p_max);
  const __m256d at_zero = _mm256_cmp_pd(_mm256_sub_pd(_mm256_load_pd(in[4]), k), zero, _CMP_LE_OQ);
  const __m256d at_max = _mm256_cmp_pd(_mm256_sub_pd(_mm256_load_pd(in[5]), k), zero, _CMP_GE_OQ);
  __m256d active =
      _mm256_andnot_pd(_mm256_or_pd(at_zero, at_max), _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
  // -b0 * b0 and e * e, as the scalar expressions evaluate them.
  const __m256d minus_b0_b0 = _mm256_mul_pd(_mm256_xor_pd(b0, _mm256_set1_pd(-0.0)), b0);
  const __m256d e_e = _mm256_mul_pd(e, e);
  __m256d p = zero;
  for (int i = 0; i < kJammingNewtonIterations && _mm256_movemask_pd(active) != 0; ++i) {
    const __m256d u = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(b0, p), one), c);
    const __m256d w = _mm256_add_pd(_mm256_mul_pd(e, p), one);
    const __m256d f = _mm256_sub_pd(_mm256_add_pd(_mm256_div_pd(b0, u), _mm256_div_pd(e, w)), k);
    const __m256d df = _mm256_sub_pd(_mm256_div_pd(minus_b0_b0, _mm256_mul_pd(u, u)),
                                     _mm256_div_pd(e_e, _mm256_mul_pd(w, w)));
    // std::min(a, p_max) is (p_max < a) ? p_max : a, which is _mm256_min_pd(p_max, a).
    const __m256d next = _mm256_min_pd(p_max_v, _mm256_sub_pd(p, _mm256_div_pd(f, df)));
    active = _mm256_and_pd(active, _mm256_cmp_pd(next, p, _CMP_GT_OQ));
    p = _mm256_blendv_pd(p, next, active);
  }
  // Both edge tests can hold (flat slopes): the scalar form returns 0 first.
  p = _mm256_blendv_pd(p, p_max_v, at_max);
  p = _mm256_blendv_pd(p, zero, at_zero);
  _mm256_storeu_pd(x, p);
}

}  // namespace

JammingStep MakeJammingStep(const JammingSlot& j, double pk, double p_max) {
  auto slope = [&](double p) {
    return j.beta0 / (j.beta0 * p + 1.0 + j.c) + j.e / (j.e * p + 1.0);
  };
  return {j.beta0 / (j.beta0 * pk + 1.0) + j.e / (j.e * pk + 1.0 + j.d), slope(0.0), slope(p_max)};
}

bool JammingAllocationVectorizes() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}

void AllocateJamming(const std::vector<JammingSlot>& slots, const std::vector<JammingStep>& steps,
                     double lambda, double p_max, bool vectorized, double* x) {
  const size_t n = slots.size();
  size_t i = 0;
  if (vectorized && JammingAllocationVectorizes()) {
    for (; i + 4 <= n; i += 4) {
      MaximizeFourJammingSlots(&slots[i], &steps[i], lambda, p_max, &x[i]);
    }
  }
  for (; i < n; ++i) x[i] = MaximizeJammingSlot(slots[i], steps[i], lambda, p_max);
}

SlotGains ComputeSlotGains(const Scenario& s, const Eigen::Matrix<double, Eigen::Dynamic, 2>& q_m) {
  const Eigen::Index n = q_m.rows() - 1;
  SlotGains g{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d q = q_m.row(i + 1).transpose();
    g.source_uav[i] = LosGain(s, q, Eigen::Vector2d::Zero());
    g.uav_eve[i] = WorstUavEveGain(s, q);
  }
  return g;
}

double SignedSecrecySum(const Scenario& s, const SlotGains& g, const Eigen::VectorXd& p_s_w,
                        const Eigen::VectorXd& p_u_w) {
  double sum = 0.0;
  const double h_se = WorstSourceEveGain(s);
  for (Eigen::Index i = 0; i < p_s_w.size(); ++i) {
    const SlotLink l{p_s_w[i] * g.source_uav[i], p_u_w[i] * s.rsi_gain_w, p_s_w[i] * h_se,
                     p_u_w[i] * g.uav_eve[i], s.noise_w};
    sum += SecrecyRateBound(l);
  }
  return sum;
}

Eigen::VectorXd OptimizeSourcePower(const Scenario& s, const SlotGains& g,
                                    const Eigen::VectorXd& p_u_w, bool* multiplier_capped) {
  const Eigen::Index n = p_u_w.size();
  // a_n, b_n of (10) in 1/W: SNR per watt of source power at the UAV and (mean) at E.
  Eigen::VectorXd a(n), b(n);
  double lambda_max = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    a[i] = g.source_uav[i] / (p_u_w[i] * s.rsi_gain_w + s.noise_w);
    b[i] = WorstSourceEveGain(s) / (p_u_w[i] * g.uav_eve[i] + s.noise_w);
    lambda_max = std::max(lambda_max, a[i] - b[i]);
  }
  const double p_max = s.source_power_max_w;
  // Stationarity (a-b)/((1+ap)(1+bp)) = lambda (lambda = mu ln 2) solved for p, written without
  // the cancellation of the paper's eta_n: p = 2(r - 1) / (a + b + sqrt((a-b)^2 + 4abr)),
  // r = (a-b)/lambda. Equal to eta_n of the paper; exact at b = 0 (water-filling).
  auto allocate = [&](double lambda) {
    Eigen::VectorXd p(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (a[i] <= b[i]) {
        p[i] = 0.0;
      } else if (lambda <= 0.0) {
        p[i] = p_max;
      } else {
        const double r = (a[i] - b[i]) / lambda;
        const double diff = a[i] - b[i];
        const double eta =
            2.0 * (r - 1.0) / (a[i] + b[i] + std::sqrt(diff * diff + 4.0 * a[i] * b[i] * r));
        p[i] = std::clamp(eta, 0.0, p_max);
      }
    }
    return p;
  };
  MultiplierBracket bracket =
      BracketMultiplier(allocate, lambda_max, static_cast<double>(n) * s.source_power_avg_w);
  if (multiplier_capped) *multiplier_capped = bracket.capped;
  return std::move(bracket.feasible);
}

double JammingSlot::Rate(double p) const {
  return (std::log1p(beta0 * p + c) - std::log1p(beta0 * p) - std::log1p(e * p + d) +
          std::log1p(e * p)) /
         ln2;
}

double JammingSlot::Surrogate(double p, double pk) const {
  // (12)-(13): log2(b0 p + 1) and log2(e p + 1 + d) replaced by their tangents at pk.
  const double tangent_rsi = std::log1p(beta0 * pk) + beta0 * (p - pk) / (beta0 * pk + 1.0);
  const double tangent_eve = std::log1p(e * pk + d) + e * (p - pk) / (e * pk + 1.0 + d);
  return (std::log1p(beta0 * p + c) - tangent_rsi - tangent_eve + std::log1p(e * p)) / ln2;
}

JammingSlot MakeJammingSlot(const Scenario& s, double h_su, double h_ue, double p_s_w) {
  return JammingSlot{.beta0 = s.rsi_gain_w / s.noise_w,
                     .c = p_s_w * h_su / s.noise_w,
                     .d = p_s_w * WorstSourceEveGain(s) / s.noise_w,
                     .e = h_ue / s.noise_w};
}

namespace {

struct JammingRun {
  Eigen::VectorXd p;
  double objective;
  int iterations;
  bool converged;
  std::vector<double> history;
  int multiplier_cap_hits = 0;
};

JammingRun RunJammingSca(const Scenario& s, const std::vector<JammingSlot>& slots,
                         Eigen::VectorXd p, bool vectorized) {
  const Eigen::Index n = p.size();
  auto objective = [&](const Eigen::VectorXd& x) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) sum += slots[i].Rate(x[i]);
    return sum;
  };
  double current = objective(p);
  JammingRun run{p, current, 0, false, {current}};
  for (int k = 0; k < kMaxJammingScaIterations; ++k) {
    const Eigen::VectorXd pk = p;
    double lambda_max = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const JammingSlot& j = slots[i];
      const double slope0 = j.beta0 / (1.0 + j.c) + j.e - j.beta0 / (j.beta0 * pk[i] + 1.0) -
                            j.e / (j.e * pk[i] + 1.0 + j.d);
      lambda_max = std::max(lambda_max, slope0);
    }
    std::vector<JammingStep> steps(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      steps[i] = MakeJammingStep(slots[i], pk[i], s.jam_power_max_w);
    }
    auto allocate = [&](double lambda) {
      Eigen::VectorXd x(n);
      AllocateJamming(slots, steps, lambda, s.jam_power_max_w, vectorized, x.data());
      return x;
    };
    MultiplierBracket bracket =
        BracketMultiplier(allocate, lambda_max, static_cast<double>(n) * s.jam_power_avg_w);
    if (bracket.capped) ++run.multiplier_cap_hits;
    const Eigen::VectorXd next = std::move(bracket.feasible);
    const double value = objective(next);
    run.iterations = k + 1;
    if (!(value >= current)) {  // MM guarantees ascent; rounding can only tie it
      run.converged = true;
      break;
    }
    const bool small = value - current <= 1e-10 * std::max(1.0, std::abs(current));
    p = next;
    current = value;
    run.history.push_back(value);
    if (small) {
      run.converged = true;
      break;
    }
  }
  run.p = p;
  run.objective = current;
  return run;
}

}  // namespace

Eigen::VectorXd OptimizeJammingPower(const Scenario& s, const SlotGains& g,
                                     const Eigen::VectorXd& p_s_w,
                                     const Eigen::VectorXd& p_u_start_w, JammingSummary* summary,
                                     bool vectorized) {
  const Eigen::Index n = p_s_w.size();
  std::vector<JammingSlot> slots;
  slots.reserve(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    slots.push_back(MakeJammingSlot(s, g.source_uav[i], g.uav_eve[i], p_s_w[i]));
  }
  const JammingRun from_start = RunJammingSca(s, slots, p_u_start_w, vectorized);
  const JammingRun from_zero = RunJammingSca(s, slots, Eigen::VectorXd::Zero(n), vectorized);
  const bool zero_wins = from_zero.objective > from_start.objective;
  const JammingRun& best = zero_wins ? from_zero : from_start;
  if (summary) {
    summary->sca_iterations = from_start.iterations + from_zero.iterations;
    summary->sca_cap_hits = (from_start.converged ? 0 : 1) + (from_zero.converged ? 0 : 1);
    summary->multiplier_cap_hits = from_start.multiplier_cap_hits + from_zero.multiplier_cap_hits;
    summary->converged = best.converged;
    summary->started_from_zero = zero_wins;
    summary->objective_history = best.history;
  }
  return best.p;
}

}  // namespace uavsec
