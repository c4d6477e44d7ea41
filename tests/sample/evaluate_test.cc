#include "uavsec/sample/evaluate.h"

#include <gtest/gtest.h>

#include <utility>

#include "uavsec/model/rates.h"
#include "uavsec/plan/planner.h"

namespace uavsec {
namespace {

// A design that parks the UAV at `q` for every slot with constant powers (hand-made designs
// are valid input: the evaluator does not care whether a plan is optimal or even feasible).
Design Parked(const Scenario& s, const Eigen::Vector2d& q, double p_s, double p_u) {
  Design d{Trajectory(s.num_slots + 1, 2), Eigen::VectorXd::Constant(s.num_slots, p_s),
           Eigen::VectorXd::Constant(s.num_slots, p_u)};
  for (int i = 0; i <= s.num_slots; ++i) d.q_m.row(i) = q.transpose();
  return d;
}

struct Case {
  double lil_dbm, p_s_dbm, p_u_dbm;
  Eigen::Vector2d q, eve;
};

// Weak to strong RSI, near-zero to peak powers, E near and far: every slot's Monte Carlo mean
// is within 4 standard errors of the closed form (exponential integral) and respects the bounds.
TEST(Evaluate, MonteCarloAgreesWithTheClosedFormsOnAGridOfSlots) {
  std::vector<Case> cases;
  for (double lil : {-100.0, -80.0, -70.0, -50.0}) {
    for (double ps : {-20.0, 20.0, 26.0}) {
      for (double pu : {-30.0, 10.0, 16.0}) {
        for (const Eigen::Vector2d& eve :
             {Eigen::Vector2d(200, 0), Eigen::Vector2d(20, 5), Eigen::Vector2d(3000, 0)}) {
          cases.push_back({lil, ps, pu, Eigen::Vector2d(80, 30), eve});
        }
      }
    }
  }
  int checked = 0;
  std::uint64_t seed = 1000;
  for (const Case& c : cases) {
    const Scenario s = MakeScenario({{"t_s", 40.0},
                                     {"sigma_rsi2_dbm", c.lil_dbm},
                                     {"p_s_max_dbm", 30.0},
                                     {"p_u_max_dbm", 30.0},
                                     {"eve_x_m", c.eve.x()},
                                     {"eve_y_m", c.eve.y()}});
    const Design d = Parked(s, c.q, DbmToWatts(c.p_s_dbm), DbmToWatts(c.p_u_dbm));
    EvaluationOptions o;
    o.samples_per_slot = 40'000;
    o.seed = ++seed;
    o.flights = 0;
    o.threads = 2;
    const Evaluation ev = Evaluate(s, d, o);
    for (int i = 0; i < s.num_slots; i += 20) {
      EXPECT_NEAR(ev.rate_u_mc[i], ev.rate_u_exact[i],
                  4 * ev.rate_u_stderr[i] + 1e-12 * ev.rate_u_exact[i])
          << "LIL " << c.lil_dbm << " pS " << c.p_s_dbm << " pU " << c.p_u_dbm;
      EXPECT_NEAR(ev.rate_e_mc[i], ev.rate_e_exact[i],
                  4 * ev.rate_e_stderr[i] + 1e-12 * ev.rate_e_exact[i]);
      // Jensen: exact and Monte Carlo respect both bounds.
      EXPECT_GE(ev.rate_u_exact[i], ev.rate_u_bound[i] * (1 - 1e-13));
      EXPECT_LE(ev.rate_e_exact[i], ev.rate_e_bound[i] * (1 + 1e-13));
      EXPECT_GT(ev.z_u[i], kViolationZ);
      EXPECT_GT(ev.z_e[i], kViolationZ);
      ++checked;
    }
    EXPECT_TRUE(ev.bound_holds);
  }
  EXPECT_GT(checked, 400);
}

// Standard errors are honest: over many independent seeds the z of (MC - exact) has unit spread.
TEST(Evaluate, StandardErrorsHaveUnitSpreadOverSeeds) {
  const Scenario s = MakeScenario({{"t_s", 40.0}});
  const Design d = Parked(s, {60, 20}, s.source_power_avg_w, s.jam_power_avg_w);
  double sum_sq_u = 0, sum_sq_e = 0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    EvaluationOptions o;
    o.samples_per_slot = 20'000;
    o.seed = seed;
    o.flights = 0;
    const Evaluation ev = Evaluate(s, d, o);
    for (int i = 0; i < s.num_slots; ++i) {
      sum_sq_u += std::pow((ev.rate_u_mc[i] - ev.rate_u_exact[i]) / ev.rate_u_stderr[i], 2);
      sum_sq_e += std::pow((ev.rate_e_mc[i] - ev.rate_e_exact[i]) / ev.rate_e_stderr[i], 2);
      ++n;
    }
  }
  // 800 z^2 values: their mean is 1 +- 0.05 (chi-square with 800 degrees of freedom / 800).
  EXPECT_NEAR(sum_sq_u / n, 1.0, 0.2);
  EXPECT_NEAR(sum_sq_e / n, 1.0, 0.2);
}

TEST(Evaluate, DeterministicSlotsAreExactAndDoNotFlagTheBound) {
  // pU = 0: no RSI, R_U is deterministic; pS = 0: every rate is 0.
  const Scenario s = MakeScenario({{"t_s", 40.0}});
  for (const Design& d :
       {Parked(s, {0, 0}, s.source_power_avg_w, 0.0), Parked(s, {0, 0}, 0.0, 0.0)}) {
    EvaluationOptions o;
    o.samples_per_slot = 4096;
    o.flights = 0;
    const Evaluation ev = Evaluate(s, d, o);
    EXPECT_TRUE(ev.bound_holds) << ev.min_z_u << " " << ev.min_z_e;
    EXPECT_NEAR(ev.rate_u_mc[0], ev.rate_u_bound[0], 1e-12 * std::max(1.0, ev.rate_u_bound[0]));
  }
}

// A planned design (P/BET, T = 60 s) shared by the tests that only need some real design; planned
// once.
const std::pair<Scenario, Design>& PlannedAt60s() {
  static const std::pair<Scenario, Design> planned = [] {
    const Scenario s = MakeScenario({{"t_s", 60.0}});
    return std::pair<Scenario, Design>{s, Plan(s, Algorithm::kPowerBestEffort).design};
  }();
  return planned;
}

TEST(Evaluate, ThreadCountDoesNotChangeAnyNumber) {
  const auto& [s, d] = PlannedAt60s();
  EvaluationOptions one, two;
  one.samples_per_slot = two.samples_per_slot = 100'000;
  one.threads = 1;
  two.threads = 2;
  const Evaluation a = Evaluate(s, d, one), b = Evaluate(s, d, two);
  EXPECT_EQ(a.rate_u_mc, b.rate_u_mc);
  EXPECT_EQ(a.rate_e_stderr, b.rate_e_stderr);
  EXPECT_EQ(a.secrecy_instant_mc, b.secrecy_instant_mc);
  EXPECT_EQ(a.flight_bits, b.flight_bits);
  EXPECT_EQ(a.ee_ergodic_bits_per_j, b.ee_ergodic_bits_per_j);
}

TEST(Evaluate, SeedsGiveDifferentButConsistentResults) {
  const auto& [s, d] = PlannedAt60s();
  EvaluationOptions o;
  o.samples_per_slot = 50'000;
  o.flights = 1000;
  const Evaluation a = Evaluate(s, d, o), again = Evaluate(s, d, o);
  EXPECT_EQ(a.rate_u_mc, again.rate_u_mc);
  EXPECT_EQ(a.flight_bits, again.flight_bits);
  o.seed = 2;
  const Evaluation b = Evaluate(s, d, o);
  EXPECT_NE(a.rate_u_mc, b.rate_u_mc);
  const double diff = a.ee_ergodic_bits_per_j - b.ee_ergodic_bits_per_j;
  EXPECT_LT(std::abs(diff), 4 * std::hypot(a.ee_ergodic_stderr, b.ee_ergodic_stderr));
  EXPECT_NE(diff, 0.0);
}

// Common random numbers: slots with the same index, seed and stream see the same draws, so two
// designs that differ in one slot agree bit for bit everywhere else.
TEST(Evaluate, CommonRandomNumbersAcrossDesigns) {
  const Scenario s = MakeScenario({{"t_s", 40.0}});
  Design a = Parked(s, {30, 10}, s.source_power_avg_w, s.jam_power_avg_w);
  Design b = a;
  b.p_u_w[5] *= 0.5;
  EvaluationOptions o;
  o.samples_per_slot = 8192;
  o.flights = 0;
  const Evaluation ea = Evaluate(s, a, o), eb = Evaluate(s, b, o);
  for (int i = 0; i < s.num_slots; ++i) {
    if (i == 5) {
      EXPECT_NE(ea.rate_u_mc[i], eb.rate_u_mc[i]);
    } else {
      EXPECT_EQ(ea.rate_u_mc[i], eb.rate_u_mc[i]) << i;
    }
  }
  // Another stream is another realization.
  o.stream = 7;
  EXPECT_NE(Evaluate(s, a, o).rate_u_mc[0], ea.rate_u_mc[0]);
}

TEST(Evaluate, PrecisionTargetIsReachedDeterministically) {
  const Scenario s = MakeScenario({{"t_s", 40.0}});
  const Design d = Parked(s, {40, 0}, s.source_power_avg_w, s.jam_power_avg_w);
  EvaluationOptions o;
  o.rel_stderr = 1e-3;
  o.flights = 0;
  o.threads = 2;
  const Evaluation ev = Evaluate(s, d, o);
  for (int i = 0; i < s.num_slots; ++i) {
    EXPECT_LE(ev.rate_u_stderr[i], 1e-3 * ev.rate_u_mc[i]);
    EXPECT_LE(ev.rate_e_stderr[i], 1e-3 * ev.rate_e_mc[i]);
  }
  o.threads = 1;
  EXPECT_EQ(Evaluate(s, d, o).samples, ev.samples);
  // The cap stops a target that cannot be met.
  o.rel_stderr = 1e-9;
  o.max_samples_per_slot = 3 * 64 * kBatchSamples;
  EXPECT_EQ(Evaluate(s, d, o).samples.maxCoeff(), static_cast<double>(o.max_samples_per_slot));
}

TEST(Evaluate, FloatKernelAgreesWithDoubleWithinErrors) {
  const auto& [s, d] = PlannedAt60s();
  EvaluationOptions o;
  o.samples_per_slot = 200'000;
  o.flights = 0;
  const Evaluation dbl = Evaluate(s, d, o);
  o.precision = Precision::kFloat;
  const Evaluation flt = Evaluate(s, d, o);
  // Same draws, so the two differ only by float rounding: far below the standard error.
  for (int i = 0; i < s.num_slots; ++i) {
    EXPECT_NEAR(flt.rate_u_mc[i], dbl.rate_u_mc[i], 0.1 * dbl.rate_u_stderr[i] + 1e-6);
    EXPECT_NEAR(flt.rate_e_mc[i], dbl.rate_e_mc[i], 0.1 * dbl.rate_e_stderr[i] + 1e-6);
  }
  EXPECT_NEAR(flt.ee_ergodic_bits_per_j, dbl.ee_ergodic_bits_per_j, dbl.ee_ergodic_stderr);
}

TEST(Evaluate, DesignLevelEstimatesAreConsistent) {
  const Scenario s = MakeScenario({{"t_s", 80.0}});
  const Design d = Plan(s, Algorithm::kNoPowerControl).design;
  EvaluationOptions o;
  o.samples_per_slot = 200'000;
  o.flights = 5000;
  o.threads = 2;
  const Evaluation ev = Evaluate(s, d, o);
  EXPECT_NEAR(ev.ee_ergodic_bits_per_j, ev.ee_exact_bits_per_j, 4 * ev.ee_ergodic_stderr);
  EXPECT_GE(ev.ee_ergodic_bits_per_j, ev.ee_bound_bits_per_j);  // the bound is a lower bound
  // Jensen on [.]^+: E[R_U - R_E]^+ >= [E R_U - E R_E]^+ slot by slot.
  EXPECT_GE(ev.ee_instant_bits_per_j, ev.ee_ergodic_bits_per_j - 4 * ev.ee_instant_stderr);
  // Flights: their mean estimates B dt sum E[.]^+ (from the first 5000 samples of each slot).
  const double expected = ev.ee_instant_bits_per_j * ComputeMetrics(s, d).energy_j_total;
  EXPECT_NEAR(ev.flight_bits_mean, expected, 4 * ev.flight_bits_sd / std::sqrt(5000.0));
  EXPECT_LE(ev.flight_bits_q01, ev.flight_bits_q05);
  EXPECT_LE(ev.flight_bits_q05, ev.flight_bits_q50);
}

TEST(Evaluate, RejectsInvalidOptions) {
  const Scenario s = MakeScenario({{"t_s", 40.0}});
  const Design d = Parked(s, {0, 0}, 0.1, 0.01);
  EvaluationOptions o;
  o.samples_per_slot = 0;
  EXPECT_THROW(Evaluate(s, d, o), std::exception);
  o.samples_per_slot = 100;
  o.threads = 0;
  EXPECT_THROW(Evaluate(s, d, o), std::exception);
}

}  // namespace
}  // namespace uavsec
