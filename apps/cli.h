#ifndef UAVSEC_APPS_CLI_H_
#define UAVSEC_APPS_CLI_H_

#include <boost/program_options.hpp>
#include <cstddef>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "uavsec/model/scenario.h"
#include "uavsec/model/truth.h"
#include "uavsec/options.h"

namespace uavsec::cli {

namespace po = boost::program_options;

// Adds one `--KEY VALUE` option per scenario key (units in the name), so every key of a scenario
// file can be overridden on the command line.
void AddScenarioOptions(po::options_description& options);

// Adds one flag per option of `table` that has one: `--flag VALUE`, or `--flag` for a switch. No
// default is registered: a flag not given leaves the options struct's own default.
template <typename Options, std::size_t N>
void AddOptionFlags(po::options_description& options, const OptionTable<Options, N>& table) {
  for (const OptionKey<Options>& k : table) {
    if (k.flag.empty()) continue;
    const std::string flag(k.flag), help = OptionHelp(k);
    if (IsSwitch(k)) {
      options.add_options()(flag.c_str(), help.c_str());
    } else {
      options.add_options()(flag.c_str(), po::value<std::string>(), help.c_str());
    }
  }
}

// Sets the options of `table` whose flags were given, checked against their ranges (InputError
// "--flag = value must be ..."); the others keep their values.
template <typename Options, std::size_t N>
void ApplyOptionFlags(const po::variables_map& vm, const OptionTable<Options, N>& table,
                      Options* o) {
  for (const OptionKey<Options>& k : table) {
    // "quiet,q": the long name, then Boost's one-letter alias.
    const std::string flag(k.flag.substr(0, k.flag.find(',')));
    if (flag.empty() || !vm.count(flag)) continue;
    SetOption(k, "--" + flag, IsSwitch(k) ? std::string() : vm[flag].as<std::string>(), o);
  }
}

// Adds one `--KEY VALUE` option per truth key (kTruthKeys; `uavsec evaluate`).
void AddTruthOptions(po::options_description& options);
// The truth keys given on the command line, each checked against its range (InputError naming
// the key and the range).
TruthValues TruthFromFlags(const po::variables_map& vm);

// The resolved scenario: the built-in defaults, then `file` (if not empty), then overrides.
Scenario ResolveScenario(const std::string& file, const po::variables_map& vm);

// Parses `args` against `options` and `positional`; throws InputError with PO's message on error.
po::variables_map Parse(const std::vector<std::string>& args,
                        const po::options_description& options,
                        const po::positional_options_description& positional = {});

// A positional argument of a command: its option key in the variables map, the name the help
// and docs/cli.md give it, and its help.
struct Argument {
  std::string key;   // "file"
  std::string name;  // "FILE", "design.h5", "DIR..."
  std::string help;
  bool repeated = false;  // takes every remaining positional word
};

// Parse() for a command with a --help option and positional `arguments` (registered here):
// prints the command's help (HelpText) and returns false on --help.
bool ParseCommand(const std::vector<std::string>& args, po::options_description options,
                  const std::vector<Argument>& arguments, po::variables_map* vm);
// As above, the arguments named after their keys in capitals ("file" -> FILE).
bool ParseCommand(const std::vector<std::string>& args, const po::options_description& options,
                  const po::positional_options_description& positional, po::variables_map* vm);

// "usage: CAPTION", the positional arguments by name with their help, then the other options.
std::string HelpText(const po::options_description& options,
                     const std::vector<Argument>& arguments);

// `j` as JSON text (dump(indent)), every string and member name made valid UTF-8 first
// (text::ValidUtf8): names and values from files and the command line may hold any bytes, and
// dump() throws on invalid UTF-8. Every JSON output goes through it.
std::string JsonText(nlohmann::ordered_json j, int indent);

// Sub-commands. Each returns the process exit code.
int ScenarioCommand(const std::vector<std::string>& args);
int PlanCommand(const std::vector<std::string>& args);
int InfoCommand(const std::vector<std::string>& args);
int EvaluateCommand(const std::vector<std::string>& args);
int CampaignCommand(const std::vector<std::string>& args);
int DesignCommand(const std::vector<std::string>& args);

}  // namespace uavsec::cli

#endif  // UAVSEC_APPS_CLI_H_
