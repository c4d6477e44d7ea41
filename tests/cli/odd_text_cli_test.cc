// File names and INI values with bytes that cannot be printed (non-UTF-8, newline, tab, ESC, NUL)
// through the built binary: JSON output parses, errors are one line, and the bytes are shown as
// \xNN (issue #25, item 10). The expected escapes are written out by hand from that rule.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/resealed_edit.h"
#include "support/run_cli.h"
#include "uavsec/h5/hdf5_interface.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::RunCli;

// A name, and how text output shows it and how JSON holds it (JSON escapes control characters
// itself, exactly; only invalid UTF-8 needs \xNN there).
struct OddName {
  std::string raw, text, json;
};
const std::vector<OddName>& OddNames() {
  static const std::vector<OddName> names = {
      {"caf\xe9", "caf\\xe9", "caf\\xe9"},  // Latin-1 e-acute: not UTF-8
      {"two\nlines", "two\\x0alines", "two\nlines"},
      {"tab\there", "tab\\x09here", "tab\there"},
      {"esc\x1b[31mred", "esc\\x1b[31mred", "esc\x1b[31mred"},
  };
  return names;
}

// `s` as one shell word: single quotes keep every byte but NUL and the quote itself.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Exactly one line of printable ASCII: what an error about an ASCII name with odd bytes must be.
void ExpectOnePrintableLine(const std::string& err) {
  ASSERT_TRUE(err.ends_with("\n")) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  for (const char c : err.substr(0, err.size() - 1)) {
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "byte " << static_cast<int>(c) << " in " << err;
  }
}

// A 40 m hop in 2 s: plans and evaluates in milliseconds.
constexpr const char* kHop = "q0_y_m = -20\nqf_y_m = 20\nt_s = 2\n";

class OddTextCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uavsec_odd_text_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  }

  fs::path dir_;
};

TEST_F(OddTextCli, InfoOfAnOddlyNamedFileIsValidJsonAndOneLineOfText) {
  const std::string hop = Write("hop.ini", kHop);
  const std::string design = Path("design.h5");
  const auto plan = RunCli("plan --scenario " + hop + " --algorithm NP/T --quiet --out " + design);
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  for (const OddName& name : OddNames()) {
    const std::string path = Path(name.raw + ".h5");
    fs::copy_file(design, path);
    // An attribute named and valued so, as a file from elsewhere may have one.
    h5::WriteAttribute(testing::ResealedEdit(path), "note " + name.raw, name.raw);
    auto r = RunCli("info --json " + Quote(path));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);  // throws on invalid UTF-8 or a raw control character
    EXPECT_EQ(j["file"], Path(name.json + ".h5"));
    EXPECT_EQ(j["format"], "uavsec-design");
    EXPECT_EQ(j["attributes"]["note " + name.json], name.json) << r.out;
    EXPECT_EQ(j["attributes"]["t_s"], 2.0);

    r = RunCli("info " + Quote(path));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.substr(0, r.out.find('\n')), Path(name.text + ".h5"));
    EXPECT_NE(r.out.find("\n  note " + name.text + " "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(" " + name.text + "\n"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << r.out;
  }
}

TEST_F(OddTextCli, ErrorsQuotingAnOddPathOrWordAreOneLine) {
  for (const OddName& name : OddNames()) {
    const std::string missing = Quote(Path(name.raw));
    for (const std::string& command :
         {"info " + missing, "info --json " + missing, "scenario show " + missing,
          "campaign run " + missing + " --dry-run", "campaign status " + missing,
          "campaign status --json " + missing, "evaluate " + missing}) {
      const auto r = RunCli(command);
      EXPECT_EQ(r.exit_code, 3) << command << ": " << r.err;
      ExpectOnePrintableLine(r.err);
      EXPECT_NE(r.err.find(Path(name.text)), std::string::npos) << command << ": " << r.err;
    }
    // Words of the command line and of Boost's own messages.
    for (const std::string& command :
         {Quote("run" + name.raw), "help " + Quote(name.raw), "info --" + Quote(name.raw) + " x"}) {
      const auto r = RunCli(command);
      EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
      ExpectOnePrintableLine(r.err);
      EXPECT_NE(r.err.find(name.text), std::string::npos) << command << ": " << r.err;
    }
  }
}

// The campaign's name is its file's stem: it reaches the identity file, the job and merged files,
// status and JSON as one line of valid UTF-8.
TEST_F(OddTextCli, CampaignOfAnOddlyNamedFileRunsReportsAndMerges) {
  for (const OddName& name : OddNames()) {
    const std::string ini = Write(name.raw + ".ini",
                                  "[campaign]\nalgorithms = P&T NP/T\nsamples_per_slot = 1024\n"
                                  "flights = 0\n[scenario]\n" +
                                      std::string(kHop));
    const std::string out = Path(name.raw + ".d");
    auto r = RunCli("campaign run " + Quote(ini) + " --quiet --out " + Quote(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;

    r = RunCli("campaign status --json " + Quote(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json status = json::parse(r.out);
    EXPECT_EQ(status["dir"], Path(name.json + ".d"));
    EXPECT_EQ(status["name"], name.text);  // the name itself is escaped, JSON keeps the escape
    EXPECT_EQ(status["total"]["done"], 2);

    r = RunCli("campaign status " + Quote(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_NE(r.out.find("campaign '" + name.text + "'"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(Path(name.text + ".d")), std::string::npos) << r.out;

    const std::string merged = Path(name.raw + ".merged.h5");
    r = RunCli("campaign merge " + Quote(out) + " --quiet --out " + Quote(merged));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(h5::ReadStringAttribute(h5::OpenFile(merged, false), "campaign_name"), name.text);
    r = RunCli("info --json " + Quote(merged));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(json::parse(r.out)["attributes"]["campaign_name"], name.text);
    r = RunCli("campaign compare --json " + Quote(merged));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(json::parse(r.out)["rows"].size(), 1u);
  }
}

// The escape is one to one for a campaign's name, which its hash covers: a name with an ESC byte
// and one with the four characters "\x1b" are two campaigns, and one's directory refuses the other.
TEST_F(OddTextCli, CampaignNamesThatPrintAlikeAreDifferentCampaigns) {
  const std::string body =
      "algorithms = NP/T\nsamples_per_slot = 1024\nflights = 0\n[scenario]\n" + std::string(kHop);
  const std::string esc = Write("esc.ini", "[campaign]\nname = sm\x1bke\n" + body);
  const std::string text = Write("text.ini", "[campaign]\nname = sm\\x1bke\n" + body);
  const std::string out = Path("run");
  auto r = RunCli("campaign run " + esc + " --quiet --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("campaign run " + text + " --quiet --resume --out " + out);
  EXPECT_NE(r.exit_code, 0) << "the other campaign's jobs were taken for its own";
  ExpectOnePrintableLine(r.err);
  r = RunCli("campaign status --json " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["name"], "sm\\x1bke");
}

// A NUL byte in an INI value is shown, not taken for the end of the message.
TEST_F(OddTextCli, NulByteInAnIniValueIsShownInAOneLineError) {
  using namespace std::string_literals;
  const std::string scenario = Write("nul.ini",
                                     "t_s = 4\0"s
                                     "2\n");
  auto r = RunCli("scenario show " + scenario);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ExpectOnePrintableLine(r.err);
  EXPECT_NE(r.err.find("scenario key 't_s' = '4\\x002' is not a number"), std::string::npos)
      << r.err;

  const std::string campaign = Write("nul_campaign.ini",
                                     "[campaign]\nalgorithms = P&T\0"s
                                     "x\n[scenario]\n"s +
                                         kHop);
  r = RunCli("campaign run " + campaign + " --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ExpectOnePrintableLine(r.err);
  EXPECT_NE(r.err.find("'P&T\\x00x'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace uavsec
