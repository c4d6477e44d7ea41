#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.h"
#include "uavsec/error.h"
#include "uavsec/io/ini.h"
#include "uavsec/printable.h"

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

void AddTruthOptions(po::options_description& options) {
  for (const TruthKey& key : kTruthKeys) {
    const std::string help = std::string(key.description) + " (absent or " + PaperWordsText(key) +
                             ": " + std::string(key.absent) + "; range " + TruthRangeText(key) +
                             ")";
    options.add_options()(std::string(key.name).c_str(), po::value<std::string>(), help.c_str());
  }
}

TruthValues TruthFromFlags(const po::variables_map& vm) {
  TruthValues values;
  for (const TruthKey& key : kTruthKeys) {
    const std::string name(key.name);
    if (!vm.count(name)) continue;
    const std::optional<double> value =
        ParseTruthWord(name, vm[name].as<std::string>(), "--" + name);
    if (value) values[name] = *value;  // a paper word: the key absent
  }
  return values;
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

namespace {

// In place: a merged file's info lists one member per job, and an ordered_json object finds a
// member by a linear search, so only an object with a name to change is rebuilt.
void MakeValidUtf8(nlohmann::ordered_json& j) {
  if (j.is_string()) {
    std::string& s = j.get_ref<std::string&>();
    s = text::ValidUtf8(s);
  } else if (j.is_array()) {
    for (nlohmann::ordered_json& item : j) MakeValidUtf8(item);
  } else if (j.is_object()) {
    bool renamed = false;
    for (auto& [name, item] : j.items()) {
      MakeValidUtf8(item);
      renamed = renamed || text::ValidUtf8(name) != name;
    }
    if (!renamed) return;
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (auto& [name, item] : j.items()) out[text::ValidUtf8(name)] = std::move(item);
    j = std::move(out);
  }
}

}  // namespace

std::string JsonText(nlohmann::ordered_json j, int indent) {
  MakeValidUtf8(j);
  return j.dump(indent);
}

namespace {

bool ParseWithHelp(const std::vector<std::string>& args, const po::options_description& options,
                   const po::positional_options_description& positional,
                   const std::vector<Argument>& arguments, po::variables_map* vm) {
  *vm = Parse(args, options, positional);
  if (vm->count("help")) {
    std::cout << HelpText(options, arguments);
    return false;
  }
  return true;
}

}  // namespace

std::string HelpText(const po::options_description& options,
                     const std::vector<Argument>& arguments) {
  std::ostringstream whole;
  whole << options;
  // Boost prints the caption (the usage line) first, with a colon.
  std::string caption = whole.str().substr(0, whole.str().find('\n'));
  if (!caption.empty() && caption.back() == ':') caption.pop_back();
  std::string text = "usage: " + caption + "\n";
  if (!arguments.empty()) {
    size_t width = 0;
    for (const Argument& a : arguments) width = std::max(width, a.name.size());
    text += "\narguments:\n";
    for (const Argument& a : arguments) {
      text += "  " + a.name + std::string(width + 2 - a.name.size(), ' ') + a.help + "\n";
    }
  }
  po::options_description named("options");
  for (const auto& option : options.options()) {
    const bool positional = std::any_of(arguments.begin(), arguments.end(), [&](const Argument& a) {
      return a.key == option->long_name();
    });
    if (!positional) named.add(option);
  }
  std::ostringstream rest;
  rest << named;
  return text + "\n" + rest.str() + "\n";
}

bool ParseCommand(const std::vector<std::string>& args, po::options_description options,
                  const std::vector<Argument>& arguments, po::variables_map* vm) {
  po::positional_options_description positional;
  for (const Argument& a : arguments) {
    if (a.repeated) {
      options.add_options()(a.key.c_str(), po::value<std::vector<std::string>>(), a.help.c_str());
    } else {
      options.add_options()(a.key.c_str(), po::value<std::string>(), a.help.c_str());
    }
    positional.add(a.key.c_str(), a.repeated ? -1 : 1);
  }
  return ParseWithHelp(args, options, positional, arguments, vm);
}

bool ParseCommand(const std::vector<std::string>& args, const po::options_description& options,
                  const po::positional_options_description& positional, po::variables_map* vm) {
  std::vector<Argument> arguments;
  const unsigned count = positional.max_total_count();
  const bool unlimited = count == std::numeric_limits<unsigned>::max();
  // Past the fixed positions, name_for_position gives the repeated one.
  for (unsigned i = 0; i < (unlimited ? 64u : count); ++i) {
    const std::string key = positional.name_for_position(i);
    if (!arguments.empty() && arguments.back().key == key) continue;
    std::string name = key;
    for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const po::option_description* option = options.find_nothrow(key, false);
    arguments.push_back({key, name, option ? option->description() : std::string(), false});
  }
  if (unlimited && !arguments.empty()) {
    arguments.back().repeated = true;
    arguments.back().name += "...";
  }
  return ParseWithHelp(args, options, positional, arguments, vm);
}

}  // namespace uavsec::cli
