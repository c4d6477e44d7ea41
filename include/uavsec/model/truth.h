#ifndef UAVSEC_MODEL_TRUTH_H_
#define UAVSEC_MODEL_TRUTH_H_

// The truth model: the channel an evaluation draws from, which may differ from the paper's model
// the planner optimizes on (line-of-sight S-U and U-E links, Rayleigh loop interference and S-E
// fading, the scenario's kappa, E where the scenario puts it). Each key of kTruthKeys changes one
// part of it; a key that is absent leaves that part as the paper has it. No I/O.

#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "uavsec/model/fading.h"
#include "uavsec/model/rates.h"
#include "uavsec/model/scenario.h"

namespace uavsec {

// Truth key values as given (dB, m, ...), keyed by name; only the keys that were given.
using TruthValues = std::map<std::string, double, std::less<>>;

// A resolved truth model.
struct Truth {
  // The keys that differ from the paper's model (truth_eve_radius_m = 0 and truth_kappa = the
  // scenario's kappa are the paper's and are dropped): what the evaluation group records.
  TruthValues values;
  fading::Model source_uav = fading::LineOfSight{};
  fading::Model uav_eve = fading::LineOfSight{};
  fading::Model source_eve = fading::Rayleigh{};
  fading::Model rsi = fading::Rayleigh{};
  double kappa = 2.0;  // the world's S-E path-loss exponent
  double eve_radius_m = 0.0;

  // No key changes the paper's model: the evaluation takes the paper's path, bit for bit.
  bool IsPaper() const { return values.empty(); }
  // No key but truth_eve_radius_m changes it: at E's nominal position the model is the paper's.
  bool IsPaperAtNominal() const {
    return values.size() == (values.contains("truth_eve_radius_m") ? 1u : 0u);
  }
  // "paper" or, e.g., "S-U Rician K = 10 dB; S-E Nakagami m = 2; kappa = 2.5": each recorded
  // key's TruthKey::describe, in kTruthKeys order.
  std::string Describe() const;
};

// One truth key, as it appears on the command line (`uavsec evaluate --KEY VALUE`) and in the
// evaluation group (an attribute of the same name). Values lie in [min_value, max_value] and, if
// step > 0, are whole multiples of it.
struct TruthKey {
  std::string_view name;
  std::string_view unit;  // of the value as written; "1" for a pure number
  double min_value;
  double max_value;
  double step;  // 0: any value in the range
  std::string_view description;
  std::string_view absent;  // the paper's model, used when the key is not given
  // The part of the model the key sets; a truth model gives at most one key per part.
  std::string_view part;
  // The value that is the paper's model for scenario `s` (the key is then dropped, as if
  // absent), or nullopt when only the key's absence is.
  std::optional<double> (*paper_value)(const Scenario& s);
  // Sets the key's part of `truth` to `value` (in range, not the paper value) for scenario `s`;
  // InputError for a value the scenario rules out.
  void (*apply)(double value, const Scenario& s, Truth* truth);
  // The key's part of a truth model that records it, for Truth::Describe: "kappa = 2.5".
  std::string (*describe)(const Truth& truth);
};

// The truth keys (truth.cc). Adding one is a row there, the Truth member it sets and its use in
// the evaluation (sample/), plus its tests; flags, attributes, sweeps, merge and the docs'
// generated lists follow the row.
extern const std::span<const TruthKey> kTruthKeys;

bool IsTruthKey(std::string_view name);
const TruthKey& FindTruthKey(std::string_view name);  // InputError for an unknown name
// "[-50, 50]" or "[0.5, 20] in steps of 0.5".
std::string TruthRangeText(const TruthKey& key);
// Whether `word` names the paper's model for `key` (the key absent), as campaign files, sweeps
// and compare's --where write it: "paper", or the key's own single word ("LoS", "Rayleigh"),
// in any case.
bool IsPaperWord(const TruthKey& key, std::string_view word);
// The words IsPaperWord accepts, for messages: "paper" or "paper, LoS".
std::string PaperWordsText(const TruthKey& key);

// A truth key's value as written in a campaign's [truth] or [sweep] or on the command line: a
// number in the key's range, or nullopt for a paper word (the key absent). InputError prefixed
// with `where`, naming the range and the paper words.
std::optional<double> ParseTruthWord(const std::string& key, const std::string& word,
                                     const std::string& where);

// The unit of sweep key `key`: ScenarioKey::unit or TruthKey::unit ("" for another name).
std::string_view SweepKeyUnit(std::string_view key);

// Checks one value: InputError "truth key 'NAME' = VALUE is out of range: must be in [...]".
void CheckTruthValue(std::string_view name, double value);

// Validates `values` (every key known and in its range, at most one key per part, e.g. not both
// truth_se_k_db and truth_se_m, the disc of truth_eve_radius_m at least 1 m from the source)
// against `s` and resolves them: every key at its paper value is dropped, every other one
// applied. Throws InputError with a one-line message naming the key and its range.
Truth MakeTruth(const TruthValues& values, const Scenario& s);

// E's exact ergodic rate E log2(1 + s Z / (j G_UE + c)) (bps/Hz) under `truth` on the world's link
// `world_link` (TrueScenario's, E at its true position): the closed form RateEveExact where the
// S-E link is Rayleigh and the U-E link LoS (the paper's), else the quadrature of
// fading_reference.h (relative accuracy about 1e-13).
double EveRateExact(const Truth& truth, const SlotLink& world_link);

// The scenario of the world for E at `eve_m`: `s` with the truth's kappa and that position (the
// planner's scenario stays `s`).
Scenario TrueScenario(const Scenario& s, const Truth& truth, const Eigen::Vector2d& eve_m);

}  // namespace uavsec

#endif  // UAVSEC_MODEL_TRUTH_H_
