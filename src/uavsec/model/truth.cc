#include "uavsec/model/truth.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "uavsec/error.h"

namespace uavsec {
namespace {

std::string Number(double x) {
  std::ostringstream out;
  out.precision(12);
  out << x;
  return out.str();
}

}  // namespace

bool IsTruthKey(std::string_view name) {
  for (const TruthKey& k : kTruthKeys) {
    if (k.name == name) return true;
  }
  return false;
}

const TruthKey& FindTruthKey(std::string_view name) {
  for (const TruthKey& k : kTruthKeys) {
    if (k.name == name) return k;
  }
  throw InputError("unknown truth key '" + std::string(name) + "'");
}

std::string TruthRangeText(const TruthKey& key) {
  std::ostringstream out;
  out.precision(12);
  out << "[" << key.min_value << ", " << key.max_value << "]";
  if (key.step > 0.0) out << " in steps of " << key.step;
  return out.str();
}

namespace {
bool OneWord(const TruthKey& key) { return key.absent.find(' ') == std::string_view::npos; }
}  // namespace

bool IsPaperWord(const TruthKey& key, std::string_view word) {
  const auto same = [](std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
             return std::tolower(static_cast<unsigned char>(x)) ==
                    std::tolower(static_cast<unsigned char>(y));
           });
  };
  return same(word, "paper") || (OneWord(key) && same(word, key.absent));
}

std::string PaperWordsText(const TruthKey& key) {
  return std::string("paper") + (OneWord(key) ? ", " + std::string(key.absent) : "");
}

// A truth key's value as written in a campaign's [truth] or [sweep] or on the command line: a
// number in its range, or nullopt for a paper word (IsPaperWord): the key absent. InputError
// prefixed with `where`, naming the range and the paper words.
std::optional<double> ParseTruthWord(const std::string& key, const std::string& word,
                                     const std::string& where) {
  const TruthKey& k = FindTruthKey(key);
  if (IsPaperWord(k, word)) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(word.c_str(), &end);
  if (word.empty() || *end != '\0') {
    throw InputError(where + ": truth key '" + key + "' = '" + word + "' is not a number in " +
                     TruthRangeText(k) + " or " + PaperWordsText(k) + " (the paper's model)");
  }
  try {
    CheckTruthValue(key, value);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  return value;
}

std::string_view SweepKeyUnit(std::string_view key) {
  for (const ScenarioKey& k : kScenarioKeys) {
    if (k.name == key) return k.unit;
  }
  for (const TruthKey& k : kTruthKeys) {
    if (k.name == key) return k.unit;
  }
  return "";
}

void CheckTruthValue(std::string_view name, double value) {
  const TruthKey& key = FindTruthKey(name);
  const bool in_range = value >= key.min_value && value <= key.max_value;
  const bool on_step = key.step <= 0.0 || std::nearbyint(value / key.step) * key.step == value;
  if (!std::isfinite(value) || !in_range || !on_step) {
    throw InputError("truth key '" + std::string(name) + "' = " + Number(value) +
                     " is out of range: must be in " + TruthRangeText(key));
  }
}

std::string Truth::Describe() const {
  if (IsPaper()) return "paper";
  std::string out;
  const auto add = [&](const std::string& part) {
    if (!out.empty()) out += "; ";
    out += part;
  };
  const auto link = [&](const char* name, const fading::Model& m, const char* key) {
    if (values.contains(key)) add(std::string(name) + " " + fading::Describe(m));
  };
  link("S-U", source_uav, "truth_su_k_db");
  link("U-E", uav_eve, "truth_ue_k_db");
  link("S-E", source_eve, "truth_se_k_db");
  link("S-E", source_eve, "truth_se_m");
  link("RSI", rsi, "truth_rsi_k_db");
  if (values.contains("truth_kappa")) add("kappa = " + Number(kappa));
  if (values.contains("truth_eve_radius_m")) add("E within " + Number(eve_radius_m) + " m");
  return out;
}

Truth MakeTruth(const TruthValues& given, const Scenario& s) {
  for (const auto& [name, value] : given) CheckTruthValue(name, value);
  if (given.contains("truth_se_k_db") && given.contains("truth_se_m")) {
    throw InputError(
        "truth keys 'truth_se_k_db' and 'truth_se_m' both model the S-E fading: give "
        "at most one");
  }
  Truth t;
  t.kappa = s.kappa;
  for (const auto& [name, value] : given) {
    if (name == "truth_su_k_db") t.source_uav = fading::Rician::FromDb(value);
    if (name == "truth_ue_k_db") t.uav_eve = fading::Rician::FromDb(value);
    if (name == "truth_se_k_db") t.source_eve = fading::Rician::FromDb(value);
    if (name == "truth_se_m") t.source_eve = fading::Nakagami{value};
    if (name == "truth_rsi_k_db") t.rsi = fading::Rician::FromDb(value);
    if (name == "truth_kappa") {
      if (value == s.kappa) continue;  // the paper's own exponent
      t.kappa = value;
    }
    if (name == "truth_eve_radius_m") {
      if (value == 0.0) continue;  // E's position known
      // rho0 is the gain at 1 m (scenario.cc): every position of the disc must be that far from S.
      const double limit_m = s.eve_m.norm() - 1.0;
      if (!(value <= limit_m)) {
        throw InputError("truth key 'truth_eve_radius_m' = " + Number(value) +
                         " is out of range: must be in [0, |wE| - 1 m = " + Number(limit_m) +
                         "] (E must stay at least 1 m from the source)");
      }
      t.eve_radius_m = value;
    }
    t.values.emplace(name, value);
  }
  return t;
}

Scenario TrueScenario(const Scenario& s, const Truth& truth, const Eigen::Vector2d& eve_m) {
  Scenario world = s;
  world.kappa = truth.kappa;
  world.eve_m = eve_m;
  return world;
}

}  // namespace uavsec
