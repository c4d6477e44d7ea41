#include "uavsec/plan/exact.h"

#include <gtest/gtest.h>

#include <boost/math/special_functions/expint.hpp>
#include <boost/multiprecision/cpp_bin_float.hpp>
#include <random>

#include "uavsec/model/expint.h"
#include "uavsec/model/rates.h"
#include "uavsec/plan/exact_rates.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {
namespace {

using Big = boost::multiprecision::cpp_bin_float_50;

// Independent 50-digit reference for e^x E1(x): Boost.Math's E1 for x < 100, beyond it 100 terms of
// the asymptotic series (the 100th is below 100!/100^100 = 1e-42 relative).
Big ScaledExpint1Big(const Big& x) {
  if (x < 100) return exp(x) * boost::math::expint(1, x);
  Big term = 1 / x, sum = 0;
  for (int k = 0; k < 100; ++k) {  // stops well before the smallest term, near k = x
    sum += term;
    term *= -(k + 1) / x;
  }
  return sum;
}

// The exact rates in 50 digits from the slot's link, so that finite differences resolve changes
// far below double rounding (tiny pU at weak RSI changes R_U by 1e-25 of its value).
Big ExactRateBig(const Scenario& s, const Eigen::Vector2d& q, const Big& ps, const Big& pu,
                 bool uav) {
  const Big h2 = Big(s.altitude_m) * s.altitude_m;
  const Big h_su = Big(s.rho0) / (h2 + q.squaredNorm()),
            h_ue = Big(s.rho0) / (h2 + (q - s.eve_m).squaredNorm());
  const Big c = s.noise_w, b = pu * s.rsi_gain_w, a = ps * h_su;
  const Big ln2 = log(Big(2));
  if (uav) return (log1p(a / c) + ScaledExpint1Big((a + c) / b) - ScaledExpint1Big(c / b)) / ln2;
  const Big t = ps * s.SourceEveGain() / (pu * h_ue + c);
  return ScaledExpint1Big(1 / t) / ln2;
}

// Central difference in 50 digits with a relative step of 1e-15: truncation ~1e-30 relative.
template <typename F>
double Numeric(F f, double x) {
  const Big h = Big(x) * Big("1e-15");
  return static_cast<double>((f(Big(x) + h) - f(Big(x) - h)) / (2 * h));
}

double ExactRate(const Scenario& s, const Eigen::Vector2d& q, double ps, double pu, bool uav) {
  const SlotLink l = MakeSlotLink(s, q, ps, pu);
  return uav ? RateUavExact(l) : RateEveExact(l);
}

// The closed-form derivatives against finite differences over the reachable range: LIL from
// -130 to -40 dBm, powers from 1e-9 W to the peaks, near and far from S and E. The e^x E1(x)
// arguments c/b and (a+c)/b then span about 1e-3 to 1e13.
TEST(ExactRateDerivatives, MatchFiniteDifferences) {
  int checked = 0;
  for (double lil : {-130.0, -100.0, -80.0, -70.0, -40.0}) {
    const Scenario s = MakeScenario({{"sigma_rsi2_dbm", lil}});
    for (const Eigen::Vector2d& q :
         {Eigen::Vector2d(0, 0), Eigen::Vector2d(150, 20), Eigen::Vector2d(900, -700)}) {
      for (double ps : {1e-9, 1e-4, 0.1, 0.398}) {
        for (double pu : {1e-9, 1e-4, 0.01, 0.0398}) {
          const ExactRateSlopes d = ExactRateDerivatives(s, q, ps, pu);
          const std::pair<double, double> pairs[] = {
              {d.du_dps,
               Numeric([&](const Big& x) { return ExactRateBig(s, q, x, pu, true); }, ps)},
              {d.de_dps,
               Numeric([&](const Big& x) { return ExactRateBig(s, q, x, pu, false); }, ps)},
              {d.du_dpu,
               Numeric([&](const Big& x) { return ExactRateBig(s, q, ps, x, true); }, pu)},
              {d.de_dpu,
               Numeric([&](const Big& x) { return ExactRateBig(s, q, ps, x, false); }, pu)}};
          for (const auto& [analytic, numeric] : pairs) {
            EXPECT_NEAR(analytic, numeric, 1e-6 * std::abs(numeric) + 1e-12)
                << "LIL " << lil << " q " << q.transpose() << " pS " << ps << " pU " << pu;
            ++checked;
          }
        }
      }
    }
  }
  EXPECT_GE(checked, 960);
}

TEST(ExactRateDerivatives, LimitsAtZeroPower) {
  const Scenario s = MakeScenario({});
  const Eigen::Vector2d q(30, 40);
  // pU = 0: the UAV rate is log2(1 + pS hSU / sigma^2); pS = 0: E's slope is its mean SNR / ln 2.
  const ExactRateSlopes d = ExactRateDerivatives(s, q, 0.1, 0.0);
  EXPECT_NEAR(d.du_dpu,
              Numeric([&](const Big& x) { return ExactRateBig(s, q, 0.1, x, true); }, 1e-12),
              1e-6 * std::abs(d.du_dpu));
  const ExactRateSlopes z = ExactRateDerivatives(s, q, 0.0, 0.01);
  EXPECT_NEAR(z.de_dps,
              Numeric([&](const Big& x) { return ExactRateBig(s, q, x, 0.01, false); }, 1e-15),
              1e-6 * z.de_dps);
  EXPECT_GT(ExactRate(s, q, 0.1, 0.01, true), 0.0);
}

// d/dx e^x E1(x) in Jets and the exact slot rate's gradient in q, against finite differences.
TEST(ExactRatesInJets, GradientInPositionMatchesFiniteDifferences) {
  using Jet = ceres::Jet<double, 2>;
  for (double lil : {-100.0, -80.0, -60.0}) {
    const Scenario s = MakeScenario({{"sigma_rsi2_dbm", lil}});
    for (const Eigen::Vector2d& q :
         {Eigen::Vector2d(10, 5), Eigen::Vector2d(180, -30), Eigen::Vector2d(-600, 700)}) {
      const Jet jq[2] = {Jet(q.x(), 0), Jet(q.y(), 1)};
      const Jet rate = ExactSecrecyRateAt(s, 0.1, 0.01, jq);
      const double value = ExactSecrecyRateAt(s, 0.1, 0.01, q.data());
      EXPECT_DOUBLE_EQ(rate.a, value);
      for (int k = 0; k < 2; ++k) {
        const double h = 1e-4 * std::max(1.0, std::abs(q[k]));
        Eigen::Vector2d up = q, down = q;
        up[k] += h, down[k] -= h;
        const double fd = (ExactSecrecyRateAt(s, 0.1, 0.01, up.data()) -
                           ExactSecrecyRateAt(s, 0.1, 0.01, down.data())) /
                          (2 * h);
        EXPECT_NEAR(rate.v[k], fd, 1e-6 * std::abs(fd) + 1e-12)
            << lil << " " << q.transpose() << " " << k;
      }
    }
  }
}

// Each slot's penalized problem max f(p) - lambda p is solved globally, also where f is not
// concave: f(p) = sin(3p) + p/2 on [0, 4] has two interior local maxima and a bound maximum.
TEST(MaximizeSeparable, SolvesEachPenalizedSlotProblemGlobally) {
  auto f = [](double p) { return std::sin(3 * p) + 0.5 * p; };
  auto df = [](double p) { return 3 * std::cos(3 * p) + 0.5; };
  for (double lambda = 0.0; lambda <= 4.0; lambda += 0.05) {
    const double p = internal::MaximizePenalizedSlot(f, df, 4.0, lambda);
    double brute = -1e300;
    for (int i = 0; i <= 400000; ++i)
      brute = std::max(brute, f(4.0 * i / 400000) - lambda * 4.0 * i / 400000);
    EXPECT_GE(f(p) - lambda * p, brute - 1e-9) << "lambda " << lambda;
  }
}

// With a shared budget the one-multiplier method may leave a duality gap on non-concave slots;
// for many distinct slots it is at most about one slot's non-concavity (Shapley-Folkman). The
// Lagrangian dual D(lambda) = sum_n max_p [f_n(p) - lambda p] + lambda budget bounds the optimum.
TEST(MaximizeSeparable, ManyNonConcaveSlotsEndWithinOneSlotOfTheDualBound) {
  const int n = 200;
  auto f = [](int i, double p) { return std::sin(3 * p + 0.1 * i) + 0.5 * p; };
  auto df = [](int i, double p) { return 3 * std::cos(3 * p + 0.1 * i) + 0.5; };
  for (double budget : {100.0, 300.0, 500.0}) {
    const Eigen::VectorXd p = MaximizeSeparable(n, 4.0, budget, Eigen::VectorXd::Zero(n), f, df);
    EXPECT_LE(p.sum(), budget * (1 + 1e-12));
    double primal = 0.0;
    for (int i = 0; i < n; ++i) primal += f(i, p[i]);
    double dual = 1e300;
    for (double lambda = 0.0; lambda <= 4.0; lambda += 0.02) {
      double d = lambda * budget;
      for (int i = 0; i < n; ++i) {
        double best = -1e300;
        for (int k = 0; k <= 1000; ++k)
          best = std::max(best, f(i, 4.0 * k / 1000) - lambda * 4.0 * k / 1000);
        d += best;
      }
      dual = std::min(dual, d);
    }
    EXPECT_LE(primal, dual + 1e-6);
    EXPECT_GE(primal, dual - 3.0) << "budget " << budget << ": gap beyond one slot's range";
  }
}

TEST(MaximizeSeparable, NeverReturnsSomethingWorseThanTheCurrentPoint) {
  auto f = [](double p) { return -std::pow(p - 1.0, 2); };  // best at p = 1, budget forces 0.5
  const Eigen::VectorXd current = Eigen::VectorXd::Constant(3, 0.5);
  const Eigen::VectorXd p = MaximizeSeparable(
      3, 2.0, 1.5, current, [&](int, double x) { return f(x); },
      [&](int, double x) { return -2 * (x - 1.0); });
  EXPECT_GE(f(p[0]) + f(p[1]) + f(p[2]), 3 * f(0.5) - 1e-12);
  EXPECT_LE(p.sum(), 1.5 * (1 + 1e-12));
}

class ExactPlanner : public ::testing::TestWithParam<std::pair<double, double>> {};

// P&T-exact is never worse than P&T on the true EE; Monte Carlo with common random numbers
// confirms the paired difference is >= 0 within its 95% CI; the design is feasible and its
// exact objective never decreases over iterations.
TEST_P(ExactPlanner, BeatsPowerAndTrajectoryOnTheTrueEnergyEfficiency) {
  const auto [t, lil] = GetParam();
  const Scenario s = MakeScenario({{"t_s", t}, {"sigma_rsi2_dbm", lil}});
  PlannerOptions o;
  o.threads = 2;
  const PlanResult pt = Plan(s, Algorithm::kPowerAndTrajectory, o);
  const PlanResult ex = Plan(s, Algorithm::kPowerAndTrajectoryExact, o);
  const double ee_pt = ComputeMetrics(s, pt.design).ee_exact_bits_per_j;
  const double ee_ex = ComputeMetrics(s, ex.design).ee_exact_bits_per_j;
  EXPECT_GE(ee_ex, ee_pt);
  EXPECT_EQ(FeasibilityViolation(s, ex.design), "");
  const auto& h = ex.summary.ee_history_bits_per_j;
  EXPECT_DOUBLE_EQ(h.front(), ee_pt);  // it starts from the P&T design
  for (size_t i = 1; i < h.size(); ++i) EXPECT_GE(h[i], h[i - 1]) << i;
  EvaluationOptions eo;
  eo.samples_per_slot = 4 * kEvaluationChunkSamples;
  eo.threads = 2;
  eo.flights = 0;
  const Evaluation a = Evaluate(s, ex.design, eo), b = Evaluate(s, pt.design, eo);
  const Eigen::VectorXd d = a.ee_batch_bits_per_j - b.ee_batch_bits_per_j;
  const double k = static_cast<double>(d.size());
  const double se = std::sqrt((d.array() - d.mean()).square().sum() / (k - 1) / k);
  EXPECT_GE(a.ee_ergodic_bits_per_j - b.ee_ergodic_bits_per_j + StudentT95(k - 1) * se, 0.0);
}

// P&T-exact is no more converged than its P&T start, lists that plan's starts, and its own record
// carries the kind of the P&T start that won.
TEST(ExactPlanner, InheritsTheTerminationAndTheWinningStartKindOfItsPowerAndTrajectoryStart) {
  const Scenario s = MakeScenario({{"t_s", 60.0}, {"dt_s", 1.0}});
  PlannerOptions o;
  o.threads = 2;
  o.max_iterations = 2;
  const PlanResult pt = Plan(s, Algorithm::kPowerAndTrajectory, o);
  const PlanResult ex = Plan(s, Algorithm::kPowerAndTrajectoryExact, o);
  ASSERT_EQ(pt.summary.termination, Termination::kMaxIterations);
  EXPECT_EQ(ex.summary.termination, Termination::kMaxIterations);
  EXPECT_FALSE(ex.summary.converged);
  EXPECT_NE(ex.summary.termination_message.find("its P&T start ended max_iterations"),
            std::string::npos)
      << ex.summary.termination_message;
  ASSERT_EQ(ex.summary.starts.size(), pt.summary.starts.size() + 1);
  for (size_t i = 0; i < pt.summary.starts.size(); ++i) {
    EXPECT_EQ(ex.summary.starts[i].name, pt.summary.starts[i].name);
  }
  EXPECT_EQ(ex.summary.Winner().name, "from-P&T");
  EXPECT_EQ(ex.summary.Winner().kind, pt.summary.Winner().kind);
}

INSTANTIATE_TEST_SUITE_P(Grid, ExactPlanner,
                         ::testing::Values(std::make_pair(40.0, -80.0), std::make_pair(60.0, -80.0),
                                           std::make_pair(60.0, -70.0),
                                           std::make_pair(100.0, -80.0)));

}  // namespace
}  // namespace uavsec
