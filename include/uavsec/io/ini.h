#ifndef UAVSEC_IO_INI_H_
#define UAVSEC_IO_INI_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "uavsec/model/scenario.h"
#include "uavsec/options.h"  // ParseUnsigned

namespace uavsec {

// One `key = value` line of an INI file in Boost.Program_options config format. Keys inside a
// [section] come back as "section.key". Comments start with '#'.
struct IniEntry {
  std::string key;
  std::string value;
};

// Reads every entry of `path` in file order. Throws FileError if the file cannot be read and
// InputError (naming the key) if a key appears twice or a line cannot be parsed.
std::vector<IniEntry> ReadIniFile(const std::string& path);

// Reads a scenario file: every key must be a scenario key with a finite number. Keys the file
// does not set are absent from the result (and take their defaults in MakeScenario).
ScenarioValues ReadScenarioFile(const std::string& path);

// Converts key/value text pairs (command-line overrides) into values, rejecting unknown keys.
ScenarioValues ParseScenarioEntries(const std::vector<IniEntry>& entries, const std::string& where);

}  // namespace uavsec

#endif  // UAVSEC_IO_INI_H_
