#ifndef UAVSEC_SAMPLE_STATISTICS_H_
#define UAVSEC_SAMPLE_STATISTICS_H_

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace uavsec {

// The statistics shared by the sampler, the evaluation file and the campaign comparison: one
// place for every confidence level, quantile and estimator. No I/O.

// Two-sided confidence level of every interval uavsec reports.
inline constexpr double kConfidenceLevel = 0.95;

// Two-sided 95% quantile of the standard normal, z_{0.975} (StudentT95 as dof -> infinity).
inline constexpr double kZ95 = 1.959963984540054;

// The bound audit: a z below -kAuditSigmas (in standard errors) is a bound violation. Five
// standard errors: about 3e-7 false alarms per slot and bound for a valid bound with normal errors.
inline constexpr double kAuditSigmas = 5.0;
inline constexpr double kViolationZ = -kAuditSigmas;

// Two-sided 95% quantile of Student's t with `dof` degrees of freedom (Boost.Math),
// t_{0.975, dof}: 12.706 at 1, kZ95 as dof -> infinity. +infinity for dof < 1 (no spread can be
// estimated: the interval is unbounded).
double StudentT95(double dof);

// Half-width of the 95% CI of an estimate with standard error `stderr_` on `dof` degrees of
// freedom: StudentT95(dof) x stderr_. The one rule of every interval uavsec reports (evaluate,
// compare, merge's summary through the evaluations, E's positions): callers give the dof of their
// stderr (samples - 1, batches - 1, replications - 1, Welch-Satterthwaite), never a quantile.
double HalfWidth95(double stderr_, double dof);

// Welch-Satterthwaite degrees of freedom of the sum of two variance estimates `a` and `b` with
// `dof_a` and `dof_b` degrees of freedom (either may be infinite; +infinity when both are 0).
double SatterthwaiteDof(double a, double dof_a, double b, double dof_b);

struct MeanError {
  double mean = 0, stderr_ = 0;  // `stderr` is a macro
};

// Mean and standard error of n values from shifted raw sums: sum = sum (x - ref),
// sumsq = sum (x - ref)^2. Shifting by a value near the mean keeps a small variance from
// cancelling. The standard error is 0 for n < 2.
MeanError FromShiftedSums(double ref, double sum, double sumsq, std::int64_t n);

double Mean(std::span<const double> v);      // 0 when empty
double SampleSd(std::span<const double> v);  // with n - 1; 0 for fewer than 2 values

// Lower empirical quantile: the value at index floor(q (n - 1)) of the sorted values; 0 when empty.
double Quantile(std::vector<double> v, double q);

// A distribution-free 95% CI of the q-quantile xi_q of the distribution n iid values come from,
// by order statistics: with X_(1) <= ... <= X_(n) and B ~ Binomial(n, q),
// P(X_(l) <= xi_q < X_(u)) = P(l <= B <= u - 1) for a continuous distribution, so
//   l = the largest rank with P(B <= l - 1) <= 0.025,  u = the smallest with P(B <= u - 1) >= 0.975
// give coverage >= 95% (exact binomial, no normal approximation). An end without such a rank (too
// few values for that tail) is -inf / +inf. `estimate` is Quantile(v, q). Empty v: all 0.
struct QuantileInterval {
  double estimate = 0, low = 0, high = 0;
};
QuantileInterval OrderStatisticInterval(std::vector<double> v, double q);

// Weighted batch means. Batch b holds w_b samples and has mean x_b; the overall mean is
// x = sum w_b x_b / W (W = sum w_b). With sigma^2 the per-sample variance and independent batches,
// E[sum w_b (x_b - x)^2] = (B - 1) sigma^2 exactly, so
//   stderr^2 = sum w_b (x_b - x)^2 / ((B - 1) W)
// is unbiased for Var(x), with B - 1 degrees of freedom (equal weights: the textbook estimator;
// uavsec's batches differ by at most one chunk, for which the t quantile is a close
// approximation). Needs B >= 2 and equal sizes of `means` and `weights`.
struct BatchMeansEstimate {
  double mean = 0, stderr_ = 0;
  int dof = 0;  // B - 1
};
BatchMeansEstimate BatchMeans(std::span<const double> means, std::span<const double> weights);

// The batch layout of a fixed-count evaluation: `chunks` sample chunks go into
// min(chunks, kMaxBatches) batches, chunk k into batch floor(k B / chunks), so batch sizes differ
// by at most one chunk and memory is O(kMaxBatches) per slot whatever the sample count.
// Designs evaluated with the same sample count have the same layout (the paired comparison
// requires it).
inline constexpr int kMaxBatches = 64;
int NumBatches(std::int64_t chunks);
int BatchOfChunk(std::int64_t chunk, std::int64_t chunks);

// The paired standard error of x - y from the batch means of two estimates that share one batch
// layout (the same weights, at least 2 batches) and draws (common random numbers): batch means of
// the per-batch differences. nullopt when the layouts differ.
std::optional<BatchMeansEstimate> PairedBatchMeans(std::span<const double> x_means,
                                                   std::span<const double> x_weights,
                                                   std::span<const double> y_means,
                                                   std::span<const double> y_weights);

// The relative difference g = x / y - 1 of the weighted means (x = sum w_i x_i / W, likewise y)
// of n paired values (x_i, y_i) and its standard error by the delta method: the linearization of
// the ratio estimator (Cochran, Sampling Techniques, 3rd ed., 1977, ch. 6). With R = x / y,
//   g - (mu_x / mu_y - 1) ~= (x - R y) / mu_y,  so  Var(g) ~= Var(mean of z) / y^2,
//   z_i = x_i - R y_i   (Var(z) = Var(x) - 2 R Cov(x, y) + R^2 Var(y): the pairing's covariance),
// with Var(mean of z) the batch-means estimate of the z_i (BatchMeans; unit weights: the sample
// variance of z over n), n - 1 degrees of freedom. Needs n >= 2 and equal sizes; mean and
// stderr_ are NaN when y <= 0 (no gain is defined over a benchmark without secrecy).
BatchMeansEstimate RelativeDifference(std::span<const double> x, std::span<const double> y,
                                      std::span<const double> weights);

// RelativeDifference of the batch means of two estimates that share one batch layout, as
// PairedBatchMeans: the delta-method estimate of x / y - 1 under common random numbers; nullopt
// when the layouts differ.
std::optional<BatchMeansEstimate> PairedBatchGain(std::span<const double> x_means,
                                                  std::span<const double> x_weights,
                                                  std::span<const double> y_means,
                                                  std::span<const double> y_weights);

// One replication of a paired comparison: the two estimates, their standard errors and, when
// available, the paired batch-means estimates of their difference (`paired`) and of their relative
// difference x / y - 1 (`paired_gain`, PairedBatchGain); x_dof, y_dof are the degrees of freedom
// of the stderrs (a design's EE: ErgodicEeDof, samples per slot - 1).
struct PairedReplication {
  double x = 0, x_stderr = 0, y = 0, y_stderr = 0;
  std::optional<BatchMeansEstimate> paired;
  double x_dof = std::numeric_limits<double>::infinity();
  double y_dof = std::numeric_limits<double>::infinity();
  std::optional<BatchMeansEstimate> paired_gain = std::nullopt;
};

// How the CI of a paired difference was obtained:
//   kBatchMeans    one replication, paired through common random numbers: Student t with
//                  batches - 1 degrees of freedom;
//   kIndependent   one replication without a common batch layout: the two stderrs combined as if
//                  independent (conservative under common random numbers), Student t with
//                  Welch-Satterthwaite degrees of freedom;
//   kReplications  Student t across replications (replications - 1 degrees of freedom);
//   kPositions     one replication under an uncertain E: over E's drawn positions plus the
//                  Monte Carlo error they share (PositionsDifference).
enum class PairedMethod { kBatchMeans, kIndependent, kReplications, kPositions };
// "batch means", "independent", "replications", "positions"
const char* PairedMethodName(PairedMethod m);

// Means and 95% CI half-widths of x, y, of the paired difference x - y and of the relative
// difference gain_rel = x / y - 1 over replications. With one replication the CIs of x and y are
// HalfWidth95 of their stderrs and dofs (so a design's CI is its evaluation's); with more,
// Student t over the replications (sd_x, sd_y: the spread over replications, 0 for one).
// gain_rel_ci is the delta method with the covariance the pairing implies (RelativeDifference):
// over the replications' pairs (kReplications), the batches' pairs (kBatchMeans, from
// `paired_gain`; NaN without it), or, for kIndependent, Var = (x_stderr^2 + R^2 y_stderr^2) / y^2
// (R = x / y) at the Welch-Satterthwaite dof of those two terms. gain_rel, gain_rel_ci are NaN
// when y <= 0. Needs >= 1 replication.
struct PairedInterval {
  int replications = 0;
  double x = 0, x_ci = 0, y = 0, y_ci = 0, diff = 0, diff_ci = 0;
  double gain_rel = 0, gain_rel_ci = 0;
  double sd_x = 0, sd_y = 0;
  PairedMethod method = PairedMethod::kReplications;
  double dof = 0;  // of diff_ci; +infinity for kIndependent
};
PairedInterval PairedDifference(std::span<const PairedReplication> replications);

// Two designs under an uncertain eavesdropper: in each replication, their EEs at the same P drawn
// positions of E (common random numbers), and the Monte Carlo standard errors at E's nominal
// position (x_stderr, y_stderr, and `paired` for their difference), which stand for the Monte
// Carlo error the positions of one replication share (they share the UAV's rate estimate).
struct PositionReplication {
  std::span<const double> x, y;
  double x_stderr = 0, y_stderr = 0;
  std::optional<BatchMeansEstimate> paired;
  double x_dof = std::numeric_limits<double>::infinity();  // of x_stderr, y_stderr
  double y_dof = std::numeric_limits<double>::infinity();
};
// The means over replications and positions, their difference, and the relative difference
// diff / y (gain_rel) with its CI by the delta method (RelativeDifference), which counts the
// spread of y over positions. With 2 or more replications the units are the replications'
// position means: PairedDifference of them (method kReplications). With one, the variance over
// positions / P plus the shared Monte Carlo variance, Student t with Welch-Satterthwaite degrees
// of freedom (method kPositions).
PairedInterval PositionsDifference(std::span<const PositionReplication> replications);
// Half-width of the 95% CI of the mean of one evaluation's EEs over E's drawn positions, which
// share a Monte Carlo error of standard error `mc_stderr` (`mc_dof` degrees of freedom): the
// variance over positions / P plus mc_stderr^2, Student t with Welch-Satterthwaite dof.
double PositionsMeanCi95(std::span<const double> values, double mc_stderr, double mc_dof);

// Whether a difference is significant: its CI excludes 0 and it exceeds `rounding` (a difference
// below it is rounding between (nearly) identical estimates).
bool Significant(double diff, double half_width, double rounding);

// Verdict of a comparison of `reference` against a benchmark, from the difference
// d = reference - benchmark, the half-width h of its 95% CI and a practical-equivalence margin
// m >= 0 (bit/J):
//   better       d - h > +m  (the whole CI lies above +m)
//   worse        d + h < -m  (the whole CI lies below -m)
//   equivalent   -m <= d - h and d + h <= m  (the whole CI lies within [-m, +m])
//   inconclusive otherwise, also when h is not finite.
// With m = 0 "better"/"worse" is plain significance and "equivalent" needs an exact tie.
enum class Verdict { kBetter, kWorse, kEquivalent, kInconclusive };
Verdict Classify(double diff, double half_width, double margin);
const char* VerdictName(Verdict v);

}  // namespace uavsec

#endif  // UAVSEC_SAMPLE_STATISTICS_H_
