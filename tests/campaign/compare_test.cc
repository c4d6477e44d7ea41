// The statistical comparison (CompareJobs) on constructed job records: verdicts, the confidence
// intervals of each method, replications after a gap, and the audit summary. No HDF5.
#include <gtest/gtest.h>

#include <cmath>

#include "uavsec/campaign/results.h"
#include "uavsec/error.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/sample/statistics.h"

namespace uavsec {
namespace {

// audit_applicable as stored: 0, the z test did not apply.
constexpr std::int64_t kNo = 0;

// An evaluated job whose batch means are `batches` (equal weights of 32768 samples).
JobRecord Job(int replication, const std::string& algorithm, double ee, double stderr_,
              const std::vector<double>& batches) {
  JobRecord j;
  j.id = replication * 10 + (algorithm == "P&T" ? 0 : 1);
  j.point = 0, j.replication = replication;
  j.algorithm = algorithm, j.status = "ok", j.evaluated = true;
  j.ee_ergodic = ee, j.ee_ergodic_stderr = stderr_;
  j.ee_bound = 0.5 * ee;
  j.ee_batches =
      Eigen::Map<const Eigen::VectorXd>(batches.data(), static_cast<Eigen::Index>(batches.size()));
  j.batch_samples = Eigen::VectorXd::Constant(j.ee_batches.size(), 32768.0);
  j.slots = 80;
  return j;
}

// One replication, batch means of the reference = benchmark's + the given per-batch differences.
ComparisonRow OneRow(double ee_bench, const std::vector<double>& batch_diffs,
                     double equivalence_rel = kDefaultEquivalenceRel) {
  std::vector<double> ref, bench;
  double mean_diff = 0;
  for (size_t b = 0; b < batch_diffs.size(); ++b) {
    const double x = ee_bench * (1 + 1e-3 * std::sin(static_cast<double>(b)));  // shared noise
    bench.push_back(x), ref.push_back(x + batch_diffs[b]);
    mean_diff += batch_diffs[b] / static_cast<double>(batch_diffs.size());
  }
  const Comparison c = CompareJobs(
      {Job(0, "P&T", ee_bench + mean_diff, 0.5, ref), Job(0, "NJ/T", ee_bench, 0.5, bench)}, {},
      equivalence_rel);
  EXPECT_EQ(c.rows.size(), 1u);
  return c.rows.at(0);
}

// The first case: P&T vs P/BET at T = 40 s, -80 dBm differ by 1.7e-8 relative with a CI
// that is tinier still. Monte Carlo calls that significant (it is: common random numbers resolve
// it), but it means nothing: the verdict is "equivalent".
TEST(Compare, ARelativeDifferenceOf1p7em8IsEquivalentThoughSignificant) {
  const double ee = 7000.0, d = -1.7e-8 * ee;
  const ComparisonRow r = OneRow(ee, {d - 1e-9, d + 1e-9, d - 2e-9, d + 2e-9});
  EXPECT_EQ(r.diff_method, "batch means");
  EXPECT_TRUE(r.significant);
  EXPECT_EQ(r.verdict, "equivalent");
  EXPECT_NEAR(r.margin, 1e-3 * ee, 1e-12);
}

// The second case: at -70 dBm P&T was "significantly worse" than NJ/T by 1e-6 to 1.6e-4
// relative, well inside the planner's own tolerance.
TEST(Compare, DifferencesInsideThePlannersToleranceAreEquivalent) {
  for (double rel : {-1e-6, -1.6e-4}) {
    const double ee = 5000.0, d = rel * ee;
    const ComparisonRow r = OneRow(ee, {d * 0.99, d * 1.01, d * 0.98, d * 1.02});
    EXPECT_TRUE(r.significant) << rel;
    EXPECT_EQ(r.verdict, "equivalent") << rel;
  }
}

TEST(Compare, EveryVerdictFromTheWholeIntervalAgainstTheMargin) {
  const double ee = 1000.0;  // margin 1 bit/J
  EXPECT_EQ(OneRow(ee, {49.0, 51.0, 50.5, 49.5}).verdict, "better");
  EXPECT_EQ(OneRow(ee, {-49.0, -51.0, -50.5, -49.5}).verdict, "worse");
  EXPECT_EQ(OneRow(ee, {0.2, 0.3, 0.25, 0.25}).verdict, "equivalent");
  // 1.5 +- a CI that straddles the margin.
  const ComparisonRow straddle = OneRow(ee, {0.5, 2.5, 1.0, 2.0});
  EXPECT_LT(straddle.diff - straddle.diff_ci, 1.0);
  EXPECT_GT(straddle.diff + straddle.diff_ci, 1.0);
  EXPECT_EQ(straddle.verdict, "inconclusive");
  EXPECT_TRUE(straddle.significant);  // it is not zero, but it may or may not matter
  // A wider margin turns the 5% gain into "equivalent"; margin 0 is plain significance.
  EXPECT_EQ(OneRow(ee, {49.0, 51.0, 50.5, 49.5}, 0.1).verdict, "equivalent");
  EXPECT_EQ(OneRow(ee, {0.2, 0.3, 0.25, 0.25}, 0.0).verdict, "better");
  EXPECT_THROW(OneRow(ee, {1, 2}, -1e-3), InputError);
}

// One replication: the paired CI is Student t with (batches - 1) degrees of freedom times the
// batch-means standard error, by hand: two batches with differences 1 and 3 give a standard
// error |3 - 1| / 2 = 1 and the t quantile 12.706 (tables).
TEST(Compare, PairedIntervalUsesStudentTWithBatchesMinusOneDegreesOfFreedom) {
  const ComparisonRow r = OneRow(1000.0, {1.0, 3.0});
  EXPECT_EQ(r.diff_method, "batch means");
  EXPECT_EQ(r.diff_dof, 1.0);
  EXPECT_NEAR(r.diff_ci, 12.706, 1e-3);
  EXPECT_EQ(r.verdict, "inconclusive");
  // The designs' own CIs: normal quantile times their stderr (0.5).
  EXPECT_NEAR(r.ee_reference_ci, 1.96 * 0.5, 1e-3);
}

// Designs without a common batch layout (different sample counts, or a precision target) are
// not paired: the two stderrs are combined as if independent, and the row says so.
TEST(Compare, DesignsWithDifferentBatchLayoutsFallBackToIndependentErrors) {
  JobRecord a = Job(0, "P&T", 1010.0, 0.3, {1010.0, 1011.0, 1009.0});
  JobRecord b = Job(0, "NJ/T", 1000.0, 0.4, {1000.0, 1001.0, 999.0});
  b.batch_samples[2] = 1000.0;  // a partial last batch: another sample count
  const Comparison c = CompareJobs({a, b}, {});
  ASSERT_EQ(c.rows.size(), 1u);
  EXPECT_EQ(c.rows[0].diff_method, "independent");
  EXPECT_NEAR(c.rows[0].diff_ci, 1.959964 * 0.5, 1e-6);  // hypot(0.3, 0.4) = 0.5
  b.ee_batches.resize(0), b.batch_samples.resize(0);     // precision target: no batches
  EXPECT_EQ(CompareJobs({a, b}, {}).rows.at(0).diff_method, "independent");
}

// Replication 1 missing for both algorithms does not hide replication 2: both 0 and 2 count, with
// the Student t interval across them (1 degree of freedom), by hand.
// The one row of a comparison of `jobs` (one point, P&T against NJ/T).
ComparisonRow OnlyRow(const std::vector<JobRecord>& jobs) {
  const Comparison c = CompareJobs(jobs, {});
  EXPECT_EQ(c.rows.size(), 1u);
  return c.rows.at(0);
}

// The gain g = EE_ref / EE_bench - 1 has its CI by the delta method with the covariance the
// pairing implies, for every method: the benchmark's EE is uncertain too, and a CI of the
// difference over EE_bench ignores it. Where EE_ref / EE_bench is the same in every pair the gain
// is known exactly (a zero-width CI) while the difference still spreads.
TEST(Compare, TheGainsCiIsZeroWhereEveryPairHasTheSameRatio) {
  const std::vector<double> bench = {900, 1000, 1100, 1000}, ref = {990, 1100, 1210, 1100};
  const ComparisonRow b =
      OnlyRow({Job(0, "P&T", 1100.0, 0.5, ref), Job(0, "NJ/T", 1000.0, 0.5, bench)});
  EXPECT_EQ(b.diff_method, "batch means");
  EXPECT_NEAR(b.gain_rel, 0.1, 1e-15);
  EXPECT_NEAR(b.gain_rel_ci, 0.0, 1e-15);
  EXPECT_GT(b.diff_ci, 10.0);  // t_{0.975, 3} x sd{90, 100, 110, 100} / 2 = 12.99
  // The verdict is the difference's: its CI lies above the margin of 1 bit/J.
  EXPECT_EQ(b.verdict, "better");
  EXPECT_TRUE(b.significant);

  std::vector<JobRecord> jobs;  // replications whose EEs move together, ratio 1.25 in each
  for (int r = 0; r < 3; ++r) {
    const double ee = 900.0 + 125.0 * r * r;
    jobs.push_back(Job(r, "P&T", 1.25 * ee, 0.5, {1.25 * ee, 1.25 * ee}));
    jobs.push_back(Job(r, "NJ/T", ee, 0.5, {ee, ee}));
  }
  const ComparisonRow s = OnlyRow(jobs);
  EXPECT_EQ(s.diff_method, "replications");
  EXPECT_NEAR(s.gain_rel, 0.25, 1e-15);
  EXPECT_NEAR(s.gain_rel_ci, 0.0, 1e-15);
  EXPECT_GT(s.diff_ci, 100.0);
}

// The delta method on the paired means (ratio estimator, Cochran 1977 ch. 6):
// Var(g) ~= Var(mean of z) / EE_bench^2 with z = x - (x_mean / y_mean) y per pair, Student t at
// the difference's dof. References from numpy/scipy on the same pairs.
TEST(Compare, TheGainsCiIsTheDeltaMethodOverTheBatchesOrReplications) {
  const ComparisonRow b = OnlyRow({Job(0, "P&T", 1105.0, 0.5, {1100, 1090, 1120, 1110}),
                                   Job(0, "NJ/T", 1000.0, 0.5, {1000, 990, 1010, 1000})});
  EXPECT_EQ(b.diff_dof, 3.0);
  EXPECT_NEAR(b.gain_rel, 0.105, 1e-15);
  EXPECT_NEAR(b.gain_rel_ci, 0.008278694321807107, 1e-12);  // the difference's / EE: 0.009187

  const std::vector<double> ref = {1012, 1130, 1090, 1150}, bench = {1000, 1100, 1080, 1120};
  std::vector<JobRecord> jobs;
  for (int r = 0; r < 4; ++r) {
    jobs.push_back(Job(r, "P&T", ref[r], 0.5, {ref[r] - 1, ref[r] + 1}));
    jobs.push_back(Job(r, "NJ/T", bench[r], 0.5, {bench[r] - 1, bench[r] + 1}));
  }
  const ComparisonRow s = OnlyRow(jobs);
  EXPECT_EQ(s.diff_dof, 3.0);
  EXPECT_NEAR(s.gain_rel, 0.019069767441860508, 1e-15);
  EXPECT_NEAR(s.gain_rel_ci, 0.015247908666010172, 1e-12);  // the difference's / EE: 0.016282
}

// Without a common batch layout the two EEs are taken as independent: Var(g) ~= (s_x^2 +
// R^2 s_y^2) / y^2 with R = x / y (first-order Taylor expansion of x / y), at the normal quantile
// here (both stderrs on infinitely many dof).
TEST(Compare, TheGainsCiOfIndependentEstimatesCountsTheBenchmarksStderr) {
  const ComparisonRow r = OnlyRow(
      {Job(0, "P&T", 1100.0, 3.0, {1100, 1100}), Job(0, "NJ/T", 1000.0, 4.0, {1000, 1000, 1000})});
  EXPECT_EQ(r.diff_method, "independent");
  EXPECT_NEAR(r.diff_ci, kZ95 * 5.0, 1e-12);
  EXPECT_NEAR(r.gain_rel_ci, kZ95 * std::sqrt(9.0 + 1.21 * 16.0) / 1000.0, 1e-15);
}

TEST(Compare, ReplicationsAfterAGapAreCounted) {
  const std::vector<JobRecord> jobs = {
      Job(0, "P&T", 1010.0, 0.5, {1010.0, 1010.0}), Job(0, "NJ/T", 1000.0, 0.5, {1000.0, 1000.0}),
      Job(2, "P&T", 1014.0, 0.5, {1014.0, 1014.0}), Job(2, "NJ/T", 1000.0, 0.5, {1000.0, 1000.0}),
      Job(3, "P&T", 1020.0, 0.5, {1020.0, 1020.0})};  // no NJ/T partner: not a pair
  const Comparison c = CompareJobs(jobs, {});
  ASSERT_EQ(c.rows.size(), 1u);
  const ComparisonRow& r = c.rows[0];
  EXPECT_EQ(r.replications, 2);
  EXPECT_EQ(r.diff_method, "replications");
  EXPECT_DOUBLE_EQ(r.diff, 12.0);
  // Differences 10 and 14: sd = 2 sqrt(2), CI = 12.706 x 2 sqrt(2) / sqrt(2) = 25.41.
  EXPECT_NEAR(r.diff_ci, 12.706 * 2.0, 2e-3);
  EXPECT_DOUBLE_EQ(r.ee_reference, 1012.0);
}

// A benchmark without any secrecy (EE 0) makes the relative gain undefined, not 0; a failed job
// is in no row and the table says so; the z scores of a design whose audit did not apply (too
// few samples) do not enter the audit's minima.
TEST(Compare, UndefinedGainsFailedJobsAndInapplicableAuditsAreNotHidden) {
  std::vector<JobRecord> jobs = {Job(0, "P&T", 800.0, 0.5, {799.0, 801.0}),
                                 Job(0, "NJ/T", 0.0, 0.0, {0.0, 0.0}),
                                 Job(0, "NP/T", 700.0, 0.5, {699.0, 701.0})};
  jobs[0].evaluation = {{"min_z_u", 40.0}, {"min_z_e", 50.0}};
  jobs[1].evaluation = {{"min_z_u", 45.0}, {"min_z_e", 55.0}};
  // 2 samples per slot: meaningless.
  jobs[2].evaluation = {{"min_z_u", -30.0}, {"min_z_e", -20.0}, {"audit_applicable", kNo}};
  JobRecord failed = Job(0, "P/BET", 0.0, 0.0, {});
  failed.id = 7, failed.status = "failed", failed.evaluated = false;
  jobs.push_back(failed);
  const Comparison c = CompareJobs(jobs, {});
  ASSERT_EQ(c.rows.size(), 2u);  // P&T vs NJ/T and vs NP/T; P/BET failed
  const ComparisonRow& nj = c.rows[0].benchmark == "NJ/T" ? c.rows[0] : c.rows[1];
  EXPECT_TRUE(std::isnan(nj.gain_rel));
  EXPECT_TRUE(std::isnan(nj.gain_rel_ci));
  EXPECT_DOUBLE_EQ(nj.diff, 800.0);
  EXPECT_EQ(c.audit[AuditRow::kMinZU], 40.0);
  EXPECT_EQ(c.audit[AuditRow::kMinZE], 50.0);
  ASSERT_EQ(c.jobs_not_compared, std::vector<int>{7});
  EXPECT_NE(c.Table().find("not compared: 1 jobs failed or were not evaluated (job ids 7)"),
            std::string::npos)
      << c.Table();
}

TEST(Compare, TableCsvAndAuditCarryTheVerdictsAndTheRealMargins) {
  std::vector<JobRecord> jobs = {Job(0, "P&T", 1050.0, 0.5, {1049.0, 1051.0, 1050.0}),
                                 Job(0, "NJ/T", 1000.0, 0.5, {999.0, 1001.0, 1000.0})};
  jobs[0].evaluation = {{"min_z_u", 3.5}, {"min_z_e", 12.0}};
  jobs[1].evaluation = {{"min_z_u", 342.0},
                        {"min_z_e", 417.0},
                        {"deterministic_slots_u", std::int64_t{80}},
                        {"deterministic_slots_e", std::int64_t{2}},
                        {"max_deterministic_residual_u", 1e-16},
                        {"max_deterministic_residual_e", 3e-16},
                        {"audit_applicable", kNo}};
  const Comparison c = CompareJobs(jobs, {}, 2e-3);
  EXPECT_EQ(c.audit[AuditRow::kMinZU], 3.5);
  EXPECT_EQ(c.audit[AuditRow::kMinZE], 12.0);
  EXPECT_EQ(c.audit.Count(AuditRow::kDeterministicSlotsU), 80);
  EXPECT_EQ(c.audit.Count(AuditRow::kDeterministicSlotsE), 2);
  EXPECT_EQ(c.audit[AuditRow::kMaxDeterministicResidual], 3e-16);  // the larger of E's and U's
  EXPECT_EQ(c.audit.Count(AuditRow::kDesignsNotApplicable), 1);
  const std::string table = c.Table(), csv = c.Csv();
  EXPECT_NE(table.find("verdict"), std::string::npos);
  EXPECT_NE(table.find("better"), std::string::npos);
  EXPECT_NE(table.find("m = 0.002 x EE bench"), std::string::npos) << table;
  EXPECT_NE(table.find("deterministic slots UAV 80, E 2"), std::string::npos) << table;
  EXPECT_NE(table.find("1 designs had fewer than 4096 samples per slot"), std::string::npos);
  EXPECT_NE(csv.find(",significant,diff_method,diff_dof,equivalence_rel,"
                     "equivalence_margin_bits_per_j,verdict,reference_winning_start,"
                     "reference_own_over_best\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",1,batch means,2,0.002,2,better,,nan\n"), std::string::npos) << csv;
}

// Under an uncertain E (truth_eve_radius_m > 0) a job of replication r, algorithm a at E's
// position draw w has the EE `ee(r, w)` there; positions (x, y) are common to the algorithms.
JobRecord EveJob(int replication, const std::string& algorithm, const std::vector<double>& ee) {
  JobRecord j = Job(replication, algorithm, /*ee at E's nominal position=*/5000.0, 0.5, {1, 2});
  j.truth_model = "E within 25 m";
  j.eve_uncertain = true;
  // As read from a file of an older version, whose EEs at the positions were drawn: they share
  // the Monte Carlo error at E's nominal position.
  j.eve_ee_shared_stderr = j.ee_ergodic_stderr;
  j.sweep = {25.0};
  const auto n = static_cast<Eigen::Index>(ee.size());
  j.eve_ee = Eigen::Map<const Eigen::VectorXd>(ee.data(), n);
  j.eve_x_m = Eigen::VectorXd::LinSpaced(n, 190.0, 210.0) * (1.0 + replication);
  j.eve_y_m = Eigen::VectorXd::LinSpaced(n, -5.0, 5.0);
  return j;
}

// The EEs of a row are the means over replications and E's positions, not the EE at E's nominal
// position (5000 in every job here). The positions of one replication share its Monte Carlo
// error, so with replications the units are their position means: differences 12 and 18 bit/J,
// mean 15, sd 3 sqrt(2), Student t with 1 dof (12.7062047362, tables). With one replication the
// pairs are the positions (10, 12, 14: sd 2) plus the Monte Carlo error at E's nominal position
// (none here: both jobs have the same batches), t with 2 dof (4.30265272975).
TEST(Compare, UnderAnUncertainEveTheRowsPairPositionByPosition) {
  const std::vector<JobRecord> jobs = {
      EveJob(0, "P&T", {1010, 1112, 1314}), EveJob(0, "NJ/T", {1000, 1100, 1300}),
      EveJob(1, "P&T", {1016, 1118, 1320}), EveJob(1, "NJ/T", {1000, 1100, 1300})};
  const Comparison c = CompareJobs(jobs, {"truth_eve_radius_m"});
  ASSERT_EQ(c.rows.size(), 1u);
  const ComparisonRow& r = c.rows[0];
  EXPECT_EQ(r.diff_method, "replications");
  EXPECT_EQ(r.replications, 2);
  EXPECT_EQ(r.diff_dof, 1.0);
  EXPECT_DOUBLE_EQ(r.ee_benchmark, 1133.0 + 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.ee_reference, 1133.0 + 1.0 / 3.0 + 15.0);
  EXPECT_DOUBLE_EQ(r.diff, 15.0);
  EXPECT_NEAR(r.diff_ci, 12.7062047362 * 3.0, 1e-8);
  EXPECT_NEAR(r.gain_rel, 15.0 / r.ee_benchmark, 1e-15);
  // The benchmark's position mean is the same in both replications: nothing to add to the gain's
  // CI.
  EXPECT_NEAR(r.gain_rel_ci, r.diff_ci / r.ee_benchmark, 1e-12);
  // Spread over replications of the position means: 1145.33 and 1151.33 -> 3 sqrt(2).
  EXPECT_NEAR(r.ee_reference_sd_seeds, 3.0 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(r.ee_benchmark_sd_seeds, 0.0);
  EXPECT_EQ(r.verdict, "inconclusive");
  const std::string table = c.Table();
  EXPECT_NE(table.find("the EEs are the means over E's drawn positions"), std::string::npos)
      << table;
  EXPECT_NE(table.find("sig: the CI excludes 0 (Monte Carlo noise; under an uncertain E also the "
                       "spread over E's positions)"),
            std::string::npos)
      << table;
  // The summary says it too.
  EXPECT_NE(c.Summary().find("the EEs are the means over E's drawn positions"), std::string::npos)
      << c.Summary();
  EXPECT_NE(c.Csv().find(",replications,1,"), std::string::npos) << c.Csv();

  const std::vector<JobRecord> one(jobs.begin(), jobs.begin() + 2);
  const ComparisonRow q = CompareJobs(one, {"truth_eve_radius_m"}).rows.at(0);
  EXPECT_EQ(q.diff_method, "positions");
  EXPECT_EQ(q.diff_dof, 2.0);
  EXPECT_DOUBLE_EQ(q.diff, 12.0);
  EXPECT_NEAR(q.diff_ci, 4.30265272975 * 2.0 / std::sqrt(3.0), 1e-9);
  EXPECT_EQ(q.verdict, "better");
}

// The truth findings under an uncertain E count the positions whose EE falls below the design's
// bound EE by more than 5 standard errors (the EE at E's nominal position has stderr 0.5 here:
// 2.5 bit/J), and leave out failed jobs, which are in no row either.
TEST(Compare, UnderAnUncertainEveTheFindingsCountPositionsBelowTheBoundEe) {
  std::vector<JobRecord> jobs = {EveJob(0, "P&T", {1010, 1112, 1314}),
                                 EveJob(0, "NJ/T", {1000, 1100, 1300}),
                                 EveJob(1, "NJ/T", {1000, 1100, 1300})};
  for (JobRecord& j : jobs) j.ee_bound = 1102.5;
  jobs[2].status = "failed";
  const Comparison c = CompareJobs(jobs, {"truth_eve_radius_m"});
  ASSERT_EQ(c.findings.size(), 1u);
  const TruthFindings& f = c.findings[0];
  EXPECT_TRUE(f.eve_uncertain);
  EXPECT_EQ(f.designs, 2);
  EXPECT_EQ(f.positions, 6);
  // 1010 and 1000 lie more than 2.5 below 1102.5; 1100 lies 2.5 below (not more); 1112 above.
  EXPECT_EQ(f.positions_below_bound, 2);
  EXPECT_EQ(f.designs_with_findings, 2);  // no finding slot: by their positions alone
  // Every job is under a truth model: the bound audit is empty, its extremes undefined (NaN).
  EXPECT_EQ(c.audit.Count(AuditRow::kDesigns), 0);
  EXPECT_TRUE(std::isnan(c.audit[AuditRow::kMinZU]) &&
              std::isnan(c.audit[AuditRow::kMinTruthOverBound]));
  EXPECT_NE(c.Table().find("bound audit: no design was evaluated under the paper's model"),
            std::string::npos);
  EXPECT_NE(c.Table().find("over E's 6 drawn positions, the EE at the position is below the bound "
                           "EE (9) in 2"),
            std::string::npos)
      << c.Table();
}

// Positions that differ between the algorithms (common random numbers broken: jobs of another
// campaign, or edited) cannot be paired: a FileError naming the jobs, not a table.
TEST(Compare, UnderAnUncertainEveMismatchedPositionsAreRefused) {
  std::vector<JobRecord> jobs = {EveJob(0, "P&T", {1010, 1112, 1314}),
                                 EveJob(0, "NJ/T", {1000, 1100, 1300})};
  jobs[1].eve_y_m[2] += 1e-9;
  try {
    CompareJobs(jobs, {});
    ADD_FAILURE() << "mismatched positions were paired";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("jobs 0 (P&T) and 1 (NJ/T) of point 0, replication 0 "
                                         "drew E's positions differently"),
              std::string::npos)
        << e.what();
  }
  jobs[1] = EveJob(0, "NJ/T", {1000, 1100});  // fewer positions
  EXPECT_THROW(CompareJobs(jobs, {}), FileError);
  jobs[1] = Job(0, "NJ/T", 5000.0, 0.5, {1, 2});  // no position draws at all
  EXPECT_THROW(CompareJobs(jobs, {}), FileError);
}

// A truth key the row's model leaves absent (NaN) is an empty cell in the table, the summary and
// the CSV, never "nan", with a legend naming the paper's value for each such key; --where KEY=paper
// selects it.
TEST(Compare, AbsentTruthKeysAreEmptyCells) {
  const double nan = std::nan("");
  std::vector<JobRecord> jobs = {Job(0, "P&T", 1050.0, 0.5, {1049.0, 1051.0}),
                                 Job(0, "NJ/T", 1000.0, 0.5, {999.0, 1001.0})};
  for (JobRecord& j : jobs) j.sweep = {nan, 0.0};
  const Comparison c = CompareJobs(jobs, {"truth_su_k_db", "truth_eve_radius_m"});
  ASSERT_EQ(c.rows.size(), 1u);
  const std::string table = c.Table(), csv = c.Csv(), summary = c.Summary();
  EXPECT_EQ(table.find("nan "), std::string::npos) << table;
  EXPECT_NE(table.find(std::string(15, ' ') + " " + std::string(17, ' ') + "0 P&T"),
            std::string::npos)
      << table;
  EXPECT_NE(
      table.find(
          "an empty truth key cell: the key is absent, the paper's model: truth_su_k_db (LoS)\n"),
      std::string::npos)
      << table;
  EXPECT_NE(csv.find("\n0,,0,P&T,NJ/T,"), std::string::npos) << csv;
  EXPECT_EQ(summary.find("nan"), std::string::npos) << summary;
  EXPECT_NE(summary.find("an empty truth key cell"), std::string::npos) << summary;
  // Each sweep key's column is as wide as its name: the radius (18 characters) ends right above
  // its value in the table and the summary.
  const auto column_end = [](const std::string& text, const std::string& what, size_t line) {
    size_t start = 0;
    for (size_t i = 0; i < line; ++i) start = text.find('\n', start) + 1;
    return text.find(what, start) + what.size() - start;
  };
  EXPECT_EQ(column_end(table, "truth_eve_radius_m", 0), column_end(table, "0 P&T", 1) - 4) << table;
  EXPECT_EQ(column_end(summary, "truth_eve_radius_m", 0), column_end(summary, "0 P&T", 1) - 4)
      << summary;
  EXPECT_EQ(SelectRows(c, {"truth_su_k_db=paper"}).rows.size(), 1u);
  // The key's own word for the paper's model, as a campaign file writes it, in any case.
  EXPECT_EQ(SelectRows(c, {"truth_su_k_db=LoS"}).rows.size(), 1u);
  EXPECT_EQ(SelectRows(c, {"truth_su_k_db=los"}).rows.size(), 1u);
  try {
    SelectRows(c, {"truth_su_k_db=Rayleigh"});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("must be a number or paper, LoS"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(SelectRows(c, {"truth_eve_radius_m=0"}).rows.size(), 1u);
  try {
    SelectRows(c, {"truth_su_k_db=5"});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("{paper}"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uavsec
