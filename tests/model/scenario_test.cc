#include "uavsec/model/scenario.h"

#include <gtest/gtest.h>

#include "support/run_cli.h"
#include "uavsec/error.h"
#include "uavsec/io/ini.h"

namespace uavsec {
namespace {

// Section IV of the paper, converted by hand: 20 dBm = 0.1 W, 26 dBm = 10^-0.4 W, 10 dBm = 0.01 W,
// 16 dBm = 10^-1.4 W, -110 dBm = 1e-14 W, -80 dBm = 1e-11 W, -60 dB = 1e-6.
TEST(Scenario, DefaultsAreThePaperScenarioInSiUnits) {
  const Scenario s = MakeScenario({});
  EXPECT_EQ(s.q0_m, Eigen::Vector2d(50, -800));
  EXPECT_EQ(s.qf_m, Eigen::Vector2d(50, 800));
  EXPECT_EQ(s.eve_m, Eigen::Vector2d(200, 0));
  EXPECT_EQ(s.altitude_m, 100.0);
  EXPECT_EQ(s.max_speed_mps, 40.0);
  EXPECT_EQ(s.slot_s, 0.5);
  EXPECT_DOUBLE_EQ(s.rho0, 1e-6);
  EXPECT_DOUBLE_EQ(s.source_power_avg_w, 0.1);
  EXPECT_DOUBLE_EQ(s.source_power_max_w, std::pow(10.0, -0.4));
  EXPECT_DOUBLE_EQ(s.jam_power_avg_w, 0.01);
  EXPECT_DOUBLE_EQ(s.jam_power_max_w, std::pow(10.0, -1.4));
  EXPECT_DOUBLE_EQ(s.noise_w, 1e-14);
  EXPECT_DOUBLE_EQ(s.rsi_gain_w, 1e-11);
  EXPECT_EQ(s.bandwidth_hz, 1e6);
  EXPECT_EQ(s.kappa, 2.0);
  EXPECT_EQ(s.epsilon, 1e-4);
  EXPECT_EQ(s.num_slots, 200);               // T = 100 s / 0.5 s
  EXPECT_DOUBLE_EQ(s.MinDurationS(), 40.0);  // 1600 m at 40 m/s
  EXPECT_DOUBLE_EQ(s.MaxStepM(), 20.0);
}

TEST(Scenario, ShippedPaperFileEqualsTheBuiltInDefaults) {
  const ScenarioValues file = ReadScenarioFile(testing::SourcePath("data/scenarios/paper.ini"));
  EXPECT_EQ(file.size(), kScenarioKeys.size());
  EXPECT_EQ(MakeScenario(file).values, MakeScenario({}).values);
}

TEST(Scenario, MinimumFlightTimeIsAccepted) {
  const Scenario s = MakeScenario({{"t_s", 40.0}});
  EXPECT_EQ(s.num_slots, 80);
}

struct Rejection {
  const char* key;
  double value;
  const char* must_mention;
};

class ScenarioRejects : public ::testing::TestWithParam<Rejection> {};

TEST_P(ScenarioRejects, WithAMessageNamingTheKey) {
  const Rejection r = GetParam();
  try {
    MakeScenario({{r.key, r.value}});
    FAIL() << "accepted " << r.key << " = " << r.value;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(std::string("'") + r.key + "'"), std::string::npos) << message;
    EXPECT_NE(message.find(r.must_mention), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, ScenarioRejects,
    ::testing::Values(Rejection{"dt_s", 0.0, "> 0"}, Rejection{"dt_s", -0.5, "> 0"},
                      Rejection{"h_m", 0.0, "> 0"}, Rejection{"v_max_mps", -1.0, "> 0"},
                      Rejection{"bandwidth_hz", 0.0, "> 0"}, Rejection{"kappa", 1.5, ">= 2"},
                      Rejection{"t_s", 100.25, "whole multiple"},
                      Rejection{"t_s", 39.5, ">= |qF - q0| / Vmax = 40"},
                      Rejection{"p_s_avg_dbm", 27.0, "<= p_s_max_dbm"},
                      Rejection{"p_u_avg_dbm", 17.0, "<= p_u_max_dbm"},
                      Rejection{"p0_w", -1.0, ">= 0"}, Rejection{"pi_w", -1.0, ">= 0"},
                      Rejection{"epsilon", 0.0, "(0, 1)"},
                      Rejection{"t_s", std::numeric_limits<double>::quiet_NaN(), "finite"},
                      Rejection{"h_m", std::numeric_limits<double>::infinity(), "finite"}),
    [](const ::testing::TestParamInfo<Rejection>& p) {
      return std::string(p.param.key) + "_" + std::to_string(p.index);
    });

TEST(Scenario, RejectsEavesdropperAtTheSource) {
  EXPECT_THROW(MakeScenario({{"eve_x_m", 0.0}, {"eve_y_m", 0.0}}), InputError);
}

TEST(Scenario, RejectsUnknownKeys) {
  try {
    MakeScenario({{"t_seconds", 3.0}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'t_seconds'"), std::string::npos);
  }
}

TEST(ParseScenarioNumber, RejectsTextThatIsNotOneFiniteNumber) {
  EXPECT_EQ(ParseScenarioNumber("t_s", " 60 "), 60.0);
  EXPECT_EQ(ParseScenarioNumber("t_s", "1e2"), 100.0);
  for (const char* bad : {"", "  ", "abc", "60s", "nan", "inf", "-inf", "1e999", "6 0"}) {
    EXPECT_THROW(ParseScenarioNumber("t_s", bad), InputError) << "'" << bad << "'";
  }
}

}  // namespace
}  // namespace uavsec
