// Coverage of the reported 95% confidence intervals, with the closed forms as the truth: over
// independent seeds, the CI of a design's ergodic EE and the paired CI of the difference of two
// designs (common random numbers, batch means through CompareJobs) must cover the exact values
// 95% of the time, with few batches (2 chunks: Student t with 1 degree of freedom) and with many.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "uavsec/campaign/results.h"
#include "uavsec/model/design.h"
#include "uavsec/model/rates.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {
namespace {

// The Release build runs the 1,000 seeds the guarantee is stated for. The sanitizer build is ~20x
// slower, so it runs 100 seeds with a band of 4.5 binomial standard deviations, which still
// rejects the normal-quantile intervals (66% with 2 chunks).
#if defined(__SANITIZE_ADDRESS__)
constexpr int kSeeds = 100;
constexpr double kCoverageLow = 0.85, kCoverageHigh = 1.0;
#else
constexpr int kSeeds = 1000;
constexpr double kCoverageLow = 0.935, kCoverageHigh = 0.965;
#endif

// One or two slots, parked near the source with different powers per slot; every slot's ergodic
// secrecy rate is about 2-3 bps/Hz, far from the [.]^+ clip (which would bias the estimator).
struct Setup {
  Scenario s;
  Design a, b;
  double truth_a = 0, truth_b = 0;  // exact ergodic EE (bit/J) from the closed forms
};

// B dt sum_n [E R_U - E R_E]^+ / sum_n E_p[n], with the rates from e^x E1(x) (model/rates).
double ExactEe(const Scenario& s, const Design& d) {
  double sum = 0;
  for (int n = 0; n < d.NumSlots(); ++n) {
    const SlotLink l = MakeSlotLink(s, d.q_m.row(n + 1).transpose(), d.p_s_w[n], d.p_u_w[n]);
    const double secrecy = RateUavExact(l) - RateEveExact(l);
    EXPECT_GT(secrecy, 1.0) << "slot " << n << ": pick powers far from the clip";
    sum += std::max(0.0, secrecy);
  }
  return s.bandwidth_hz * s.slot_s * sum / ComputeMetrics(s, d).energy_j_total;
}

Setup MakeSetup(int slots) {
  Setup u;
  // q0 = qF, so a flight of one or two slots of 0.5 s is feasible.
  u.s = MakeScenario({{"t_s", 0.5 * slots}, {"qf_x_m", 50.0}, {"qf_y_m", -800.0}});
  const int n = u.s.num_slots;
  EXPECT_EQ(n, slots);
  Eigen::Matrix<double, 3, 2> q;
  q << 50, -800, 20, 10, 40, -30;
  u.a = Design{q.topRows(n + 1), Eigen::Vector2d(0.1, 0.2).head(n),
               Eigen::Vector2d(0.01, 0.005).head(n)};
  u.b = Design{q.topRows(n + 1), Eigen::Vector2d(0.1, 0.2).head(n),
               Eigen::Vector2d(0.002, 0.02).head(n)};
  u.truth_a = ExactEe(u.s, u.a);
  u.truth_b = ExactEe(u.s, u.b);
  return u;
}

JobRecord AsJob(const Evaluation& ev, const char* algorithm, int replication) {
  JobRecord j;
  j.id = replication, j.point = 0, j.replication = replication;
  j.algorithm = algorithm, j.status = "ok", j.evaluated = true;
  j.ee_ergodic = ev.ee_ergodic_bits_per_j, j.ee_ergodic_stderr = ev.ee_ergodic_stderr;
  j.ee_batches = ev.ee_batch_bits_per_j, j.batch_samples = ev.batch_samples;
  return j;
}

void ExpectCoverage(std::int64_t chunks, int slots) {
  const Setup u = MakeSetup(slots);
  int covered_a = 0, covered_b = 0, covered_diff = 0, covered_ci_a = 0, covered_normal = 0;
  for (int k = 0; k < kSeeds; ++k) {
    EvaluationOptions o;
    o.samples_per_slot = chunks * kEvaluationChunkSamples;
    o.seed = 1 + static_cast<std::uint64_t>(k);
    o.flights = 0;
    const Evaluation a = Evaluate(u.s, u.a, o), b = Evaluate(u.s, u.b, o);
    ASSERT_EQ(a.ee_batch_bits_per_j.size(), std::min<std::int64_t>(chunks, kMaxBatches));
    covered_a += std::abs(a.ee_ergodic_bits_per_j - u.truth_a) <= a.ee_ergodic_ci95;
    covered_b += std::abs(b.ee_ergodic_bits_per_j - u.truth_b) <= b.ee_ergodic_ci95;
    // The paired comparison as `campaign compare` makes it, for one replication.
    std::vector<JobRecord> jobs;
    jobs.push_back(AsJob(a, "P&T", 0));
    jobs.push_back(AsJob(b, "NJ/T", 0));
    const Comparison c = CompareJobs(jobs, {}, kDefaultEquivalenceRel);
    ASSERT_EQ(c.rows.size(), 1u);
    const ComparisonRow& r = c.rows[0];
    ASSERT_EQ(r.diff_method, "batch means");
    ASSERT_EQ(r.diff_dof, static_cast<double>(a.ee_batch_bits_per_j.size() - 1));
    covered_diff += std::abs(r.diff - (u.truth_a - u.truth_b)) <= r.diff_ci;
    covered_ci_a += std::abs(r.ee_reference - u.truth_a) <= r.ee_reference_ci;
    // The same standard error with the normal quantile instead of Student's t.
    const double normal_half =
        r.diff_ci / StudentT95(r.diff_dof) * StudentT95(std::numeric_limits<double>::infinity());
    covered_normal += std::abs(r.diff - (u.truth_a - u.truth_b)) <= normal_half;
  }
  const double n = kSeeds;
  std::printf(
      "coverage over %d seeds, %lld chunks, %d slots: EE A %.3f, EE B %.3f, paired diff %.3f\n",
      kSeeds, static_cast<long long>(chunks), slots, covered_a / n, covered_b / n,
      covered_diff / n);
  std::printf("  paired diff with the normal quantile instead: %.3f\n", covered_normal / n);
  for (double coverage : {covered_a / n, covered_b / n, covered_diff / n}) {
    EXPECT_GE(coverage, kCoverageLow);
    EXPECT_LE(coverage, kCoverageHigh);
  }
  EXPECT_EQ(covered_ci_a, covered_a);  // compare reports the design's own CI
  // The test has power: with 2 batches the normal quantile covers about 70%, not 95%.
  if (chunks == 2) {
    EXPECT_LT(covered_normal / n, 0.8) << covered_normal / n;
  }
}

// 2 chunks = 65,536 samples per slot: 2 batches, t with 1 degree of freedom (the normal quantile
// covered 66%).
TEST(EvaluateCoverage, ConfidenceIntervalsCoverTheClosedFormsWithTwoChunks) {
  ExpectCoverage(2, 2);
}

// 30 chunks: 30 batches, t with 29 degrees of freedom. One slot, to keep the test fast (the two
// slot case above checks the sum over slots).
TEST(EvaluateCoverage, ConfidenceIntervalsCoverTheClosedFormsWithThirtyChunks) {
  ExpectCoverage(30, 1);
}

}  // namespace
}  // namespace uavsec
