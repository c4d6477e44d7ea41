// Drives the uavsec binary on what its command line and input files mean: no option or key is
// ever guessed from a prefix, seeds and streams are whole numbers in range and stored exactly,
// every scenario key has a range and planning at the edges of the ranges is silent and finite,
// a design file without t_s or dt_s is named as such, and defaulted scenario keys are recorded.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

#include "support/run_cli.h"
#include "uavsec/error.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/model/scenario.h"
#include "uavsec/plan/planner.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::RunCli;

class InputCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    dir_ = fs::temp_directory_path() / ("uavsec_input_" + std::to_string(::getpid()) + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name)) << text;
    return Path(name);
  }
  // A small planned design (30 slots), every scenario key stored.
  std::string Design(const std::string& name = "design.h5") const {
    const auto r = RunCli("plan --algorithm NP/T --t_s 60 --dt_s 2 --quiet --out " + Path(name));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return Path(name);
  }
  // A campaign of one point and one algorithm, 20 slots.
  std::string Campaign(const std::string& campaign_keys, const std::string& more = "") const {
    return Write("c.ini", "[campaign]\nalgorithms = P/BET\nsamples_per_slot = 4096\nflights = 0\n" +
                              campaign_keys + "\n[scenario]\nt_s = 40\ndt_s = 2\n" + more);
  }
  fs::path dir_;
};

// Exit 2 and one line on stderr that contains `mention`; nothing on stdout.
void ExpectInvalid(const CliResult& r, const std::string& mention) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(mention), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

bool HasEvaluation(const std::string& path) {
  return h5::Exists(h5::OpenFile(path, false), "evaluation");
}

// --p_u_avg is a prefix of --p_u_avg_dbm only: Boost's guessing would take it for that key (and
// its value in dBm). Every command refuses it, and every other abbreviation, by name.
TEST_F(InputCli, NoCommandGuessesAnOptionFromItsPrefix) {
  const std::string plan = "plan --algorithm NP/T --t_s 60 --dt_s 2 --quiet --out " + Path("x.h5");
  ExpectInvalid(RunCli(plan + " --p_u_avg 0.01"), "unrecognised option '--p_u_avg'");
  ExpectInvalid(RunCli(plan + " --qui"), "'--qui'");
  EXPECT_FALSE(fs::exists(Path("x.h5")));

  ExpectInvalid(RunCli("scenario show --p_u_avg 0.01"), "unrecognised option '--p_u_avg'");
  EXPECT_EQ(RunCli("scenario show --p_u_avg_dbm 0.01").exit_code, 0);

  const std::string design = Design();
  const std::string evaluate = "evaluate " + design + " --quiet --samples-per-slot 4096";
  ExpectInvalid(RunCli(evaluate + " --p_u_avg 0.01"), "unrecognised option '--p_u_avg'");
  ExpectInvalid(RunCli("evaluate " + design + " --quiet --samples 4096"), "'--samples'");
  EXPECT_FALSE(HasEvaluation(design));

  const std::string campaign = "campaign run " + Campaign("seed = 1") + " --dry-run";
  ExpectInvalid(RunCli(campaign + " --p_u_avg 0.01"), "unrecognised option '--p_u_avg'");
  ExpectInvalid(RunCli(campaign + " --thread 2"), "'--thread'");
  const auto ok = RunCli(campaign + " --threads 2");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST_F(InputCli, NoFileGuessesAKeyFromItsPrefix) {
  ExpectInvalid(RunCli("scenario show " + Write("s.ini", "p_u_avg = 0.01\n")), "'p_u_avg'");
  const std::string run = "campaign run --dry-run ";
  ExpectInvalid(RunCli(run + Campaign("", "p_u_avg = 0.01\n")), "'p_u_avg'");
  ExpectInvalid(RunCli(run + Campaign("replication = 2")),
                "campaign key 'replication' in [campaign] is unknown");
  ExpectInvalid(RunCli(run + Campaign("", "[sweep]\np_u_avg = 0 10\n")),
                "'sweep.p_u_avg' is not a scenario key");
}

struct BadNumber {
  std::string option;
  std::string value;  // shell-quoted
  std::string message;
};

class EvaluateRejectsSeedOrStream : public InputCli,
                                    public ::testing::WithParamInterface<BadNumber> {};

TEST_P(EvaluateRejectsSeedOrStream, NamingTheOptionAndTheRange) {
  const BadNumber b = GetParam();
  const std::string design = Design();
  ExpectInvalid(
      RunCli("evaluate " + design + " --quiet --samples-per-slot 4096 " + b.option + " " + b.value),
      b.message);
  EXPECT_FALSE(HasEvaluation(design));
}

const std::string kSeedRange = "must be a whole number in [0, 18446744073709551615]";
const std::string kStreamRange = "must be a whole number in [0, 4294967295]";

INSTANTIATE_TEST_SUITE_P(
    Inputs, EvaluateRejectsSeedOrStream,
    ::testing::Values(BadNumber{"--seed", "-1", "--seed = '-1' " + kSeedRange},
                      BadNumber{"--seed", "18446744073709551616", kSeedRange},
                      BadNumber{"--seed", "1e3", kSeedRange}, BadNumber{"--seed", "+5", kSeedRange},
                      BadNumber{"--seed", "0x10", kSeedRange},
                      BadNumber{"--seed", "' 5'", kSeedRange},
                      BadNumber{"--seed", "''", kSeedRange},
                      BadNumber{"--stream", "-1", "--stream = '-1' " + kStreamRange},
                      BadNumber{"--stream", "4294967296", kStreamRange},
                      BadNumber{"--stream", "2.0", kStreamRange}),
    [](const ::testing::TestParamInfo<BadNumber>& p) { return "case" + std::to_string(p.index); });

// The largest seed and stream are taken as given and stored exactly: the seed as an unsigned
// 64-bit attribute (a double or an int64 could not hold it).
TEST_F(InputCli, LargestSeedAndStreamAreStoredExactly) {
  const std::string design = Design();
  const auto r = RunCli("evaluate " + design +
                        " --quiet --samples-per-slot 4096 --flights 0 --seed 18446744073709551615 "
                        "--stream 4294967295");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const h5::Object g = h5::OpenGroup(h5::OpenFile(design, false), "evaluation");
  EXPECT_EQ(h5::ReadUint64Attribute(g, "seed"), UINT64_MAX);
  EXPECT_EQ(h5::ReadIntAttribute(g, "stream"), 4294967295);
  const auto info = RunCli("info " + design);
  EXPECT_NE(info.out.find("seed                         18446744073709551615"), std::string::npos)
      << info.out;
}

// Files that stored seeds as int64 hold the upper half as negative numbers: read back as bits.
TEST_F(InputCli, SeedsStoredAsInt64AreReadAsTheirBits) {
  {
    const h5::Object f = h5::CreateFile(Path("old.h5"));
    h5::WriteAttribute(f, "seed", std::int64_t{-1});
    h5::WriteAttribute(f, "small", std::int64_t{7});
    h5::WriteAttribute(f, "not_an_integer", 7.0);
  }
  const h5::Object f = h5::OpenFile(Path("old.h5"), false);
  EXPECT_EQ(h5::ReadUint64Attribute(f, "seed"), UINT64_MAX);
  EXPECT_EQ(h5::ReadUint64Attribute(f, "small"), 7u);
  EXPECT_THROW(h5::ReadUint64Attribute(f, "not_an_integer"), FileError);
}

class CampaignRejectsSeed : public InputCli, public ::testing::WithParamInterface<std::string> {};

TEST_P(CampaignRejectsSeed, NamingTheKeyAndTheRange) {
  ExpectInvalid(RunCli("campaign run --dry-run " + Campaign("seed = " + GetParam())),
                "campaign key 'seed' in [campaign] = '" + GetParam() + "' " + kSeedRange);
}

INSTANTIATE_TEST_SUITE_P(Inputs, CampaignRejectsSeed,
                         ::testing::Values("-1", "18446744073709551616", "1e3", "1.5", "seven"));

// SplitMix64 (Steele, Lea and Flood 2014; Vigna's splitmix64.c), written out here as the
// reference: output k is the mix of seed + k * 0x9E3779B97F4A7C15.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

// Replication r of a campaign is evaluated with output r + 1 of SplitMix64 seeded with the
// campaign seed, stored exactly; here the campaign seed and the first job seed are >= 2^63, which
// int64 storage turned negative.
TEST_F(InputCli, CampaignJobSeedsAreSplitMix64OfTheCampaignSeedStoredUnsigned) {
  SplitMix64 known(1234567);  // splitmix64.c's first outputs for seed 1234567
  ASSERT_EQ(known.Next(), 6457827717110365317ull);
  ASSERT_EQ(known.Next(), 3203168211198807973ull);
  ASSERT_EQ(known.Next(), 9817491932198370423ull);

  const std::uint64_t seed = 18446744073709551557ull;
  const auto r =
      RunCli("campaign run " + Campaign("seed = 18446744073709551557\nreplications = 2") +
             " --out " + Path("run") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  SplitMix64 expected(seed);
  for (const char* job : {"job-000000.h5", "job-000001.h5"}) {
    const h5::Object f = h5::OpenFile((dir_ / "run" / "jobs" / job).string(), false);
    const std::uint64_t want = expected.Next();
    EXPECT_EQ(h5::ReadUint64Attribute(h5::OpenGroup(f, "evaluation"), "seed"), want) << job;
  }
  // Stored unsigned: an int64 attribute would show as negative.
  const std::uint64_t first = SplitMix64(seed).Next();
  ASSERT_GE(first, std::uint64_t{1} << 63);
  const auto info = RunCli("info " + (dir_ / "run" / "jobs" / "job-000000.h5").string());
  EXPECT_NE(info.out.find("seed                         " + std::to_string(first) + "\n"),
            std::string::npos)
      << info.out;
}

// Values whose linear or SI value would be infinite, zero or beyond what the solvers handle are
// refused before any work, naming the key and its range.
TEST_F(InputCli, ValuesOutsideTheirRangeAreRefusedBeforeAnyWork) {
  const std::string plan = "plan --algorithm 'P&T' --quiet --out " + Path("x.h5") + " ";
  ExpectInvalid(RunCli(plan + "--rho0_db 1e300"),
                "scenario key 'rho0_db' = 1e+300 is out of range: must be in [-150, 0]");
  ExpectInvalid(RunCli(plan + "--noise_dbm -4000"), "'noise_dbm' = -4000");
  ExpectInvalid(RunCli(plan + "--p_u_max_dbm 400"), "'p_u_max_dbm' = 400");
  ExpectInvalid(RunCli(plan + "--v_max_mps 1e200"),
                "'v_max_mps' = 1e+200 is out of range: must be in [1, 200]");
  ExpectInvalid(RunCli(plan + "--v0_mps 1e-300"), "'v0_mps' = 1e-300 is out of range");
  // Without blade power and with a vanishing drag, Ceres' loss correction aborts.
  ExpectInvalid(RunCli(plan + "--p0_w 0 --d0 1e-300"),
                "'p0_w' = 0 is out of range: must be in [0.1, 100000]");
  ExpectInvalid(RunCli(plan + "--solidity 0"), "'solidity' = 0 is out of range: must be in (0, 1]");
  ExpectInvalid(RunCli(plan + "--eve_x_m 0.5 --eve_y_m 0"), "at least 1 m from the source");
  EXPECT_FALSE(fs::exists(Path("x.h5")));
  ExpectInvalid(RunCli("campaign run --dry-run " + Campaign("", "[sweep]\nv_max_mps = 40 1e200\n")),
                "point 1 (v_max_mps = ");
}

// Each command names what was wrong as the user wrote it: the flag, or the campaign key and its
// section; "scenario key" only for scenario keys.
TEST_F(InputCli, OptionRangesNameTheFlagOrTheCampaignKey) {
  const std::string design = Design();
  ExpectInvalid(RunCli("evaluate " + design + " --quiet --samples-per-slot 0"),
                "--samples-per-slot = 0 must be in [2, 1e12]");
  ExpectInvalid(RunCli("evaluate " + design + " --quiet --rel-stderr 1"),
                "--rel-stderr = 1 must be in (0, 1)");
  EXPECT_FALSE(HasEvaluation(design));
  ExpectInvalid(RunCli("plan --algorithm NP/T --max-iterations 0 --quiet --out " + Path("x.h5")),
                "--max-iterations = 0 must be in [1, 100000]");
  ExpectInvalid(RunCli("plan --algorithm NP/T --threads 1025 --quiet --out " + Path("x.h5")),
                "--threads = 1025 must be in [1, 1024]");
  EXPECT_FALSE(fs::exists(Path("x.h5")));
  ExpectInvalid(RunCli("campaign run --dry-run --threads 0 " + Campaign("")),
                "--threads = 0 must be in [1, 1024]");
  for (const auto& [line, message] : std::vector<std::pair<std::string, std::string>>{
           {"samples_per_slot = 1",
            "campaign key 'samples_per_slot' in [campaign] = 1 must be "
            "in [2, 1e12]"},
           {"max_iterations = 0",
            "campaign key 'max_iterations' in [campaign] = 0 must be in "
            "[1, 100000]"},
           {"flights = 20000000",
            "campaign key 'flights' in [campaign] = 20000000 must be in "
            "[0, 1e7]"},
           {"rel_stderr = 0", "campaign key 'rel_stderr' in [campaign] = 0 must be in (0, 1)"}}) {
    const auto r = RunCli("campaign run --dry-run " +
                          Write("r.ini", "[campaign]\nalgorithms = P/BET\n" + line + "\n"));
    ExpectInvalid(r, message);
    EXPECT_EQ(r.err.find("scenario key"), std::string::npos) << r.err;
  }
  ExpectInvalid(RunCli("campaign run --dry-run " + Campaign("", "h_m = 0\n")),
                "scenario key 'h_m' = 0 is out of range: must be in [1, 10000]");
}

// `evaluate` without option flags and a campaign without option keys evaluate alike: the
// options recorded in the two evaluation groups agree (seed, stream and threads aside, which a
// campaign sets per job), and are the documented defaults.
TEST_F(InputCli, EvaluateAndCampaignRunEvaluateWithTheSameDefaults) {
  const auto p = RunCli("plan --algorithm P/BET --t_s 40 --dt_s 2 --quiet --out " + Path("d.h5"));
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto e = RunCli("evaluate " + Path("d.h5") + " --quiet");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const std::string campaign =
      Write("defaults.ini", "[campaign]\nalgorithms = P/BET\n[scenario]\nt_s = 40\ndt_s = 2\n");
  const auto c = RunCli("campaign run " + campaign + " --out " + Path("run") + " --quiet");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const h5::Object fe = h5::OpenFile(Path("d.h5"), false);
  const h5::Object fc = h5::OpenFile((dir_ / "run" / "jobs" / "job-000000.h5").string(), false);
  const h5::Object ge = h5::OpenGroup(fe, "evaluation"), gc = h5::OpenGroup(fc, "evaluation");
  for (const char* name : {"samples_per_slot", "max_samples_per_slot", "flights_requested"}) {
    EXPECT_EQ(h5::ReadIntAttribute(ge, name), h5::ReadIntAttribute(gc, name)) << name;
  }
  EXPECT_EQ(h5::ReadDoubleAttribute(ge, "rel_stderr_target"),
            h5::ReadDoubleAttribute(gc, "rel_stderr_target"));
  for (const char* name : {"precision", "kernel_isa"}) {
    EXPECT_EQ(h5::ReadStringAttribute(ge, name), h5::ReadStringAttribute(gc, name)) << name;
  }
  // evaluate --help: 1e6 samples per slot, 10,000 flights, no precision target, double precision.
  EXPECT_EQ(h5::ReadIntAttribute(ge, "samples_per_slot"), 1'000'000);
  EXPECT_EQ(h5::ReadIntAttribute(ge, "flights_requested"), 10'000);
  EXPECT_EQ(h5::ReadDoubleAttribute(ge, "rel_stderr_target"), 0.0);
  EXPECT_EQ(h5::ReadStringAttribute(ge, "precision"), "double");
}

class PlanAtRangeEdges : public InputCli, public ::testing::WithParamInterface<std::string> {};

// P&T (which also runs NJ/T, NP/T and P/BET as its starts) at the edges of the key ranges: exit
// 0, nothing on stderr with --quiet (no solver logging), finite non-negative EE; the evaluation
// of the design is silent too and its bounds hold.
TEST_P(PlanAtRangeEdges, IsSilentAndFinite) {
  const auto r = RunCli("plan --algorithm 'P&T' --quiet --out " + Path("d.h5") + " " + GetParam());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  {
    const h5::Object f = h5::OpenFile(Path("d.h5"), false);
    for (const char* ee : {"ee_bound_bits_per_j", "ee_exact_bits_per_j"}) {
      const double v = h5::ReadDoubleAttribute(f, ee);
      EXPECT_TRUE(std::isfinite(v) && v >= 0.0) << ee << " = " << v;
    }
  }
  const auto e = RunCli("evaluate " + Path("d.h5") + " --samples-per-slot 4096 --flights 100 -q");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_TRUE(e.err.empty()) << e.err;
  const h5::Object g = h5::OpenGroup(h5::OpenFile(Path("d.h5"), false), "evaluation");
  EXPECT_TRUE(std::isfinite(h5::ReadDoubleAttribute(g, "ee_ergodic_bits_per_j")));
  EXPECT_EQ(h5::ReadIntAttribute(g, "bound_holds"), 1);
}

const std::string kSmall = "--t_s 60 --dt_s 2 ";
INSTANTIATE_TEST_SUITE_P(
    Edges, PlanAtRangeEdges,
    ::testing::Values(
        kSmall + "--v0_mps 0.1", kSmall + "--v0_mps 50", kSmall + "--v_max_mps 200",
        kSmall + "--v_max_mps 1 --qf_y_m -760",
        // The shortest slots, near S so that the trajectory has something to gain.
        "--t_s 0.5 --dt_s 0.01 --q0_x_m 0 --q0_y_m 0 --qf_x_m 10 --qf_y_m 0 --v0_mps 0.1",
        "--t_s 60 --dt_s 10 --v0_mps 0.1 --v_max_mps 200", kSmall + "--h_m 1", kSmall + "--h_m 1e4",
        kSmall + "--rho0_db -150", kSmall + "--rho0_db 0",
        kSmall + "--p_s_avg_dbm -100 --p_s_max_dbm -100 --p_u_avg_dbm -100 --p_u_max_dbm -100",
        kSmall + "--p_s_avg_dbm 60 --p_s_max_dbm 60 --p_u_avg_dbm 60 --p_u_max_dbm 60",
        kSmall + "--noise_dbm -200", kSmall + "--noise_dbm 0", kSmall + "--sigma_rsi2_dbm -200",
        kSmall + "--sigma_rsi2_dbm 0", kSmall + "--kappa 6", kSmall + "--bandwidth_hz 1",
        kSmall + "--bandwidth_hz 1e10", kSmall + "--epsilon 1e-12", kSmall + "--epsilon 0.5",
        // The propulsion powers at their floors, without drag or with a vanishing one (the
        // blade term alone keeps Ceres' loss correction away from a zero derivative).
        kSmall + "--p0_w 0.1 --d0 1e-300", kSmall + "--p0_w 0.1 --pi_w 0.1 --d0 0",
        kSmall + "--p0_w 1e5 --pi_w 1e5", kSmall + "--u_tip_mps 10 --v0_mps 0.1 --v_max_mps 200",
        kSmall + "--u_tip_mps 300",
        kSmall + "--d0 10 --rho_kgpm3 2 --solidity 1 --rotor_area_m2 1e3",
        kSmall + "--rho_kgpm3 0.01 --rotor_area_m2 1e-4", kSmall + "--solidity 1e-300",
        "--t_s 1500 --dt_s 10 --v_max_mps 200 --q0_x_m -1e5 --q0_y_m -1e5 --qf_x_m 1e5 "
        "--qf_y_m 1e5 --eve_x_m 1e5 --eve_y_m -1e5",
        kSmall + "--eve_x_m 1 --eve_y_m 0",
        // Every SNR at its smallest, and at its largest.
        kSmall + "--rho0_db -150 --noise_dbm 0 --p_s_avg_dbm -100 --p_s_max_dbm -100",
        kSmall +
            "--rho0_db 0 --noise_dbm -200 --p_s_avg_dbm 60 --p_s_max_dbm 60 --sigma_rsi2_dbm -200"),
    [](const ::testing::TestParamInfo<std::string>& p) {
      return "case" + std::to_string(p.index);
    });

// Ceres reports through glog, on stderr, e.g. one warning per non-finite residual; the library
// silences it. A hover induced velocity far below its range makes Ceres meet such residuals.
TEST(SolverLogging, NeverReachesStderr) {
  Scenario s = MakeScenario({{"t_s", 60.0}, {"dt_s", 2.0}});
  s.uav.hover_induced_velocity_mps = 1e-160;
  ::testing::internal::CaptureStderr();
  Plan(s, Algorithm::kNoPowerControl, PlannerOptions{});
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(err.empty()) << err.substr(0, 500);
}

// A file of a design: q_m the constant-speed line of the default scenario in `slots` slots,
// constant powers, and only the scenario attributes given.
void WriteHandMadeDesign(const std::string& path, int slots,
                         const std::vector<std::pair<std::string, double>>& attributes) {
  const h5::Object f = h5::CreateFile(path);
  std::vector<double> q;
  for (int i = 0; i <= slots; ++i) {
    q.push_back(50.0);
    q.push_back(-800.0 + 1600.0 * i / slots);
  }
  const auto n = static_cast<std::uint64_t>(slots);
  h5::WriteDataset(f, "q_m", q, {n + 1, 2}, "m");
  h5::WriteDataset(f, "p_s_w", std::vector<double>(n, 0.1), {n}, "W");
  h5::WriteDataset(f, "p_u_w", std::vector<double>(n, 0.01), {n}, "W");
  for (const auto& [name, value] : attributes) h5::WriteAttribute(f, name, value);
}

TEST_F(InputCli, DesignWithoutTheSlotAttributesIsAFileErrorNamingIt) {
  WriteHandMadeDesign(Path("no_t.h5"), 20, {{"dt_s", 2.0}});
  WriteHandMadeDesign(Path("no_dt.h5"), 20, {{"t_s", 40.0}});
  for (const auto& [file, message] :
       {std::pair<std::string, std::string>{"no_t.h5", "has no attribute 't_s' (flight time, s)"},
        {"no_dt.h5", "has no attribute 'dt_s' (slot length, s)"}}) {
    const auto r = RunCli("evaluate " + Path(file) + " --samples-per-slot 4096 --quiet");
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("'" + Path(file) + "' " + message + ": cannot tell its number of slots"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_FALSE(HasEvaluation(Path(file)));
  }
}

// Absent scenario keys take their defaults: said on stderr even with --quiet, and recorded.
TEST_F(InputCli, DefaultedScenarioKeysAreReportedAndRecorded) {
  WriteHandMadeDesign(Path("bare.h5"), 20, {{"t_s", 40.0}, {"dt_s", 2.0}, {"kappa", 2.0}});
  const auto r = RunCli("evaluate " + Path("bare.h5") + " --samples-per-slot 4096 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string absent;
  for (const ScenarioKey& key : kScenarioKeys) {
    // An extension of the model (a_max_mps2) absent from a file is off, not defaulted.
    if (key.name != "t_s" && key.name != "dt_s" && key.name != "kappa" && !key.off_at_default) {
      absent += (absent.empty() ? "" : " ") + std::string(key.name);
    }
  }
  EXPECT_NE(r.err.find("does not set 25 scenario keys"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(": " + absent + "\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  const h5::Object g = h5::OpenGroup(h5::OpenFile(Path("bare.h5"), false), "evaluation");
  EXPECT_EQ(h5::ReadStringAttribute(g, "defaulted_scenario_keys"), absent);

  // A planned design sets every key: nothing to say, and an empty record.
  const std::string design = Design();
  const auto full = RunCli("evaluate " + design + " --samples-per-slot 4096 --quiet");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  EXPECT_TRUE(full.err.empty()) << full.err;
  EXPECT_EQ(h5::ReadStringAttribute(h5::OpenGroup(h5::OpenFile(design, false), "evaluation"),
                                    "defaulted_scenario_keys"),
            "");
}

}  // namespace
}  // namespace uavsec
