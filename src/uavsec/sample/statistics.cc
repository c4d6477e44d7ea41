#include "uavsec/sample/statistics.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace uavsec {

double StudentT95(double dof) {
  const double upper = 0.5 + 0.5 * kConfidenceLevel;
  if (!(dof >= 1.0)) return std::numeric_limits<double>::infinity();
  if (std::isinf(dof) || dof > 1e12) {
    return boost::math::quantile(boost::math::normal_distribution<double>(), upper);
  }
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), upper);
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
