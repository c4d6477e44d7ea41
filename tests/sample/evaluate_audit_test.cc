// The bound audit: z minima over the slots whose rates are random only, deterministic slots
// counted apart with their rounding residual, no verdict from too few samples, no verdict from
// rounding, and float refused where it cannot resolve the UAV's rate.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "uavsec/error.h"
#include "uavsec/model/scenario.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/sample/kernel.h"

namespace uavsec {
namespace {

// 8 slots parked near the source: slots 0-3 jam (random R_U and R_E), 4-6 do not (R_U is
// deterministic: no RSI), slot 7 has no source power (both rates are 0, deterministic).
Design MixedDesign(const Scenario& s) {
  Design d{Eigen::Matrix<double, Eigen::Dynamic, 2>::Constant(s.num_slots + 1, 2, 30.0),
           Eigen::VectorXd::Constant(s.num_slots, s.source_power_avg_w),
           Eigen::VectorXd::Constant(s.num_slots, s.jam_power_avg_w)};
  for (int i = 4; i < 8; ++i) d.p_u_w[i] = 0.0;
  d.p_s_w[7] = 0.0;
  return d;
}

Scenario EightSlots() { return MakeScenario({{"t_s", 4.0}, {"qf_x_m", 50.0}, {"qf_y_m", -800.0}}); }

TEST(EvaluateAudit, MinimaSkipDeterministicSlotsWhichAreCountedApart) {
  const Scenario s = EightSlots();
  ASSERT_EQ(s.num_slots, 8);
  for (Precision precision : {Precision::kDouble, Precision::kFloat}) {
    EvaluationOptions o;
    o.samples_per_slot = 50'000;
    o.flights = 0;
    o.precision = precision;
    const Evaluation ev = Evaluate(s, MixedDesign(s), o);
    EXPECT_EQ(ev.deterministic_slots_u, 4);  // slots 4-7
    EXPECT_EQ(ev.deterministic_slots_e, 1);  // slot 7
    double min_u = std::numeric_limits<double>::infinity(), min_e = min_u;
    for (int i = 0; i < 4; ++i) min_u = std::min(min_u, ev.z_u[i]);
    for (int i = 0; i < 7; ++i) min_e = std::min(min_e, ev.z_e[i]);
    EXPECT_EQ(ev.min_z_u, min_u);
    EXPECT_EQ(ev.min_z_e, min_e);
    // The random slots' bounds are loose by many standard errors at 50,000 samples (the Jensen
    // gap is a few percent of the rate); a deterministic slot's z (0 or rounding) would swamp it.
    EXPECT_GT(ev.min_z_u, 10.0);
    EXPECT_GT(ev.min_z_e, 10.0);
    EXPECT_LE(ev.max_deterministic_residual_u, DeterministicTolerance(precision));
    EXPECT_EQ(ev.max_deterministic_residual_e, 0.0);  // log1p(0) = 0 = the bound, exactly
    EXPECT_TRUE(ev.bound_holds);
    EXPECT_TRUE(ev.audit_applicable);
  }
}

TEST(EvaluateAudit, NoRandomSlotGivesAnInfiniteMinimum) {
  const Scenario s = EightSlots();
  Design d = MixedDesign(s);
  d.p_u_w.setZero();
  EvaluationOptions o;
  o.samples_per_slot = 8192;
  o.flights = 0;
  const Evaluation ev = Evaluate(s, d, o);
  EXPECT_EQ(ev.deterministic_slots_u, 8);
  EXPECT_TRUE(std::isinf(ev.min_z_u) && ev.min_z_u > 0);
  EXPECT_TRUE(std::isfinite(ev.min_z_e));
}

// 2 or 3 samples cannot test a bound at 5 standard errors: nothing is flagged, and the evaluation
// says why. At kAuditMinSamples the test applies.
TEST(EvaluateAudit, TooFewSamplesMakeTheZTestNotApplicable) {
  const Scenario s = EightSlots();
  for (std::int64_t samples : {2, 3, 4095}) {
    EvaluationOptions o;
    o.samples_per_slot = samples;
    o.flights = 0;
    const Evaluation ev = Evaluate(s, MixedDesign(s), o);
    EXPECT_FALSE(ev.audit_applicable) << samples;
    EXPECT_EQ(ev.slots_violating, 0);
    EXPECT_TRUE(ev.bound_holds);
    EXPECT_NE(ev.audit_note.find("at least 4096 samples per slot, this evaluation drew " +
                                 std::to_string(samples)),
              std::string::npos)
        << ev.audit_note;
  }
  EvaluationOptions o;
  o.samples_per_slot = kAuditMinSamples;
  o.flights = 0;
  const Evaluation ev = Evaluate(s, MixedDesign(s), o);
  EXPECT_TRUE(ev.audit_applicable);
  EXPECT_EQ(ev.audit_note, "");
}

// The z test counts only the difference beyond the rounding allowance: within it a difference is
// rounding (z = 0) however small the stderr; beyond it the excess is in standard errors, so a
// violation by the allowance + 6 standard errors is flagged and real violations stay detectable.
TEST(EvaluateAudit, ZCountsOnlyTheDifferenceBeyondTheRoundingAllowance) {
  const double bound = 2.0, se = 1e-7;
  const double rounding = DeterministicTolerance(Precision::kFloat) * 3.0;  // 2.3e-5
  EXPECT_EQ(AuditZ(-0.9 * rounding, 1e-12, bound, rounding), 0.0);
  EXPECT_EQ(AuditZ(0.9 * rounding, 1e-12, bound, rounding), 0.0);
  EXPECT_NEAR(AuditZ(-(rounding + 6 * se), se, bound, rounding), -6.0, 1e-6);
  EXPECT_LT(AuditZ(-(rounding + 6 * se), se, bound, rounding), kViolationZ);
  EXPECT_GT(AuditZ(-(rounding + 4 * se), se, bound, rounding), kViolationZ);
  EXPECT_NEAR(AuditZ(rounding + 3 * se, se, bound, rounding), 3.0, 1e-6);
  EXPECT_NEAR(AuditZ(-6 * se, se, bound, 0.0), -6.0, 1e-8);
  // The stderr's floor, 1e-12 of the bound, keeps a deterministic slot's z finite.
  EXPECT_NEAR(AuditZ(-1e-11, 0.0, bound, 0.0), -5.0, 1e-9);
}

// Float is refused where it cannot resolve the UAV's rate, before any work and naming the option:
// RSI weak against the noise (noise -20 dBm: p_U sigma_RSI^2 / noise = 1e-8, where float's spread
// of R_U is its rounding and its bias thousands of standard errors), or strong at many samples
// per slot (sigma_RSI^2 -20 dBm: 1e7). Double is never refused; the paper's scenario passes in
// float.
TEST(EvaluateAudit, FloatIsRefusedOutsideItsRsiToNoiseWindow) {
  const Scenario paper = EightSlots();
  const auto with = [](const char* key, double value) {
    return MakeScenario({{"t_s", 4.0}, {"qf_x_m", 50.0}, {"qf_y_m", -800.0}, {key, value}});
  };
  const Scenario noisy = with("noise_dbm", -20.0), loud = with("sigma_rsi2_dbm", -20.0);
  EvaluationOptions o;
  o.samples_per_slot = 1'000'000;
  o.precision = Precision::kFloat;
  EXPECT_NO_THROW(CheckPrecisionResolvesRates(paper, MixedDesign(paper), o, "--precision"));
  EXPECT_NO_THROW(CheckPrecisionResolvesRates(loud, MixedDesign(loud), o, "--precision"));
  const auto refusal = [&](const Scenario& s) {
    try {
      CheckPrecisionResolvesRates(s, MixedDesign(s), o, "--precision");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("not refused");
  };
  const std::string weak = refusal(noisy);
  EXPECT_EQ(weak.find("--precision float cannot resolve the UAV's rate in slot 1 at 1e+06 samples "
                      "per slot: its RSI-to-noise ratio p_U sigma_RSI^2 / noise = 1e-08 is below "
                      "0.0026"),
            0u)
      << weak;
  EXPECT_EQ(weak.find('\n'), std::string::npos);
  EXPECT_THROW(Evaluate(noisy, MixedDesign(noisy), o), InputError);
  o.samples_per_slot = 1'000'000'000;
  EXPECT_NE(refusal(loud).find("= 1e+07 is above 2.8e+05"), std::string::npos) << refusal(loud);
  o.samples_per_slot = 1000;
  o.rel_stderr = 1e-3;  // a precision target is checked at its cap
  o.max_samples_per_slot = 1'000'000'000;
  EXPECT_NE(refusal(loud).find("at 1e+09 samples per slot"), std::string::npos) << refusal(loud);
  o.precision = Precision::kDouble;
  EXPECT_EQ(refusal(noisy), "not refused");
  EXPECT_EQ(refusal(loud), "not refused");
}

// The window against the kernel's own bias: float and double draw the same samples, so their
// means differ by float's rounding alone (double's is 2^29 times finer). At the window's edge the
// bias stays within a fifth of the standard error and a tenth of the audit's rounding allowance;
// at a hundredth of the edge it exceeds a fifth (the refusal is not gratuitous); at RSI 1e10 times
// the noise (the strong side, open at 2^20 samples) it stays within a fifth.
TEST(EvaluateAudit, FloatWindowAgreesWithTheKernelsMeasuredBias) {
  constexpr std::uint64_t kSamples = 1 << 20;
  const double noise = 1e-13;
  const auto bias = [&](double snr, double ratio) {
    const SlotSampler p = MakeSlotSampler(SlotLink{snr * noise, ratio * noise, noise, 0, noise});
    const SampleStream where{1, 0, 0};
    const RateMoments f = SampleSlot(p, where, 0, kSamples, Precision::kFloat);
    const RateMoments d = SampleSlot(p, where, 0, kSamples, Precision::kDouble);
    const MeanError mf = FromShiftedSums(p.ref_u, f.sum_u, f.sumsq_u, f.count);
    const MeanError md = FromShiftedSums(p.ref_u, d.sum_u, d.sumsq_u, d.count);
    return std::pair{std::abs(mf.mean - md.mean), md.stderr_};
  };
  for (double snr : {1e-3, 1.0, 1e3, 1e12}) {
    const double r0 = std::log2(1.0 + snr);
    const double edge = FloatRsiToNoiseWindow(kSamples, r0).min;
    const auto [at_edge, se] = bias(snr, edge);
    EXPECT_LE(at_edge, 0.2 * se) << snr;
    EXPECT_LE(at_edge, 0.1 * DeterministicTolerance(Precision::kFloat) * r0) << snr;
    const auto [outside, se_outside] = bias(snr, edge / 100);
    EXPECT_GT(outside, 0.2 * se_outside) << snr;
    const auto [strong, se_strong] = bias(snr, 1e10);
    EXPECT_LE(strong, 0.2 * se_strong) << snr;
  }
  EXPECT_TRUE(std::isinf(FloatRsiToNoiseWindow(6.9e7, 1.0).max));
}

}  // namespace
}  // namespace uavsec