#include "uavsec/model/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <vector>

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
    ::testing::Values(Rejection{"dt_s", 0.0, "must be in [0.01, 10]"},
                      Rejection{"dt_s", -0.5, "must be in [0.01, 10]"},
                      Rejection{"h_m", 0.0, "must be in [1, 10000]"},
                      Rejection{"v_max_mps", -1.0, "must be in [1, 200]"},
                      Rejection{"v_max_mps", 1e200, "1e+200 is out of range: must be in [1, 200]"},
                      Rejection{"bandwidth_hz", 0.0, "must be in [1, 1e+10]"},
                      Rejection{"kappa", 1.5, "must be in [2, 6]"},
                      Rejection{"t_s", 100.25, "whole multiple"},
                      Rejection{"t_s", 39.5, ">= |qF - q0| / Vmax = 40"},
                      Rejection{"p_s_avg_dbm", 27.0, "<= p_s_max_dbm"},
                      Rejection{"p_u_avg_dbm", 17.0, "<= p_u_max_dbm"},
                      Rejection{"p0_w", 0.0, "must be in [0.1, 100000]"},
                      Rejection{"pi_w", -1.0, "must be in [0.1, 100000]"},
                      Rejection{"epsilon", 0.0, "must be in [1e-12, 0.5]"},
                      Rejection{"solidity", 0.0, "must be in (0, 1]"},
                      Rejection{"rho0_db", 1e300, "must be in [-150, 0]"},
                      Rejection{"noise_dbm", -3500.0, "must be in [-200, 0]"},
                      Rejection{"v0_mps", 1e-300, "must be in [0.1, 50]"},
                      Rejection{"eve_x_m", 0.5, "at least 1 m from the source"},
                      // |wE| = 200 m: a disc of 199.5 m reaches within 0.5 m of S.
                      Rejection{"eve_radius_m", 199.5, "must be <= |wE| - 1 = 199 m"},
                      Rejection{"t_s", std::numeric_limits<double>::quiet_NaN(), "finite"},
                      Rejection{"h_m", std::numeric_limits<double>::infinity(), "finite"}),
    [](const ::testing::TestParamInfo<Rejection>& p) {
      return std::string(p.param.key) + "_" + std::to_string(p.index);
    });

// The values that must accompany `key` = `value` for the scenario to be valid otherwise: a long
// flight at full speed, so that no derived constraint (flight time, mean <= peak) interferes.
ScenarioValues AtEdge(const ScenarioKey& key, double value) {
  ScenarioValues v{{"t_s", 86400.0}, {"v_max_mps", 200.0}};
  if (key.name == "v_max_mps") v["t_s"] = 1600.0;  // |qF - q0| = 1600 m at 1 m/s
  if (key.name == "t_s") v = {{"dt_s", 0.01}, {"qf_x_m", 50.0}, {"qf_y_m", -800.0}};
  if (key.name == "p_s_avg_dbm") v["p_s_max_dbm"] = 60.0;
  if (key.name == "p_s_max_dbm") v["p_s_avg_dbm"] = -100.0;
  if (key.name == "p_u_avg_dbm") v["p_u_max_dbm"] = 60.0;
  if (key.name == "p_u_max_dbm") v["p_u_avg_dbm"] = -100.0;
  // The largest disc needs E far enough from S to keep it 1 m away.
  if (key.name == "eve_radius_m") v["eve_x_m"] = 1e5, v["eve_y_m"] = 1e5;
  v[std::string(key.name)] = value;
  // At most kMaxSlots = 1e6 slots: the longest flight in slots of 0.1 s, the shortest slots over
  // 10,000 s (a whole multiple of the longest slot too).
  if (key.name == "t_s" && value > 1000.0) v["dt_s"] = 0.1;
  if (key.name == "dt_s") v["t_s"] = 10000.0;
  return v;
}

// Every key accepts both ends of its range (or the least number above an open lower end) and
// rejects the nearest doubles outside, naming the key and the range; the dB and dBm keys give
// normal positive linear values at both ends.
TEST(Scenario, EveryKeyAcceptsItsWholeRangeAndNothingOutside) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const ScenarioKey& key : kScenarioKeys) {
    const double lowest = key.min_open ? std::nextafter(key.min_value, inf) : key.min_value;
    for (double edge : {lowest, key.max_value}) {
      if (key.name == "t_s" && edge == lowest) edge = 0.01;  // one slot of the shortest length
      try {
        const Scenario s = MakeScenario(AtEdge(key, edge));
        for (double linear : {s.rho0, s.source_power_avg_w, s.source_power_max_w, s.jam_power_avg_w,
                              s.jam_power_max_w, s.noise_w, s.rsi_gain_w}) {
          EXPECT_TRUE(std::isnormal(linear) && linear > 0.0) << key.name << " = " << edge;
        }
      } catch (const InputError& e) {
        ADD_FAILURE() << key.name << " = " << edge << " rejected: " << e.what();
      }
    }
    const double below = key.min_open ? key.min_value : std::nextafter(key.min_value, -inf);
    for (double outside : {below, std::nextafter(key.max_value, inf)}) {
      try {
        MakeScenario(AtEdge(key, outside));
        ADD_FAILURE() << key.name << " = " << outside << " accepted";
      } catch (const InputError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("'" + std::string(key.name) + "'"), std::string::npos) << message;
        EXPECT_NE(message.find("must be in " + RangeText(key)), std::string::npos) << message;
      }
    }
  }
}

TEST(Scenario, RangeTextShowsAnOpenLowerEnd) {
  EXPECT_EQ(RangeText({"x", 1.0, 0.0, 1.0, true, "", "1"}), "(0, 1]");
  EXPECT_EQ(RangeText({"x", 1.0, -1e5, 1e10, false, "", "1"}), "[-100000, 1e+10]");
}

// A key's unit is the one its name's suffix spells (the naming rule), "1" without one.
TEST(Scenario, EveryKeysUnitIsTheOneItsNameSpells) {
  const std::vector<std::pair<std::string, std::string>> suffixes{
      {"_mps2", "m/s^2"}, {"_mps", "m/s"}, {"_kgpm3", "kg/m^3"}, {"_m2", "m^2"}, {"_dbm", "dBm"},
      {"_db", "dB"},      {"_hz", "Hz"},   {"_m", "m"},          {"_s", "s"},    {"_w", "W"}};
  for (const ScenarioKey& key : kScenarioKeys) {
    const std::string name(key.name);
    std::string expected = "1";
    for (const auto& [suffix, unit] : suffixes) {
      if (name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        expected = unit;
        break;
      }
    }
    EXPECT_EQ(key.unit, expected) << name;
  }
}

// docs/model.md's scenario table has one row per key of kScenarioKeys, in its order, with its
// default and range: the documentation cannot drift from the code.
TEST(Scenario, DocumentedTableListsEveryKeyWithItsDefaultAndRange) {
  std::istringstream page(testing::ReadWhole(testing::SourcePath("docs/model.md")));
  std::string line;
  while (std::getline(page, line) && line != "| key | default | range | meaning |") {
  }
  ASSERT_TRUE(page) << "no scenario table header in docs/model.md";
  std::getline(page, line);  // | --- | ...
  size_t row = 0;
  for (; std::getline(page, line) && line.rfind("| `", 0) == 0; ++row) {
    ASSERT_LT(row, kScenarioKeys.size()) << "extra row: " << line;
    const ScenarioKey& key = kScenarioKeys[row];
    std::vector<std::string> cells;
    for (size_t start = 1, bar; (bar = line.find('|', start)) != std::string::npos;
         start = bar + 1) {
      const std::string cell = line.substr(start, bar - start);
      cells.push_back(cell.substr(1, cell.size() - 2));
    }
    ASSERT_EQ(cells.size(), 4u) << line;
    EXPECT_EQ(cells[0], "`" + std::string(key.name) + "`") << line;
    EXPECT_EQ(std::strtod(cells[1].c_str(), nullptr), key.default_value) << line;
    const std::string& range = cells[2];
    ASSERT_GE(range.size(), 6u) << line;
    EXPECT_EQ(range.front(), key.min_open ? '(' : '[') << line;
    EXPECT_EQ(range.back(), ']') << line;
    char* end = nullptr;
    EXPECT_EQ(std::strtod(range.c_str() + 1, &end), key.min_value) << line;
    ASSERT_EQ(std::string(end, 2), ", ") << line;
    EXPECT_EQ(std::strtod(end + 2, nullptr), key.max_value) << line;
  }
  EXPECT_EQ(row, kScenarioKeys.size());
}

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
