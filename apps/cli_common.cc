#include <cstdio>
#include <iostream>

#include "cli.h"
#include "uavsec/error.h"
#include "uavsec/io/ini.h"

namespace uavsec::cli {

void AddScenarioOptions(po::options_description& options) {
  for (const ScenarioKey& key : kScenarioKeys) {
    char default_text[32];
    std::snprintf(default_text, sizeof default_text, "%g", key.default_value);
    const std::string help = std::string(key.description) + " (default " + default_text +
                             ", range " + RangeText(key) + ")";
    options.add_options()(std::string(key.name).c_str(), po::value<std::string>(), help.c_str());
  }
}

Scenario ResolveScenario(const std::string& file, const po::variables_map& vm) {
  ScenarioValues values = file.empty() ? ScenarioValues{} : ReadScenarioFile(file);
  std::vector<IniEntry> overrides;
  for (const ScenarioKey& key : kScenarioKeys) {
    const std::string name(key.name);
    if (vm.count(name)) overrides.push_back({name, vm[name].as<std::string>()});
  }
  for (const auto& [key, value] : ParseScenarioEntries(overrides, "the command line")) {
    values[key] = value;
  }
  return MakeScenario(values);
}

po::variables_map Parse(const std::vector<std::string>& args,
                        const po::options_description& options,
                        const po::positional_options_description& positional) {
  po::variables_map vm;
  try {
    // No prefix guessing: `--p_u_avg 0.01` must not silently set p_u_avg_dbm.
    const int style =
        po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
    po::store(
        po::command_line_parser(args).options(options).positional(positional).style(style).run(),
        vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw InputError(e.what());
  }
  return vm;
}

bool ParseCommand(const std::vector<std::string>& args, const po::options_description& options,
                  const po::positional_options_description& positional, po::variables_map* vm) {
  *vm = Parse(args, options, positional);
  if (vm->count("help")) {
    std::cout << options << "\n";
    return false;
  }
  return true;
}

}  // namespace uavsec::cli
