#include "uavsec/model/truth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_cli.h"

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

}  // namespace
}  // namespace uavsec
