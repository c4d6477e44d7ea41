#include "uavsec/plan/power.h"

#include <gtest/gtest.h>

#include <random>

#include "uavsec/plan/planner.h"

namespace uavsec {
namespace {

// Objective of (10): sum_n log2(1 + a_n p) - log2(1 + b_n p), from the rate functions.
double SourceObjective(const Scenario& s, const SlotGains& g, const Eigen::VectorXd& p_s,
                       const Eigen::VectorXd& p_u) {
  return SignedSecrecySum(s, g, p_s, p_u);
}

class PowerTest : public ::testing::Test {
 protected:
  Scenario s = MakeScenario({{"t_s", 60.0}});
  Trajectory q = MakeInitialTrajectory(s, InitialTrajectory::kLoiterAtSource);
  SlotGains gains = ComputeSlotGains(s, q);
  Eigen::VectorXd p_u = Eigen::VectorXd::Constant(s.num_slots, s.jam_power_avg_w);
};

TEST_F(PowerTest, SourcePowerIsFeasibleAndBindsTheMeanConstraint) {
  const Eigen::VectorXd p = OptimizeSourcePower(s, gains, p_u);
  EXPECT_GE(p.minCoeff(), 0.0);
  EXPECT_LE(p.maxCoeff(), s.source_power_max_w);
  EXPECT_LE(p.mean(), s.source_power_avg_w * (1 + 1e-12));
  // The objective increases in every power, so the mean budget is spent (up to the search).
  EXPECT_GT(p.mean(), s.source_power_avg_w * (1 - 1e-9));
}

// Independent optimality check of the closed form: the problem is concave and separable but for
// the budget, so no transfer of power between two slots may increase the objective.
TEST_F(PowerTest, NoPairwiseTransferImprovesTheSourcePower) {
  const Eigen::VectorXd p = OptimizeSourcePower(s, gains, p_u);
  const double best = SourceObjective(s, gains, p, p_u);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> slot(0, s.num_slots - 1);
  int tried = 0;
  for (int t = 0; t < 3000; ++t) {
    const int i = slot(rng), j = slot(rng);
    for (double delta : {1e-3, 1e-5}) {
      Eigen::VectorXd x = p;
      const double move = std::min(delta, std::min(x[i], s.source_power_max_w - x[j]));
      if (i == j || move <= 0.0) continue;
      x[i] -= move;
      x[j] += move;
      EXPECT_LE(SourceObjective(s, gains, x, p_u), best + 1e-9) << i << " -> " << j;
      ++tried;
    }
  }
  EXPECT_GT(tried, 1000);
}

TEST_F(PowerTest, SourcePowerIsZeroWhereEveHearsBetter) {
  // With E at 10 m from S and kappa = 2, E's S-E gain beats the UAV's LoS gain everywhere.
  const Scenario close = MakeScenario({{"t_s", 60.0}, {"eve_x_m", 10.0}});
  const SlotGains g = ComputeSlotGains(close, q);
  const Eigen::VectorXd p = OptimizeSourcePower(close, g, Eigen::VectorXd::Zero(close.num_slots));
  EXPECT_EQ(p.maxCoeff(), 0.0);
}

// (12)-(13): the surrogate is a lower bound of the slot rate and touches it at the expansion point.
TEST_F(PowerTest, JammingSurrogateIsATightLowerBound) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int t = 0; t < 2000; ++t) {
    const int i = static_cast<int>(unit(rng) * s.num_slots);
    const JammingSlot j =
        MakeJammingSlot(s, gains.source_uav[i], gains.uav_eve[i], unit(rng) * s.source_power_max_w);
    const double pk = unit(rng) * s.jam_power_max_w, p = unit(rng) * s.jam_power_max_w;
    EXPECT_LE(j.Surrogate(p, pk), j.Rate(p) + 1e-12);
    EXPECT_NEAR(j.Surrogate(pk, pk), j.Rate(pk), 1e-12);
  }
}

TEST_F(PowerTest, JammingScaIsFeasibleAndNeverWorseThanItsStarts) {
  const Eigen::VectorXd p_s = OptimizeSourcePower(s, gains, p_u);
  JammingSummary summary;
  const Eigen::VectorXd p = OptimizeJammingPower(s, gains, p_s, p_u, &summary);
  EXPECT_GE(p.minCoeff(), 0.0);
  EXPECT_LE(p.maxCoeff(), s.jam_power_max_w);
  EXPECT_LE(p.mean(), s.jam_power_avg_w * (1 + 1e-12));
  const double value = SignedSecrecySum(s, gains, p_s, p);
  EXPECT_GE(value, SignedSecrecySum(s, gains, p_s, p_u));
  EXPECT_GE(value, SignedSecrecySum(s, gains, p_s, Eigen::VectorXd::Zero(s.num_slots)));
  // Majorization-minimization: every SCA iteration raises the objective (or ties it).
  ASSERT_GT(summary.objective_history.size(), 2u);
  for (size_t k = 1; k < summary.objective_history.size(); ++k) {
    EXPECT_GE(summary.objective_history[k], summary.objective_history[k - 1]) << "iteration " << k;
  }
  EXPECT_DOUBLE_EQ(summary.objective_history.back(), value);
}

// A slot's jamming optimum is checked against a dense grid search of the same 1-D problem with
// the budget removed (one slot with all the budget): the SCA must reach the grid's best to 1e-6.
TEST_F(PowerTest, JammingScaMatchesGridSearchOnOneSlot) {
  const Scenario one = MakeScenario({{"t_s", 40.0}, {"q0_x_m", 0.0}, {"qf_x_m", 0.0}});
  Trajectory line = StraightLine(one);
  const SlotGains g = ComputeSlotGains(one, line);
  for (int i : {0, 20, 40, 60, 79}) {
    const JammingSlot j =
        MakeJammingSlot(one, g.source_uav[i], g.uav_eve[i], one.source_power_avg_w);
    double grid_best = -1e300;
    for (int k = 0; k <= 100000; ++k)
      grid_best = std::max(grid_best, j.Rate(k * one.jam_power_max_w / 1e5));
    // Budget N * mean >= peak for a single active slot: emulate with all other slots silent.
    Eigen::VectorXd p_s = Eigen::VectorXd::Zero(one.num_slots);
    p_s[i] = one.source_power_avg_w;
    const Eigen::VectorXd p =
        OptimizeJammingPower(one, g, p_s, Eigen::VectorXd::Zero(one.num_slots));
    EXPECT_NEAR(j.Rate(p[i]), grid_best, 1e-6) << "slot " << i;
  }
}

}  // namespace
}  // namespace uavsec
