// Drives the uavsec binary: every rejected input gives exit code 2 (invalid input) or 3 (file)
// and a one-line message that names the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/run_cli.h"

namespace uavsec {
namespace {

using testing::RunCli;
using testing::SourcePath;

std::string WriteTempIni(const std::string& text) {
  static int counter = 0;
  const auto path =
      std::filesystem::temp_directory_path() /
      ("uavsec_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".ini");
  std::ofstream(path) << text;
  return path.string();
}

TEST(ScenarioCli, ShowsTheBuiltInScenarioWithDerivedValues) {
  const auto r = RunCli("scenario show");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("p_s_avg_dbm      = 20"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("n_slots                      = 200"), std::string::npos);
  EXPECT_NE(r.out.find("min_flight_time              = 40 s"), std::string::npos);
  EXPECT_NE(r.out.find("hover_power                  = 168.484 W"), std::string::npos);
}

TEST(ScenarioCli, CommandLineOverridesTheFile) {
  const auto r = RunCli("scenario show " + SourcePath("data/scenarios/paper.ini") + " --t_s 160");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("n_slots                      = 320"), std::string::npos) << r.out;
}

struct BadInput {
  std::string args;
  int exit_code;
  std::string must_mention;
};

class ScenarioCliRejects : public ::testing::TestWithParam<BadInput> {};

TEST_P(ScenarioCliRejects, WithExitCodeAndKeyNamed) {
  const BadInput b = GetParam();
  const auto r = RunCli("scenario show " + b.args);
  EXPECT_EQ(r.exit_code, b.exit_code) << r.err;
  EXPECT_NE(r.err.find(b.must_mention), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, ScenarioCliRejects,
    ::testing::Values(BadInput{"--dt_s 0", 2, "'dt_s'"}, BadInput{"--h_m -100", 2, "'h_m'"},
                      BadInput{"--v_max_mps 0", 2, "'v_max_mps'"},
                      BadInput{"--bandwidth_hz 0", 2, "'bandwidth_hz'"},
                      BadInput{"--t_s 100.3", 2, "'t_s'"}, BadInput{"--t_s 30", 2, "40 s"},
                      BadInput{"--kappa 1.9", 2, "'kappa'"},
                      BadInput{"--p_s_avg_dbm 30", 2, "'p_s_avg_dbm'"},
                      BadInput{"--p_u_avg_dbm 20", 2, "'p_u_avg_dbm'"},
                      BadInput{"--pi_w -5", 2, "'pi_w'"}, BadInput{"--t_s nan", 2, "'t_s'"},
                      BadInput{"--h_m inf", 2, "'h_m'"}, BadInput{"--t_s abc", 2, "'t_s'"},
                      BadInput{"--eve_x_m 0 --eve_y_m 0", 2, "'eve_x_m'"},
                      BadInput{"--no_such_key 3", 2, "no_such_key"}, BadInput{"--t_s", 2, "t_s"},
                      BadInput{"/nonexistent/scenario.ini", 3, "/nonexistent/scenario.ini"},
                      BadInput{WriteTempIni("t_s = 60\nwarp_factor = 9\n"), 2, "'warp_factor'"},
                      BadInput{WriteTempIni("t_s =\n"), 2, "'t_s'"},
                      BadInput{WriteTempIni("t_s = 60\nt_s = 80\n"), 2, "'t_s'"},
                      BadInput{WriteTempIni("kappa = 1\n"), 2, "'kappa'"}),
    [](const ::testing::TestParamInfo<BadInput>& p) { return "case" + std::to_string(p.index); });

TEST(ScenarioCli, UnreadableFileIsAFileError) {
  const std::string path = WriteTempIni("t_s = 60\n");
  std::filesystem::permissions(path, std::filesystem::perms::none);
  const auto r = RunCli("scenario show " + path);
  // root reads files regardless of permission bits; a directory is unreadable as a file for all.
  const auto dir = RunCli("scenario show " + std::filesystem::temp_directory_path().string());
  EXPECT_EQ(dir.exit_code, 3) << dir.err;
  if (::geteuid() != 0) {
    EXPECT_EQ(r.exit_code, 3) << r.err;
  }
}

}  // namespace
}  // namespace uavsec
