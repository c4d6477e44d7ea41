#include "uavsec/model/feasibility.h"

#include <gtest/gtest.h>

#include <cmath>

namespace uavsec {
namespace {

// The paper scenario at T = 100 s: N = 200 slots of 0.5 s, the straight line (50, -800) ->
// (50, 800) steps 8 m per slot, Vmax dt = 20 m; mean/peak source power 0.1 W / 10^-0.4 W
// (20 / 26 dBm), jamming 0.01 W / 10^-1.4 W (10 / 16 dBm).
Design MeanPowerLine(const Scenario& s) {
  return Design{StraightLine(s), Eigen::VectorXd::Constant(s.num_slots, 0.1),
                Eigen::VectorXd::Constant(s.num_slots, 0.01)};
}

TEST(Feasibility, TheStraightLineAtMeanPowersIsFeasible) {
  const Scenario s = MakeScenario({});
  const FeasibilityReport r = CheckFeasibility(s, MeanPowerLine(s));
  EXPECT_TRUE(r.Feasible()) << r.Summary();
  EXPECT_EQ(r.Summary(), "");
}

TEST(Feasibility, OneHundredWattsOfSourcePowerViolatesThePeakInItsSlot) {
  const Scenario s = MakeScenario({});
  Design d = MeanPowerLine(s);
  d.p_s_w[6] = 100.0;  // slot 7
  const FeasibilityReport r = CheckFeasibility(s, d);
  // Peak in slot 7, and the mean (199 * 0.1 + 100) / 200 = 0.5995 W above 0.1 W.
  ASSERT_EQ(r.violations.size(), 2u) << r.Summary();
  EXPECT_EQ(r.violations[0].constraint, "source power (3) peak");
  EXPECT_EQ(r.violations[0].slot, 7);
  EXPECT_EQ(r.violations[0].value, 100.0);
  EXPECT_NEAR(r.violations[0].limit, std::pow(10.0, -0.4), 1e-15);
  EXPECT_EQ(r.violations[1].constraint, "source power (3) mean");
  EXPECT_EQ(r.violations[1].slot, 0);
  EXPECT_NEAR(r.violations[1].value, 0.5995, 1e-12);
  EXPECT_NE(r.Summary().find("source power (3) peak in slot 7: 100 W > 0.398107"),
            std::string::npos)
      << r.Summary();
  EXPECT_NE(r.Summary().find("(2 violations in all)"), std::string::npos) << r.Summary();
}

TEST(Feasibility, AKilometreJumpViolatesMobilityOnBothItsSegments) {
  const Scenario s = MakeScenario({});
  Design d = MeanPowerLine(s);
  d.q_m(50, 0) += 10'000.0;  // position q[50]: segments 50 and 51 become sqrt(10000^2 + 8^2) m
  const FeasibilityReport r = CheckFeasibility(s, d);
  ASSERT_EQ(r.violations.size(), 2u) << r.Summary();
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(r.violations[k].constraint, "mobility (1), |q[n] - q[n-1]|");
    EXPECT_EQ(r.violations[k].slot, 50 + k);
    EXPECT_NEAR(r.violations[k].value, std::sqrt(1e8 + 64.0), 1e-6);
    EXPECT_EQ(r.violations[k].limit, 20.0);
    EXPECT_EQ(r.violations[k].units, "m");
  }
}

// A point 1e300 m away violates by about 1e300 m, not by inf: squaring its distance would
// overflow, and an infeasible design evaluated anyway records these values.
TEST(Feasibility, AFarOffPointViolatesByFiniteAmounts) {
  const Scenario s = MakeScenario({{"a_max_mps2", 2.0}});
  Design d = MeanPowerLine(s);
  d.q_m(50, 0) = 1e300;  // x = 50 m elsewhere: 1e300 - 50 rounds to 1e300
  const FeasibilityReport r = CheckFeasibility(s, d);
  ASSERT_FALSE(r.Feasible());
  int mobility = 0, acceleration = 0;
  for (const ConstraintViolation& v : r.violations) {
    EXPECT_TRUE(std::isfinite(v.value)) << v.Describe();
    if (v.constraint == "mobility (1), |q[n] - q[n-1]|") {
      ++mobility;
      EXPECT_EQ(v.value, 1e300) << v.Describe();  // |(1e300 - 50, 8)| m
    }
    // |q[51] - 2 q[50] + q[49]|: x = 50 - 2e300 + 50, y = 0.
    if (v.constraint.ends_with("at n = 50")) {
      ++acceleration;
      EXPECT_DOUBLE_EQ(v.value, 2e300) << v.Describe();
    }
  }
  EXPECT_EQ(mobility, 2) << r.Summary();
  EXPECT_EQ(acceleration, 1) << r.Summary();
}

TEST(Feasibility, AWrongEndPointIsNamedWithItsDistance) {
  const Scenario s = MakeScenario({});
  Design d = MeanPowerLine(s);
  d.q_m(s.num_slots, 1) += 3.0;  // qF moved 3 m; the last step becomes 11 m <= 20 m
  d.q_m(0, 0) -= 4.0;            // q0 moved 4 m; the first step becomes sqrt(16 + 64) m
  const FeasibilityReport r = CheckFeasibility(s, d);
  ASSERT_EQ(r.violations.size(), 2u) << r.Summary();
  EXPECT_EQ(r.violations[0].constraint, "initial point q[0] = q0 (2), distance from q0");
  EXPECT_NEAR(r.violations[0].value, 4.0, 1e-12);
  EXPECT_EQ(r.violations[1].constraint, "final point q[N] = qF (2), distance from qF");
  EXPECT_EQ(r.violations[1].slot, 200);
  EXPECT_NEAR(r.violations[1].value, 3.0, 1e-12);
}

TEST(Feasibility, MeanAndSignOfThePowersAreChecked) {
  const Scenario s = MakeScenario({});
  Design d = MeanPowerLine(s);
  // Every jamming slot at 0.02 W: below the peak 10^-1.4 = 0.0398 W, twice the mean 0.01 W.
  d.p_u_w.setConstant(0.02);
  d.p_s_w[3] = -0.01;  // slot 4
  const FeasibilityReport r = CheckFeasibility(s, d);
  ASSERT_EQ(r.violations.size(), 2u) << r.Summary();
  EXPECT_EQ(r.violations[0].constraint, "source power (3) non-negative");
  EXPECT_EQ(r.violations[0].slot, 4);
  EXPECT_EQ(r.violations[0].value, -0.01);
  EXPECT_NE(r.violations[0].Describe().find("-0.01 W < 0 W"), std::string::npos);
  EXPECT_EQ(r.violations[1].constraint, "jamming power (4) mean");
  EXPECT_NEAR(r.violations[1].value, 0.02, 1e-15);
  EXPECT_NEAR(r.violations[1].limit, 0.01, 1e-15);
}

TEST(Feasibility, ToleranceIsOnePartInTenToTheNine) {
  const Scenario s = MakeScenario({});
  Design d = MeanPowerLine(s);
  d.p_s_w.setConstant(0.05);  // so that the peak in slot 1 keeps the mean below 0.1 W
  const double peak_w = s.source_power_max_w;
  d.p_s_w[0] = peak_w * (1.0 + 5e-10);
  EXPECT_TRUE(CheckFeasibility(s, d).Feasible());
  d.p_s_w[0] = peak_w * (1.0 + 2e-9);
  EXPECT_FALSE(CheckFeasibility(s, d).Feasible());
  EXPECT_TRUE(CheckFeasibility(s, d, 1e-8).Feasible());
  // NaN is never feasible.
  d = MeanPowerLine(s);
  d.q_m(10, 1) = std::nan("");
  EXPECT_FALSE(CheckFeasibility(s, d).Feasible());
}

}  // namespace
}  // namespace uavsec
