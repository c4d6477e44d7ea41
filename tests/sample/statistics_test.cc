#include "uavsec/sample/statistics.h"

#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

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

// Reference values to 17 digits: mpmath at 30 digits, the root t of the Student t CDF
// 1 - I_{n/(n+t^2)}(n/2, 1/2) / 2 = 0.975 (mpmath.findroot, mpmath.betainc); dof 1 and 2 agree
// with the closed forms tan(0.475 pi) and 0.95 / sqrt(2 x 0.975 x 0.025). scipy 1.10's t.ppf is
// off by up to 4e-10 relative here, so it is not the reference.
TEST(Statistics, StudentT95MatchesHighPrecisionQuantiles) {
  const std::vector<std::pair<double, double>> table = {
      {1, 12.706204736174705},  {2, 4.3026527297494639},   {3, 3.1824463052837096},
      {5, 2.5705818356363155},  {10, 2.2281388519862747},  {30, 2.0422724563012383},
      {63, 1.9983405425207416}, {1000, 1.9623390808264085}};
  for (const auto& [dof, t] : table) EXPECT_NEAR(StudentT95(dof), t, 1e-13 * t) << dof;
  EXPECT_EQ(kZ95, 1.959963984540054);  // sqrt(2) erfinv(0.95), mpmath, rounded to double
  EXPECT_EQ(StudentT95(INFINITY), kZ95);
  // The constant is Boost's normal quantile to the last bit, so the intervals do not depend on
  // which of the two a caller uses.
  EXPECT_EQ(boost::math::quantile(boost::math::normal_distribution<double>(), 0.975), kZ95);
  EXPECT_EQ(kViolationZ, -kAuditSigmas);
  EXPECT_EQ(kAuditSigmas, 5.0);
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
  // The ends and a sample of two: floor(q (n - 1)) picks the lower of the two below q = 1.
  EXPECT_EQ(Quantile(v, 0.0), 0.0);
  EXPECT_EQ(Quantile(v, 1.0), 100.0);
  EXPECT_EQ(Quantile({4.0, 2.0}, 0.99), 2.0);
  EXPECT_EQ(Quantile({4.0, 2.0}, 1.0), 4.0);
  EXPECT_EQ(Quantile({7.0}, 0.3), 7.0);
}

// Equal weights: the textbook batch-means estimator sd(batch means) / sqrt(B).
// The order-statistic CI of a quantile covers the true quantile of a known distribution (uniform
// on (0, 1): xi_q = q) at least 95% of the time, and is not needlessly wide; with too few values
// for a tail its end is infinite.
TEST(Statistics, OrderStatisticIntervalCoversTheQuantileOfAKnownDistribution) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  constexpr int kTrials = 4000;
  for (const auto& [n, q] : {std::pair{100, 0.05}, std::pair{100, 0.5}, std::pair{40, 0.5}}) {
    int covered = 0;
    for (int t = 0; t < kTrials; ++t) {
      std::vector<double> v(static_cast<size_t>(n));
      for (double& x : v) x = u01(rng);
      const QuantileInterval ci = OrderStatisticInterval(v, q);
      EXPECT_LE(ci.low, ci.estimate);
      EXPECT_LE(ci.estimate, ci.high);
      covered += ci.low <= q && q < ci.high;
    }
    const double coverage = static_cast<double>(covered) / kTrials;
    // Binomial noise of the coverage over 4000 trials: sd about 0.0035.
    EXPECT_GE(coverage, 0.95 - 0.012) << n << " " << q;
    EXPECT_LE(coverage, 0.99) << n << " " << q;
  }
  // 0.95^50 = 0.077 > 0.025: no rank gives the lower end of the 5% quantile's CI.
  std::vector<double> v(50);
  std::iota(v.begin(), v.end(), 1.0);
  const QuantileInterval ci = OrderStatisticInterval(v, 0.05);
  EXPECT_EQ(ci.low, -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isfinite(ci.high));
}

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

// Paired batch means: the batch means of the per-batch differences, weighted. Reference by hand
// (mpmath): differences {1, 0.5, 0.5} with weights {2, 2, 4} have mean 0.625 and stderr
// sqrt(sum w (d - 0.625)^2 / (2 x 8)) = 0.15309310892394863.
TEST(Statistics, PairedBatchMeansNeedOneLayout) {
  const std::vector<double> x = {5.0, 7.0, 6.5}, y = {4.0, 6.5, 6.0}, w = {2.0, 2.0, 4.0};
  const auto e = PairedBatchMeans(x, w, y, w);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->mean, 0.625, 1e-15);
  EXPECT_NEAR(e->stderr_, 0.15309310892394863, 1e-15);
  EXPECT_EQ(e->dof, 2);
  // Another layout (weights, batch count) or a single batch: no pairing.
  EXPECT_FALSE(PairedBatchMeans(x, w, y, std::vector<double>{2.0, 2.0, 3.0}));
  EXPECT_FALSE(PairedBatchMeans(x, w, std::vector<double>{4.0, 6.5}, std::vector<double>{2, 2}));
  EXPECT_FALSE(PairedBatchMeans(std::vector<double>{1.0}, std::vector<double>{1.0},
                                std::vector<double>{1.0}, std::vector<double>{1.0}));
}

// The delta method for x / y - 1 of weighted pairs: z = x - R y with R = sum w x / sum w y, the
// batch-means stderr of z over the weighted mean of y. Reference (numpy, the formula by hand):
// x = {5, 7, 6.5}, y = {4, 6.5, 6}, w = {2, 2, 4}: R = 52 / 46.8, stderr 0.040421495169740494.
TEST(Statistics, RelativeDifferenceIsTheDeltaMethodOfTheRatioOfMeans) {
  const std::vector<double> x = {5.0, 7.0, 6.5}, y = {4.0, 6.5, 6.0}, w = {2.0, 2.0, 4.0};
  const BatchMeansEstimate g = RelativeDifference(x, y, w);
  EXPECT_NEAR(g.mean, 52.0 / 46.8 - 1.0, 1e-15);
  EXPECT_NEAR(g.stderr_, 0.040421495169740494, 1e-15);
  EXPECT_EQ(g.dof, 2);
  const auto paired = PairedBatchGain(x, w, y, w);
  ASSERT_TRUE(paired.has_value());
  EXPECT_EQ(paired->stderr_, g.stderr_);
  EXPECT_FALSE(PairedBatchGain(x, w, y, std::vector<double>{2.0, 2.0, 3.0}));  // other layout
  // A constant ratio is known exactly; a benchmark without secrecy has no gain.
  const std::vector<double> y2 = {3.0, 5.0, 8.0}, x2 = {6.0, 10.0, 16.0};
  EXPECT_NEAR(RelativeDifference(x2, y2, w).stderr_, 0.0, 1e-15);
  EXPECT_TRUE(std::isnan(RelativeDifference(x, std::vector<double>{0, 0, 0}, w).stderr_));
}

// The gain's CI covers the true mu_x / mu_y - 1 95% of the time (93.5-96.5%) for paired normal
// estimates whose difference moves against the benchmark (E[x] / E[y] = 1.8), over 4
// replications (Student t, 3 dof) and over one replication's 16 unequal batches (15 dof); the
// difference's CI over the benchmark's mean, which ignores the benchmark's own error, covers
// far less.
TEST(Statistics, TheGainsCiCoversTheTrueRatioForEveryPairing) {
  std::mt19937_64 rng(20260125);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int trials = 4000;
  const double true_gain = 0.8;
  const auto draw = [&](double weight, double* x, double* y) {
    const double u = normal(rng) / std::sqrt(weight);  // a batch of `weight` units
    *y = 5000.0 + 1000.0 * u;
    *x = *y + 4000.0 - 500.0 * u + 20.0 * normal(rng) / std::sqrt(weight);
  };
  for (const int batches : {0, 16}) {
    int covered = 0, covered_naive = 0;
    for (int t = 0; t < trials; ++t) {
      PairedInterval p;
      if (batches == 0) {
        std::vector<PairedReplication> reps(4);
        for (PairedReplication& r : reps) draw(1.0, &r.x, &r.y);
        p = PairedDifference(reps);
      } else {
        std::vector<double> x(batches), y(batches), w(batches);
        for (int b = 0; b < batches; ++b) {
          w[b] = 2.0 + b % 2;
          draw(w[b], &x[b], &y[b]);
        }
        PairedReplication r{.paired = PairedBatchMeans(x, w, y, w),
                            .paired_gain = PairedBatchGain(x, w, y, w)};
        r.x = r.paired_gain->mean + 1.0;  // the weighted means, as an evaluation's EE
        double y_mean = 0;
        for (int b = 0; b < batches; ++b) y_mean += w[b] * y[b] / 40.0;
        r.y = y_mean, r.x *= y_mean;
        p = PairedDifference(std::vector<PairedReplication>{r});
        EXPECT_EQ(p.method, PairedMethod::kBatchMeans);
      }
      covered += std::abs(p.gain_rel - true_gain) <= p.gain_rel_ci;
      covered_naive += std::abs(p.gain_rel - true_gain) <= p.diff_ci / p.y;
    }
    std::printf("batches %d: gain CI coverage %d of %d, the difference's CI over y %d\n", batches,
                covered, trials, covered_naive);
    EXPECT_GE(covered, 0.935 * trials) << batches;
    EXPECT_LE(covered, 0.965 * trials) << batches;
    EXPECT_LT(covered_naive, 0.8 * trials) << batches;
  }
}

// One replication: the designs' own stderrs with the normal quantile, the difference's CI from
// the paired batch means (Student t, batches - 1 dof) or, without them, from the two stderrs as
// if independent.
TEST(Statistics, PairedDifferenceOfOneReplication) {
  const BatchMeansEstimate bm{0.625, 0.15309310892394862, 2};
  const std::vector<PairedReplication> paired = {{10.0, 0.5, 9.0, 0.25, bm}};
  const PairedInterval p = PairedDifference(paired);
  EXPECT_EQ(p.replications, 1);
  EXPECT_EQ(p.method, PairedMethod::kBatchMeans);
  EXPECT_STREQ(PairedMethodName(p.method), "batch means");
  EXPECT_EQ(p.dof, 2.0);
  EXPECT_EQ(p.diff, 1.0);  // the replication's own difference, not the batch-means mean
  EXPECT_NEAR(p.diff_ci, 0.65870648301745953, 1e-14);  // t_{0.975, 2} x 0.153093... (mpmath)
  EXPECT_NEAR(p.x_ci, 1.959963984540054 * 0.5, 1e-15);
  EXPECT_NEAR(p.y_ci, 1.959963984540054 * 0.25, 1e-15);
  EXPECT_EQ(p.sd_x, 0.0);

  const std::vector<PairedReplication> unpaired = {{10.0, 0.3, 9.0, 0.4, std::nullopt}};
  const PairedInterval q = PairedDifference(unpaired);
  EXPECT_EQ(q.method, PairedMethod::kIndependent);
  EXPECT_STREQ(PairedMethodName(q.method), "independent");
  EXPECT_TRUE(std::isinf(q.dof));
  EXPECT_NEAR(q.diff_ci, 1.959963984540054 * 0.5, 1e-15);  // hypot(0.3, 0.4) = 0.5
  EXPECT_THROW(PairedDifference({}), std::invalid_argument);
}

// Every interval is HalfWidth95: Student t at the caller's dof times the stderr. References as
// above (mpmath; dof 1 and 2 also the closed forms tan(0.475 pi), 0.95 / sqrt(0.04875)).
TEST(Statistics, HalfWidth95IsStudentTAtTheGivenDofTimesTheStderr) {
  EXPECT_NEAR(HalfWidth95(2.0, 1), 2.0 * std::tan(0.475 * std::numbers::pi), 1e-13);
  EXPECT_NEAR(HalfWidth95(0.5, 2), 0.5 * 0.95 / std::sqrt(2 * 0.975 * 0.025), 1e-14);
  EXPECT_NEAR(HalfWidth95(3.0, 3), 3.0 * 3.1824463052837096, 1e-13);
  EXPECT_EQ(HalfWidth95(3.0, std::numeric_limits<double>::infinity()), 3.0 * kZ95);
  EXPECT_EQ(HalfWidth95(0.0, 7), 0.0);
  // Welch-Satterthwaite: (a + b)^2 / (a^2 / dof_a + b^2 / dof_b), the single dof when the other
  // variance is 0, infinite when both are.
  EXPECT_NEAR(SatterthwaiteDof(0.25, 1, 0.0625, 3), 1.5306122448979592, 1e-15);
  EXPECT_EQ(SatterthwaiteDof(0.25, 4, 0.0, 9), 4.0);
  EXPECT_TRUE(std::isinf(SatterthwaiteDof(0.0, 4, 0.0, 9)));
}

// One replication: each design's CI is Student t at its own stderr's dof (an evaluation's
// samples per slot - 1), as its evaluation's is; without a common batch layout the difference's
// is Student t at the Welch-Satterthwaite dof of the two. With 2 samples per slot (dof 1) the
// normal quantile would make it 0.154 of the evaluation's.
TEST(Statistics, OneReplicationCisUseEachStderrsDof) {
  const std::vector<PairedReplication> one = {{10.0, 0.5, 9.0, 0.25, std::nullopt, 1.0, 3.0}};
  const PairedInterval p = PairedDifference(one);
  EXPECT_NEAR(p.x_ci, 0.5 * std::tan(0.475 * std::numbers::pi), 1e-14);  // t_{0.975, 1} x 0.5
  EXPECT_NEAR(p.y_ci, 0.25 * 3.1824463052837096, 1e-14);                 // t_{0.975, 3} x 0.25
  EXPECT_EQ(p.method, PairedMethod::kIndependent);
  // dof (0.25 + 0.0625)^2 / (0.25^2 / 1 + 0.0625^2 / 3) = 1.5306..., t = 5.8509933417046 (mpmath).
  EXPECT_NEAR(p.dof, 1.5306122448979592, 1e-14);
  EXPECT_NEAR(p.diff_ci, 5.8509933417046499 * std::hypot(0.5, 0.25), 1e-9);
  // Under an uncertain E, positions alike: each design's CI is its Monte Carlo one at its dof.
  const std::vector<double> x = {1010, 1010, 1010}, y = {1000, 1000, 1000};
  PositionReplication r{x, y, 2.0, 1.0, std::nullopt, 1.0, 1.0};
  const PairedInterval q = PositionsDifference(std::vector<PositionReplication>{r});
  EXPECT_NEAR(q.x_ci, 2.0 * std::tan(0.475 * std::numbers::pi), 1e-12);
  EXPECT_NEAR(q.y_ci, 1.0 * std::tan(0.475 * std::numbers::pi), 1e-12);
  // Their difference without batch means: dof (4 + 1)^2 / (16 + 1) = 1.4706, t = 6.18811494077.
  EXPECT_NEAR(q.dof, 25.0 / 17.0, 1e-14);
  EXPECT_NEAR(q.diff_ci, 6.1881149407692548 * std::sqrt(5.0), 1e-9);
}

// Several replications: Student t over the replications; per-replication stderrs and batch means
// play no part. Reference: differences {1, 2, 0.5}, sd sqrt(21/36), so
// t_{0.975, 2} sqrt(21/36) / sqrt(3) = 1.8972915167983806 (mpmath, as above).
TEST(Statistics, PairedDifferenceOverReplications) {
  const BatchMeansEstimate ignored{5.0, 100.0, 3};
  const std::vector<PairedReplication> r = {{10.0, 9.0, 9.0, 9.0, ignored},
                                            {12.0, 9.0, 10.0, 9.0, std::nullopt},
                                            {11.0, 9, 10.5, 9, std::nullopt}};
  const PairedInterval p = PairedDifference(r);
  EXPECT_EQ(p.replications, 3);
  EXPECT_EQ(p.method, PairedMethod::kReplications);
  EXPECT_STREQ(PairedMethodName(p.method), "replications");
  EXPECT_EQ(p.dof, 2.0);
  EXPECT_NEAR(p.x, 11.0, 1e-14);
  EXPECT_NEAR(p.y, 29.5 / 3, 1e-14);
  EXPECT_NEAR(p.diff, 3.5 / 3, 1e-14);
  EXPECT_NEAR(p.diff_ci, 1.8972915167983806, 1e-14);
  EXPECT_NEAR(p.sd_x, 1.0, 1e-14);                  // {10, 12, 11}
  EXPECT_NEAR(p.x_ci, 2.4841377117503311, 1e-14);   // t_{0.975, 2} / sqrt(3): sd 1
  EXPECT_NEAR(p.sd_y, std::sqrt(7.0 / 12), 1e-14);  // {9, 10, 10.5}
}

// One replication under an uncertain E. With every position alike the intervals are the Monte
// Carlo ones at the nominal position (batch means: Student t with their dof); with no Monte
// Carlo error they are Student t over the positions.
TEST(Statistics, PositionsMeanCiAddsTheSharedMonteCarloErrorToTheSpread) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::vector<double> ee = {1, 2, 3, 4};  // variance 5/3 over P = 4 positions
  // No shared error: Student t over the positions, t_{0.975, 3} sd / sqrt(4) (scipy).
  EXPECT_NEAR(PositionsMeanCi95(ee, 0.0, kInf), 2.054260256760879, 1e-9);
  // Both: sqrt(5/12 + 0.25) with Welch-Satterthwaite dof (5/12 + 1/4)^2 / ((5/12)^2 / 3) = 7.68,
  // t_{0.975, 7.68} from scipy; narrower than t_3 alone because the dof grow.
  EXPECT_NEAR(PositionsMeanCi95(ee, 0.5, kInf), 1.8965879046968537, 1e-9);
  // No spread: the shared error alone, normal.
  const std::vector<double> same = {7, 7, 7};
  EXPECT_NEAR(PositionsMeanCi95(same, 0.5, kInf), 1.95996398454 * 0.5, 1e-9);
}

TEST(Statistics, PositionsDifferenceOfOneReplicationCountsPositionsAndMonteCarlo) {
  const std::vector<double> x_same = {1010, 1010, 1010}, y_same = {1000, 1000, 1000};
  const BatchMeansEstimate paired{2.0, 1.0, 1};
  const std::vector<PositionReplication> alike = {{x_same, y_same, 3.0, 2.0, paired}};
  const PairedInterval a = PositionsDifference(alike);
  EXPECT_EQ(a.method, PairedMethod::kPositions);
  EXPECT_DOUBLE_EQ(a.diff, 10.0);
  EXPECT_NEAR(a.diff_ci, 12.7062047362, 1e-8);     // t_{0.975, 1} x 1
  EXPECT_NEAR(a.x_ci, 1.95996398454 * 3.0, 1e-9);  // its own stderr: from every sample, normal
  EXPECT_EQ(a.dof, 1.0);
  const std::vector<double> x = {1010, 1112, 1314}, y = {1000, 1100, 1300};  // d = 10, 12, 14
  const std::vector<PositionReplication> spread = {{x, y, 0.0, 0.0, BatchMeansEstimate{0, 0, 1}}};
  const PairedInterval b = PositionsDifference(spread);
  EXPECT_NEAR(b.diff_ci, 4.30265272975 * 2.0 / std::sqrt(3.0), 1e-9);  // t_{0.975, 2} sd / sqrt 3
  EXPECT_EQ(b.dof, 2.0);
  EXPECT_DOUBLE_EQ(b.gain_rel, 12.0 / (3400.0 / 3.0));
  const std::vector<PositionReplication> unequal = {
      {x, std::span<const double>(y.data(), 2), 0, 0, {}}};
  EXPECT_THROW(PositionsDifference(unequal), std::invalid_argument);
}

// With replications the units are the replications' position means (the positions of one share
// its Monte Carlo error): the same as PairedDifference of those means.
TEST(Statistics, PositionsDifferenceOverReplicationsIsOverTheirMeans) {
  const std::vector<double> x0 = {1010, 1112, 1314}, y0 = {1000, 1100, 1300};
  const std::vector<double> x1 = {1016, 1118, 1320}, y1 = {1000, 1100, 1300};
  const std::vector<PositionReplication> reps = {{x0, y0, 9.0, 9.0, {}}, {x1, y1, 9.0, 9.0, {}}};
  const PairedInterval p = PositionsDifference(reps);
  const std::vector<PairedReplication> means = {{3436.0 / 3, 0, 3400.0 / 3, 0, {}},
                                                {3454.0 / 3, 0, 3400.0 / 3, 0, {}}};
  const PairedInterval q = PairedDifference(means);
  EXPECT_EQ(p.method, PairedMethod::kReplications);
  EXPECT_DOUBLE_EQ(p.diff, q.diff);
  EXPECT_DOUBLE_EQ(p.diff_ci, q.diff_ci);
  EXPECT_DOUBLE_EQ(p.x_ci, q.x_ci);
  EXPECT_EQ(p.dof, 1.0);
  // The benchmark is the same in both: the ratio's CI is the difference's over it.
  EXPECT_NEAR(p.gain_rel_ci, q.diff_ci / q.y, 1e-12);
}

// The relative difference's CI covers the true ratio E[d] / E[y] 95% of the time over simulated
// campaigns where the benchmark's EE spreads over positions and the difference moves against it
// (as the reviewer's radius-50 m case: correlation near -1); dividing the difference's CI by the
// benchmark mean, which ignores that spread, covers far less.
TEST(Statistics, PositionsRatioIntervalCoversTheTrueRatio) {
  std::mt19937_64 rng(20261217);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int trials = 2000, positions = 100;
  const double true_ratio = 4000.0 / 5000.0;  // E[d] = 4000, E[y] = 5000: an 80% gain
  int covered = 0, covered_naive = 0;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> x(positions), y(positions);
    for (int p = 0; p < positions; ++p) {
      const double u = normal(rng);
      y[p] = 5000.0 + 1000.0 * u;                                // E's position moves the benchmark
      const double d = 4000.0 - 500.0 * u + 20.0 * normal(rng);  // and the gain against it
      x[p] = y[p] + d;
    }
    const std::vector<PositionReplication> one = {{x, y, 0.0, 0.0, BatchMeansEstimate{0, 0, 1}}};
    const PairedInterval r = PositionsDifference(one);
    covered += std::abs(r.gain_rel - true_ratio) <= r.gain_rel_ci;
    covered_naive += std::abs(r.gain_rel - true_ratio) <= r.diff_ci / r.y;
  }
  std::printf("ratio CI coverage %d of %d, the difference's CI over the mean %d\n", covered, trials,
              covered_naive);
  EXPECT_GE(covered, 0.93 * trials);
  EXPECT_LE(covered, 0.97 * trials);
  EXPECT_LT(covered_naive, 0.8 * trials) << covered_naive;
}

TEST(Statistics, SignificantNeedsTheDifferenceBeyondTheIntervalAndRounding) {
  EXPECT_TRUE(Significant(1.0, 0.5, 0.0));
  EXPECT_TRUE(Significant(-1.0, 0.5, 0.0));
  EXPECT_FALSE(Significant(0.5, 0.5, 0.0));  // the CI touches 0
  EXPECT_FALSE(Significant(1.0, 0.5, 1.0));  // rounding
  EXPECT_TRUE(Significant(1.0, 0.0, 0.5));
  EXPECT_FALSE(Significant(1.0, INFINITY, 0.0));
  EXPECT_FALSE(Significant(NAN, 0.1, 0.0));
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
  // The CI's far end exactly at a margin edge: whole-interval claims are strict outside it.
  EXPECT_EQ(Classify(2.0, 1.0, m), Verdict::kInconclusive);   // CI [1, 3]: low = +m
  EXPECT_EQ(Classify(-2.0, 1.0, m), Verdict::kInconclusive);  // CI [-3, -1]: high = -m
  EXPECT_EQ(Classify(2.25, 1.0, m), Verdict::kBetter);        // CI [1.25, 3.25]
  EXPECT_EQ(Classify(-2.25, 1.0, m), Verdict::kWorse);
  EXPECT_EQ(Classify(0.5, 0.5, m), Verdict::kEquivalent);  // CI [0, 1]: high = +m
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
