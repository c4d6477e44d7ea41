#include "uavsec/sample/statistics.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace uavsec {

double StudentT95(double dof) {
  const double upper = 0.5 + 0.5 * kConfidenceLevel;
  if (!(dof >= 1.0)) return std::numeric_limits<double>::infinity();
  if (std::isinf(dof) || dof > 1e12) return kZ95;
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), upper);
}

double HalfWidth95(double stderr_, double dof) { return StudentT95(dof) * stderr_; }

double SatterthwaiteDof(double a, double dof_a, double b, double dof_b) {
  const double denominator = a * a / dof_a + b * b / dof_b;
  return denominator > 0 ? (a + b) * (a + b) / denominator
                         : std::numeric_limits<double>::infinity();
}

MeanError FromShiftedSums(double ref, double sum, double sumsq, std::int64_t n) {
  if (n < 1) return {ref, 0.0};
  const double nd = static_cast<double>(n);
  const double mean_d = sum / nd;
  const double var = n > 1 ? std::max(0.0, (sumsq - sum * mean_d) / (nd - 1.0)) : 0.0;
  return {ref + mean_d, std::sqrt(var / nd)};
}

double Mean(std::span<const double> v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double SampleSd(std::span<const double> v) {
  if (v.size() < 2) return 0.0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = static_cast<size_t>(std::floor(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

QuantileInterval OrderStatisticInterval(std::vector<double> v, double q) {
  QuantileInterval out;
  if (v.empty()) return out;
  out.estimate = Quantile(v, q);
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  const double tail = 0.5 * (1.0 - kConfidenceLevel);
  // cdf[k] = P(B <= k), summed from the pmf in logs (n up to millions without underflow of terms
  // that matter).
  std::vector<double> cdf(n + 1);
  double sum = 0.0;
  const double nd = static_cast<double>(n);
  for (std::size_t k = 0; k <= n; ++k) {
    const double kd = static_cast<double>(k);
    const double log_pmf = std::lgamma(nd + 1.0) - std::lgamma(kd + 1.0) -
                           std::lgamma(nd - kd + 1.0) + (k > 0 ? kd * std::log(q) : 0.0) +
                           (k < n ? (nd - kd) * std::log1p(-q) : 0.0);
    sum += std::exp(log_pmf);
    cdf[k] = sum;
  }
  out.low = -std::numeric_limits<double>::infinity();
  out.high = std::numeric_limits<double>::infinity();
  for (std::size_t l = n; l >= 1; --l) {  // ranks are 1-based: X_(l) = v[l - 1]
    if (cdf[l - 1] <= tail) {
      out.low = v[l - 1];
      break;
    }
  }
  for (std::size_t u = 1; u <= n; ++u) {
    if (cdf[u - 1] >= 1.0 - tail) {
      out.high = v[u - 1];
      break;
    }
  }
  return out;
}

BatchMeansEstimate BatchMeans(std::span<const double> means, std::span<const double> weights) {
  if (means.size() != weights.size() || means.size() < 2) {
    throw std::invalid_argument("batch means need at least 2 batches with one weight each (got " +
                                std::to_string(means.size()) + " means, " +
                                std::to_string(weights.size()) + " weights)");
  }
  double w_total = 0, sum = 0;
  for (size_t b = 0; b < means.size(); ++b) w_total += weights[b], sum += weights[b] * means[b];
  const double mean = sum / w_total;
  double ss = 0;
  for (size_t b = 0; b < means.size(); ++b)
    ss += weights[b] * (means[b] - mean) * (means[b] - mean);
  const int dof = static_cast<int>(means.size()) - 1;
  return {mean, std::sqrt(ss / (static_cast<double>(dof) * w_total)), dof};
}

int NumBatches(std::int64_t chunks) {
  return static_cast<int>(std::clamp<std::int64_t>(chunks, 0, kMaxBatches));
}

int BatchOfChunk(std::int64_t chunk, std::int64_t chunks) {
  return static_cast<int>(chunk * NumBatches(chunks) / chunks);
}

namespace {

// Whether two estimates' batch means share one layout of at least 2 batches (the pairing needs it).
bool SameBatchLayout(std::span<const double> x_means, std::span<const double> x_weights,
                     std::span<const double> y_means, std::span<const double> y_weights) {
  return x_means.size() >= 2 && x_means.size() == y_means.size() &&
         x_weights.size() == x_means.size() &&
         std::equal(x_weights.begin(), x_weights.end(), y_weights.begin(), y_weights.end());
}

double WeightedMean(std::span<const double> v, std::span<const double> weights) {
  double sum = 0, w_total = 0;
  for (size_t i = 0; i < v.size(); ++i) sum += weights[i] * v[i], w_total += weights[i];
  return sum / w_total;
}

}  // namespace

std::optional<BatchMeansEstimate> PairedBatchMeans(std::span<const double> x_means,
                                                   std::span<const double> x_weights,
                                                   std::span<const double> y_means,
                                                   std::span<const double> y_weights) {
  if (!SameBatchLayout(x_means, x_weights, y_means, y_weights)) return std::nullopt;
  std::vector<double> d(x_means.size());
  for (size_t b = 0; b < d.size(); ++b) d[b] = x_means[b] - y_means[b];
  return BatchMeans(d, x_weights);
}

BatchMeansEstimate RelativeDifference(std::span<const double> x, std::span<const double> y,
                                      std::span<const double> weights) {
  if (x.size() != y.size()) {
    throw std::invalid_argument("a relative difference needs as many x as y values");
  }
  const double y_mean = WeightedMean(y, weights);
  const int dof = static_cast<int>(x.size()) - 1;
  if (!(y_mean > 0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan, dof};
  }
  const double x_mean = WeightedMean(x, weights), ratio = x_mean / y_mean;
  std::vector<double> z(x.size());  // the linearized ratio; its weighted mean is 0
  for (size_t i = 0; i < z.size(); ++i) z[i] = x[i] - ratio * y[i];
  const BatchMeansEstimate z_mean = BatchMeans(z, weights);
  return {(x_mean - y_mean) / y_mean, z_mean.stderr_ / y_mean, z_mean.dof};  // not R - 1: digits
}

std::optional<BatchMeansEstimate> PairedBatchGain(std::span<const double> x_means,
                                                  std::span<const double> x_weights,
                                                  std::span<const double> y_means,
                                                  std::span<const double> y_weights) {
  if (!SameBatchLayout(x_means, x_weights, y_means, y_weights)) return std::nullopt;
  return RelativeDifference(x_means, y_means, x_weights);
}

const char* PairedMethodName(PairedMethod m) {
  switch (m) {
    case PairedMethod::kBatchMeans:
      return "batch means";
    case PairedMethod::kIndependent:
      return "independent";
    case PairedMethod::kPositions:
      return "positions";
    case PairedMethod::kReplications:
      break;
  }
  return "replications";
}

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The gain's CI of one replication without batch means: the delta method with x and y
// independent, Var(x / y) ~= (x_stderr^2 + R^2 y_stderr^2) / y^2, Welch-Satterthwaite dof of the
// two terms (as the difference's, whose terms are x_stderr^2 and y_stderr^2).
double IndependentGainCi(const PairedReplication& r) {
  if (!(r.y > 0)) return kNan;
  const double ratio = r.x / r.y;
  const double var_x = r.x_stderr * r.x_stderr;
  const double var_y = ratio * ratio * r.y_stderr * r.y_stderr;
  const double dof = SatterthwaiteDof(var_x, r.x_dof, var_y, r.y_dof);
  return HalfWidth95(std::sqrt(var_x + var_y), dof) / r.y;
}

// PairedDifference of one replication: its own estimates' stderrs and batch means.
void OneReplication(const PairedReplication& r, PairedInterval* p) {
  p->x_ci = HalfWidth95(r.x_stderr, r.x_dof);
  p->y_ci = HalfWidth95(r.y_stderr, r.y_dof);
  if (r.paired) {
    p->method = PairedMethod::kBatchMeans;
    p->dof = r.paired->dof;
    p->diff_ci = HalfWidth95(r.paired->stderr_, p->dof);
    p->gain_rel_ci = r.paired_gain ? HalfWidth95(r.paired_gain->stderr_, p->dof) : kNan;
  } else {
    p->method = PairedMethod::kIndependent;
    p->dof = SatterthwaiteDof(r.x_stderr * r.x_stderr, r.x_dof, r.y_stderr * r.y_stderr, r.y_dof);
    p->diff_ci = HalfWidth95(std::hypot(r.x_stderr, r.y_stderr), p->dof);
    p->gain_rel_ci = IndependentGainCi(r);
  }
}

}  // namespace

PairedInterval PairedDifference(std::span<const PairedReplication> replications) {
  if (replications.empty()) {
    throw std::invalid_argument("a paired difference needs at least 1 replication");
  }
  std::vector<double> x, y, diffs;
  for (const PairedReplication& r : replications) {
    x.push_back(r.x), y.push_back(r.y), diffs.push_back(r.x - r.y);
  }
  PairedInterval p;
  p.replications = static_cast<int>(diffs.size());
  p.x = Mean(x), p.y = Mean(y), p.diff = Mean(diffs);
  p.gain_rel = p.y > 0 ? p.diff / p.y : kNan;
  p.sd_x = SampleSd(x), p.sd_y = SampleSd(y);
  if (diffs.size() == 1) {
    OneReplication(replications.front(), &p);
    if (!(p.y > 0)) p.gain_rel_ci = kNan;
    return p;
  }
  const double root_n = std::sqrt(static_cast<double>(diffs.size()));
  p.method = PairedMethod::kReplications;
  p.dof = static_cast<double>(diffs.size() - 1);
  p.x_ci = HalfWidth95(p.sd_x / root_n, p.dof);
  p.y_ci = HalfWidth95(p.sd_y / root_n, p.dof);
  p.diff_ci = HalfWidth95(SampleSd(diffs) / root_n, p.dof);
  const std::vector<double> unit(x.size(), 1.0);  // replications weigh alike
  p.gain_rel_ci = HalfWidth95(RelativeDifference(x, y, unit).stderr_, p.dof);
  return p;
}

namespace {

// Half-width of the 95% CI of a mean over positions whose variance is `over_positions` (the
// sample variance / P, with P - 1 = `positions_dof` degrees of freedom) plus a shared Monte Carlo
// variance `mc` of `mc_dof` degrees of freedom; `dof` receives the combined dof.
double PositionsHalfWidth(double over_positions, double positions_dof, double mc, double mc_dof,
                          double* dof = nullptr) {
  const double v = SatterthwaiteDof(over_positions, positions_dof, mc, mc_dof);
  if (dof) *dof = v;
  return HalfWidth95(std::sqrt(over_positions + mc), v);
}

double VarianceOfMean(std::span<const double> v) {
  return SampleSd(v) * SampleSd(v) / static_cast<double>(v.size());
}

// PositionsDifference of one replication: pairs over its positions plus the Monte Carlo error
// at E's nominal position, which they share.
PairedInterval OverPositions(const PositionReplication& r) {
  const double positions_dof = static_cast<double>(r.x.size()) - 1.0;
  std::vector<double> d;
  for (size_t i = 0; i < r.x.size(); ++i) d.push_back(r.x[i] - r.y[i]);
  PairedInterval p;
  p.replications = 1;
  p.method = PairedMethod::kPositions;
  p.x = Mean(r.x), p.y = Mean(r.y), p.diff = Mean(d);
  const double mc_x = r.x_stderr * r.x_stderr, mc_y = r.y_stderr * r.y_stderr;
  const double mc_d = r.paired ? r.paired->stderr_ * r.paired->stderr_ : mc_x + mc_y;
  const double mc_dof = r.paired ? r.paired->dof : SatterthwaiteDof(mc_x, r.x_dof, mc_y, r.y_dof);
  // The designs' own stderrs come from every sample's variance (their evaluations' dof); the
  // difference's from batch means (mc_dof).
  p.x_ci = PositionsMeanCi95(r.x, r.x_stderr, r.x_dof);
  p.y_ci = PositionsMeanCi95(r.y, r.y_stderr, r.y_dof);
  p.diff_ci = PositionsHalfWidth(VarianceOfMean(d), positions_dof, mc_d, mc_dof, &p.dof);
  const std::vector<double> unit(r.x.size(), 1.0);  // positions weigh alike
  const BatchMeansEstimate gain = RelativeDifference(r.x, r.y, unit);
  p.gain_rel = p.y > 0 ? p.diff / p.y : kNan;
  // The Monte Carlo error of the linearized ratio z = d - g y, in gain units (over y^2).
  const double mc_gain = (mc_d + p.gain_rel * p.gain_rel * mc_y) / (p.y * p.y);
  p.gain_rel_ci =
      p.y > 0 ? PositionsHalfWidth(gain.stderr_ * gain.stderr_, positions_dof, mc_gain, mc_dof)
              : kNan;
  return p;
}

}  // namespace

double PositionsMeanCi95(std::span<const double> values, double mc_stderr, double mc_dof) {
  return PositionsHalfWidth(VarianceOfMean(values), static_cast<double>(values.size()) - 1.0,
                            mc_stderr * mc_stderr, mc_dof);
}

PairedInterval PositionsDifference(std::span<const PositionReplication> replications) {
  if (replications.empty()) {
    throw std::invalid_argument("a paired difference needs at least 1 replication");
  }
  for (const PositionReplication& r : replications) {
    if (r.x.size() < 2 || r.x.size() != r.y.size()) {
      throw std::invalid_argument("a difference over positions needs the same 2 or more positions");
    }
  }
  if (replications.size() == 1) return OverPositions(replications.front());
  // Replications are independent; the positions of one share its Monte Carlo error.
  std::vector<PairedReplication> means;
  for (const PositionReplication& r : replications)
    means.push_back({Mean(r.x), 0, Mean(r.y), 0, {}});
  return PairedDifference(means);
}

bool Significant(double diff, double half_width, double rounding) {
  return std::abs(diff) > std::max(half_width, rounding);
}

Verdict Classify(double diff, double half_width, double margin) {
  if (!std::isfinite(diff) || !std::isfinite(half_width)) return Verdict::kInconclusive;
  const double low = diff - half_width, high = diff + half_width;
  if (low >= -margin && high <= margin) return Verdict::kEquivalent;
  if (low > margin) return Verdict::kBetter;
  if (high < -margin) return Verdict::kWorse;
  return Verdict::kInconclusive;
}

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kBetter:
      return "better";
    case Verdict::kWorse:
      return "worse";
    case Verdict::kEquivalent:
      return "equivalent";
    case Verdict::kInconclusive:
      break;
  }
  return "inconclusive";
}

}  // namespace uavsec
