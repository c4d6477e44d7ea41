// The options tables (options.h) through every surface in process: IsValid on the structs, the
// command-line flags (apps/cli_common.cc's Parse and cli.h's flag templates, as the commands use
// them) and campaign files (ReadCampaignFile). The expected ranges are written out here from the
// documented limits (--help, docs/campaigns.md), not read from the tables.
#include "uavsec/options.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "cli.h"
#include "uavsec/campaign/campaign.h"
#include "uavsec/campaign/runner_options.h"
#include "uavsec/error.h"
#include "uavsec/plan/planner_options.h"
#include "uavsec/sample/evaluate.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;

// The options `args` give on the command line of a command whose flags are `table`'s.
template <typename Options, std::size_t N>
Options FromFlags(const OptionTable<Options, N>& table, const std::vector<std::string>& args) {
  cli::po::options_description description;
  cli::AddOptionFlags(description, table);
  const cli::po::variables_map vm = cli::Parse(args, description);
  Options o;
  cli::ApplyOptionFlags(vm, table, &o);
  return o;
}

// Campaign files of this test, in a directory removed when the tests end.
fs::path CampaignDirectory() {
  static const fs::path dir =
      fs::temp_directory_path() / ("uavsec_options_" + std::to_string(::getpid()));
  return dir;
}

class RemoveCampaignDirectory : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(CampaignDirectory()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new RemoveCampaignDirectory);

std::string WriteCampaign(const std::string& text) {
  static int count = 0;
  fs::create_directories(CampaignDirectory());
  const fs::path path = CampaignDirectory() / std::to_string(count++).append(".ini");
  std::ofstream(path) << text;
  return path.string();
}

// The message of the InputError `f` throws ("" if it throws none).
template <typename F>
std::string InputErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// One option's documented range and values just outside it (and the ends, which are allowed).
struct Limits {
  std::string name;  // flag (without --) or campaign key
  std::string range;
  std::vector<std::string> outside;
  std::vector<std::string> inside;
};

const std::vector<Limits> kEvaluationFlags = {
    {"samples-per-slot", "[2, 1e12]", {"1", "0", "-5", "1000000000001"}, {"2", "1000000000000"}},
    {"rel-stderr", "(0, 1)", {"0", "1", "-0.5", "2"}, {"1e-9", "0.999"}},
    {"max-samples-per-slot", "[2, 1e12]", {"1", "1e13"}, {"2", "1e12"}},
    {"threads", "[1, 1024]", {"0", "1025"}, {"1", "1024"}},
    {"flights", "[0, 1e7]", {"-1", "10000001"}, {"0", "10000000"}},
};
const std::vector<Limits> kPlannerFlags = {
    {"max-iterations", "[1, 100000]", {"0", "100001"}, {"1", "100000"}},
    {"threads", "[1, 1024]", {"0", "1025"}, {"1", "1024"}},
};
const std::vector<Limits> kCampaignFileKeys = {
    {"samples_per_slot", "[2, 1e12]", {"1", "1000000000001"}, {"2", "1e12"}},
    {"rel_stderr", "(0, 1)", {"0", "1"}, {"1e-9", "0.999"}},
    {"max_samples_per_slot", "[2, 1e12]", {"1", "1e13"}, {"2", "1e12"}},
    {"flights", "[0, 1e7]", {"-1", "10000001"}, {"0", "10000000"}},
    {"max_iterations", "[1, 100000]", {"0", "100001"}, {"1", "100000"}},
    // The upper end would make a list of 4e5 jobs: only the lower one is tried.
    {"replications", "[1, 100000]", {"0", "100001"}, {"1"}},
};

TEST(Options, EveryFlagRangeIsEnforcedNamingTheFlag) {
  auto check = [](const auto& table, const std::vector<Limits>& limits) {
    for (const Limits& l : limits) {
      for (const std::string& v : l.outside) {
        const std::string message = InputErrorOf([&] { FromFlags(table, {"--" + l.name, v}); });
        EXPECT_EQ(message.rfind("--" + l.name + " = " + v + " must be in " + l.range, 0), 0u)
            << message;
      }
      for (const std::string& v : l.inside) {
        EXPECT_EQ(InputErrorOf([&] { FromFlags(table, {"--" + l.name, v}); }), "") << l.name;
      }
    }
  };
  check(kEvaluationKeys, kEvaluationFlags);
  check(kPlannerKeys, kPlannerFlags);
  check(kRunKeys, std::vector<Limits>{{"threads", "[1, 1024]", {"0", "1025"}, {"1", "1024"}}});
  // Counts are whole numbers; identifiers are digits only.
  EXPECT_EQ(InputErrorOf([] {
              FromFlags(kEvaluationKeys, {"--flights", "1.5"});
            }),
            "--flights = 1.5 must be a whole number in [0, 1e7]");
  EXPECT_EQ(InputErrorOf([] {
              FromFlags(kEvaluationKeys, {"--samples-per-slot", "many"});
            }),
            "--samples-per-slot = 'many' is not a number");
  EXPECT_EQ(InputErrorOf([] {
              FromFlags(kEvaluationKeys, {"--stream", "4294967296"});
            }),
            "--stream = '4294967296' must be a whole number in [0, 4294967295]");
  EXPECT_EQ(InputErrorOf([] {
              FromFlags(kEvaluationKeys, {"--precision", "half"});
            }),
            "--precision = 'half' must be double or float");
}

TEST(Options, EveryCampaignKeyRangeIsEnforcedNamingTheKeyAndItsSection) {
  for (const Limits& l : kCampaignFileKeys) {
    for (const std::string& v : l.outside) {
      const std::string path = WriteCampaign("[campaign]\n" + l.name + " = " + v + "\n");
      const std::string message = InputErrorOf([&] { ReadCampaignFile(path); });
      EXPECT_EQ(message, "campaign '" + path + "': campaign key '" + l.name +
                             "' in [campaign] = " + v + " must be in " + l.range);
      EXPECT_EQ(message.find("scenario key"), std::string::npos) << message;
    }
    for (const std::string& v : l.inside) {
      // The cap is valid only beside the precision target it caps.
      const std::string target = l.name == "max_samples_per_slot" ? "rel_stderr = 0.01\n" : "";
      const std::string path =
          WriteCampaign("[campaign]\nalgorithms = P/BET\n" + target + l.name + " = " + v + "\n");
      EXPECT_EQ(InputErrorOf([&] { ReadCampaignFile(path); }), "") << l.name << " = " << v;
    }
  }
  const std::string path = WriteCampaign("[campaign]\nsamples_per_slot = 1e3x\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCampaignFile(path); }),
            "campaign '" + path +
                "': campaign key 'samples_per_slot' in [campaign] = '1e3x' is not a number");
  // A count may be written with an exponent in a file, as before.
  EXPECT_EQ(ReadCampaignFile(WriteCampaign("[campaign]\nsamples_per_slot = 1e6\n"))
                .evaluation.samples_per_slot,
            1'000'000);
}

// What a campaign file without any option key and a command line without any option flag
// resolve to: the options structs' own defaults, field by field.
TEST(Options, EmptyCampaignFileAndDefaultFlagsGiveTheSameOptions) {
  const Campaign c = ReadCampaignFile(WriteCampaign(""));
  const EvaluationOptions cli = FromFlags(kEvaluationKeys, {});
  const EvaluationOptions& file = c.evaluation;
  const EvaluationOptions defaults;
  for (const EvaluationOptions* o : {&cli, &file}) {
    EXPECT_EQ(o->samples_per_slot, defaults.samples_per_slot);
    EXPECT_EQ(o->rel_stderr, defaults.rel_stderr);
    EXPECT_EQ(o->max_samples_per_slot, defaults.max_samples_per_slot);
    EXPECT_EQ(o->seed, defaults.seed);
    EXPECT_EQ(o->stream, defaults.stream);
    EXPECT_EQ(o->threads, defaults.threads);
    EXPECT_EQ(o->flights, defaults.flights);
    EXPECT_EQ(o->precision, defaults.precision);
    EXPECT_EQ(o->isa, defaults.isa);
  }
  // The documented defaults (evaluate's usage).
  EXPECT_EQ(defaults.samples_per_slot, 1'000'000);
  EXPECT_EQ(defaults.flights, 10'000);
  EXPECT_EQ(defaults.rel_stderr, 0.0);
  EXPECT_EQ(defaults.isa, BestIsa());
  EXPECT_EQ(c.kernel_isa, "auto");

  const PlannerOptions plan = FromFlags(kPlannerKeys, {});
  const PlannerOptions planner_defaults;
  EXPECT_EQ(plan.max_iterations, planner_defaults.max_iterations);
  EXPECT_EQ(c.max_iterations, planner_defaults.max_iterations);
  EXPECT_EQ(plan.threads, planner_defaults.threads);
  EXPECT_EQ(plan.start_from_benchmarks, planner_defaults.start_from_benchmarks);
  EXPECT_EQ(planner_defaults.max_iterations, 100);
  EXPECT_TRUE(planner_defaults.start_from_benchmarks);

  const RunOptions run = FromFlags(kRunKeys, {});
  EXPECT_EQ(run.threads, RunOptions{}.threads);
  EXPECT_FALSE(run.dry_run);
}

TEST(Options, SwitchesFlipTheirDefault) {
  EXPECT_FALSE(FromFlags(kPlannerKeys, {"--no-benchmark-starts"}).start_from_benchmarks);
  EXPECT_TRUE(FromFlags(kRunKeys, {"--dry-run"}).dry_run);
}

TEST(Options, GivenFlagsAndKeysSetTheirMember) {
  const EvaluationOptions o =
      FromFlags(kEvaluationKeys,
                {"--samples-per-slot", "4096", "--rel-stderr", "0.01", "--max-samples-per-slot",
                 "8192", "--seed", "18446744073709551615", "--stream", "4294967295", "--threads",
                 "3", "--flights", "7", "--precision", "float", "--isa", "baseline"});
  EXPECT_EQ(o.samples_per_slot, 4096);
  EXPECT_EQ(o.rel_stderr, 0.01);
  EXPECT_EQ(o.max_samples_per_slot, 8192);
  EXPECT_EQ(o.seed, UINT64_MAX);
  EXPECT_EQ(o.stream, UINT32_MAX);
  EXPECT_EQ(o.threads, 3);
  EXPECT_EQ(o.flights, 7);
  EXPECT_EQ(o.precision, Precision::kFloat);
  EXPECT_EQ(o.isa, Isa::kBaseline);
  const Campaign c = ReadCampaignFile(
      WriteCampaign("[campaign]\nsamples_per_slot = 4096\nflights = 7\nkernel_isa = baseline\n"
                    "max_iterations = 12\nreplications = 3\nseed = 18446744073709551615\n"));
  EXPECT_EQ(c.evaluation.samples_per_slot, 4096);
  const Campaign target = ReadCampaignFile(
      WriteCampaign("[campaign]\nrel_stderr = 0.01\nmax_samples_per_slot = 8192\n"));
  EXPECT_EQ(target.evaluation.rel_stderr, 0.01);
  EXPECT_EQ(target.evaluation.max_samples_per_slot, 8192);
  EXPECT_EQ(c.evaluation.flights, 7);
  EXPECT_EQ(c.evaluation.isa, Isa::kBaseline);
  EXPECT_EQ(c.kernel_isa, "baseline");
  EXPECT_EQ(c.max_iterations, 12);
  EXPECT_EQ(c.replications, 3);
  EXPECT_EQ(c.seed, UINT64_MAX);
}

// Options a campaign sets per job (seed, stream, threads) or not at all (precision) are no
// campaign keys, and the message lists the keys there are.
TEST(Options, CampaignFilesHaveOnlyTheirKeys) {
  for (const char* key : {"stream", "threads", "precision", "isa", "start_from_benchmarks"}) {
    const std::string path = WriteCampaign(std::string("[campaign]\n") + key + " = 1\n");
    const std::string message = InputErrorOf([&] { ReadCampaignFile(path); });
    EXPECT_EQ(message,
              "campaign '" + path + "': campaign key '" + key +
                  "' in [campaign] is unknown (campaign keys: name, scenario, "
                  "algorithms, truth_sweep, replications, seed, samples_per_slot, rel_stderr, "
                  "max_samples_per_slot, flights, kernel_isa, max_iterations)");
  }
}

// Every flag of a command and every key of [campaign] names one option.
TEST(Options, NamesAreUniqueOnEachSurface) {
  auto names = [](const auto& table, auto field, std::vector<std::string>* out) {
    for (const auto& k : table) {
      if (!(k.*field).empty()) out->emplace_back(k.*field);
    }
  };
  auto unique = [](std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return std::adjacent_find(v.begin(), v.end()) == v.end();
  };
  std::vector<std::string> evaluate, plan, run, campaign = {"name", "scenario", "algorithms"};
  names(kEvaluationKeys, &OptionKey<EvaluationOptions>::flag, &evaluate);
  names(kPlannerKeys, &OptionKey<PlannerOptions>::flag, &plan);
  names(kRunKeys, &OptionKey<RunOptions>::flag, &run);
  names(kCampaignKeys, &OptionKey<Campaign>::key, &campaign);
  names(kEvaluationKeys, &OptionKey<EvaluationOptions>::key, &campaign);
  names(kPlannerKeys, &OptionKey<PlannerOptions>::key, &campaign);
  EXPECT_TRUE(unique(evaluate));
  EXPECT_TRUE(unique(plan));
  EXPECT_TRUE(unique(run));
  EXPECT_TRUE(unique(campaign));
  EXPECT_EQ(campaign.size(), 11u);
}

// A key given twice is named with its section, as the file writes it.
TEST(Options, CampaignKeySetTwiceIsNamedWithItsSection) {
  const std::string path = WriteCampaign("[campaign]\nflights = 1\nflights = 2\n");
  EXPECT_EQ(InputErrorOf([&] { ReadCampaignFile(path); }),
            "key 'flights' in [campaign] is set twice in '" + path + "'");
}

TEST(Options, IsValidChecksTheRangesOnTheStructs) {
  std::string error;
  EXPECT_TRUE(EvaluationOptions{}.IsValid(&error)) << error;
  auto invalid = [](EvaluationOptions o) {
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    return why;
  };
  EvaluationOptions o;
  o.samples_per_slot = 1;
  EXPECT_EQ(invalid(o), "samples_per_slot = 1 must be in [2, 1e12]");
  o = {};
  o.rel_stderr = 1.0;
  EXPECT_EQ(invalid(o), "rel_stderr = 1 must be in (0, 1)");
  o.rel_stderr = -1e-3;
  EXPECT_EQ(invalid(o), "rel_stderr = -0.001 must be in (0, 1)");
  o.rel_stderr = 1e-3;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o = {};
  o.max_samples_per_slot = 1;
  EXPECT_EQ(invalid(o), "max_samples_per_slot = 1 must be in [2, 1e12]");
  o = {};
  o.threads = 0;
  EXPECT_EQ(invalid(o), "threads = 0 must be in [1, 1024]");
  o.threads = 1025;
  EXPECT_EQ(invalid(o), "threads = 1025 must be in [1, 1024]");
  o = {};
  o.flights = -1;
  EXPECT_EQ(invalid(o), "flights = -1 must be in [0, 1e7]");
  o.flights = 10'000'001;
  EXPECT_EQ(invalid(o), "flights = 10000001 must be in [0, 1e7]");
  for (Isa isa : {Isa::kBaseline, Isa::kAvx2, Isa::kAvx512}) {
    o = {};
    o.isa = isa;
    EXPECT_EQ(o.IsValid(&error), IsaSupported(isa)) << IsaName(isa);
  }

  EXPECT_TRUE(PlannerOptions{}.IsValid(&error)) << error;
  auto planner_invalid = [](const PlannerOptions& p) {
    std::string why;
    EXPECT_FALSE(p.IsValid(&why));
    return why;
  };
  PlannerOptions p;
  p.max_iterations = 0;
  EXPECT_EQ(planner_invalid(p), "max_iterations = 0 must be in [1, 100000]");
  p.max_iterations = 100'001;
  EXPECT_EQ(planner_invalid(p), "max_iterations = 100001 must be in [1, 100000]");
  p = {};
  p.threads = 0;
  EXPECT_EQ(planner_invalid(p), "threads = 0 must be in [1, 1024]");
  p = {};
  p.starts.clear();
  EXPECT_EQ(planner_invalid(p), "at least one initial trajectory is needed");
}

TEST(Options, RangeTextIsHowPeopleWriteLimits) {
  EXPECT_EQ(OptionRangeText({2, 1e12}), "[2, 1e12]");
  EXPECT_EQ(OptionRangeText({0, 1e7}), "[0, 1e7]");
  EXPECT_EQ(OptionRangeText({1, 100000}), "[1, 100000]");
  EXPECT_EQ(OptionRangeText({0, 1, true, true}), "(0, 1)");
  EXPECT_EQ(OptionRangeText({-0.5, 2.5e6}), "[-0.5, 2500000]");
}

}  // namespace
}  // namespace uavsec
