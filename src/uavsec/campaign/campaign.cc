#include "uavsec/campaign/campaign.h"

#include <algorithm>
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>

#include "uavsec/error.h"
#include "uavsec/io/ini.h"
#include "uavsec/plan/planner.h"
#include "uavsec/printable.h"
#include "uavsec/text.h"
#include "uavsec/version.h"

namespace uavsec {
namespace {

std::vector<std::string> SplitWords(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

// The section of external designs.
constexpr const char* kDesignsSection = "[designs]";

[[noreturn]] void Bad(const std::string& path, const std::string& key, const std::string& why) {
  throw InputError("campaign '" + path + "': key '" + key + "' " + why);
}

// Every key of [campaign], in the order the unknown-key message lists them.
std::string CampaignKeyList() {
  std::string list = "name, scenario, algorithms, truth_sweep";
  auto add = [&list](const auto& table) {
    for (const auto& k : table) {
      if (!k.key.empty()) list += ", " + std::string(k.key);
    }
  };
  add(kCampaignKeys);
  add(kEvaluationKeys);
  add(kPlannerKeys);
  return list;
}

std::string Number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

// "truth_su_k_db=10 truth_kappa=2.5" ("paper" for no key), as the canonical text and messages
// write a truth model.
std::string TruthText(const TruthValues& t) {
  if (t.empty()) return "paper";
  std::string out;
  for (const auto& [key, value] : t) out += (out.empty() ? "" : " ") + key + "=" + Number(value);
  return out;
}

struct TruthSweep {
  std::string key;
  std::vector<std::optional<double>> values;
};

// Campaign::truth_models from the [truth] values and the truth sweeps (see campaign.h).
std::vector<TruthValues> TruthModels(const TruthValues& base, const std::vector<TruthSweep>& sweeps,
                                     const std::string& mode) {
  const auto with = [](TruthValues t, const std::string& key, std::optional<double> v) {
    if (v) {
      t[key] = *v;
    } else {
      t.erase(key);
    }
    return t;
  };
  std::vector<TruthValues> models;
  if (sweeps.empty()) {
    models.push_back(base);
  } else if (mode == "union") {
    for (const TruthSweep& sweep : sweeps) {
      for (const std::optional<double>& v : sweep.values) {
        TruthValues t = with(base, sweep.key, v);
        if (std::find(models.begin(), models.end(), t) == models.end()) models.push_back(t);
      }
    }
  } else {
    size_t n = 1;
    for (const TruthSweep& sweep : sweeps) n *= sweep.values.size();
    for (size_t i = 0; i < n; ++i) {
      TruthValues t = base;
      size_t rest = i;
      for (size_t k = sweeps.size(); k-- > 0;) {
        t = with(t, sweeps[k].key, sweeps[k].values[rest % sweeps[k].values.size()]);
        rest /= sweeps[k].values.size();
      }
      models.push_back(t);
    }
  }
  // One paper model alone is no truth model at all: the campaign is the one without [truth].
  if (models.size() == 1 && models.front().empty()) models.clear();
  return models;
}

// Scenario point `point`'s scenario, and its value of each scenario sweep key in `sweep` (the
// first sweep key slowest, the last fastest).
ScenarioValues PointScenario(const Campaign& c, int point, std::vector<double>* sweep) {
  ScenarioValues values = c.base;
  int rest = point;
  for (int k = static_cast<int>(c.sweeps.size()) - 1; k >= 0; --k) {
    const int size = static_cast<int>(c.sweeps[k].values.size());
    (*sweep)[k] = c.sweeps[k].values[rest % size];
    values[c.sweeps[k].key] = (*sweep)[k];
    rest /= size;
  }
  return values;
}

// "t_s = 40, sigma_rsi2_dbm = -80": a point's sweep values in messages.
std::string PointText(const Campaign& c, const std::vector<double>& sweep) {
  std::string where;
  for (size_t k = 0; k < c.sweeps.size(); ++k) {
    where += (k ? ", " : "") + c.sweeps[k].key + " = " + text::ShortNumber(sweep[k]);
  }
  return where;
}

// The campaign's name as its identity (and so its hash) holds it: one printable line
// (text::Printable), with its backslashes written as \x5c first, so that the escape is one to one:
// a name holding an ESC byte and one holding the four characters "\x1b" are different campaigns.
std::string CampaignName(std::string_view raw) {
  std::string escaped;
  for (const char c : raw) escaped += c == '\\' ? std::string("\\x5c") : std::string(1, c);
  return text::Printable(escaped);
}

// What a campaign file's sections give beyond the Campaign's own fields.
struct CampaignSections {
  PlannerOptions planner;
  std::string scenario_file;
  std::vector<IniEntry> overrides;  // [scenario]
  bool have_algorithms = false;
  TruthValues truth_base;  // [truth]
  std::vector<TruthSweep> truth_sweeps;
  std::set<std::string, std::less<>> evaluation_keys;  // of [campaign], as given
};

// A [designs] entry's label: a design label (CheckDesignLabel: not an algorithm's name, in any
// case) that is one word, as the identity's lines hold it. A label given twice is refused by the
// INI reader.
void ReadDesignsEntry(const std::string& path, const std::string& label, const std::string& value,
                      Campaign* c) {
  const std::string what = "campaign '" + path + "' [designs] label '" + label + "'";
  if (label.find_first_of(" \t") != std::string::npos) {
    throw InputError(what + " holds a blank: a label in a campaign is one word");
  }
  CheckDesignLabel(label, "campaign '" + path + "' [designs] label");
  if (value.empty()) throw InputError(what + " has no path pattern");
  c->external_designs.push_back({.label = label, .pattern = value, .imports = {}, .paths = {}});
}

void ReadAlgorithms(const std::string& what, const std::string& value, Campaign* c) {
  c->algorithms.clear();
  for (const std::string& a : SplitWords(value)) {
    const Algorithm algorithm = ParseAlgorithm(a);
    if (c->Runs(algorithm)) throw InputError(what + " lists " + a + " twice");
    c->algorithms.push_back(algorithm);
  }
  if (c->algorithms.empty()) throw InputError(what + " lists no algorithm");
}

// One key of [campaign]: its own keys, then the campaign's, evaluation's and planner's options.
void ReadCampaignKey(const std::string& path, const std::string& key, const std::string& value,
                     Campaign* c, CampaignSections* sections) {
  const std::string what = "campaign '" + path + "': campaign key '" + key + "' in [campaign]";
  if (key == "name") {
    c->name = CampaignName(value);
  } else if (key == "scenario") {
    sections->scenario_file = value;
  } else if (key == "truth_sweep") {
    if (value != "product" && value != "union") {
      throw InputError(what + " = '" + value + "' must be product or union");
    }
    c->truth_sweep = value;
  } else if (key == "algorithms") {
    ReadAlgorithms(what, value, c);
    sections->have_algorithms = true;
  } else if (const auto* ck = FindOptionKey(kCampaignKeys, key)) {
    SetOption(*ck, what, value, c);
  } else if (const auto* ek = FindOptionKey(kEvaluationKeys, key)) {
    SetOption(*ek, what, value, &c->evaluation);
    sections->evaluation_keys.insert(key);
    // The word as written enters the identity: "auto" may resolve differently per machine.
    if (key == "kernel_isa") c->kernel_isa = value;
  } else if (const auto* pk = FindOptionKey(kPlannerKeys, key)) {
    SetOption(*pk, what, value, &sections->planner);
  } else {
    throw InputError(what + " is unknown (campaign keys: " + CampaignKeyList() + ")");
  }
}

// One key of [truth]: a truth key's value, or a paper word that removes it.
void ReadTruthKey(const std::string& path, const std::string& key, const std::string& value,
                  TruthValues* truth_base) {
  const std::string where = "campaign '" + path + "' [truth]";
  if (!IsTruthKey(key)) {
    std::string keys;
    for (const TruthKey& k : kTruthKeys) keys += (keys.empty() ? "" : ", ") + std::string(k.name);
    throw InputError(where + ": '" + key + "' is not a truth key (truth keys: " + keys + ")");
  }
  const std::optional<double> parsed = ParseTruthWord(key, value, where);
  if (parsed) {
    (*truth_base)[key] = *parsed;
  } else {
    truth_base->erase(key);
  }
}

// A truth key of [sweep] (`entry` as written, for messages): its values, each once.
TruthSweep ReadTruthSweep(const std::string& path, const IniEntry& entry, const std::string& key,
                          const std::vector<TruthSweep>& earlier) {
  TruthSweep sweep{key, {}};
  const std::string where = "campaign '" + path + "' [sweep]";
  for (const std::string& w : SplitWords(entry.value)) {
    const std::optional<double> value = ParseTruthWord(key, w, where);
    if (std::find(sweep.values.begin(), sweep.values.end(), value) != sweep.values.end()) {
      Bad(path, entry.key, "lists the value " + w + " twice");
    }
    sweep.values.push_back(value);
  }
  if (sweep.values.empty()) Bad(path, entry.key, "lists no value");
  for (const TruthSweep& other : earlier) {
    if (other.key == key) Bad(path, entry.key, "is swept twice");
  }
  return sweep;
}

// A scenario key of [sweep]: its values, each once.
Sweep ReadScenarioSweep(const std::string& path, const IniEntry& entry, const std::string& key) {
  if (!IsScenarioKey(key)) Bad(path, entry.key, "is not a scenario key or a truth key");
  Sweep sweep{key, {}};
  for (const std::string& w : SplitWords(entry.value)) {
    const double value = ParseScenarioNumber(key, w);
    // A value listed twice would plan and evaluate the same point twice, under two streams.
    if (std::find(sweep.values.begin(), sweep.values.end(), value) != sweep.values.end()) {
      Bad(path, entry.key, "lists the value " + w + " twice (as " + Number(value) + ")");
    }
    sweep.values.push_back(value);
  }
  // (A key set twice in [sweep] is refused by the INI reader.)
  if (sweep.values.empty()) Bad(path, entry.key, "lists no value");
  return sweep;
}

// One entry "section.key = value" of the file, by its section.
void ReadEntry(const std::string& path, const IniEntry& e, Campaign* c,
               CampaignSections* sections) {
  const auto dot = e.key.find('.');
  const std::string section = dot == std::string::npos ? "" : e.key.substr(0, dot);
  const std::string key = dot == std::string::npos ? e.key : e.key.substr(dot + 1);
  if (section == "campaign") {
    ReadCampaignKey(path, key, e.value, c, sections);
  } else if (section == "scenario") {
    sections->overrides.push_back({key, e.value});
  } else if (section == "truth") {
    ReadTruthKey(path, key, e.value, &sections->truth_base);
  } else if (section == "sweep" && IsTruthKey(key)) {
    sections->truth_sweeps.push_back(ReadTruthSweep(path, e, key, sections->truth_sweeps));
  } else if (section == "sweep") {
    c->sweeps.push_back(ReadScenarioSweep(path, e, key));
  } else if ("[" + section + "]" == kDesignsSection) {
    ReadDesignsEntry(path, key, e.value, c);
  } else {
    Bad(path, e.key,
        "is outside the sections [campaign], [scenario], [truth], [sweep] and [designs]");
  }
}

// Campaign::truth_models and truth_keys from [truth] and the truth sweeps.
void SetTruthModels(const std::string& path, const CampaignSections& sections, Campaign* c) {
  // Each truth sweep's size caps the model count (the product may exceed memory).
  std::int64_t truth_count = 1;
  for (const TruthSweep& sweep : sections.truth_sweeps) {
    truth_count =
        c->truth_sweep == "union"
            ? truth_count + static_cast<std::int64_t>(sweep.values.size())
            : std::min<std::int64_t>(truth_count * static_cast<std::int64_t>(sweep.values.size()),
                                     kMaxJobs + 1ll);
  }
  if (truth_count > kMaxJobs) {
    throw InputError("campaign '" + path + "': the truth sweeps give more than " +
                     std::to_string(kMaxJobs) + " truth models");
  }
  c->truth_models = TruthModels(sections.truth_base, sections.truth_sweeps, c->truth_sweep);
  for (const TruthKey& k : kTruthKeys) {
    const std::string name(k.name);
    if (std::any_of(c->truth_models.begin(), c->truth_models.end(),
                    [&](const TruthValues& t) { return t.contains(name); })) {
      c->truth_keys.push_back(name);
    }
  }
  if (c->HasTruth() && c->evaluation.precision != Precision::kDouble) {
    throw InputError("campaign '" + path +
                     "': truth models evaluate in double precision only (precision = double)");
  }
}

// Counted with a cap, so a sweep product beyond int (or memory) is refused before anything sizes
// a job list by it.
void CheckJobCount(const std::string& path, const Campaign& c) {
  const size_t designs = c.DesignSources().size();
  std::int64_t jobs = c.replications * static_cast<std::int64_t>(designs) *
                      static_cast<std::int64_t>(c.NumTruthModels());
  std::string product =
      c.HasTruth() ? std::to_string(c.NumTruthModels()) + " truth models x " : std::string();
  for (const Sweep& sweep : c.sweeps) {
    jobs = std::min<std::int64_t>(jobs * static_cast<std::int64_t>(sweep.values.size()),
                                  kMaxJobs + 1ll);
    product += std::to_string(sweep.values.size()) + " " + sweep.key + " values x ";
  }
  if (jobs > kMaxJobs) {
    throw InputError("campaign '" + path + "': " + product + std::to_string(c.replications) +
                     " replications x " + std::to_string(designs) +
                     (c.external_designs.empty() ? " algorithms" : " designs") + " is more than " +
                     std::to_string(kMaxJobs) +
                     " jobs, the most a campaign may have; split it into several campaigns");
  }
}

// Campaign::base: the scenario file (relative to the campaign file) with [scenario] over it.
void SetBaseScenario(const std::string& path, const CampaignSections& sections, Campaign* c) {
  if (!sections.scenario_file.empty()) {
    std::filesystem::path p(sections.scenario_file);
    if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
    c->base = ReadScenarioFile(p.lexically_normal().string());
  }
  for (const auto& [key, value] :
       ParseScenarioEntries(sections.overrides, "campaign '" + path + "' [scenario]")) {
    c->base[key] = value;
  }
}

// Validates every point, and every truth model against it, before any work.
void CheckEveryPoint(const std::string& path, const Campaign& c) {
  const DesignSource first = c.DesignSources().front();
  for (const Job& job : MakeJobs(c)) {
    if (job.replication != 0) continue;
    try {
      const Scenario s = MakeScenario(job.values);
      if (const Algorithm* a = std::get_if<Algorithm>(&job.design)) RequirePlannable(s, *a);
      if (job.design != first) continue;
      try {
        MakeTruth(job.truth, s);
      } catch (const InputError& e) {
        throw InputError("truth model " + std::to_string(job.truth_model) + " (" +
                         TruthText(job.truth) + "): " + e.what());
      }
    } catch (const InputError& e) {
      throw InputError("campaign '" + path + "' point " + std::to_string(job.scenario_point) +
                       " (" + PointText(c, job.sweep) + "): " + e.what());
    }
  }
}

// The path of external design `d` at a point of sweep values `sweep`: its pattern with each
// {KEY} replaced by the scenario sweep key's value (text::ShortNumber: t_s = 40 is "40").
// Throws InputError for a brace without its pair or a KEY that is not a scenario sweep key.
std::string ExpandPattern(const std::string& path, const Campaign& c, const ExternalDesignEntry& d,
                          const std::vector<double>& sweep) {
  std::string out;
  const std::string& p = d.pattern;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] == '}') {
      Bad(path, std::string(kDesignsSection) + " " + d.label,
          "has a '}' without its '{' in '" + p + "'");
    }
    if (p[i] != '{') {
      out += p[i];
      continue;
    }
    const size_t close = p.find('}', i);
    if (close == std::string::npos) {
      Bad(path, std::string(kDesignsSection) + " " + d.label,
          "has a '{' without its '}' in '" + p + "'");
    }
    const std::string key = p.substr(i + 1, close - i - 1);
    const auto it = std::find_if(c.sweeps.begin(), c.sweeps.end(),
                                 [&](const Sweep& sweep_key) { return sweep_key.key == key; });
    if (it == c.sweeps.end()) {
      std::string keys;
      for (const Sweep& sweep_key : c.sweeps) keys += (keys.empty() ? "" : ", ") + sweep_key.key;
      Bad(path, std::string(kDesignsSection) + " " + d.label,
          "names {" + key + "} in '" + p + "', which is not a scenario sweep key (" +
              (keys.empty() ? std::string("[sweep] has none") : "sweep keys: " + keys) + ")");
    }
    const size_t k = static_cast<size_t>(it - c.sweeps.begin());
    out += text::ShortNumber(sweep[k]);
    i = close;
  }
  return out;
}

// Imports every external design for every scenario point, before any work: a pattern naming an
// unknown key, a missing or unreadable file, a design of another slot count or endpoints, or an
// infeasible one is an error naming the label and the point.
void ImportExternalDesigns(const std::string& path, Campaign* c) {
  const int points = c->NumScenarioPoints();
  std::vector<double> sweep(c->sweeps.size());
  for (const ExternalDesignEntry& d : c->external_designs) ExpandPattern(path, *c, d, sweep);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  for (ExternalDesignEntry& d : c->external_designs) {
    for (int point = 0; point < points; ++point) {
      const Scenario s = MakeScenario(PointScenario(*c, point, &sweep));
      const std::string relative = ExpandPattern(path, *c, d, sweep);
      std::filesystem::path file(relative);
      if (file.is_relative()) file = dir / file;
      const std::string where = "campaign '" + path + "' [designs] " + d.label + ", point " +
                                std::to_string(point) +
                                (c->sweeps.empty() ? "" : " (" + PointText(*c, sweep) + ")") + ": ";
      const std::string read_from = file.lexically_normal().string();
      try {
        // Infeasible designs are refused below, in the campaign's words (it has no
        // --allow-infeasible).
        d.imports.push_back(ImportDesign(read_from, s, d.label, /*allow_infeasible=*/true));
      } catch (const InputError& e) {
        throw InputError(where + e.what());
      } catch (const FileError& e) {
        throw FileError(where + e.what());
      }
      if (!d.imports.back().feasibility.Feasible()) {
        throw InputError(where + text::Printable(read_from) +
                         ": the design is infeasible: " + d.imports.back().feasibility.Summary() +
                         " (a campaign evaluates feasible designs only)");
      }
      d.imports.back().source_file = relative;
      d.paths.push_back(read_from);
    }
  }
}

}  // namespace

std::uint64_t ReplicationSeed(std::uint64_t campaign_seed, int replication) {
  std::uint64_t z =
      campaign_seed + 0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(replication + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Campaign ReadCampaignFile(const std::string& path) {
  const std::vector<IniEntry> entries = ReadIniFile(path);
  Campaign c;
  c.source_path = path;
  // The name is one line of valid UTF-8 wherever it goes: the identity file's "name = " line, the
  // files' campaign_name attributes, status and JSON.
  c.name = CampaignName(std::filesystem::path(path).stem().string());
  CampaignSections sections;
  for (const IniEntry& e : entries) ReadEntry(path, e, &c, &sections);
  const std::string conflict = SampleCountConflict(
      [&](std::string_view key) { return sections.evaluation_keys.contains(key); },
      [](std::string_view key) { return std::string(key); });
  if (!conflict.empty()) throw InputError("campaign '" + path + "' [campaign]: " + conflict);
  SetTruthModels(path, sections, &c);
  if (!sections.have_algorithms) c.algorithms = DefaultCampaignAlgorithms();
  c.max_iterations = sections.planner.max_iterations;
  CheckJobCount(path, c);
  SetBaseScenario(path, sections, &c);
  CheckEveryPoint(path, c);
  ImportExternalDesigns(path, &c);
  return c;
}

bool Campaign::Runs(Algorithm a) const {
  return std::find(algorithms.begin(), algorithms.end(), a) != algorithms.end();
}

std::vector<DesignSource> Campaign::DesignSources() const {
  std::vector<DesignSource> out(algorithms.begin(), algorithms.end());
  for (size_t i = 0; i < external_designs.size(); ++i) {
    out.push_back(ExternalDesignId{static_cast<int>(i)});
  }
  return out;
}

std::string Campaign::DesignName(const DesignSource& d) const {
  if (const Algorithm* a = std::get_if<Algorithm>(&d)) return AlgorithmName(*a);
  return external_designs.at(static_cast<size_t>(std::get<ExternalDesignId>(d).index)).label;
}

int Campaign::NumScenarioPoints() const {
  int points = 1;
  for (const Sweep& s : sweeps) points *= static_cast<int>(s.values.size());
  return points;
}

int StreamOfPoint(std::span<const std::string> keys, std::span<const int> sizes, int point) {
  int stream = 0, stride = 1, rest = point;
  for (size_t k = keys.size(); k-- > 0;) {
    const ScenarioKey* key = FindScenarioKey(keys[k]);
    const bool plan_only = key && key->plan_only;
    if (!plan_only) stream += rest % sizes[k] * stride;
    rest /= sizes[k];
    stride *= sizes[k];
  }
  return stream;
}

std::vector<Job> MakeJobs(const Campaign& c) {
  std::vector<std::string> keys;
  std::vector<int> sizes;
  for (const Sweep& s : c.sweeps) {
    keys.push_back(s.key);
    sizes.push_back(static_cast<int>(s.values.size()));
  }
  std::vector<Job> jobs;
  const int points = c.NumScenarioPoints();
  const int models = c.NumTruthModels();
  jobs.reserve(static_cast<size_t>(c.NumJobs()));
  const std::vector<DesignSource> designs = c.DesignSources();
  for (int point = 0; point < points; ++point) {
    std::vector<double> sweep(c.sweeps.size() + c.truth_keys.size());
    const ScenarioValues values = PointScenario(c, point, &sweep);
    const int stream = StreamOfPoint(keys, sizes, point);
    for (int t = 0; t < models; ++t) {
      const TruthValues truth = c.HasTruth() ? c.truth_models[t] : TruthValues{};
      for (size_t k = 0; k < c.truth_keys.size(); ++k) {
        const auto it = truth.find(c.truth_keys[k]);
        sweep[c.sweeps.size() + k] = it == truth.end() ? std::nan("") : it->second;
      }
      for (int r = 0; r < c.replications; ++r) {
        for (const DesignSource& d : designs) {
          jobs.push_back(Job{static_cast<int>(jobs.size()), point * models + t, r, d, values, sweep,
                             ReplicationSeed(c.seed, r), point, t, truth, stream});
        }
      }
    }
  }
  return jobs;
}

std::string Campaign::CanonicalText() const {
  std::ostringstream out;
  // The program version is part of the identity: a newer uavsec never resumes an older one's run.
  out << "uavsec-campaign 1\nuavsec " << kVersion << "\nname " << name << "\nbase";
  // Not validated: only the jobs' scenarios are (ReadCampaignFile), the base may be invalid where
  // a sweep replaces it.
  const ScenarioValues resolved = WithDefaults(base);
  for (const ScenarioKey& key : kScenarioKeys) {
    const double value = resolved.find(key.name)->second;
    if (key.off_at_default && value == key.default_value) continue;
    out << " " << key.name << "=" << Number(value);
  }
  out << "\n";
  for (const Sweep& s : sweeps) {
    out << "sweep " << s.key;
    for (double v : s.values) out << " " << Number(v);
    out << "\n";
  }
  // Only a campaign with truth models has these lines.
  if (HasTruth()) {
    out << "truth_keys";
    for (const std::string& k : truth_keys) out << " " << k;
    out << "\n";
    for (const TruthValues& t : truth_models) out << "truth_model " << TruthText(t) << "\n";
    out << "eve_positions " << evaluation.eve_positions << "\n";
    // Only with a radius: its evaluations' EEs over positions are exact since this line (results
    // of older versions, drawn, do not merge with them).
    const bool uncertain_eve =
        std::any_of(truth_models.begin(), truth_models.end(), [](const TruthValues& t) {
          const auto r = t.find("truth_eve_radius_m");
          return r != t.end() && r->second > 0.0;
        });
    if (uncertain_eve) out << "eve_audit_positions " << evaluation.eve_audit_positions << "\n";
  }
  out << "algorithms";
  for (Algorithm a : algorithms) out << " " << AlgorithmName(a);
  // Only a campaign with [designs] has these lines: each label, and the SHA-256 of its file at
  // each scenario point (not the path: the bytes evaluated are the identity).
  for (const ExternalDesignEntry& d : external_designs) {
    out << "\nexternal_design " << d.label;
    for (size_t p = 0; p < d.imports.size(); ++p) {
      out << "\nexternal_file " << d.label << " " << p << " " << d.imports[p].source_sha256;
    }
  }
  out << "\nreplications " << replications << "\nseed " << seed << "\nsamples_per_slot "
      << evaluation.samples_per_slot << "\nrel_stderr " << Number(evaluation.rel_stderr)
      << "\nmax_samples_per_slot " << evaluation.max_samples_per_slot << "\nflights "
      << evaluation.flights << "\nmax_iterations " << max_iterations << "\n";
  // "auto" does not enter the hash, so shards on different CPUs form one campaign.
  if (kernel_isa != "auto") out << "kernel_isa " << kernel_isa << "\n";
  return out.str();
}

std::string Campaign::Hash() const { return HashText(CanonicalText()); }

std::string HashText(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 0x100000001b3ull;
  }
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016" PRIx64, h);
  return buffer;
}

}  // namespace uavsec
