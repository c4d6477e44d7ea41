// The bound audit: z minima over the slots whose rates are random only, deterministic slots
// counted apart with their rounding residual, and no verdict from too few samples.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "uavsec/model/scenario.h"
#include "uavsec/sample/evaluate.h"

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

}  // namespace
}  // namespace uavsec
