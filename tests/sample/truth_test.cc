// Truth models (model/truth.h) in the evaluation: validation, the named streams, Monte Carlo
// against the numerical-integration references (fading_reference.h, independent of the sampler),
// thread-count bit identity and the audit under mismatch.
#include "uavsec/model/truth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "support/line_design.h"
#include "uavsec/error.h"
#include "uavsec/model/design.h"
#include "uavsec/model/fading_reference.h"
#include "uavsec/model/rates.h"
#include "uavsec/plan/planner.h"
#include "uavsec/sample/evaluate.h"
#include "uavsec/sample/statistics.h"
#include "uavsec/sample/truth_kernel.h"

namespace uavsec {
namespace {

Design Line(const Scenario& s) { return testing::LineDesign(s); }

std::string ErrorOf(const TruthValues& values, const Scenario& s) {
  try {
    MakeTruth(values, s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Truth, EveryKeyOutsideItsRangeIsRejectedNamingTheKeyAndTheRange) {
  const Scenario s = MakeScenario({});
  for (const TruthKey& k : kTruthKeys) {
    for (double bad : {k.min_value - 1.0, k.max_value + 1.0, std::nan("")}) {
      const std::string e = ErrorOf({{std::string(k.name), bad}}, s);
      EXPECT_NE(e.find("'" + std::string(k.name) + "'"), std::string::npos) << e;
      EXPECT_NE(e.find(TruthRangeText(k)), std::string::npos) << e;
      EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    }
    // Both ends are allowed (truth_eve_radius_m's upper end is limited by the scenario, below).
    if (k.name != "truth_eve_radius_m") {
      EXPECT_EQ(ErrorOf({{std::string(k.name), k.min_value}}, s), "");
      EXPECT_EQ(ErrorOf({{std::string(k.name), k.max_value}}, s), "");
    }
  }
  EXPECT_NE(ErrorOf({{"truth_se_m", 1.25}}, s).find("in steps of 0.5"), std::string::npos);
  EXPECT_EQ(ErrorOf({{"truth_se_m", 2.5}}, s), "");
  EXPECT_NE(ErrorOf({{"truth_se_m", 2.0}, {"truth_se_k_db", 3.0}}, s).find("at most one"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"truth_nonsense", 1.0}}, s).find("unknown truth key 'truth_nonsense'"),
            std::string::npos);
  // The paper's E is 200 m from S: a disc beyond 199 m would put E within 1 m of it.
  EXPECT_NE(ErrorOf({{"truth_eve_radius_m", 199.5}}, s).find("199"), std::string::npos);
}

TEST(Truth, KeysAtThePapersValuesAreThePapersModel) {
  const Scenario s = MakeScenario({{"kappa", 2.5}});
  EXPECT_TRUE(MakeTruth({}, s).IsPaper());
  EXPECT_TRUE(MakeTruth({{"truth_kappa", 2.5}, {"truth_eve_radius_m", 0.0}}, s).IsPaper());
  const Truth t = MakeTruth({{"truth_kappa", 3.0}, {"truth_su_k_db", 10.0}}, s);
  EXPECT_FALSE(t.IsPaper());
  EXPECT_EQ(t.kappa, 3.0);
  EXPECT_EQ(t.Describe(), "S-U Rician K = 10 dB; kappa = 3");
  EXPECT_NEAR(std::get<fading::Rician>(t.source_uav).k, 10.0, 1e-12);
  EXPECT_TRUE(std::holds_alternative<fading::Rayleigh>(t.source_eve));
}

// The world's slot: the paper's scenario with the truth applied, one parked slot.
TruthSlotSampler SlotUnder(const Truth& t, const Scenario& s, const Eigen::Vector2d& q, double p_s,
                           double p_u) {
  return MakeTruthSlotSampler(MakeSlotLink(TrueScenario(s, t, s.eve_m), q, p_s, p_u), t);
}

struct Grid {
  double lil_dbm, p_s_dbm, p_u_dbm;
  Eigen::Vector2d q;
};

// Every model and a few combinations, on a grid of slots (weak to strong RSI, low to peak powers,
// the UAV near S, near E and far away): the Monte Carlo mean is within 4 standard errors of the
// reference by numerical integration. The shift of the sums is that reference too, but the mean
// is reference + sum / n, so a sampler of the wrong law moves it by its bias.
TEST(TruthKernel, MonteCarloAgreesWithTheReferencesForEveryModelOnAGridOfSlots) {
  const std::vector<TruthValues> models = {
      {{"truth_su_k_db", -10.0}},
      {{"truth_su_k_db", 0.0}},
      {{"truth_su_k_db", 10.0}},
      {{"truth_ue_k_db", 0.0}},
      {{"truth_ue_k_db", 8.0}},
      {{"truth_se_k_db", 0.0}},
      {{"truth_se_k_db", 12.0}},
      {{"truth_se_m", 0.5}},
      {{"truth_se_m", 1.0}},
      {{"truth_se_m", 1.5}},
      {{"truth_se_m", 2.0}},
      {{"truth_se_m", 4.5}},
      {{"truth_rsi_k_db", 0.0}},
      {{"truth_rsi_k_db", 10.0}},
      {{"truth_kappa", 3.0}},
      {{"truth_su_k_db", 5.0},
       {"truth_ue_k_db", 5.0},
       {"truth_se_m", 2.5},
       {"truth_rsi_k_db", 3.0}},
      {{"truth_su_k_db", 0.0}, {"truth_se_k_db", 6.0}, {"truth_kappa", 2.5}},
  };
  const std::vector<Grid> grid = {{-100, 20, 10, {80, 30}},
                                  {-80, 26, 16, {190, 10}},
                                  {-70, 0, 16, {50, -300}},
                                  {-50, 26, -30, {0, 0}},
                                  {-80, 10, 10, {400, 600}}};
  int checked = 0;
  double max_abs_z = 0;
  std::uint32_t slot = 0;
  for (const TruthValues& values : models) {
    for (const Grid& g : grid) {
      const Scenario s = MakeScenario(
          {{"sigma_rsi2_dbm", g.lil_dbm}, {"p_s_max_dbm", 30.0}, {"p_u_max_dbm", 30.0}});
      const Truth t = MakeTruth(values, s);
      const TruthSlotSampler p = SlotUnder(t, s, g.q, DbmToWatts(g.p_s_dbm), DbmToWatts(g.p_u_dbm));
      const RateMoments m = SampleSlotTruth(p, {77, 3, slot++}, 0, 1 << 17);
      const MeanError u = FromShiftedSums(p.ref_u, m.sum_u, m.sumsq_u, m.count);
      const MeanError e = FromShiftedSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
      // The references, recomputed here from the slot's powers alone.
      const double ref_u = fading::ErgodicRateReference(t.source_uav, p.a, t.rsi, p.b, p.c);
      const double ref_e = fading::ErgodicRateReference(t.source_eve, p.s, t.uav_eve, p.j, p.c);
      max_abs_z = std::max(
          {max_abs_z, std::abs(u.mean - ref_u) / u.stderr_, std::abs(e.mean - ref_e) / e.stderr_});
      EXPECT_NEAR(u.mean, ref_u, 4 * u.stderr_ + 1e-12 * ref_u) << t.Describe() << " " << slot;
      EXPECT_NEAR(e.mean, ref_e, 4 * e.stderr_ + 1e-12 * ref_e) << t.Describe() << " " << slot;
      EXPECT_GT(u.stderr_, 0.0);
      EXPECT_GT(e.stderr_, 0.0);
      checked += 2;
    }
  }
  EXPECT_EQ(checked, 2 * 17 * 5);
  RecordProperty("max_abs_z", std::to_string(max_abs_z));
}

// Nakagami m = 1 and Rician K -> -inf dB are Rayleigh: the truth kernel agrees with the paper's
// closed form of E's rate (e^x E1(x)) on its own draws.
TEST(TruthKernel, RayleighLimitsAgreeWithThePapersClosedForm) {
  const Scenario s = MakeScenario({});
  for (const TruthValues& values :
       {TruthValues{{"truth_se_m", 1.0}}, TruthValues{{"truth_se_k_db", -50.0}}}) {
    const Truth t = MakeTruth(values, s);
    const Eigen::Vector2d q(150, 40);
    const TruthSlotSampler p = SlotUnder(t, s, q, s.source_power_avg_w, s.jam_power_avg_w);
    const double closed = RateEveExact(MakeSlotLink(s, q, s.source_power_avg_w, s.jam_power_avg_w));
    EXPECT_NEAR(p.ref_e, closed, 1e-4 * closed) << t.Describe();  // K = -50 dB: 1e-5 of Rayleigh
    const RateMoments m = SampleSlotTruth(p, {5, 0, 0}, 0, 1 << 17);
    const MeanError e = FromShiftedSums(p.ref_e, m.sum_e, m.sumsq_e, m.count);
    EXPECT_NEAR(e.mean, closed, 4 * e.stderr_ + 1e-4 * closed) << t.Describe();
  }
}

bool SameBits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

// One sample the slow way, as random.h's TruthDraws documents it: link `link` of sample i takes
// word w of its draw from word w % 4 of Random123's Philox4x32-10 at pair index
// (stream << 48) + ((i / 256) B + w / 4) 256 + i % 256, B = ceil(words / 4), through fading.h's
// scalar transforms, rates in plain double (this file is not compiled with -ffast-math).
struct TruthRates {
  double u, e;
};
double ReferenceGain(const fading::Model& model, std::uint64_t stream_number, std::uint64_t i,
                     const SampleStream& where) {
  const int words = fading::Words(model);
  const std::uint64_t blocks = static_cast<std::uint64_t>((words + 3) / 4);
  return fading::Gain(model, [&](int w) {
    const std::uint64_t pair = (stream_number << 48) +
                               ((i / 256) * blocks + static_cast<std::uint64_t>(w / 4)) * 256 +
                               i % 256;
    return PhiloxReference({static_cast<std::uint32_t>(pair),
                            static_cast<std::uint32_t>(pair >> 32), where.slot, where.stream},
                           KeyFromSeed(where.seed))[static_cast<std::size_t>(w % 4)];
  });
}
TruthRates ReferenceTruthSample(const TruthSlotSampler& p, const SampleStream& where,
                                std::uint64_t i) {
  const std::uint64_t eve = static_cast<std::uint64_t>(p.eve_position + 1) << 3;
  const double g_su = ReferenceGain(p.source_uav, 1, i, where);
  const double x = ReferenceGain(p.rsi, 2, i, where);
  const double g_ue = ReferenceGain(p.uav_eve, 3 + eve, i, where);
  const double z = ReferenceGain(p.source_eve, 4 + eve, i, where);
  return {std::log2(1.0 + p.a * g_su / (p.b * x + p.c)),
          std::log2(1.0 + p.s * z / (p.j * g_ue + p.c))};
}

// The vectorized kernel draws the documented samples on every instruction set: sample by sample
// (instantaneous secrecy rates, and E's rate alone at a position draw) and in the summed moments
// (from a batch other than the first, ending inside a batch), within a few ulp of libmvec's
// against glibc's scalar functions, for every model on each link.
TEST(TruthKernel, EverySampleIsTheDocumentedOneOnEveryInstructionSet) {
  const Scenario s = MakeScenario({{"sigma_rsi2_dbm", -70.0}});
  const std::vector<TruthValues> models = {
      {{"truth_su_k_db", 10.0}},
      {{"truth_se_m", 2.0}},
      {{"truth_se_m", 0.5}},
      {{"truth_se_m", 7.5}},
      {{"truth_se_k_db", -3.0}},
      {{"truth_su_k_db", 10.0},
       {"truth_ue_k_db", 10.0},
       {"truth_se_m", 2.5},
       {"truth_rsi_k_db", 3.0}},
  };
  const SampleStream where{0x5eedull, 6, 13};
  const std::uint64_t count = 3 * kBatchPairs + 17, first = 2 * kBatchPairs;
  std::vector<double> out(count);
  int isas = 0;
  for (const TruthValues& values : models) {
    const Truth t = MakeTruth(values, s);
    const TruthSlotSampler p = SlotUnder(t, s, {120, -40}, s.source_power_max_w, s.jam_power_avg_w);
    TruthSlotSampler at_position = p;
    at_position.eve_position = 5;
    long double su = 0, sse = 0, ss = 0, se_at = 0;
    for (std::uint64_t i = first; i < first + count; ++i) {
      const TruthRates r = ReferenceTruthSample(p, where, i);
      su += static_cast<long double>(r.u - p.ref_u);
      sse += static_cast<long double>((r.e - p.ref_e) * (r.e - p.ref_e));
      ss += static_cast<long double>(std::max(r.u - r.e, 0.0) - p.ref_s);
      se_at += static_cast<long double>(ReferenceTruthSample(at_position, where, i).e - p.ref_e);
    }
    const double n = static_cast<double>(count), scale = std::max(1.0, p.ref_u + p.ref_e);
    isas = 0;
    for (Isa isa : {Isa::kBaseline, Isa::kAvx2, Isa::kAvx512}) {
      if (!IsaSupported(isa)) continue;
      ++isas;
      SampleInstantSecrecyTruth(p, where, count, out.data(), isa);
      for (std::uint64_t i = 0; i < count; ++i) {
        const TruthRates r = ReferenceTruthSample(p, where, i);
        ASSERT_NEAR(out[i], std::max(r.u - r.e, 0.0),
                    1e-12 * std::max(1.0, std::abs(r.u) + std::abs(r.e)))
            << t.Describe() << " sample " << i << " on " << IsaName(isa);
      }
      const RateMoments m = SampleSlotTruth(p, where, first, count, isa);
      ASSERT_EQ(m.count, static_cast<std::int64_t>(count));
      EXPECT_NEAR(m.sum_u / n, static_cast<double>(su) / n, 1e-12 * scale) << IsaName(isa);
      EXPECT_NEAR(m.sumsq_e / n, static_cast<double>(sse) / n, 1e-12 * scale * scale);
      EXPECT_NEAR(m.sum_s / n, static_cast<double>(ss) / n, 1e-12 * scale) << IsaName(isa);
      TruthSlotSampler shifted = at_position;
      shifted.ref_e = p.ref_e;
      const RateMoments e = SampleEveRateTruth(shifted, where, first, count, isa);
      EXPECT_NEAR(e.sum_e / n, static_cast<double>(se_at) / n, 1e-12 * scale) << IsaName(isa);
      EXPECT_EQ(e.sum_u, 0.0);
    }
  }
  EXPECT_GE(isas, 1);
}

// Named streams: the S-E draws do not depend on the S-U model (and so R_E is bit for bit the same
// under either). A sample's value does not depend on where a call starts or ends (every batch is
// computed whole), so results are bit-identical however the samples are split over calls.
TEST(TruthKernel, EachLinkDrawsFromItsOwnStreamAndSamplesDoNotDependOnTheSplit) {
  const Scenario s = MakeScenario({});
  const Eigen::Vector2d q(120, -40);
  const TruthSlotSampler a = SlotUnder(MakeTruth({{"truth_su_k_db", 10.0}, {"truth_se_m", 2.0}}, s),
                                       s, q, s.source_power_avg_w, s.jam_power_avg_w);
  const TruthSlotSampler b = SlotUnder(MakeTruth({{"truth_su_k_db", 0.0}, {"truth_se_m", 2.0}}, s),
                                       s, q, s.source_power_avg_w, s.jam_power_avg_w);
  const RateMoments ma = SampleSlotTruth(a, {9, 1, 4}, 512, 4096);
  const RateMoments mb = SampleSlotTruth(b, {9, 1, 4}, 512, 4096);
  EXPECT_TRUE(SameBits(ma.sum_e, mb.sum_e) && SameBits(ma.sumsq_e, mb.sumsq_e));
  EXPECT_FALSE(SameBits(ma.sum_u, mb.sum_u));
  // Samples [512, 4608) are the same whether drawn in one call or two.
  RateMoments parts = SampleSlotTruth(a, {9, 1, 4}, 512, 2048);
  parts.Add(SampleSlotTruth(a, {9, 1, 4}, 2560, 2048));
  EXPECT_NEAR(parts.sum_u, ma.sum_u, 1e-12 * std::abs(ma.sumsq_u) + 1e-12);
  EXPECT_EQ(parts.count, ma.count);
  // The first 300 samples are the same bits whether the call ends inside their batch or later.
  std::vector<double> short_run(300), long_run(1000);
  SampleInstantSecrecyTruth(a, {9, 1, 4}, short_run.size(), short_run.data());
  SampleInstantSecrecyTruth(a, {9, 1, 4}, long_run.size(), long_run.data());
  EXPECT_EQ(std::memcmp(short_run.data(), long_run.data(), sizeof(double) * short_run.size()), 0);
}

void ExpectBitIdentical(const Eigen::VectorXd& x, const Eigen::VectorXd& y, const char* what) {
  ASSERT_EQ(x.size(), y.size()) << what;
  EXPECT_EQ(std::memcmp(x.data(), y.data(), sizeof(double) * static_cast<size_t>(x.size())), 0)
      << what;
}

TEST(TruthEvaluate, ResultsAreBitIdenticalForAnyThreadCount) {
  const Scenario s = MakeScenario({{"t_s", 20.0}, {"q0_y_m", -300.0}, {"qf_y_m", 300.0}});
  const Design d = Line(s);
  const Truth t = MakeTruth({{"truth_su_k_db", 3.0},
                             {"truth_se_m", 1.5},
                             {"truth_rsi_k_db", 0.0},
                             {"truth_kappa", 2.2},
                             {"truth_eve_radius_m", 60.0}},
                            s);
  EvaluationOptions o;
  o.eve_positions = 3;
  o.samples_per_slot = 3 * kEvaluationChunkSamples + 1000;
  o.flights = 300;
  o.seed = 11;
  Evaluation ev[2];
  for (int k = 0; k < 2; ++k) {
    o.threads = k + 1;
    ev[k] = Evaluate(s, d, o, t);
  }
  ExpectBitIdentical(ev[0].rate_u_mc, ev[1].rate_u_mc, "rate_u_mc");
  ExpectBitIdentical(ev[0].rate_e_stderr, ev[1].rate_e_stderr, "rate_e_stderr");
  ExpectBitIdentical(ev[0].secrecy_instant_mc, ev[1].secrecy_instant_mc, "secrecy_instant_mc");
  ExpectBitIdentical(ev[0].rate_u_exact, ev[1].rate_u_exact, "rate_u_exact");
  ExpectBitIdentical(ev[0].flight_bits, ev[1].flight_bits, "flight_bits");
  ExpectBitIdentical(ev[0].ee_batch_bits_per_j, ev[1].ee_batch_bits_per_j, "ee_batch");
  ExpectBitIdentical(ev[0].eve_ee_bits_per_j, ev[1].eve_ee_bits_per_j, "eve_ee_bits_per_j");
  ExpectBitIdentical(ev[0].eve_x_m, ev[1].eve_x_m, "eve_x_m");
  EXPECT_EQ(ev[0].eve_ee_bits_per_j.size(), 3);
  EXPECT_TRUE(SameBits(ev[0].ee_ergodic_bits_per_j, ev[1].ee_ergodic_bits_per_j));
  EXPECT_TRUE(SameBits(ev[0].ee_bound_excess_u_bits_per_j, ev[1].ee_bound_excess_u_bits_per_j));
  EXPECT_EQ(ev[0].finding_slots_u, ev[1].finding_slots_u);
  EXPECT_EQ(ev[0].truth_model,
            "S-U Rician K = 3 dB; S-E Nakagami m = 1.5; RSI Rician K = 0 dB; kappa = 2.2; E "
            "within 60 m");
  // The evaluation is the truth's, not the paper's: the exact rates differ from the closed forms.
  const Evaluation paper = Evaluate(s, d, o);
  EXPECT_NE(paper.rate_e_exact[0], ev[0].rate_e_exact[0]);
  EXPECT_FALSE(paper.IsTruthModel());
}

// A truth model at the paper's values takes the paper's path: the same numbers bit for bit.
TEST(TruthEvaluate, ThePapersTruthIsThePapersEvaluationBitForBit) {
  const Scenario s = MakeScenario({{"t_s", 10.0}, {"q0_y_m", -150.0}, {"qf_y_m", 150.0}});
  const Design d = Line(s);
  EvaluationOptions o;
  o.samples_per_slot = 5000;
  o.flights = 100;
  const Evaluation a = Evaluate(s, d, o);
  const Evaluation b =
      Evaluate(s, d, o, MakeTruth({{"truth_kappa", s.kappa}, {"truth_eve_radius_m", 0.0}}, s));
  ExpectBitIdentical(a.rate_u_mc, b.rate_u_mc, "rate_u_mc");
  ExpectBitIdentical(a.rate_e_mc, b.rate_e_mc, "rate_e_mc");
  ExpectBitIdentical(a.flight_bits, b.flight_bits, "flight_bits");
  EXPECT_FALSE(b.IsTruthModel());
  EXPECT_TRUE(b.finding_slots_u.empty());
}

// Jensen turned around: with a Rayleigh-like S-U link (K = -20 dB) the UAV's true ergodic rate
// lies below the LoS rate, so the paper's "lower bound" (5) exceeds it in every slot with signal,
// a finding that the audit records slot by slot; the bound EE overstates the true EE, all of it
// through (5). With a strong LoS (K = 40 dB) (5) holds again.
TEST(TruthEvaluate, TheAuditRecordsWhereTheBoundFailsUnderTheTruth) {
  const Scenario s = MakeScenario(
      {{"t_s", 10.0}, {"q0_y_m", -150.0}, {"qf_y_m", 150.0}, {"sigma_rsi2_dbm", -120.0}});
  const Design d = Line(s);
  EvaluationOptions o;
  o.samples_per_slot = 20'000;
  o.flights = 0;
  const Evaluation weak = Evaluate(s, d, o, MakeTruth({{"truth_su_k_db", -20.0}}, s));
  ASSERT_TRUE(weak.IsTruthModel());
  EXPECT_EQ(weak.finding_slots_u.size(), static_cast<size_t>(s.num_slots));
  EXPECT_TRUE(weak.finding_slots_e.empty());
  EXPECT_FALSE(weak.bound_holds);
  for (int i = 0; i < s.num_slots; ++i) {
    // The truth's exact rate (numerical integration) is below the bound, as Jensen says.
    EXPECT_LT(weak.rate_u_exact[i], weak.rate_u_bound[i]);
  }
  EXPECT_GT(weak.ee_bound_excess_bits_per_j, 5 * weak.ee_bound_excess_ci95);
  EXPECT_GT(weak.ee_bound_excess_u_bits_per_j, 5 * weak.ee_bound_excess_u_ci95);
  // (6) holds, so replacing it by the truth only lowers E's rate and raises the EE.
  EXPECT_LT(weak.ee_bound_excess_e_bits_per_j, 0.0);

  const Evaluation strong = Evaluate(s, d, o, MakeTruth({{"truth_su_k_db", 40.0}}, s));
  EXPECT_TRUE(strong.finding_slots_u.empty());
  EXPECT_TRUE(strong.finding_slots_e.empty());
  EXPECT_TRUE(strong.bound_holds);
}

TEST(TruthEvaluate, FloatPrecisionIsRefusedUnderATruthModel) {
  const Scenario s = MakeScenario({{"t_s", 10.0}, {"q0_y_m", -150.0}, {"qf_y_m", 150.0}});
  EvaluationOptions o;
  o.precision = Precision::kFloat;
  o.samples_per_slot = 1000;
  EXPECT_THROW(Evaluate(s, Line(s), o, MakeTruth({{"truth_se_m", 2.0}}, s)), InputError);
}

// E's position draws are uniform in the disc: inside it, r^2 / R^2 ~ U(0, 1) (mean 1/2, sd
// 1/sqrt(12)), the angle uniform (a quarter in each quadrant), centred on the nominal position.
TEST(TruthEvePosition, DrawsAreUniformInTheDisc) {
  const Scenario s = MakeScenario({});
  const Truth t = MakeTruth({{"truth_eve_radius_m", 150.0}}, s);
  constexpr int kDraws = kMaxEvePositions;
  double sum_r2 = 0, sum_x = 0, sum_y = 0;
  int quadrant[4] = {0, 0, 0, 0};
  for (int p = 0; p < kDraws; ++p) {
    const Eigen::Vector2d d = DrawEvePosition(t, s.eve_m, 3, 7, p) - s.eve_m;
    ASSERT_LE(d.norm(), 150.0 * (1 + 1e-15));
    sum_r2 += d.squaredNorm() / (150.0 * 150.0);
    sum_x += d.x(), sum_y += d.y();
    ++quadrant[(d.x() >= 0 ? 0 : 1) + (d.y() >= 0 ? 0 : 2)];
  }
  const double n = kDraws;
  EXPECT_NEAR(sum_r2 / n, 0.5, 4 / std::sqrt(12 * n));
  EXPECT_NEAR(sum_x / n, 0.0, 4 * 75.0 / std::sqrt(n));  // sd of x: R / 2
  EXPECT_NEAR(sum_y / n, 0.0, 4 * 75.0 / std::sqrt(n));
  for (int c : quadrant) EXPECT_NEAR(c / n, 0.25, 4 * std::sqrt(0.25 * 0.75 / n));
  // Another design stream, other positions (the stream names the realization).
  EXPECT_NE(DrawEvePosition(t, s.eve_m, 3, 7, 0), DrawEvePosition(t, s.eve_m, 3, 8, 0));
}

// The EE conditional on each drawn position is the exact one at that position, from the
// references (numerical integration) of the world with E there.
TEST(TruthEvePosition, ConditionalEeAgreesWithTheReferencesAtEachPosition) {
  const Scenario s = MakeScenario({{"t_s", 20.0}, {"q0_y_m", -300.0}, {"qf_y_m", 300.0}});
  const Design d = Line(s);
  const Truth t = MakeTruth({{"truth_eve_radius_m", 120.0}, {"truth_se_m", 2.0}}, s);
  EvaluationOptions o;
  o.samples_per_slot = 2 * kEvaluationChunkSamples;
  o.eve_positions = 6;
  o.flights = 0;
  o.threads = 2;
  const Evaluation ev = Evaluate(s, d, o, t);
  ASSERT_EQ(ev.eve_ee_bits_per_j.size(), 6);
  const DesignMetrics metrics = ComputeMetrics(s, d);
  for (int w = 0; w < 6; ++w) {
    const Eigen::Vector2d at(ev.eve_x_m[w], ev.eve_y_m[w]);
    EXPECT_LE((at - s.eve_m).norm(), 120.0 * (1 + 1e-15));
    const Scenario world = TrueScenario(s, t, at);
    double sum = 0;
    for (int i = 0; i < s.num_slots; ++i) {
      const SlotLink l = MakeSlotLink(world, d.q_m.row(i + 1).transpose(), d.p_s_w[i], d.p_u_w[i]);
      const double ru =
          fading::ErgodicRateReference(t.source_uav, l.signal_u_w, t.rsi, l.rsi_u_w, l.noise_w);
      const double re =
          fading::ErgodicRateReference(t.source_eve, l.signal_e_w, t.uav_eve, l.jam_e_w, l.noise_w);
      sum += std::max(0.0, ru - re);
    }
    const double exact = s.bandwidth_hz * s.slot_s * sum / metrics.energy_j_total;
    // Both quadratures are accurate to about 1e-13 (fading_reference.h).
    EXPECT_NEAR(ev.eve_ee_bits_per_j[w], exact, 1e-10 * exact) << "position " << w;
  }
  EXPECT_GE(ev.eve_ee_q50.estimate, ev.eve_ee_q05.estimate);
  EXPECT_NEAR(ev.eve_ee_mean_bits_per_j, ev.eve_ee_bits_per_j.mean(), 1e-9);
}

}  // namespace
}  // namespace uavsec
