// A campaign's [scenario] section is the base of its jobs, not a scenario of its own: a swept key's
// base value is used by no job, so only the jobs' scenarios are validated (issue #25, item 9).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "support/run_cli.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/plan/algorithm.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

// A hop of 40 m at Vmax = 40 m/s: any flight time from 1 s on is feasible, and a few slots plan
// and evaluate in milliseconds.
constexpr const char* kShortHop =
    "[campaign]\nalgorithms = NP/T\nsamples_per_slot = 1024\nflights = 0\n"
    "[scenario]\nq0_y_m = -20\nqf_y_m = 20\n";

class CampaignBaseCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uavsec_campaign_base_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  fs::path dir_;
};

// The one line of a refusal, or a failure.
void ExpectOneLine(const std::string& err) {
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_TRUE(err.ends_with("\n")) << err;
}

// t_s = 2.1 s is not a whole multiple of the base's dt_s = 0.5 s (4.2 slots), but of every swept
// dt_s: 3, 7 and 21 slots.
TEST_F(CampaignBaseCli, SweptSlotLengthsNeedNotFitTheBaseOne) {
  const std::string ini = Write(
      "slots.ini", std::string(kShortHop) + "dt_s = 0.5\nt_s = 2.1\n[sweep]\ndt_s = 0.7 0.3 0.1\n");
  auto r = RunCli("campaign run " + ini + " --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("= 3 jobs"), std::string::npos) << r.out;

  const std::string out = (dir_ / "slots").string();
  r = RunCli("campaign run " + ini + " --out " + out + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::set<std::int64_t> slots;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "jobs")) {
    const h5::Object f = h5::OpenFile(e.path().string(), false);
    EXPECT_EQ(h5::ReadStringAttribute(f, "status"), "ok") << e.path();
    EXPECT_EQ(h5::ReadDoubleAttribute(f, "t_s"), 2.1) << e.path();
    const double dt_s = h5::ReadDoubleAttribute(f, "dt_s");
    const std::int64_t n = h5::ReadIntAttribute(f, "n_slots");
    EXPECT_NEAR(static_cast<double>(n) * dt_s, 2.1, 1e-12) << e.path();
    slots.insert(n);
  }
  EXPECT_EQ(slots, (std::set<std::int64_t>{3, 7, 21}));
}

// A mean source power of 28 dBm is above the base's default peak of 26 dBm, but below both swept
// peaks.
TEST_F(CampaignBaseCli, SweptPeakPowersNeedNotFitTheBaseMean) {
  const std::string ini =
      Write("peaks.ini",
            std::string(kShortHop) + "t_s = 2\np_s_avg_dbm = 28\n[sweep]\np_s_max_dbm = 30 32\n");
  const auto r = RunCli("campaign run " + ini + " --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("= 2 jobs"), std::string::npos) << r.out;
}

// A job whose own scenario is invalid is still refused before any work, in one line naming the
// job's sweep values, the key and what it must be.
TEST_F(CampaignBaseCli, AnInvalidJobIsRefusedNamingItsSweepValuesAndTheRange) {
  struct Case {
    std::string sweep, point, key, range;
  };
  for (const Case& c : {
           // 2.1 / 0.4 = 5.25 slots.
           Case{"t_s = 2.1\n[sweep]\ndt_s = 0.7 0.4", "(dt_s = 0.4)", "'t_s' = 2.1",
                "whole multiple of dt_s = 0.4"},
           Case{"t_s = 2\np_s_avg_dbm = 28\n[sweep]\np_s_max_dbm = 30 27", "(p_s_max_dbm = 27)",
                "'p_s_avg_dbm' = 28", "<= p_s_max_dbm = 27"},
       }) {
    const std::string ini = Write("bad.ini", std::string(kShortHop) + c.sweep + "\n");
    const std::string out = (dir_ / "bad").string();
    const auto r = RunCli("campaign run " + ini + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    ExpectOneLine(r.err);
    for (const std::string& s : {c.point, c.key, c.range}) {
      EXPECT_NE(r.err.find(s), std::string::npos) << s << " in " << r.err;
    }
    EXPECT_FALSE(fs::exists(out));
  }
}

// P&T-exact plans for a known eavesdropper: a point with a planning radius is refused when the
// campaign is read, not recorded as a failed job after the others have run.
TEST_F(CampaignBaseCli, AnAlgorithmThatCannotPlanAPointIsRefusedBeforeAnyWork) {
  const std::string ini =
      Write("exact.ini",
            "[campaign]\nalgorithms = P&T P&T-exact\nsamples_per_slot = 1024\nflights = 0\n"
            "[scenario]\nq0_y_m = -20\nqf_y_m = 20\nt_s = 2\n[sweep]\neve_radius_m = 0 25\n");
  const std::string out = (dir_ / "exact").string();
  const auto r = RunCli("campaign run " + ini + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ExpectOneLine(r.err);
  EXPECT_NE(r.err.find("point 1 (eve_radius_m = 25): P&T-exact plans for a known eavesdropper"),
            std::string::npos)
      << r.err;
  // The algorithms that can plan it, from the registry's rows.
  std::string robust;
  for (const AlgorithmInfo& info : Algorithms()) {
    if (info.eve_uncertainty == EveUncertaintyHandling::kWorstCase) {
      robust += (robust.empty() ? "" : ", ") + info.name;
    }
  }
  ASSERT_EQ(robust, "P&T, NJ/T, NP/T");
  EXPECT_NE(r.err.find("(P&T, NJ/T and NP/T plan for its worst case)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace uavsec
