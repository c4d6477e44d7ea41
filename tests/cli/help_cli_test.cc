// `uavsec help COMMAND [ACTION]` and `uavsec COMMAND [ACTION] --help`: the same text, positional
// arguments under the names docs/cli.md gives them, clear errors for what does not exist.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "support/run_cli.h"

namespace uavsec {
namespace {

using testing::RunCli;

struct HelpCase {
  std::string command;                 // as typed after `uavsec`
  std::vector<std::string> arguments;  // positional names that must be listed
  std::vector<std::string> absent;     // option spellings of them that must not appear
};

const std::vector<HelpCase> kCases = {
    {"scenario show", {"show", "FILE"}, {"--action", "--file"}},
    {"plan", {}, {}},
    {"evaluate", {"design.h5"}, {"--design"}},
    {"info", {"FILE"}, {"--file"}},
    {"campaign run", {"FILE"}, {"--file"}},
    {"campaign merge", {"DIR..."}, {"--dirs"}},
    {"campaign compare", {"results.h5"}, {"--file"}},
};

TEST(HelpCli, HelpCommandEqualsDashDashHelpAndNamesArguments) {
  for (const HelpCase& c : kCases) {
    const auto help = RunCli("help " + c.command);
    const auto dash = RunCli(c.command + " --help");
    ASSERT_EQ(help.exit_code, 0) << c.command << ": " << help.err;
    ASSERT_EQ(dash.exit_code, 0) << c.command << ": " << dash.err;
    EXPECT_EQ(help.out, dash.out) << c.command;
    EXPECT_EQ(help.err, "");
    // A trailing --help or -h asks for the same page.
    for (const char* flag : {" --help", " -h"}) {
      const auto twice = RunCli("help " + c.command + flag);
      EXPECT_EQ(twice.exit_code, 0) << c.command << flag << ": " << twice.err;
      EXPECT_EQ(twice.out, help.out) << c.command << flag;
    }
    EXPECT_EQ(help.out.rfind("usage: uavsec " + c.command, 0), 0u) << help.out;
    EXPECT_NE(help.out.find("  -h [ --help ]"), std::string::npos) << help.out;
    if (!c.arguments.empty()) {
      EXPECT_NE(help.out.find("\narguments:\n"), std::string::npos) << help.out;
    }
    for (const std::string& a : c.arguments) {
      EXPECT_NE(help.out.find("\n  " + a + " "), std::string::npos) << c.command << ": " << a;
    }
    for (const std::string& a : c.absent) {
      EXPECT_EQ(help.out.find(a + " "), std::string::npos) << c.command << ": " << a;
    }
  }
}

// The help lists the command's own options: plan's come from its option tables.
TEST(HelpCli, PlanHelpListsItsOptions) {
  const auto r = RunCli("help plan");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* option : {"--algorithm", "--out", "--max-iterations", "--no-benchmark-starts",
                             "--quiet", "--progress-interval", "--t_s"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
  // Not another command's.
  EXPECT_EQ(r.out.find("--samples-per-slot"), std::string::npos);
}

TEST(HelpCli, BareHelpIsTheOverview) {
  const auto r = RunCli("help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, RunCli("--help").out);
  EXPECT_NE(r.out.find("help [COMMAND [ACTION]]"), std::string::npos);
  for (const char* args : {"help help", "help --help", "help -h"}) {
    const auto h = RunCli(args);
    EXPECT_EQ(h.exit_code, 0) << args;
    EXPECT_EQ(h.out, r.out) << args;
  }
}

TEST(HelpCli, UnknownCommandsAndActionsAreOneLineErrors) {
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{
           {"help bogus",
            "unknown command 'bogus' (commands: campaign, design, evaluate, info, plan, "
            "scenario)"},
           {"help design bogus", "unknown design action 'bogus'"},
           {"help campaign bogus", "unknown campaign action 'bogus'"},
           {"help scenario bogus", "unknown scenario action 'bogus'"},
           {"help plan extra", "too many words after 'plan'"},
           {"help campaign run extra", "too many words after 'campaign'"}}) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": " << r.err;
  }
}

}  // namespace
}  // namespace uavsec
