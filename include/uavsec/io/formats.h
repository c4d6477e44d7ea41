#ifndef UAVSEC_IO_FORMATS_H_
#define UAVSEC_IO_FORMATS_H_

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uavsec/io/hdf5_interface.h"

// The declared layout of every uavsec file kind: one table per kind, one row per object. `uavsec
// info` describes files by these tables, `uavsec info --formats` prints them (docs/formats.md's
// tables are that output), and CheckConformance holds a file against them.
namespace uavsec::format {

// The format version the tables describe (of the design, job and campaign files alike; the
// writers' constants are checked against it at compile time).
inline constexpr std::int64_t kDeclaredFormatVersion = 2;
// The oldest format version uavsec still reads (uavsec 0.2: variable-length strings, no
// checksums); files of version 1 are read, not checked against the tables.
inline constexpr std::int64_t kOldestFormatVersion = 1;
// The declared units of a sweep key's column: the key's own (ScenarioKey::unit).
inline constexpr std::string_view kSweepKeyUnit = "the key's (`kScenarioKeys`, `kTruthKeys`)";

struct FormatEntry {
  // Path below the table's group. Placeholders: "{scenario key}" stands for every key of
  // kScenarioKeys, "{truth key}" for every key of kTruthKeys, "{sweep key}" for every key of the
  // campaign's sweep, "job-NNNNNN" for the job groups of a merged file.
  std::string_view name;
  std::string_view kind;   // "attribute", "dataset" or "group"
  std::string_view shape;  // "scalar" for attributes; datasets: "N", "N+1 x 2", "B", ...
  std::string_view type;   // "double", "int64", "uint64", "string"; "" for groups
  std::string_view units;  // a dataset's `units` attribute ("" for none); units of attributes
  std::string_view description;
  bool required = true;  // present in every file of the kind (within its group, if that exists)
};

extern const std::span<const FormatEntry> kDesignFormat;      // uavsec plan (uavsec-design)
extern const std::span<const FormatEntry> kEvaluationFormat;  // the evaluation/ group
extern const std::span<const FormatEntry> kJobFormat;         // a job file's own additions
extern const std::span<const FormatEntry> kCampaignFormat;    // uavsec campaign merge
extern const std::span<const FormatEntry> kComparisonFormat;  // the comparison/ group

// A table placed at a group of a file kind ("" the root).
struct Part {
  std::string prefix;  // "" the root, "evaluation/", "jobs/job-NNNNNN/", ...
  std::span<const FormatEntry> entries;
};
// The tables a file of `format` (its `format` attribute) is made of; empty for an unknown format.
std::vector<Part> PartsOf(std::string_view format);

// The entry that declares `path` (a slash-separated path from the root) in a file of `format`,
// nullptr if none. `sweep_keys` are those of the campaign (merged files; empty otherwise).
const FormatEntry* Find(std::string_view format, std::string_view path,
                        const std::vector<std::string>& sweep_keys);

// Every object of `root` that no entry declares, every required one absent, and every type,
// rank, slot shape or `units` attribute that differs from its entry: one line each, empty when
// the file conforms. A file of another format version gets one line saying so.
std::vector<std::string> CheckConformance(const h5::Object& root);

// Throws FileError unless `obj` (a file's root, a merged file's job group, an evaluation group)
// has a `format_version` from kOldestFormatVersion to kDeclaredFormatVersion: a file of a newer
// uavsec, or one edited by hand, would be misread. The message names the version found and the
// versions known.
void RequireKnownFormatVersion(const h5::Object& obj);

// The tables as Markdown, one per table (docs/formats.md's tables).
std::string FormatsMarkdown();

}  // namespace uavsec::format

#endif  // UAVSEC_IO_FORMATS_H_
