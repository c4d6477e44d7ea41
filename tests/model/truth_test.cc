#include "uavsec/model/truth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_cli.h"
#include "uavsec/error.h"

namespace uavsec {
namespace {

std::string WithoutBackticks(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '`'), s.end());
  return s;
}

// docs/evaluation.md's truth table has one row per key of kTruthKeys, in its order, with its
// range and what its absence means.
TEST(Truth, DocumentedTableListsEveryKeyWithItsRange) {
  std::istringstream page(testing::ReadWhole(testing::SourcePath("docs/evaluation.md")));
  std::string line;
  while (std::getline(page, line) && line != "| key | range | absent | meaning |") {
  }
  ASSERT_TRUE(page) << "no truth table header in docs/evaluation.md";
  std::getline(page, line);  // | --- | ...
  size_t row = 0;
  for (; std::getline(page, line) && line.rfind("| `", 0) == 0; ++row) {
    ASSERT_LT(row, kTruthKeys.size()) << "extra row: " << line;
    const TruthKey& key = kTruthKeys[row];
    std::vector<std::string> cells;
    for (size_t start = 1, bar; (bar = line.find('|', start)) != std::string::npos;
         start = bar + 1) {
      const std::string cell = line.substr(start, bar - start);
      cells.push_back(cell.substr(1, cell.size() - 2));
    }
    ASSERT_EQ(cells.size(), 4u) << line;
    EXPECT_EQ(cells[0], "`" + std::string(key.name) + "`") << line;
    EXPECT_EQ(cells[1], TruthRangeText(key)) << line;
    EXPECT_EQ(WithoutBackticks(cells[2]), key.absent) << line;
  }
  EXPECT_EQ(row, kTruthKeys.size());
}

// Each row applies to its own part of the model and describes it: one value per key, with the
// description written out by hand and the one Truth member it must change.
TEST(Truth, EveryKeyChangesItsOwnPartAndDescribesIt) {
  const Scenario s = MakeScenario({});
  struct Case {
    std::string key;
    double value;
    std::string description;
  };
  const std::vector<Case> cases = {
      {"truth_su_k_db", 10.0, "S-U Rician K = 10 dB"},
      {"truth_ue_k_db", 3.0, "U-E Rician K = 3 dB"},
      {"truth_se_k_db", 0.0, "S-E Rician K = 0 dB"},
      {"truth_se_m", 2.5, "S-E Nakagami m = 2.5"},
      {"truth_rsi_k_db", -10.0, "RSI Rician K = -10 dB"},
      {"truth_kappa", 3.5, "kappa = 3.5"},
      {"truth_eve_radius_m", 20.0, "E within 20 m"},
  };
  ASSERT_EQ(cases.size(), kTruthKeys.size()) << "a key without its case here";
  const Truth paper = MakeTruth({}, s);
  const auto parts = [](const Truth& t) {
    return std::vector<std::string>{fading::Describe(t.source_uav), fading::Describe(t.uav_eve),
                                    fading::Describe(t.source_eve), fading::Describe(t.rsi),
                                    std::to_string(t.kappa),        std::to_string(t.eve_radius_m)};
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    EXPECT_EQ(kTruthKeys[i].name, c.key);
    const Truth t = MakeTruth({{c.key, c.value}}, s);
    EXPECT_EQ(t.Describe(), c.description) << c.key;
    EXPECT_EQ(t.values, (TruthValues{{c.key, c.value}})) << c.key;
    size_t changed = 0;
    for (size_t k = 0; k < parts(t).size(); ++k) changed += parts(t)[k] != parts(paper)[k];
    EXPECT_EQ(changed, 1u) << c.key;
    // Two keys of one part are one model too many; of two parts, a model.
    for (size_t j = i + 1; j < cases.size(); ++j) {
      const TruthValues both{{c.key, c.value}, {cases[j].key, cases[j].value}};
      if (kTruthKeys[i].part == kTruthKeys[j].part) {
        EXPECT_THROW(MakeTruth(both, s), InputError) << c.key << " " << cases[j].key;
      } else {
        EXPECT_NO_THROW(MakeTruth(both, s)) << c.key << " " << cases[j].key;
      }
    }
  }
  // The S-E fading is the one part with two keys.
  EXPECT_EQ(kTruthKeys[2].part, kTruthKeys[3].part);
}

}  // namespace
}  // namespace uavsec
