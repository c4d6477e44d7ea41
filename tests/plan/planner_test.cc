#include "uavsec/plan/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "support/file_fixture.h"
#include "support/plan_file.h"
#include "uavsec/io/design_file.h"
#include "uavsec/model/energy.h"

namespace uavsec {
namespace {

struct Key {
  double lil_dbm;
  double t_s;
  Algorithm algorithm;
  bool operator<(const Key& o) const {
    return std::tie(lil_dbm, t_s, algorithm) < std::tie(o.lil_dbm, o.t_s, o.algorithm);
  }
};

// The paper's grid: LIL -80 dBm at T = 40, 60, ..., 160 s and LIL -70 dBm at T = 60, 100, 160 s,
// for every algorithm.
std::vector<Key> PaperGridKeys() {
  std::vector<Key> keys;
  for (double t = 40; t <= 160; t += 20) {
    for (Algorithm a : DefaultCampaignAlgorithms()) keys.push_back({-80.0, t, a});
  }
  for (double t : {60.0, 100.0, 160.0}) {
    for (Algorithm a : DefaultCampaignAlgorithms()) keys.push_back({-70.0, t, a});
  }
  return keys;
}

Scenario PaperGridScenario(const Key& k) {
  return MakeScenario({{"t_s", k.t_s}, {"sigma_rsi2_dbm", k.lil_dbm}});
}

std::string PaperGridFile(const std::string& dir, const Key& k) {
  return dir + "/lil" + std::to_string(static_cast<int>(k.lil_dbm)) + "_t" +
         std::to_string(static_cast<int>(k.t_s)) + "_" +
         std::to_string(static_cast<int>(k.algorithm)) + ".h5";
}

using testing::FixtureDir;

// The CTest fixture of PaperGrid (FIXTURES_SETUP, run once before its tests): plans the grid a
// point at a time (PlanEach: each design once, the designs of planning each alone), two points at
// a time, into design files, and checks that each reads back as the plan made.
TEST(PaperGridSetup, PlansTheGridIntoDesignFiles) {
  if (!FixtureDir()) GTEST_SKIP() << "UAVSEC_FIXTURE_DIR is set by CTest";
  const std::string dir = testing::FreshFixtureDir().string();
  const std::vector<Key> keys = PaperGridKeys();
  std::vector<std::pair<double, double>> points;  // (LIL, T), in key order
  for (const Key& k : keys) {
    if (points.empty() || points.back() != std::pair{k.lil_dbm, k.t_s}) {
      points.push_back({k.lil_dbm, k.t_s});
    }
  }
  std::vector<PlannedDesigns> planned(points.size());
  std::vector<std::exception_ptr> errors(points.size());
  std::atomic<size_t> next{0};
  const auto worker = [&] {
    for (size_t i; (i = next++) < points.size();) {
      try {
        const Key k{points[i].first, points[i].second, Algorithm::kPowerAndTrajectory};
        planned[i] = PlanEach(PaperGridScenario(k), DefaultCampaignAlgorithms());  // one thread
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::thread other(worker);
  worker();
  other.join();
  for (std::exception_ptr e : errors) {
    if (e) std::rethrow_exception(e);
  }
  std::vector<PlanResult> plans;
  for (const Key& k : keys) {
    const size_t i =
        std::find(points.begin(), points.end(), std::pair{k.lil_dbm, k.t_s}) - points.begin();
    plans.push_back(planned[i].at(k.algorithm));
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string path = PaperGridFile(dir, keys[i]);
    WriteDesignFile(path, PaperGridScenario(keys[i]), AlgorithmName(keys[i].algorithm), plans[i]);
    const PlanResult back = testing::ReadPlanResult(path);
    const PlanSummary &a = plans[i].summary, &b = back.summary;
    EXPECT_EQ(back.design.q_m, plans[i].design.q_m) << path;
    EXPECT_EQ(back.design.p_s_w, plans[i].design.p_s_w) << path;
    EXPECT_EQ(back.design.p_u_w, plans[i].design.p_u_w) << path;
    EXPECT_EQ(b.ee_history_bits_per_j, a.ee_history_bits_per_j) << path;
    EXPECT_EQ(std::tie(b.iterations, b.termination, b.termination_message, b.converged, b.start,
                       b.jamming_sca_iterations, b.dinkelbach_iterations, b.penalty_stages,
                       b.ceres_iterations),
              std::tie(a.iterations, a.termination, a.termination_message, a.converged, a.start,
                       a.jamming_sca_iterations, a.dinkelbach_iterations, a.penalty_stages,
                       a.ceres_iterations))
        << path;
    EXPECT_EQ(b.diagnostics.Abnormal(), a.diagnostics.Abnormal()) << path;
    EXPECT_EQ(b.diagnostics.max_restoration_blend, a.diagnostics.max_restoration_blend) << path;
    ASSERT_EQ(b.starts.size(), a.starts.size()) << path;
    for (size_t j = 0; j < a.starts.size(); ++j) {
      const StartRecord &x = a.starts[j], &y = b.starts[j];
      EXPECT_EQ(std::tie(y.name, y.kind, y.ee_bound_bits_per_j, y.ee_exact_bits_per_j, y.iterations,
                         y.termination, y.termination_message),
                std::tie(x.name, x.kind, x.ee_bound_bits_per_j, x.ee_exact_bits_per_j, x.iterations,
                         x.termination, x.termination_message))
          << path << " start " << j;
    }
  }
}

// The paper's grid for every PaperGrid test, planned with one thread per plan: read from the
// PaperGridSetup fixture's files under CTest (every test is its own process), else planned here.
class PaperGrid : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    plans_ = new std::map<Key, PlanResult>;
    scenarios_ = new std::map<Key, Scenario>;
    for (const Key& k : PaperGridKeys()) {
      scenarios_->emplace(k, PaperGridScenario(k));
      if (FixtureDir()) {
        plans_->emplace(k, testing::ReadPlanResult(PaperGridFile(FixtureDir(), k)));
      } else {
        plans_->emplace(k, Plan(scenarios_->at(k), k.algorithm));  // one thread, as the setup
      }
    }
  }
  static void TearDownTestSuite() {
    delete plans_;
    delete scenarios_;
  }
  static double Ee(const Key& k) { return plans_->at(k).summary.ee_history_bits_per_j.back(); }
  static std::map<Key, PlanResult>* plans_;
  static std::map<Key, Scenario>* scenarios_;
};
std::map<Key, PlanResult>* PaperGrid::plans_ = nullptr;
std::map<Key, Scenario>* PaperGrid::scenarios_ = nullptr;

// The record of every start of a P&T plan, and what its own starts reach: at least 0.99 of the
// best of all starts (own and benchmark designs), from one plan with both.
void ExpectOwnStartsReachTheBest(const Scenario& s, const PlanResult& plan,
                                 const std::string& where) {
  const PlanSummary& summary = plan.summary;
  const double ee = BoundEnergyEfficiency(s, plan.design);
  int own = 0, benchmark = 0;
  double best = 0.0;
  for (const StartRecord& r : summary.starts) {
    (r.kind == StartKind::kOwn ? own : benchmark) += 1;
    best = std::max(best, r.ee_bound_bits_per_j);
    EXPECT_EQ(r.name.rfind("from-", 0) == 0, r.kind == StartKind::kBenchmark) << r.name;
  }
  EXPECT_EQ(own, IsMinimumTime(s) ? 2 : 5) << where;
  EXPECT_EQ(benchmark, 3) << where;  // NJ/T, NP/T, P/BET
  // The kept design is the best start, and its record is the design's own EE.
  EXPECT_EQ(summary.Winner().ee_bound_bits_per_j, best) << where;
  EXPECT_NEAR(best, ee, 1e-12 * ee) << where;
  EXPECT_NEAR(summary.Winner().ee_exact_bits_per_j,
              ComputeMetrics(s, plan.design).ee_exact_bits_per_j, 1e-12 * ee)
      << where;
  EXPECT_GE(summary.BestStartEe(StartKind::kOwn), 0.99 * best) << where;
  EXPECT_GT(summary.BestStartEe(StartKind::kBenchmark), 0.0) << where;
}

TEST_F(PaperGrid, EveryDesignIsFeasibleConvergedAndRecordsItsStarts) {
  for (const auto& [k, plan] : *plans_) {
    const Scenario& s = scenarios_->at(k);
    const std::string where = AlgorithmName(k.algorithm) + " T=" + std::to_string(k.t_s) +
                              " LIL=" + std::to_string(k.lil_dbm);
    EXPECT_EQ(FeasibilityViolation(s, plan.design, 1e-9), "") << where;
    EXPECT_EQ(plan.design.q_m.row(0).transpose(), s.q0_m);
    EXPECT_EQ(plan.design.q_m.row(s.num_slots).transpose(), s.qf_m);
    EXPECT_TRUE(plan.summary.converged) << where;
    EXPECT_EQ(plan.summary.termination, Termination::kConverged) << where;
    EXPECT_NE(plan.summary.termination_message.find("< epsilon"), std::string::npos) << where;
    EXPECT_EQ(plan.summary.diagnostics.Abnormal(), "") << where;
    for (const StartRecord& r : plan.summary.starts) {
      EXPECT_NE(r.termination, Termination::kFailed) << where << " " << r.name;
    }
    if (k.algorithm == Algorithm::kPowerAndTrajectory) ExpectOwnStartsReachTheBest(s, plan, where);
  }
}

// The rest of the paper grid (LIL -70 dBm at T = 40, 80, 120, 140 s), a scenario with E near S,
// and ten off-paper scenarios
// drawn once with numpy.random.default_rng(20261212): q0 = (U(-300, 300), -U(600, 1000)),
// qF = (U(-300, 300), U(600, 1000)), E at radius U(100, 400) and angle U(0, 2 pi), H ~ U(80, 150),
// mean source / jamming power U(15, 25) / U(5, 15) dBm with peaks 6 dB above, kappa ~ U(2, 3),
// LIL ~ U(-85, -65) dBm, T from {60, 80, 100} s (at least the minimum flight time), all rounded;
// slots of 1 s to keep the test fast.
TEST(Planner, OwnStartsReachTheBestOfAllStartsOnTheRestOfTheGridAndOffPaper) {
  std::vector<ScenarioValues> cases;
  for (double t : {40.0, 80.0, 120.0, 140.0})
    cases.push_back({{"t_s", t}, {"sigma_rsi2_dbm", -70.0}});
  const std::vector<std::array<double, 14>> drawn = {
      // q0_x, q0_y, qf_x, qf_y, eve_x, eve_y, h, p_s_avg, p_s_max, p_u_avg, p_u_max, kappa, LIL, T
      {-104, -855, -36, 911, 30, -388, 81, 19.5, 25.5, 13.1, 19.1, 2.62, -69.3, 100},
      {-107, -762, 163, 685, 206, 140, 146, 21.0, 27.0, 13.4, 19.4, 2.4, -72.4, 60},
      {-131, -621, 136, 618, -51, 291, 100, 20.4, 26.4, 14.9, 20.9, 2.76, -77.1, 60},
      {-187, -667, -101, 617, 170, 103, 118, 24.0, 30.0, 12.2, 18.2, 2.52, -77.3, 80},
      {281, -960, 64, 805, -31, -122, 132, 20.7, 26.7, 10.5, 16.5, 2.06, -68.9, 100},
      {-226, -862, -92, 840, -207, 96, 86, 16.6, 22.6, 12.4, 18.4, 2.33, -72.9, 60},
      {-5, -681, -36, 906, -235, 1, 88, 21.7, 27.7, 11.5, 17.5, 2.01, -73.4, 60},
      {-83, -857, 238, 713, 192, 144, 94, 19.1, 25.1, 6.7, 12.7, 3.0, -67.2, 100},
      {219, -987, -67, 618, -101, -139, 141, 24.3, 30.3, 11.3, 17.3, 2.03, -66.8, 60},
      {80, -628, -213, 674, 28, -193, 105, 16.4, 22.4, 11.4, 17.4, 2.55, -74.3, 60},
  };
  const char* keys[] = {"q0_x_m",      "q0_y_m", "qf_x_m",         "qf_y_m",      "eve_x_m",
                        "eve_y_m",     "h_m",    "p_s_avg_dbm",    "p_s_max_dbm", "p_u_avg_dbm",
                        "p_u_max_dbm", "kappa",  "sigma_rsi2_dbm", "t_s"};
  for (const auto& d : drawn) {
    ScenarioValues v{{"dt_s", 1.0}};
    for (size_t i = 0; i < d.size(); ++i) v[keys[i]] = d[i];
    cases.push_back(v);
  }
  // E near S (42 m away): only a jamming UAV over S hears more than E; every own start but the
  // best-effort path with mean jamming ends at EE 0 there. (At T = 120 s with E at (30, -30) m
  // the own starts reach 0.989 of the NP/T design as a start: see docs/planner.md.)
  cases.push_back({{"dt_s", 1.0}, {"t_s", 80.0}, {"eve_x_m", 30.0}, {"eve_y_m", 30.0}});
  PlannerOptions options;
  options.threads = 2;
  for (size_t i = 0; i < cases.size(); ++i) {
    const Scenario s = MakeScenario(cases[i]);
    const PlanResult plan = Plan(s, Algorithm::kPowerAndTrajectory, options);
    EXPECT_EQ(plan.summary.termination, Termination::kConverged) << "case " << i;
    ExpectOwnStartsReachTheBest(s, plan, "case " + std::to_string(i));
  }
}

// Termination::kMaxIterations: one BCD iteration is not enough from the straight line.
TEST(Planner, OneIterationEndsAsMaxIterationsAndIsNotConverged) {
  const Scenario s = MakeScenario({{"t_s", 60.0}});
  PlannerOptions options;
  options.max_iterations = 1;
  const PlanResult plan = Plan(s, Algorithm::kNoJamming, options);
  EXPECT_EQ(plan.summary.termination, Termination::kMaxIterations);
  EXPECT_FALSE(plan.summary.converged);
  EXPECT_EQ(plan.summary.iterations, 1);
  EXPECT_NE(plan.summary.termination_message.find("iteration cap reached after 1 BCD iterations"),
            std::string::npos)
      << plan.summary.termination_message;
  ASSERT_EQ(plan.summary.starts.size(), 2u);  // straight line and loiter path
  for (const StartRecord& r : plan.summary.starts) {
    EXPECT_EQ(r.termination, Termination::kMaxIterations) << r.name;
    EXPECT_EQ(r.iterations, 1) << r.name;
  }
}

// A BCD iteration that lowers the EE (made to, here) ends the run as stalled, and the best
// iterate, not the last, is returned.
TEST(Planner, AnIterationThatLowersTheEeStallsAndTheBestIterateIsReturned) {
  const Scenario s = MakeScenario({{"t_s", 60.0}});
  PlannerOptions options;
  options.starts = {InitialTrajectory::kStraightLine};
  Design after_two;
  options.perturb_iterate_for_testing = [&](int k, Design* d) {
    if (k == 2) after_two = *d;
    if (k == 3) d->p_s_w *= 1e-3;  // feasible, and far below iteration 2's EE
  };
  const PlanResult plan = Plan(s, Algorithm::kNoJamming, options);
  EXPECT_EQ(plan.summary.termination, Termination::kStalled);
  EXPECT_FALSE(plan.summary.converged);
  EXPECT_EQ(plan.summary.iterations, 3);
  EXPECT_NE(plan.summary.termination_message.find("BCD iteration 3 lowered the bound EE"),
            std::string::npos)
      << plan.summary.termination_message;
  const auto& h = plan.summary.ee_history_bits_per_j;
  ASSERT_EQ(h.size(), 4u);
  EXPECT_LT(h[3], h[2]);
  EXPECT_EQ(plan.design.q_m, after_two.q_m);
  EXPECT_EQ(plan.design.p_s_w, after_two.p_s_w);
  EXPECT_EQ(BoundEnergyEfficiency(s, plan.design), h[2]);
}

// The bookkeeping of FinishBcdIteration and FinishBcdRun on hand-made values.
TEST(BcdBookkeeping, EveryTerminationAndItsMessage) {
  const PlannerOptions options;  // max_iterations = 100, epsilon passed explicitly
  const auto t0 = std::chrono::steady_clock::now();
  auto run = [&](int k, double before, double next, PlanSummary* summary) {
    double ee = before;
    const bool stop = FinishBcdIteration(k, next, 1e-4, "x", options, t0, &ee, summary);
    return std::make_pair(stop, ee);
  };
  PlanSummary a;
  EXPECT_EQ(run(5, 100.0, 100.5, &a), std::make_pair(false, 100.5));  // +0.5% >= epsilon
  EXPECT_EQ(run(6, 100.5, 100.5 * (1 + 5e-5), &a).first, true);       // below epsilon
  EXPECT_EQ(a.termination, Termination::kConverged);
  FinishBcdRun(&a);
  EXPECT_TRUE(a.converged);

  PlanSummary b;  // a decrease beyond rounding: stalled, *ee stays the best value
  EXPECT_EQ(run(4, 100.0, 99.0, &b), std::make_pair(true, 100.0));
  EXPECT_EQ(b.termination, Termination::kStalled);
  FinishBcdRun(&b);
  EXPECT_FALSE(b.converged);

  PlanSummary c;  // a decrease at rounding level is a tie: converged
  EXPECT_EQ(run(4, 100.0, 100.0 * (1 - 1e-14), &c).first, true);
  EXPECT_EQ(c.termination, Termination::kConverged);

  PlanSummary d;
  EXPECT_EQ(run(100, 100.0, 110.0, &d).first, true);  // the cap
  EXPECT_EQ(d.termination, Termination::kMaxIterations);

  PlanSummary e;
  EXPECT_EQ(run(3, 100.0, std::nan(""), &e).first, true);
  EXPECT_EQ(e.termination, Termination::kFailed);

  // Converged by epsilon, but a block ended abnormally: stalled, or failed for Ceres.
  PlanSummary f;
  run(2, 100.0, 100.0, &f);
  f.diagnostics.multiplier_cap_hits = 2;
  FinishBcdRun(&f);
  EXPECT_EQ(f.termination, Termination::kStalled);
  EXPECT_FALSE(f.converged);
  EXPECT_NE(f.termination_message.find("2 multiplier searches hit their iteration cap"),
            std::string::npos)
      << f.termination_message;
  PlanSummary g;
  run(2, 100.0, 100.0, &g);
  g.diagnostics.ceres_failure = 1;
  FinishBcdRun(&g);
  EXPECT_EQ(g.termination, Termination::kFailed);
  // Ceres' and Dinkelbach's iteration caps are abnormal ends of a block too.
  PlanSummary h;
  run(2, 100.0, 100.0, &h);
  h.diagnostics.ceres_no_convergence = 3;
  h.diagnostics.dinkelbach_cap_hits = 1;
  FinishBcdRun(&h);
  EXPECT_EQ(h.termination, Termination::kStalled);
  EXPECT_NE(h.termination_message.find("3 Ceres solves hit their iteration cap"), std::string::npos)
      << h.termination_message;
  EXPECT_NE(h.termination_message.find("1 Dinkelbach searches hit their iteration cap"),
            std::string::npos)
      << h.termination_message;
  // An EE of 0 (no slot with a positive secrecy rate) that stays 0 is no convergence: no block
  // had anything to trade.
  PlanSummary z;
  EXPECT_TRUE(run(1, 0.0, 0.0, &z).first);
  FinishBcdRun(&z);
  EXPECT_EQ(z.termination, Termination::kStalled);
  EXPECT_FALSE(z.converged);
  EXPECT_NE(z.termination_message.find("no slot has a positive secrecy rate"), std::string::npos);
  for (Termination t : {Termination::kConverged, Termination::kMaxIterations, Termination::kStalled,
                        Termination::kFailed}) {
    EXPECT_FALSE(TerminationName(t).empty());
  }
  EXPECT_EQ(TerminationName(Termination::kMaxIterations), "max_iterations");
}

TEST_F(PaperGrid, ObjectiveNeverDecreasesOverBcdIterations) {
  for (const auto& [k, plan] : *plans_) {
    const auto& h = plan.summary.ee_history_bits_per_j;
    for (size_t i = 1; i < h.size(); ++i) {
      EXPECT_GE(h[i], h[i - 1] * (1 - 1e-9))
          << AlgorithmName(k.algorithm) << " T=" << k.t_s << " iteration " << i;
    }
    // The history ends at the design's own objective.
    EXPECT_NEAR(h.back(), BoundEnergyEfficiency(scenarios_->at(k), plan.design), 1e-9 * h.back());
  }
}

// Fig. 3(c), LIL -80 dBm: P&T outperforms every benchmark.
TEST_F(PaperGrid, PowerAndTrajectoryBeatsEveryBenchmarkAtLil80) {
  for (double t : {60.0, 100.0, 160.0}) {
    const double pt = Ee({-80, t, Algorithm::kPowerAndTrajectory});
    for (Algorithm b :
         {Algorithm::kNoJamming, Algorithm::kNoPowerControl, Algorithm::kPowerBestEffort}) {
      EXPECT_GE(pt, Ee({-80, t, b})) << AlgorithmName(b) << " T=" << t;
    }
  }
}

// Fig. 3(c): the EE of every algorithm increases with T.
TEST_F(PaperGrid, EnergyEfficiencyIsNonDecreasingInT) {
  for (Algorithm a : DefaultCampaignAlgorithms()) {
    for (double t = 60; t <= 160; t += 20) {
      EXPECT_GE(Ee({-80, t, a}), Ee({-80, t - 20, a}) * (1 - 1e-9))
          << AlgorithmName(a) << " T=" << t;
    }
  }
}

// Fig. 3(a): P/BET's best-effort trajectory uses the most propulsion energy.
TEST_F(PaperGrid, BestEffortUsesTheMostEnergy) {
  for (double t = 60; t <= 160; t += 20) {
    const auto energy = [&](Algorithm a) {
      return ComputeMetrics(scenarios_->at({-80, t, a}), plans_->at({-80, t, a}).design)
          .energy_j_total;
    };
    for (Algorithm a :
         {Algorithm::kPowerAndTrajectory, Algorithm::kNoJamming, Algorithm::kNoPowerControl}) {
      EXPECT_GT(energy(Algorithm::kPowerBestEffort), energy(a)) << AlgorithmName(a) << " T=" << t;
    }
  }
}

// Zeng et al.'s energy model: loitering at the minimum-power speed (10.2 m/s, 126 W) beats
// hovering (168 W), so P&T never hovers for T >= 100 s and loiters near that speed.
TEST_F(PaperGrid, PowerAndTrajectoryNeverHoversAndLoitersNearTheMinimumPowerSpeed) {
  for (double t : {100.0, 120.0, 140.0, 160.0}) {
    const Scenario& s = scenarios_->at({-80, t, Algorithm::kPowerAndTrajectory});
    const Design& d = plans_->at({-80, t, Algorithm::kPowerAndTrajectory}).design;
    const Eigen::VectorXd v = SlotSpeeds(s, d.q_m);
    EXPECT_GT(v.minCoeff(), 5.0) << "T=" << t;
    // Slots within 300 m of S are the loiter: their median speed is near 10.2 m/s.
    std::vector<double> loiter;
    for (int i = 0; i < s.num_slots; ++i) {
      if (d.q_m.row(i + 1).norm() < 300.0) loiter.push_back(v[i]);
    }
    ASSERT_GT(loiter.size(), 10u);
    std::nth_element(loiter.begin(), loiter.begin() + loiter.size() / 2, loiter.end());
    EXPECT_NEAR(loiter[loiter.size() / 2], MinPowerSpeedMps(s.uav), 1.5) << "T=" << t;
  }
}

// Fig. 3(c), LIL -70 dBm: jamming is ineffective, P&T reduces to NJ/T (within 1%, never below).
TEST_F(PaperGrid, PowerAndTrajectoryReducesToNoJammingAtLil70) {
  for (double t : {60.0, 100.0, 160.0}) {
    const double pt = Ee({-70, t, Algorithm::kPowerAndTrajectory});
    const double nj = Ee({-70, t, Algorithm::kNoJamming});
    EXPECT_GE(pt, nj) << "T=" << t;
    EXPECT_LE(pt, nj * 1.01) << "T=" << t;
    // P&T still beats the other benchmarks, and P/BET does not collapse to zero (a BCD started
    // from mean jamming alone would: the source step silences every slot).
    EXPECT_GE(pt, Ee({-70, t, Algorithm::kNoPowerControl})) << "T=" << t;
    EXPECT_GE(pt, Ee({-70, t, Algorithm::kPowerBestEffort})) << "T=" << t;
    EXPECT_GT(Ee({-70, t, Algorithm::kPowerBestEffort}), 0.5 * nj) << "T=" << t;
  }
}

// T = |qF - q0| / Vmax = 40 s: the straight line at Vmax is the only feasible trajectory.
TEST_F(PaperGrid, MinimumTimeGivesTheStraightLineAtVmaxForEveryAlgorithm) {
  for (Algorithm a : DefaultCampaignAlgorithms()) {
    const Scenario& s = scenarios_->at({-80, 40, a});
    const Design& d = plans_->at({-80, 40, a}).design;
    EXPECT_EQ(d.q_m, StraightLine(s)) << AlgorithmName(a);
    const Eigen::VectorXd v = SlotSpeeds(s, d.q_m);
    EXPECT_NEAR(v.minCoeff(), 40.0, 1e-9);
    EXPECT_NEAR(v.maxCoeff(), 40.0, 1e-9);
  }
}

// The grid's plans are made with one thread each (PaperGridSetup); two threads give the same
// designs bit for bit.
TEST_F(PaperGrid, ThreadCountDoesNotChangeTheDesign) {
  for (Algorithm a : {Algorithm::kPowerAndTrajectory, Algorithm::kNoPowerControl}) {
    const Key k{-80, 100, a};
    PlannerOptions two;
    two.threads = 2;
    const PlanResult &r1 = plans_->at(k), r2 = Plan(scenarios_->at(k), a, two);
    EXPECT_EQ(r1.design.q_m, r2.design.q_m) << AlgorithmName(a);  // bit for bit
    EXPECT_EQ(r1.design.p_s_w, r2.design.p_s_w);
    EXPECT_EQ(r1.design.p_u_w, r2.design.p_u_w);
    EXPECT_EQ(r1.summary.ee_history_bits_per_j, r2.summary.ee_history_bits_per_j);
  }
}

TEST(Planner, BestEffortTrajectoryFliesToSHoversAndLeavesAtVmax) {
  const Scenario s = MakeScenario({{"t_s", 100.0}});
  const Trajectory q = BestEffortTrajectory(s);
  const Eigen::VectorXd v = SlotSpeeds(s, q);
  EXPECT_LE(v.maxCoeff(), s.max_speed_mps * (1 + 1e-12));
  int hovering = 0;
  for (int i = 0; i < s.num_slots; ++i) hovering += (v[i] == 0.0 && q.row(i + 1).norm() == 0.0);
  // 1603.1 m at 40 m/s leaves 59.92 s of hover: at S from t = 20.04 s to 79.96 s, which holds
  // the positions n = 41..159 (t = n dt), so 118 whole slots hover.
  EXPECT_EQ(hovering, 118);
  // At T = 40 s the path via S (1603 m) exceeds Vmax T = 1600 m: the straight line.
  const Scenario tight = MakeScenario({{"t_s", 40.0}});
  EXPECT_EQ(BestEffortTrajectory(tight), StraightLine(tight));
}

TEST(Planner, RejectsInvalidOptionsAndNames) {
  PlannerOptions o;
  o.max_iterations = 0;
  EXPECT_THROW(Plan(MakeScenario({}), Algorithm::kNoJamming, o), std::exception);
  EXPECT_THROW(ParseAlgorithm("PT"), std::exception);
  for (Algorithm a : DefaultCampaignAlgorithms()) EXPECT_EQ(ParseAlgorithm(AlgorithmName(a)), a);
}

}  // namespace
}  // namespace uavsec
