#include "uavsec/plan/power.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "uavsec/model/rates.h"
#include "uavsec/plan/multiplier.h"

namespace uavsec {
namespace {

using std::numbers::ln2;

// The parts of one slot's jamming subproblem that do not depend on the multiplier lambda,
// computed once per SCA step rather than at every trial multiplier (the same operations in the
// same order, so the allocation is bit for bit the same): the tangent slopes at pk, and the
// surrogate's derivative plus k at both ends of [0, p_max].
struct JammingStep {
  double tangents, slope_zero, slope_max;
};
JammingStep MakeJammingStep(const JammingSlot& j, double pk, double p_max) {
  auto slope = [&](double p) {
    return j.beta0 / (j.beta0 * p + 1.0 + j.c) + j.e / (j.e * p + 1.0);
  };
  return {j.beta0 / (j.beta0 * pk + 1.0) + j.e / (j.e * pk + 1.0 + j.d), slope(0.0), slope(p_max)};
}

// Maximizes Surrogate(p; pk) - lambda p / ln2 over [0, p_max]: the surrogate's derivative,
// (b0/(b0 p + 1 + c) + e/(e p + 1) - k) / ln 2, is convex and decreasing in p, so Newton's method
// from the left end climbs monotonically to the root without overshooting.
double MaximizeJammingSlot(const JammingSlot& j, const JammingStep& step, double lambda,
                           double p_max) {
  const double k = step.tangents + lambda;
  if (step.slope_zero - k <= 0.0) return 0.0;
  if (step.slope_max - k >= 0.0) return p_max;
  double p = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double u = j.beta0 * p + 1.0 + j.c, w = j.e * p + 1.0;
    const double f = j.beta0 / u + j.e / w - k;
    const double df = -j.beta0 * j.beta0 / (u * u) - j.e * j.e / (w * w);
    const double next = std::min(p - f / df, p_max);
    if (!(next > p)) break;  // converged (or rounding stalled): f(p) >= 0 and p is at the root
    p = next;
  }
  return p;
}

}  // namespace

SlotGains ComputeSlotGains(const Scenario& s, const Eigen::Matrix<double, Eigen::Dynamic, 2>& q_m) {
  const Eigen::Index n = q_m.rows() - 1;
  SlotGains g{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d q = q_m.row(i + 1).transpose();
    g.source_uav[i] = LosGain(s, q, Eigen::Vector2d::Zero());
    g.uav_eve[i] = LosGain(s, q, s.eve_m);
  }
  return g;
}

double SignedSecrecySum(const Scenario& s, const SlotGains& g, const Eigen::VectorXd& p_s_w,
                        const Eigen::VectorXd& p_u_w) {
  double sum = 0.0;
  const double h_se = s.SourceEveGain();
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
    b[i] = s.SourceEveGain() / (p_u_w[i] * g.uav_eve[i] + s.noise_w);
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
                     .d = p_s_w * s.SourceEveGain() / s.noise_w,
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
                         Eigen::VectorXd p) {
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
      for (Eigen::Index i = 0; i < n; ++i) {
        x[i] = MaximizeJammingSlot(slots[i], steps[i], lambda, s.jam_power_max_w);
      }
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
                                     const Eigen::VectorXd& p_u_start_w, JammingSummary* summary) {
  const Eigen::Index n = p_s_w.size();
  std::vector<JammingSlot> slots;
  slots.reserve(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    slots.push_back(MakeJammingSlot(s, g.source_uav[i], g.uav_eve[i], p_s_w[i]));
  }
  const JammingRun from_start = RunJammingSca(s, slots, p_u_start_w);
  const JammingRun from_zero = RunJammingSca(s, slots, Eigen::VectorXd::Zero(n));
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
