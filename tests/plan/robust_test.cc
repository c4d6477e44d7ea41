// Planning for an eavesdropper known only to lie in a disc (eve_radius_m): the worst-case gains
// against a brute-force search of the disc, radius 0 as the nominal model bit for bit, the
// guarantee of every robust design against a dense search of its own, monotone ascent of the
// worst-case objective, and the algorithms that ignore or refuse the radius.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "uavsec/error.h"
#include "uavsec/model/energy.h"
#include "uavsec/model/eve_disc.h"
#include "uavsec/model/rates.h"
#include "uavsec/plan/planner.h"
#include "uavsec/plan/power.h"
#include "uavsec/plan/trajectory.h"

namespace uavsec {
namespace {

// A 600 m hop past S and E in 30 s, slots of 1 s: seconds to plan every algorithm.
ScenarioValues Small(double radius_m) {
  return {{"q0_x_m", 50.0}, {"q0_y_m", -300.0}, {"qf_x_m", 50.0},          {"qf_y_m", 300.0},
          {"t_s", 30.0},    {"dt_s", 1.0},      {"eve_radius_m", radius_m}};
}

// Uniform points of the disc around wE (and its boundary), from a fixed seed.
std::vector<Eigen::Vector2d> DiscPoints(const Scenario& s, int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * std::numbers::pi * u(rng);
    const double radius = s.eve_radius_m * (i % 4 == 0 ? 1.0 : std::sqrt(u(rng)));
    out.push_back(s.eve_m + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
  return out;
}

// The worst-case gains are the extremes over the disc: no point of it has a larger S-E gain or
// a smaller jamming gain (rho0 d^-kappa and rho0/(H^2 + d^2) evaluated here at every point), and
// the disc's nearest point to S and farthest point from q attain them.
TEST(EveDisc, WorstGainsAreTheExtremesOverTheDisc) {
  const Scenario s = MakeScenario({{"eve_radius_m", 60.0}, {"kappa", 3.0}});
  const Eigen::Vector2d q(120.0, -40.0);
  const double h2 = s.altitude_m * s.altitude_m;
  for (const Eigen::Vector2d& e : DiscPoints(s, 4000, 3)) {
    EXPECT_LE(s.rho0 * std::pow(e.norm(), -s.kappa), WorstSourceEveGain(s) * (1 + 1e-12));
    EXPECT_GE(s.rho0 / (h2 + (q - e).squaredNorm()), WorstUavEveGain(s, q) * (1 - 1e-12));
  }
  const Eigen::Vector2d nearest = s.eve_m * (1.0 - s.eve_radius_m / s.eve_m.norm());
  const Eigen::Vector2d farthest = s.eve_m + s.eve_radius_m * (s.eve_m - q).normalized();
  EXPECT_NEAR(s.rho0 * std::pow(nearest.norm(), -s.kappa), WorstSourceEveGain(s),
              1e-12 * WorstSourceEveGain(s));
  EXPECT_NEAR(s.rho0 / (h2 + (q - farthest).squaredNorm()), WorstUavEveGain(s, q),
              1e-12 * WorstUavEveGain(s, q));
}

TEST(EveDisc, RadiusZeroGivesTheNominalGainsBitForBit) {
  const Scenario s = MakeScenario({{"eve_radius_m", 0.0}});
  const Eigen::Vector2d q(80.0, 30.0);
  EXPECT_EQ(WorstSourceEveGain(s), s.SourceEveGain());
  EXPECT_EQ(WorstUavEveGain(s, q), LosGain(s, q, s.eve_m));
}

// The disc must keep E at least 1 m from S: one line naming the key and the limit.
TEST(EveDisc, ARadiusReachingWithinAMetreOfTheSourceIsRefused) {
  EXPECT_NO_THROW(MakeScenario({{"eve_radius_m", 199.0}}));
  try {
    MakeScenario({{"eve_radius_m", 199.0 + 1e-9}});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'eve_radius_m'"), std::string::npos) << message;
    EXPECT_NE(message.find("at least 1 m from the source"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_THROW(MakeScenario({{"eve_radius_m", -1.0}}), InputError);
}

// The robust designs of the small scenario, planned once for the suite.
class RobustDesigns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robust_ = new Scenario(MakeScenario(Small(50.0)));
    planned_ = new PlannedDesigns(
        PlanEach(*robust_, {Algorithm::kPowerAndTrajectory, Algorithm::kNoJamming,
                            Algorithm::kNoPowerControl, Algorithm::kPowerBestEffort}));
  }
  static void TearDownTestSuite() {
    delete planned_;
    delete robust_;
  }
  static const Scenario& S() { return *robust_; }
  static const PlanResult& Of(Algorithm a) { return planned_->at(a); }
  static Scenario* robust_;
  static PlannedDesigns* planned_;
};
Scenario* RobustDesigns::robust_ = nullptr;
PlannedDesigns* RobustDesigns::planned_ = nullptr;

// The bound EE (9) with E at e, from ComputeMetrics of the scenario with E moved there (not the
// dense search's own evaluation).
double BoundEeWithEveAt(const Scenario& s, const Design& d, const Eigen::Vector2d& e) {
  ScenarioValues v = s.values;
  v["eve_x_m"] = e.x(), v["eve_y_m"] = e.y(), v["eve_radius_m"] = 0.0;
  return ComputeMetrics(MakeScenario(v), d).ee_bound_bits_per_j;
}

// Every design guarantees no more than any position of the disc gives, on a brute-force grid of
// its own; the dense search finds a position at least as bad as the grid's worst; its recorded
// value is the bound EE there.
TEST_F(RobustDesigns, TheGuaranteeHoldsAtEveryPositionOfABruteForceGrid) {
  for (Algorithm a : {Algorithm::kPowerAndTrajectory, Algorithm::kNoJamming,
                      Algorithm::kNoPowerControl, Algorithm::kPowerBestEffort}) {
    const PlanResult& p = Of(a);
    ASSERT_TRUE(p.summary.eve_disc.has_value()) << AlgorithmName(a);
    const EveDiscReport& e = *p.summary.eve_disc;
    EXPECT_EQ(e.ee_bound_worst_bits_per_j, WorstCaseBoundEnergyEfficiency(S(), p.design));
    EXPECT_GT(e.ee_bound_worst_bits_per_j, 0.0) << AlgorithmName(a);
    double grid_worst = std::numeric_limits<double>::infinity();
    const double r = S().eve_radius_m;
    for (double x = -r; x <= r; x += r / 20) {
      for (double y = -r; y <= r; y += r / 20) {
        if (std::hypot(x, y) > r) continue;
        const double ee = BoundEeWithEveAt(S(), p.design, S().eve_m + Eigen::Vector2d(x, y));
        EXPECT_GE(ee, e.ee_bound_worst_bits_per_j * (1 - 1e-12)) << AlgorithmName(a);
        grid_worst = std::min(grid_worst, ee);
      }
    }
    EXPECT_LE(e.ee_bound_at_worst_bits_per_j, grid_worst * (1 + 1e-12)) << AlgorithmName(a);
    EXPECT_LE((e.worst_m - S().eve_m).norm(), r * (1 + 1e-12));
    EXPECT_NEAR(BoundEeWithEveAt(S(), p.design, e.worst_m), e.ee_bound_at_worst_bits_per_j,
                1e-12 * e.ee_bound_at_worst_bits_per_j);
    EXPECT_GE(e.ee_bound_at_worst_bits_per_j, e.ee_bound_worst_bits_per_j);
  }
}

// Without jamming only the S-E gain depends on E, and every slot's worst is the disc's point
// nearest S: the guarantee is exact, the bound EE (9) with E there, and the dense search finds it.
TEST_F(RobustDesigns, WithoutJammingTheGuaranteeIsTheBoundAtThePointNearestTheSource) {
  const PlanResult& p = Of(Algorithm::kNoJamming);
  ASSERT_EQ(p.design.p_u_w.maxCoeff(), 0.0);
  const Eigen::Vector2d nearest = S().eve_m * (1.0 - S().eve_radius_m / S().eve_m.norm());
  const EveDiscReport& e = *p.summary.eve_disc;
  EXPECT_NEAR(e.ee_bound_worst_bits_per_j, BoundEeWithEveAt(S(), p.design, nearest),
              1e-12 * e.ee_bound_worst_bits_per_j);
  EXPECT_NEAR(e.ee_bound_at_worst_bits_per_j, e.ee_bound_worst_bits_per_j,
              1e-9 * e.ee_bound_worst_bits_per_j);
  EXPECT_LT((e.worst_m - nearest).norm(), 1e-3 * S().eve_radius_m);
}

// BCD ascends on the worst-case objective: the recorded history, which is that objective (the
// final entry the design's guarantee), never falls; P&T, started from the robust benchmarks,
// guarantees at least as much as each.
TEST_F(RobustDesigns, BcdAscendsOnTheWorstCaseObjective) {
  for (Algorithm a :
       {Algorithm::kPowerAndTrajectory, Algorithm::kNoJamming, Algorithm::kNoPowerControl}) {
    const PlanResult& p = Of(a);
    const std::vector<double>& h = p.summary.ee_history_bits_per_j;
    ASSERT_GE(h.size(), 2u) << AlgorithmName(a);
    for (size_t k = 1; k < h.size(); ++k) {
      EXPECT_GE(h[k], h[k - 1] * (1 - 1e-12)) << AlgorithmName(a) << " iteration " << k;
    }
    EXPECT_GT(h.back(), h.front()) << AlgorithmName(a);
    EXPECT_EQ(h.back(), p.summary.eve_disc->ee_bound_worst_bits_per_j) << AlgorithmName(a);
  }
  const double pt = Of(Algorithm::kPowerAndTrajectory).summary.eve_disc->ee_bound_worst_bits_per_j;
  for (Algorithm a :
       {Algorithm::kNoJamming, Algorithm::kNoPowerControl, Algorithm::kPowerBestEffort}) {
    EXPECT_GE(pt, Of(a).summary.eve_disc->ee_bound_worst_bits_per_j) << AlgorithmName(a);
  }
}

// What the robust planner maximizes is the guarantee: the robust P&T design guarantees more
// over the disc than the nominal P&T design (stated by the same AssessEveDisc) does. The per-slot
// guarantee is conservative: the true worst position of the robust design need not be better
// than the nominal design's (here it is not; docs/planner.md gives the measurements).
TEST_F(RobustDesigns, TheRobustDesignGuaranteesMoreThanTheNominalOne) {
  const Scenario nominal = MakeScenario(Small(0.0));
  const PlanResult n = Plan(nominal, Algorithm::kPowerAndTrajectory);
  EXPECT_FALSE(n.summary.eve_disc.has_value());
  const EveDiscReport nominal_over_disc = AssessEveDisc(S(), n.design);
  const EveDiscReport& robust = *Of(Algorithm::kPowerAndTrajectory).summary.eve_disc;
  EXPECT_GT(robust.ee_bound_worst_bits_per_j, nominal_over_disc.ee_bound_worst_bits_per_j);
  EXPECT_GE(nominal_over_disc.ee_bound_at_worst_bits_per_j,
            nominal_over_disc.ee_bound_worst_bits_per_j);
}

// P/BET plans its powers for the nominal E (EveUncertaintyHandling::kNominal): the same design
// as without a radius, with its guarantee over the disc recorded.
TEST_F(RobustDesigns, BestEffortPlansForTheNominalEavesdropper) {
  const PlanResult n = Plan(MakeScenario(Small(0.0)), Algorithm::kPowerBestEffort);
  const Design& d = Of(Algorithm::kPowerBestEffort).design;
  EXPECT_EQ(d.q_m, n.design.q_m);
  EXPECT_EQ(d.p_s_w, n.design.p_s_w);
  EXPECT_EQ(d.p_u_w, n.design.p_u_w);
}

TEST(RobustPlanning, ExactRefinementRefusesARadius) {
  try {
    Plan(MakeScenario(Small(25.0)), Algorithm::kPowerAndTrajectoryExact);
    FAIL() << "planned";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("P&T-exact plans for a known eavesdropper: scenario key "
                           "'eve_radius_m' = 25 must be 0"),
              std::string::npos)
        << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// eve_radius_m = 0 is the scenario without the key: the same plan, bit for bit.
TEST(RobustPlanning, RadiusZeroPlansTheDesignOfNoKey) {
  ScenarioValues without = Small(0.0);
  without.erase("eve_radius_m");
  const PlanResult a = Plan(MakeScenario(without), Algorithm::kPowerAndTrajectory);
  const PlanResult b = Plan(MakeScenario(Small(0.0)), Algorithm::kPowerAndTrajectory);
  EXPECT_EQ(a.design.q_m, b.design.q_m);
  EXPECT_EQ(a.design.p_s_w, b.design.p_s_w);
  EXPECT_EQ(a.design.p_u_w, b.design.p_u_w);
  EXPECT_EQ(a.summary.ee_history_bits_per_j, b.summary.ee_history_bits_per_j);
  EXPECT_FALSE(b.summary.eve_disc.has_value());
}

// The safe worst-case objective of one trajectory for fixed powers, per slot with both of E's
// gains at their extremes (the nearest point to S, the farthest from q), written out here.
double WorstRatio(const Scenario& s, const Trajectory& q, const Eigen::VectorXd& p_s,
                  const Eigen::VectorXd& p_u) {
  const double h2 = s.altitude_m * s.altitude_m, r = s.eve_radius_m;
  const double h_se = s.rho0 * std::pow(s.eve_m.norm() - r, -s.kappa);
  double num = 0.0, den = 0.0;
  for (int i = 0; i < s.num_slots; ++i) {
    const Eigen::Vector2d qn = q.row(i + 1).transpose();
    const double h_su = s.rho0 / (h2 + qn.squaredNorm());
    const double far_m = (qn - s.eve_m).norm() + r;
    const double h_ue = s.rho0 / (h2 + far_m * far_m);
    const double r_u = std::log2(1 + p_s[i] * h_su / (p_u[i] * s.rsi_gain_w + s.noise_w));
    const double r_e = std::log2(1 + p_s[i] * h_se / (p_u[i] * h_ue + s.noise_w));
    num += std::max(0.0, r_u - r_e);
    den += PropulsionPowerW(s.uav, (q.row(i + 1) - q.row(i)).norm() / s.slot_s);
  }
  return num / den;
}

// The robust surrogate of (20) is a global lower bound of the worst-case ratio, tight at q^k:
// at q^k and at random feasible trajectories near and far from it.
TEST(RobustPlanning, TrajectorySurrogateIsATightLowerBoundOfTheWorstCase) {
  const Scenario s = MakeScenario({{"t_s", 80.0}, {"eve_radius_m", 40.0}});
  const Trajectory q_k = MakeInitialTrajectory(s, InitialTrajectory::kLoiterAtSource);
  const Eigen::VectorXd p_u = Eigen::VectorXd::Constant(s.num_slots, s.jam_power_avg_w);
  const Eigen::VectorXd p_s = OptimizeSourcePower(s, ComputeSlotGains(s, q_k), p_u);
  const TrajectorySurrogate sur = MakeTrajectorySurrogate(s, q_k, p_s, p_u);
  const double at_k = sur.Numerator(q_k) / sur.Denominator(q_k);
  EXPECT_NEAR(at_k, WorstRatio(s, q_k, p_s, p_u), 1e-12 * at_k);
  std::mt19937 rng(17);
  for (double scale_m : {0.1, 2.0, 20.0, 80.0}) {
    std::normal_distribution<double> noise(0.0, scale_m);
    for (int t = 0; t < 40; ++t) {
      Trajectory q = q_k;
      for (int i = 1; i < s.num_slots; ++i) q(i, 0) += noise(rng), q(i, 1) += noise(rng);
      RestoreMobility(s, &q);
      EXPECT_LE(sur.Numerator(q) / sur.Denominator(q), WorstRatio(s, q, p_s, p_u) * (1 + 1e-12));
    }
  }
}

// The jamming block's SCA ascends on the worst-case sum of (11).
TEST(RobustPlanning, JammingScaAscendsOnTheWorstCase) {
  const Scenario s = MakeScenario({{"t_s", 80.0}, {"eve_radius_m", 40.0}});
  const Trajectory q = MakeInitialTrajectory(s, InitialTrajectory::kLoiterAtSource);
  const SlotGains g = ComputeSlotGains(s, q);
  const Eigen::VectorXd p_s = Eigen::VectorXd::Constant(s.num_slots, s.source_power_avg_w);
  const Eigen::VectorXd p_u0 = Eigen::VectorXd::Constant(s.num_slots, s.jam_power_avg_w);
  JammingSummary js;
  const Eigen::VectorXd p_u = OptimizeJammingPower(s, g, p_s, p_u0, &js);
  for (size_t k = 1; k < js.objective_history.size(); ++k) {
    EXPECT_GE(js.objective_history[k], js.objective_history[k - 1]);
  }
  const Design before{q, p_s, p_u0}, after{q, p_s, p_u};
  EXPECT_GE(WorstCaseBoundEnergyEfficiency(s, after), WorstCaseBoundEnergyEfficiency(s, before));
}

}  // namespace
}  // namespace uavsec
