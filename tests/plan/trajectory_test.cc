#include "uavsec/plan/trajectory.h"

#include <gtest/gtest.h>

#include <random>

#include "plan/ipopt_reference.h"
#include "uavsec/model/energy.h"
#include "uavsec/model/rates.h"
#include "uavsec/plan/planner.h"
#include "uavsec/plan/power.h"

namespace uavsec {
namespace {

// The true ratio the surrogate (20) bounds: sum_n [R_sec]^+ over sum_n P(v[n]), in bps/Hz per W.
double TrueRatio(const Scenario& s, const Trajectory& q, const Eigen::VectorXd& p_s,
                 const Eigen::VectorXd& p_u) {
  double num = 0.0, den = 0.0;
  for (int i = 0; i < s.num_slots; ++i) {
    num +=
        std::max(0.0, SecrecyRateBound(MakeSlotLink(s, q.row(i + 1).transpose(), p_s[i], p_u[i])));
    den += PropulsionPowerW(s.uav, (q.row(i + 1) - q.row(i)).norm() / s.slot_s);
  }
  return num / den;
}

// A random feasible trajectory near q: perturb, then restore mobility.
Trajectory Perturb(const Scenario& s, const Trajectory& q, double scale_m, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, scale_m);
  Trajectory x = q;
  for (int i = 1; i < s.num_slots; ++i) x(i, 0) += noise(rng), x(i, 1) += noise(rng);
  RestoreMobility(s, &x);
  return x;
}

struct Expansion {
  Scenario s;
  Trajectory q;
  Eigen::VectorXd p_s, p_u;
};

Expansion MakeExpansion(const Scenario& s) {
  Expansion e{s, MakeInitialTrajectory(s, InitialTrajectory::kLoiterAtSource), {}, {}};
  e.p_u = Eigen::VectorXd::Constant(s.num_slots, s.jam_power_avg_w);
  const SlotGains g = ComputeSlotGains(s, e.q);
  e.p_s = OptimizeSourcePower(s, g, e.p_u);
  return e;
}

TEST(InducedSlack, SolvesTheSlackEquationAndBoundsTheInducedFactor) {
  const Rotorcraft uav = MakeScenario({}).uav;
  const double v0 = uav.hover_induced_velocity_mps;
  for (double v_k : {0.5, 5.0, 10.0, 20.0, 40.0}) {
    const double s_k = InducedFactor(uav, v_k);
    EXPECT_NEAR(InducedSlack(s_k, v_k * v_k / (v0 * v0)), s_k, 1e-14);  // tight at expansion
    for (double v : {0.0, 3.0, 12.0, 30.0, 40.0}) {
      // (19): l <= v^2/v0^2 along the expansion direction, so s*(l) >= sqrt(induced factor(v)).
      const double l = (2.0 * v_k * v - v_k * v_k) / (v0 * v0);
      const double slack = InducedSlack(s_k, l);
      EXPECT_NEAR(1.0 / (slack * slack), 2 * s_k * slack - s_k * s_k + l, 1e-9 / (slack * slack));
      EXPECT_GE(slack, InducedFactor(uav, v) * (1 - 1e-13)) << v_k << " " << v;
    }
  }
}

// The surrogate ratio (20) is below the true ratio everywhere near q^k and equal at q^k.
TEST(TrajectorySurrogate, IsATightLowerBoundOfTheTrueRatio) {
  const Expansion e = MakeExpansion(MakeScenario({{"t_s", 80.0}}));
  const TrajectorySurrogate sur = MakeTrajectorySurrogate(e.s, e.q, e.p_s, e.p_u);
  const double at_k = sur.Numerator(e.q) / sur.Denominator(e.q);
  EXPECT_NEAR(at_k, TrueRatio(e.s, e.q, e.p_s, e.p_u), 1e-12 * at_k);
  std::mt19937 rng(11);
  for (double scale : {0.1, 1.0, 5.0, 20.0}) {
    for (int t = 0; t < 50; ++t) {
      const Trajectory q = Perturb(e.s, e.q, scale, rng);
      EXPECT_LE(sur.Numerator(q) / sur.Denominator(q),
                TrueRatio(e.s, q, e.p_s, e.p_u) * (1 + 1e-12));
    }
  }
}

TEST(RestoreMobility, ReturnsAFeasibleTrajectoryWithExactEndPoints) {
  const Scenario s = MakeScenario({{"t_s", 60.0}});
  std::mt19937 rng(5);
  for (int t = 0; t < 20; ++t) {
    Trajectory q = Perturb(s, StraightLine(s), 30.0, rng);
    const Design d{q, Eigen::VectorXd::Zero(s.num_slots), Eigen::VectorXd::Zero(s.num_slots)};
    EXPECT_EQ(FeasibilityViolation(s, d, 1e-12), "");
  }
}

// The Dinkelbach subproblem solved by Ceres (slacks eliminated, augmented Lagrangian) against
// Ipopt on the paper's own slack formulation: the same optimal value to 1e-6 of its scale.
void ExpectCeresMatchesIpopt(const Scenario& s) {
  const Expansion e = MakeExpansion(s);
  const TrajectorySurrogate sur = MakeTrajectorySurrogate(s, e.q, e.p_s, e.p_u);
  const double lambda = sur.Numerator(e.q) / sur.Denominator(e.q);
  const Trajectory q_ceres = SolveDinkelbachSubproblem(sur, lambda, e.q, TrajectoryOptions{});
  Trajectory q_ipopt;
  const double ipopt_objective = testing::SolveDinkelbachWithIpopt(sur, lambda, e.q, &q_ipopt);
  const double ceres_objective = lambda * sur.Denominator(q_ceres) - sur.Numerator(q_ceres);
  const double ipopt_eliminated = lambda * sur.Denominator(q_ipopt) - sur.Numerator(q_ipopt);
  const double scale = lambda * sur.Denominator(q_ceres);
  EXPECT_NEAR(ceres_objective, ipopt_objective, 1e-6 * scale);
  EXPECT_NEAR(ipopt_eliminated, ipopt_objective, 1e-6 * scale);  // slack elimination is exact
  // Dinkelbach: the subproblem's optimum is <= its value at q^k, where it is 0.
  EXPECT_LE(ceres_objective, 1e-9 * scale);
  const Design d{q_ceres, e.p_s, e.p_u};
  EXPECT_EQ(FeasibilityViolation(s, d), "");
}

TEST(DinkelbachSubproblem, CeresMatchesIpoptOnASmallCase) {
  // N = 40: a 400 m flight in 20 s around S.
  ExpectCeresMatchesIpopt(MakeScenario(
      {{"q0_x_m", 50.0}, {"q0_y_m", -200.0}, {"qf_x_m", 50.0}, {"qf_y_m", 200.0}, {"t_s", 20.0}}));
}

TEST(DinkelbachSubproblem, CeresMatchesIpoptOnThePaperCase) {
  ExpectCeresMatchesIpopt(MakeScenario({{"t_s", 160.0}}));
}

// With E anywhere in a disc of 50 m: the worst-case surrogate (its slack m majorized per slot).
TEST(DinkelbachSubproblem, CeresMatchesIpoptForTheWorstCaseOverEsDisc) {
  ExpectCeresMatchesIpopt(MakeScenario({{"q0_x_m", 50.0},
                                        {"q0_y_m", -200.0},
                                        {"qf_x_m", 50.0},
                                        {"qf_y_m", 200.0},
                                        {"t_s", 20.0},
                                        {"eve_radius_m", 50.0}}));
  ExpectCeresMatchesIpopt(MakeScenario({{"t_s", 160.0}, {"eve_radius_m", 100.0}}));
}

TEST(DinkelbachSubproblem, CeresMatchesIpoptWhenMobilityIsActive) {
  // T = 44 s leaves 10% slack over the minimum time: most segments fly at Vmax.
  ExpectCeresMatchesIpopt(MakeScenario({{"t_s", 44.0}}));
}

}  // namespace
}  // namespace uavsec
