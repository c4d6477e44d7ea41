// The exact EEs over E's positions under an uncertain E (sample/eve_positions.h): each position's
// EE against a brute-force Monte Carlo at that position (std::mt19937_64 and the standard
// library's distributions, independent of uavsec's kernels), the dense search of the disc against
// a fine Cartesian grid, the nominal position under a radius alone against the evaluation
// without it, the Monte Carlo audit, and 1e5 positions.
#include "uavsec/sample/eve_positions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "support/line_design.h"
#include "uavsec/model/design.h"
#include "uavsec/model/rates.h"
#include "uavsec/model/truth.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/sample/statistics.h"

namespace uavsec {
namespace {

Design Line(const Scenario& s) { return testing::LineDesign(s); }

// E's link passes the trajectory's middle (E at (0, 150) m, the flight along y = 0... x): E is
// close to the UAV there, far from S elsewhere.
Scenario SmallScenario() {
  return MakeScenario({{"t_s", 16.0},
                       {"dt_s", 1.0},
                       {"q0_x_m", -300.0},
                       {"q0_y_m", 100.0},
                       {"qf_x_m", 300.0},
                       {"qf_y_m", 100.0},
                       {"eve_x_m", 150.0},
                       {"eve_y_m", 200.0}});
}

// The EE at one position of E by brute force: in every slot R_U = log2(1 + a / (b X + c)) and
// R_E = log2(1 + s Z / (j + c)) drawn `samples` times, X ~ Exp(1) and Z ~ Exp(1) or Gamma(m, 1/m)
// (Nakagami-m power), and the EE of the slots' means with its standard error (delta method over
// the slots whose secrecy rate is positive).
struct BruteForceEe {
  double ee = 0, stderr_ = 0;
};
BruteForceEe BruteForce(const Scenario& s, const Design& d, const Truth& t,
                        const Eigen::Vector2d& eve_m, double nakagami_m, int samples) {
  const Scenario world = TrueScenario(s, t, eve_m);
  std::mt19937_64 rng(20261221);
  std::exponential_distribution<double> exponential(1.0);
  std::gamma_distribution<double> gamma(nakagami_m, 1.0 / nakagami_m);
  double sum = 0, var = 0;
  for (int i = 0; i < s.num_slots; ++i) {
    const SlotLink l = MakeSlotLink(world, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
    double su = 0, ssu = 0, se = 0, sse = 0;
    for (int k = 0; k < samples; ++k) {
      const double u = std::log2(1.0 + l.signal_u_w / (l.rsi_u_w * exponential(rng) + l.noise_w));
      const double z = nakagami_m == 1.0 ? exponential(rng) : gamma(rng);
      const double e = std::log2(1.0 + l.signal_e_w * z / (l.jam_e_w + l.noise_w));
      su += u, ssu += u * u, se += e, sse += e * e;
    }
    const double n = samples, mu = su / n, me = se / n;
    const double vu = (ssu - su * mu) / (n - 1) / n, ve = (sse - se * me) / (n - 1) / n;
    sum += std::max(0.0, mu - me);
    var += mu > me ? vu + ve : 0.0;
  }
  const double scale = s.bandwidth_hz * s.slot_s / ComputeMetrics(s, d).energy_j_total;
  return {scale * sum, scale * std::sqrt(var)};
}

EvaluationOptions SmallOptions() {
  EvaluationOptions o;
  o.samples_per_slot = 8192;
  o.flights = 0;
  o.eve_positions = 4;
  o.threads = 2;
  return o;
}

// The exact EE at each drawn position agrees with a brute-force Monte Carlo at that position, for
// the paper's E links (closed forms) and a Nakagami-2 S-E link (quadrature), within 5 standard
// errors of the brute force; and two designs of one seed and stream draw the same positions.
TEST(EveExact, EachPositionsEeAgreesWithABruteForceMonteCarloThere) {
  const Scenario s = SmallScenario();
  const Design d = Line(s);
  for (double m : {1.0, 2.0}) {
    const TruthValues values = m == 1.0
                                   ? TruthValues{{"truth_eve_radius_m", 120.0}}
                                   : TruthValues{{"truth_eve_radius_m", 120.0}, {"truth_se_m", m}};
    const Truth t = MakeTruth(values, s);
    const Evaluation ev = Evaluate(s, d, SmallOptions(), t);
    ASSERT_EQ(ev.eve_ee_bits_per_j.size(), 4);
    for (int w = 0; w < 2; ++w) {
      const Eigen::Vector2d at(ev.eve_x_m[w], ev.eve_y_m[w]);
      const BruteForceEe brute = BruteForce(s, d, t, at, m, 200'000);
      EXPECT_NEAR(ev.eve_ee_bits_per_j[w], brute.ee, 5 * brute.stderr_)
          << "m = " << m << ", position " << w;
      // The positions differ, and so do their EEs: the test discriminates.
      EXPECT_GT(std::abs(ev.eve_ee_bits_per_j[w] - ev.ee_exact_bits_per_j), 10 * brute.stderr_);
    }
    Design other = d;
    other.p_u_w *= 0.5;
    const Evaluation paired = Evaluate(s, other, SmallOptions(), t);
    EXPECT_EQ(paired.eve_x_m, ev.eve_x_m);
    EXPECT_EQ(paired.eve_y_m, ev.eve_y_m);
    EXPECT_TRUE(ev.eve_audit_holds);
    EXPECT_EQ(ev.eve_audit_positions, 1);
    EXPECT_GT(ev.eve_audit_max_abs_z, 0.0);
    // The mean's CI is the position sample's alone (Student t on P - 1 dof).
    std::vector<double> ee(ev.eve_ee_bits_per_j.data(), ev.eve_ee_bits_per_j.data() + 4);
    EXPECT_NEAR(ev.eve_ee_mean_ci95, 3.182446305284263 * SampleSd(ee) / 2.0,
                1e-9 * ev.eve_ee_mean_ci95);
  }
}

// The worst position that the dense search finds is no higher than the lowest EE of a fine
// Cartesian grid over the disc (spacing R / 150, about 70,000 points, each EE from the closed
// forms directly), lies in the disc, has the EE that the closed forms give there, and is at most
// every drawn position's EE.
TEST(EveExact, TheWorstPositionIsNoHigherThanAFineGridOfTheDisc) {
  const Scenario s = SmallScenario();
  const Design d = Line(s);
  constexpr double kRadius = 120.0;
  const Truth t = MakeTruth({{"truth_eve_radius_m", kRadius}}, s);
  EvaluationOptions o = SmallOptions();
  o.eve_positions = 50;
  const Evaluation ev = Evaluate(s, d, o, t);
  const double scale = s.bandwidth_hz * s.slot_s / ComputeMetrics(s, d).energy_j_total;
  const auto ee_at = [&](const Eigen::Vector2d& at) {
    const Scenario world = TrueScenario(s, t, at);
    double sum = 0;
    for (int i = 0; i < s.num_slots; ++i) {
      const SlotLink l = MakeSlotLink(world, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
      sum += std::max(0.0, RateUavExact(l) - RateEveExact(l));
    }
    return scale * sum;
  };
  double grid_min = std::numeric_limits<double>::infinity();
  constexpr int kSteps = 150;
  for (int ix = -kSteps; ix <= kSteps; ++ix) {
    for (int iy = -kSteps; iy <= kSteps; ++iy) {
      const Eigen::Vector2d offset(kRadius * ix / kSteps, kRadius * iy / kSteps);
      if (offset.norm() > kRadius) continue;
      grid_min = std::min(grid_min, ee_at(s.eve_m + offset));
    }
  }
  const Eigen::Vector2d worst(ev.eve_ee_worst_x_m, ev.eve_ee_worst_y_m);
  EXPECT_LE((worst - s.eve_m).norm(), kRadius * (1 + 1e-12));
  EXPECT_LE(ev.eve_ee_worst_bits_per_j, grid_min * (1 + 1e-12));
  EXPECT_NEAR(ev.eve_ee_worst_bits_per_j, ee_at(worst), 1e-12 * grid_min);
  EXPECT_LE(ev.eve_ee_worst_bits_per_j, ev.eve_ee_bits_per_j.minCoeff());
  EXPECT_LT(ev.eve_ee_worst_bits_per_j, ev.eve_ee_q05.estimate);
}

// A radius alone leaves the paper's model at E's nominal position: there the evaluation is the
// one without the radius, bit for bit.
TEST(EveExact, ARadiusAloneKeepsTheNominalEvaluationBitForBit) {
  const Scenario s = SmallScenario();
  const Design d = Line(s);
  const Evaluation known = Evaluate(s, d, SmallOptions());
  const Evaluation uncertain =
      Evaluate(s, d, SmallOptions(), MakeTruth({{"truth_eve_radius_m", 50.0}}, s));
  ASSERT_TRUE(uncertain.IsTruthModel());
  for (const auto& [a, b] : {std::pair{&known.rate_u_mc, &uncertain.rate_u_mc},
                             {&known.rate_e_mc, &uncertain.rate_e_mc},
                             {&known.rate_e_exact, &uncertain.rate_e_exact},
                             {&known.ee_batch_bits_per_j, &uncertain.ee_batch_bits_per_j}}) {
    ASSERT_EQ(a->size(), b->size());
    EXPECT_EQ(std::memcmp(a->data(), b->data(), sizeof(double) * a->size()), 0);
  }
  EXPECT_EQ(known.ee_ergodic_bits_per_j, uncertain.ee_ergodic_bits_per_j);
}

// 1e5 positions: their EEs are exact (recomputed at a few), their mean and quantiles follow.
TEST(EveExact, AHundredThousandPositions) {
  const Scenario s = SmallScenario();
  const Design d = Line(s);
  const Truth t = MakeTruth({{"truth_eve_radius_m", 80.0}}, s);
  EvaluationOptions o = SmallOptions();
  o.samples_per_slot = 4096;
  o.eve_positions = 100'000;
  const Evaluation ev = Evaluate(s, d, o, t);
  ASSERT_EQ(ev.eve_ee_bits_per_j.size(), 100'000);
  std::vector<double> rate_u;
  for (int i = 0; i < s.num_slots; ++i) rate_u.push_back(ev.rate_u_exact[i]);
  const ExactEveEe exact(s, d, t, rate_u, s.bandwidth_hz * s.slot_s,
                         ComputeMetrics(s, d).energy_j_total);
  for (int w : {0, 77'777, 99'999}) {
    EXPECT_EQ(ev.eve_ee_bits_per_j[w], exact.At(Eigen::Vector2d(ev.eve_x_m[w], ev.eve_y_m[w])));
  }
  std::vector<double> ee(ev.eve_ee_bits_per_j.data(), ev.eve_ee_bits_per_j.data() + 100'000);
  EXPECT_NEAR(ev.eve_ee_mean_bits_per_j, Mean(ee), 1e-9 * Mean(ee));
  EXPECT_EQ(ev.eve_ee_q05.estimate, Quantile(ee, 0.05));
  EXPECT_LE(ev.eve_ee_q05.low, ev.eve_ee_q05.estimate);
  EXPECT_GE(ev.eve_ee_q05.high, ev.eve_ee_q05.estimate);
  EXPECT_LE(ev.eve_ee_worst_bits_per_j, *std::min_element(ee.begin(), ee.end()));
}

TEST(EveExact, MoreAuditedPositionsThanDrawnAreRefused) {
  EvaluationOptions o;
  o.eve_positions = 3;
  o.eve_audit_positions = 4;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("eve_audit_positions = 4"), std::string::npos) << error;
}

// The audit's decision, fed a wrong exact value (an injected failure): a drawn rate 6 standard
// errors from its exact value fails it, 4 do not; a slot where the source is silent is not
// audited; a deterministic slot (no standard error) agrees within the kernel's rounding only.
TEST(EveAudit, AnExactRateFiveStandardErrorsFromItsDrawFailsTheAudit) {
  const std::vector<double> exact = {1.0, 0.5, 0.0, 2.0}, p_s_w = {1e-3, 2e-3, 0.0, 1e-3};
  const double se = 0.01, tolerance = 1e-12;
  std::vector<MeanError> drawn;
  for (double r : exact) drawn.push_back({r, se});
  EXPECT_EQ(EveAuditMaxAbsZ(drawn, exact, p_s_w, tolerance), 0.0);
  drawn[2].mean = 100.0;  // silent source: not audited
  EXPECT_EQ(EveAuditMaxAbsZ(drawn, exact, p_s_w, tolerance), 0.0);
  std::vector<double> wrong = exact;
  wrong[1] = exact[1] - 6.0 * se;
  EXPECT_NEAR(EveAuditMaxAbsZ(drawn, wrong, p_s_w, tolerance), 6.0, 1e-6);
  EXPECT_GT(EveAuditMaxAbsZ(drawn, wrong, p_s_w, tolerance), kAuditSigmas);
  wrong[1] = exact[1] + 4.0 * se;
  EXPECT_NEAR(EveAuditMaxAbsZ(drawn, wrong, p_s_w, tolerance), 4.0, 1e-6);
  EXPECT_LE(EveAuditMaxAbsZ(drawn, wrong, p_s_w, tolerance), kAuditSigmas);
  drawn[3] = {2.0, 0.0};  // deterministic: within rounding, or a bug
  wrong = exact;
  wrong[3] = 2.0 * (1.0 + 0.5 * tolerance);
  EXPECT_EQ(EveAuditMaxAbsZ(drawn, wrong, p_s_w, tolerance), 0.0);
  wrong[3] = 2.0 * (1.0 + 1e-9);
  EXPECT_GT(EveAuditMaxAbsZ(drawn, wrong, p_s_w, tolerance), kAuditSigmas);
}

}  // namespace
}  // namespace uavsec
