#ifndef UAVSEC_APPS_CLI_H_
#define UAVSEC_APPS_CLI_H_

#include <boost/program_options.hpp>
#include <string>
#include <vector>

#include "uavsec/model/scenario.h"

namespace uavsec::cli {

namespace po = boost::program_options;

// Adds one `--KEY VALUE` option per scenario key (units in the name), so every key of a scenario
// file can be overridden on the command line.
void AddScenarioOptions(po::options_description& options);

// The resolved scenario: the built-in defaults, then `file` (if not empty), then overrides.
Scenario ResolveScenario(const std::string& file, const po::variables_map& vm);

// Parses `args` against `options` and `positional`; throws InputError with PO's message on error.
po::variables_map Parse(const std::vector<std::string>& args,
                        const po::options_description& options,
                        const po::positional_options_description& positional = {});

// Parse() for a command with a --help option: prints the options and returns false on --help.
bool ParseCommand(const std::vector<std::string>& args, const po::options_description& options,
                  const po::positional_options_description& positional, po::variables_map* vm);

// The value of --threads, checked to be in [1, 1024] (InputError naming the option otherwise).
int ThreadsOption(const po::variables_map& vm);

// Sub-commands. Each returns the process exit code.
int ScenarioCommand(const std::vector<std::string>& args);
int PlanCommand(const std::vector<std::string>& args);
int InfoCommand(const std::vector<std::string>& args);
int EvaluateCommand(const std::vector<std::string>& args);
int CampaignCommand(const std::vector<std::string>& args);

}  // namespace uavsec::cli

#endif  // UAVSEC_APPS_CLI_H_
