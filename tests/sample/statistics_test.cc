#include "uavsec/sample/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace uavsec {
namespace {

// Reference values: two-sided 95% t quantiles from standard tables (e.g. NIST/SEMATECH
// e-Handbook, Table 1.3.6.7.2) and the normal quantile 1.959964.
TEST(Statistics, StudentT95MatchesTheTables) {
  EXPECT_NEAR(StudentT95(1), 12.706, 5e-4);
  EXPECT_NEAR(StudentT95(2), 4.303, 5e-4);
  EXPECT_NEAR(StudentT95(4), 2.776, 5e-4);
  EXPECT_NEAR(StudentT95(29), 2.045, 5e-4);
  EXPECT_NEAR(StudentT95(63), 1.998, 5e-4);
  EXPECT_NEAR(StudentT95(100), 1.984, 5e-4);
  EXPECT_NEAR(StudentT95(std::numeric_limits<double>::infinity()), 1.959964, 1e-6);
  EXPECT_NEAR(StudentT95(1e9), 1.959964, 1e-6);
  EXPECT_TRUE(std::isinf(StudentT95(0)));  // no spread can be estimated
  EXPECT_TRUE(std::isinf(StudentT95(std::numeric_limits<double>::quiet_NaN())));
}

TEST(Statistics, ShiftedSumsGiveTheTwoPassMeanAndStandardError) {
  const std::vector<double> x = {1e6 + 0.1, 1e6 + 0.4, 1e6 - 0.2, 1e6 + 0.3, 1e6};
  const double ref = 1e6;
  double sum = 0, sumsq = 0;
  for (double v : x) sum += v - ref, sumsq += (v - ref) * (v - ref);
  const MeanError m = FromShiftedSums(ref, sum, sumsq, static_cast<std::int64_t>(x.size()));
  EXPECT_NEAR(m.mean, Mean(x), 1e-9);
  EXPECT_NEAR(m.stderr_, SampleSd(x) / std::sqrt(5.0), 1e-9);
  // Two-pass by hand: mean 1e6 + 0.12, deviations -0.02 0.28 -0.32 0.18 -0.12.
  EXPECT_NEAR(SampleSd(x), std::sqrt(0.228 / 4), 1e-9);
  EXPECT_EQ(FromShiftedSums(2.0, 0.0, 0.0, 1).stderr_, 0.0);
  EXPECT_EQ(SampleSd(std::vector<double>{3.0}), 0.0);
  EXPECT_EQ(Mean(std::vector<double>{}), 0.0);
}

TEST(Statistics, QuantileIsTheLowerEmpiricalQuantile) {
  std::vector<double> v(101);
  std::iota(v.begin(), v.end(), 0.0);
  std::shuffle(v.begin(), v.end(), std::mt19937_64(3));
  EXPECT_EQ(Quantile(v, 0.01), 1.0);
  EXPECT_EQ(Quantile(v, 0.05), 5.0);
  EXPECT_EQ(Quantile(v, 0.5), 50.0);
  EXPECT_EQ(Quantile({}, 0.5), 0.0);
}

// Equal weights: the textbook batch-means estimator sd(batch means) / sqrt(B).
TEST(Statistics, BatchMeansWithEqualWeightsIsTheTextbookEstimator) {
  const std::vector<double> m = {1.0, 2.0, 4.0, 5.0}, w(4, 10.0);
  const BatchMeansEstimate e = BatchMeans(m, w);
  EXPECT_DOUBLE_EQ(e.mean, 3.0);
  EXPECT_NEAR(e.stderr_, SampleSd(m) / 2.0, 1e-15);
  EXPECT_EQ(e.dof, 3);
  EXPECT_THROW(BatchMeans(std::vector<double>{1.0}, std::vector<double>{1.0}),
               std::invalid_argument);
  EXPECT_THROW(BatchMeans(m, std::vector<double>{1.0, 2.0}), std::invalid_argument);
}

// Unequal weights: the weighted mean is the mean of all samples, and the squared stderr is
// unbiased for the variance of that mean (sigma^2 / n), checked over many simulated data sets.
TEST(Statistics, BatchMeansWithUnequalWeightsIsUnbiased) {
  const std::vector<int> sizes = {1, 2, 5, 8};
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(3.0, 2.0);
  double sum_se2 = 0;
  const int reps = 40'000;
  for (int r = 0; r < reps; ++r) {
    std::vector<double> means, weights;
    double all = 0;
    int n = 0;
    for (int size : sizes) {
      double s = 0;
      for (int k = 0; k < size; ++k) s += normal(rng);
      all += s, n += size;
      means.push_back(s / size), weights.push_back(size);
    }
    const BatchMeansEstimate e = BatchMeans(means, weights);
    ASSERT_NEAR(e.mean, all / n, 1e-12);
    sum_se2 += e.stderr_ * e.stderr_;
  }
  // Var(mean) = 4 / 16 = 0.25; the average of 40,000 chi-square(3)-like values is within 1.5%.
  EXPECT_NEAR(sum_se2 / reps, 0.25, 0.25 * 0.015);
}

TEST(Statistics, BatchLayoutHasAtMostMaxBatchesOfNearlyEqualSize) {
  for (std::int64_t chunks : {1LL, 2LL, 30LL, 64LL, 65LL, 100LL, 3'051'757LL, 30'517'578'125LL}) {
    const int b = NumBatches(chunks);
    EXPECT_EQ(b, std::min<std::int64_t>(chunks, kMaxBatches));
    // Batch of chunk k is non-decreasing in k, starts at 0 and ends at b - 1; sizes differ by
    // at most one chunk (checked from the boundaries, without enumerating every chunk).
    std::vector<std::int64_t> first(b + 1, chunks);
    first[0] = 0;
    for (int j = 1; j < b; ++j) {
      // The first chunk of batch j: smallest k with floor(k b / chunks) >= j.
      std::int64_t k = (j * chunks + b - 1) / b;
      EXPECT_EQ(BatchOfChunk(k, chunks), j);
      EXPECT_EQ(BatchOfChunk(k - 1, chunks), j - 1);
      first[j] = k;
    }
    EXPECT_EQ(BatchOfChunk(0, chunks), 0);
    EXPECT_EQ(BatchOfChunk(chunks - 1, chunks), b - 1);
    std::int64_t lo = chunks, hi = 0;
    for (int j = 0; j < b; ++j) {
      lo = std::min(lo, first[j + 1] - first[j]), hi = std::max(hi, first[j + 1] - first[j]);
    }
    EXPECT_LE(hi - lo, 1) << chunks;
    EXPECT_GE(lo, 1) << chunks;
  }
}

TEST(Statistics, ClassifyGivesEachVerdictByTheWholeInterval) {
  const double m = 1.0;
  EXPECT_EQ(Classify(3.0, 1.5, m), Verdict::kBetter);        // CI [1.5, 4.5] above +m
  EXPECT_EQ(Classify(-3.0, 1.5, m), Verdict::kWorse);        // CI [-4.5, -1.5] below -m
  EXPECT_EQ(Classify(0.3, 0.5, m), Verdict::kEquivalent);    // CI [-0.2, 0.8] within +-m
  EXPECT_EQ(Classify(-0.5, 0.5, m), Verdict::kEquivalent);   // touches -m: still within
  EXPECT_EQ(Classify(1.5, 1.0, m), Verdict::kInconclusive);  // CI [0.5, 2.5] straddles +m
  EXPECT_EQ(Classify(0.0, 2.0, m), Verdict::kInconclusive);  // too wide to say anything
  EXPECT_EQ(Classify(1.0, 0.0, m), Verdict::kEquivalent);    // exactly at the margin
  EXPECT_EQ(Classify(1.0, std::numeric_limits<double>::infinity(), m), Verdict::kInconclusive);
  EXPECT_EQ(Classify(std::numeric_limits<double>::quiet_NaN(), 0.1, m), Verdict::kInconclusive);
  // Margin 0: plain significance; equivalence needs an exact tie.
  EXPECT_EQ(Classify(1e-9, 1e-10, 0.0), Verdict::kBetter);
  EXPECT_EQ(Classify(0.0, 0.0, 0.0), Verdict::kEquivalent);
  EXPECT_EQ(Classify(0.0, 1e-10, 0.0), Verdict::kInconclusive);
  EXPECT_STREQ(VerdictName(Verdict::kBetter), "better");
  EXPECT_STREQ(VerdictName(Verdict::kWorse), "worse");
  EXPECT_STREQ(VerdictName(Verdict::kEquivalent), "equivalent");
  EXPECT_STREQ(VerdictName(Verdict::kInconclusive), "inconclusive");
}

}  // namespace
}  // namespace uavsec
