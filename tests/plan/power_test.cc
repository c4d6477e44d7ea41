#include "uavsec/plan/power.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "uavsec/plan/jamming_allocation.h"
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

// The jamming block's allocation at a trial multiplier, four slots at a time (AVX2) and one at a
// time: the same bits for every slot, over slots drawn across the paper's range and beyond, with
// the multipliers that put slots at 0, at p_max and in between (the edges included).
TEST(JammingAllocation, VectorizedGivesTheBitsOfOneSlotAtATime) {
  if (!JammingAllocationVectorizes()) GTEST_SKIP() << "this CPU has no AVX2";
  std::mt19937_64 rng(20261217);
  auto log_uniform = [&](double lo, double hi) {
    return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
  };
  const double p_max = 4.0;
  int interior = 0, at_zero = 0, at_max = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 37;  // remainders of 4 too
    std::vector<JammingSlot> slots;
    std::vector<JammingStep> steps;
    for (int i = 0; i < n; ++i) {
      JammingSlot j{log_uniform(1e-2, 1e6), log_uniform(1e-3, 1e4), log_uniform(1e-6, 1e2),
                    log_uniform(1e-4, 1e5)};
      // Flat slopes (strong noise, weak links): both edge tests of the solver hold at once.
      if (trial % 5 == 4 && i % 2 == 0) j = {1e-20, 0.0, log_uniform(1e-30, 1e-20), 1e-20};
      slots.push_back(j);
      steps.push_back(MakeJammingStep(j, trial % 3 == 0 ? 0.0 : log_uniform(1e-4, p_max), p_max));
    }
    for (const double lambda :
         {0.0, log_uniform(1e-6, 1e-2), log_uniform(1e-2, 1e2), log_uniform(1e2, 1e6),
          steps[0].slope_zero - steps[0].tangents, steps[0].slope_max - steps[0].tangents}) {
      std::vector<double> vectorized(n), scalar(n);
      AllocateJamming(slots, steps, lambda, p_max, true, vectorized.data());
      AllocateJamming(slots, steps, lambda, p_max, false, scalar.data());
      for (int i = 0; i < n; ++i) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(vectorized[i]),
                  std::bit_cast<std::uint64_t>(scalar[i]))
            << "trial " << trial << " slot " << i << " lambda " << lambda << ": " << vectorized[i]
            << " vs " << scalar[i];
        if (scalar[i] == 0.0) {
          ++at_zero;
        } else if (scalar[i] == p_max) {
          ++at_max;
        } else {
          ++interior;
        }
      }
    }
  }
  // Every branch of the solver was exercised, Newton's loop most.
  EXPECT_GT(at_zero, 100);
  EXPECT_GT(at_max, 100);
  EXPECT_GT(interior, 1000);
}

}  // namespace
}  // namespace uavsec
