#include "uavsec/model/truth.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <sstream>

#include "uavsec/error.h"
#include "uavsec/model/fading_reference.h"

namespace uavsec {
namespace {

std::string Number(double x) {
  std::ostringstream out;
  out.precision(12);
  out << x;
  return out.str();
}

// The apply of a key that makes one link Rician with K in dB, and the describe of a key that sets
// one link's fading model (after the link's name).
template <fading::Model Truth::*kLink>
void ApplyRicianDb(double k_db, const Scenario& /*s*/, Truth* t) {
  t->*kLink = fading::Rician::FromDb(k_db);
}
template <fading::Model Truth::*kLink>
std::string DescribeLink(const char* link, const Truth& t) {
  return std::string(link) + " " + fading::Describe(t.*kLink);
}

std::optional<double> NoPaperValue(const Scenario& /*s*/) { return std::nullopt; }

}  // namespace

// Rician K-factors in dB over [-50, 50]: -50 dB is Rayleigh to 1e-5 in the mean of any rate and
// +50 dB is LoS to about 1e-5 (the fading_reference tests check both limits). Nakagami m up to 20
// keeps a draw at most 21 Philox words (sample/random.h: TruthDraws::kMaxBlocks).
constexpr TruthKey kTruthKeyRows[] = {
    {.name = "truth_su_k_db",
     .unit = "dB",
     .min_value = -50.0,
     .max_value = 50.0,
     .step = 0.0,
     .description = "Rician K-factor of the S-U link (mean power gain = the LoS gain)",
     .absent = "LoS",
     .part = "S-U fading",
     .paper_value = NoPaperValue,
     .apply = ApplyRicianDb<&Truth::source_uav>,
     .describe = [](const Truth& t) { return DescribeLink<&Truth::source_uav>("S-U", t); }},
    {.name = "truth_ue_k_db",
     .unit = "dB",
     .min_value = -50.0,
     .max_value = 50.0,
     .step = 0.0,
     .description = "Rician K-factor of the U-E jamming link (mean power gain = the LoS gain)",
     .absent = "LoS",
     .part = "U-E fading",
     .paper_value = NoPaperValue,
     .apply = ApplyRicianDb<&Truth::uav_eve>,
     .describe = [](const Truth& t) { return DescribeLink<&Truth::uav_eve>("U-E", t); }},
    {.name = "truth_se_k_db",
     .unit = "dB",
     .min_value = -50.0,
     .max_value = 50.0,
     .step = 0.0,
     .description = "Rician K-factor of the S-E link (not with truth_se_m)",
     .absent = "Rayleigh",
     .part = "S-E fading",
     .paper_value = NoPaperValue,
     .apply = ApplyRicianDb<&Truth::source_eve>,
     .describe = [](const Truth& t) { return DescribeLink<&Truth::source_eve>("S-E", t); }},
    {.name = "truth_se_m",
     .unit = "1",
     .min_value = 0.5,
     .max_value = 20.0,
     .step = 0.5,
     .description = "Nakagami-m of the S-E link, a multiple of 0.5 (not with truth_se_k_db)",
     .absent = "Rayleigh (m = 1)",
     .part = "S-E fading",
     .paper_value = NoPaperValue,
     .apply = [](double m, const Scenario&, Truth* t) { t->source_eve = fading::Nakagami{m}; },
     .describe = [](const Truth& t) { return DescribeLink<&Truth::source_eve>("S-E", t); }},
    {.name = "truth_rsi_k_db",
     .unit = "dB",
     .min_value = -50.0,
     .max_value = 50.0,
     .step = 0.0,
     .description = "Rician K-factor of the loop interference",
     .absent = "Rayleigh",
     .part = "RSI fading",
     .paper_value = NoPaperValue,
     .apply = ApplyRicianDb<&Truth::rsi>,
     .describe = [](const Truth& t) { return DescribeLink<&Truth::rsi>("RSI", t); }},
    {.name = "truth_kappa",
     .unit = "1",
     .min_value = 2.0,
     .max_value = 6.0,
     .step = 0.0,
     .description = "S-E path-loss exponent of the world",
     .absent = "the scenario's kappa",
     .part = "S-E path loss",
     .paper_value = [](const Scenario& s) -> std::optional<double> { return s.kappa; },
     .apply = [](double kappa, const Scenario&, Truth* t) { t->kappa = kappa; },
     .describe = [](const Truth& t) { return "kappa = " + Number(t.kappa); }},
    {.name = "truth_eve_radius_m",
     .unit = "m",
     .min_value = 0.0,
     .max_value = 1e4,
     .step = 0.0,
     .description = "E's true position: uniform in a disc of this radius around eve_x_m, "
                    "eve_y_m, drawn once per flight (at most |wE| - 1 m; --eve-positions draws)",
     .absent = "0: known",
     .part = "E's position",
     .paper_value = [](const Scenario&) -> std::optional<double> { return 0.0; },
     .apply =
         [](double radius_m, const Scenario& s, Truth* t) {
           // rho0 is the gain at 1 m (scenario.cc): every position of the disc must be that far
           // from S.
           const double limit_m = s.eve_m.norm() - 1.0;
           if (!(radius_m <= limit_m)) {
             throw InputError("truth key 'truth_eve_radius_m' = " + Number(radius_m) +
                              " is out of range: must be in [0, |wE| - 1 m = " + Number(limit_m) +
                              "] (E must stay at least 1 m from the source)");
           }
           t->eve_radius_m = radius_m;
         },
     .describe = [](const Truth& t) { return "E within " + Number(t.eve_radius_m) + " m"; }},
};

constinit const std::span<const TruthKey> kTruthKeys = kTruthKeyRows;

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
  for (const TruthKey& key : kTruthKeys) {
    if (values.contains(key.name)) out += (out.empty() ? "" : "; ") + key.describe(*this);
  }
  return out;
}

Truth MakeTruth(const TruthValues& given, const Scenario& s) {
  for (const auto& [name, value] : given) CheckTruthValue(name, value);
  for (auto a = given.begin(); a != given.end(); ++a) {
    for (auto b = std::next(a); b != given.end(); ++b) {
      const std::string_view part = FindTruthKey(a->first).part;
      if (FindTruthKey(b->first).part == part) {
        throw InputError("truth keys '" + a->first + "' and '" + b->first + "' both model the " +
                         std::string(part) + ": give at most one");
      }
    }
  }
  Truth t;
  t.kappa = s.kappa;
  for (const auto& [name, value] : given) {
    const TruthKey& key = FindTruthKey(name);
    if (key.paper_value(s) == value) continue;  // the paper's model, as if absent
    key.apply(value, s, &t);
    t.values.emplace(name, value);
  }
  return t;
}

double EveRateExact(const Truth& truth, const SlotLink& l) {
  if (std::holds_alternative<fading::Rayleigh>(truth.source_eve) &&
      std::holds_alternative<fading::LineOfSight>(truth.uav_eve)) {
    return RateEveExact(l);
  }
  return fading::ErgodicRateReference(truth.source_eve, l.signal_e_w, truth.uav_eve, l.jam_e_w,
                                      l.noise_w);
}

Scenario TrueScenario(const Scenario& s, const Truth& truth, const Eigen::Vector2d& eve_m) {
  Scenario world = s;
  world.kappa = truth.kappa;
  world.eve_m = eve_m;
  return world;
}

}  // namespace uavsec
