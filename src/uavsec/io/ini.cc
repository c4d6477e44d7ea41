#include "uavsec/io/ini.h"

#include <boost/program_options/errors.hpp>
#include <boost/program_options/options_description.hpp>
#include <boost/program_options/parsers.hpp>
#include <set>
#include <sstream>

#include "uavsec/durable/files.h"
#include "uavsec/error.h"
#include "uavsec/text.h"

namespace uavsec {

std::vector<IniEntry> ReadIniFile(const std::string& path) {
  std::istringstream in(std::string(text::WithoutBom(durable::ReadTextFile(path, "file"))));
  namespace po = boost::program_options;
  po::parsed_options parsed(nullptr);
  try {
    const po::options_description none;
    parsed = po::parse_config_file(in, none, /*allow_unregistered=*/true);
  } catch (const po::error& e) {
    throw InputError("cannot parse '" + path + "': " + e.what());
  }
  std::vector<IniEntry> entries;
  std::set<std::string> seen;
  for (const po::option& option : parsed.options) {
    if (!seen.insert(option.string_key).second) {
      // Named as written: the key, and its [section] if it has one.
      const std::string& key = option.string_key;
      const auto dot = key.find('.');
      std::string named = "'";
      if (dot == std::string::npos) {
        named.append(key).append("'");
      } else {
        named.append(key, dot + 1).append("' in [").append(key, 0, dot).append("]");
      }
      throw InputError("key " + named + " is set twice in '" + path + "'");
    }
    entries.push_back({option.string_key, option.value.empty() ? "" : option.value.front()});
  }
  return entries;
}

ScenarioValues ParseScenarioEntries(const std::vector<IniEntry>& entries,
                                    const std::string& where) {
  ScenarioValues values;
  for (const IniEntry& e : entries) {
    if (!IsScenarioKey(e.key)) {
      throw InputError("unknown scenario key '" + e.key + "' in " + where);
    }
    values[e.key] = ParseScenarioNumber(e.key, e.value);
  }
  return values;
}

ScenarioValues ReadScenarioFile(const std::string& path) {
  return ParseScenarioEntries(ReadIniFile(path), "'" + path + "'");
}

}  // namespace uavsec
