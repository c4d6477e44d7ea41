#ifndef UAVSEC_IO_FORMATS_H_
#define UAVSEC_IO_FORMATS_H_

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/model/truth.h"

// The declared layout of every uavsec file kind: one table per kind, one row per object. `uavsec
// info` describes files by these tables, `uavsec info --formats` prints them (docs/formats.md's
// tables are that output), and CheckConformance holds a file against them.
namespace uavsec::format {

// The format version the tables describe (of the design, job and campaign files alike; the
// writers' constants are checked against it at compile time).
inline constexpr std::int64_t kDeclaredFormatVersion = 3;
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

// One value of a column in one row: HDF5 stores it as the column's declared type, the CSV as
// text (a bool as 1 or 0), the JSON as its own type.
using Cell = std::variant<bool, std::int64_t, double, std::string>;

// A column of a table of records (a merged file's summary/, comparison/): its declaration, where
// its value lives in the record, and its place in the CSV. The HDF5 writer (WriteColumns), the
// CSV and the JSON of `campaign compare` and `info --formats` all follow one table.
template <class Row>
struct Column {
  FormatEntry entry;
  // The value of the row (Of<&Row::member> for a member); nullptr for a column the writer of the
  // group fills itself (`{sweep key}`: the row's `sweep`; a dimension scale).
  Cell (*get)(const Row&) = nullptr;
  int csv = 0;                 // position among the CSV's columns (1, 2, ...; 0: not in the CSV)
  bool in_file = true;         // false: a column of the CSV only, declared elsewhere in the file
  std::string_view json = "";  // the JSON's key when it is not the object's name
};

template <class Member>
struct MemberPointer;
template <class Class, class Value>
struct MemberPointer<Value Class::*> {
  using Of = Class;
};

// The getter of a column that is the member `member` of its row (integers as int64).
template <auto member>
Cell Of(const typename MemberPointer<decltype(member)>::Of& row) {
  const auto& value = row.*member;
  using Value = std::remove_cvref_t<decltype(value)>;
  if constexpr (std::is_same_v<Value, bool> || std::is_same_v<Value, double> ||
                std::is_same_v<Value, std::string>) {
    return value;
  } else {
    return static_cast<std::int64_t>(value);
  }
}

// The last segment of a declared path: the object's name in its group.
std::string_view Leaf(std::string_view path);

// The columns of `columns` in the CSV's order (those with a `csv` position).
template <class Row>
std::vector<const Column<Row>*> CsvOrder(std::span<const Column<Row>> columns) {
  std::vector<const Column<Row>*> out;
  for (const Column<Row>& c : columns) {
    if (c.csv > 0) out.push_back(&c);
  }
  std::sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->csv < b->csv; });
  return out;
}

// Writes `cells` as the dataset `entry` declares (its leaf name, type and units) under `group`.
void WriteCells(const h5::Object& group, const FormatEntry& entry, const std::vector<Cell>& cells);
// Writes `cell` as the attribute `entry` declares.
void WriteCell(const h5::Object& group, const FormatEntry& entry, const Cell& cell);

// Every dataset column of `columns` over `rows` under `group`: one dataset per column, a
// `{sweep key}` column expanded to one per key of `sweep_keys` (the rows' `sweep`, in the key's
// units).
template <class Row>
void WriteColumns(const h5::Object& group, std::span<const Column<Row>> columns,
                  const std::vector<Row>& rows, const std::vector<std::string>& sweep_keys = {}) {
  for (const Column<Row>& c : columns) {
    if (!c.in_file || c.entry.kind != "dataset") continue;
    if (c.get) {
      std::vector<Cell> cells;
      for (const Row& r : rows) cells.push_back(c.get(r));
      WriteCells(group, c.entry, cells);
    } else if constexpr (requires(const Row& r) { r.sweep; }) {
      if (Leaf(c.entry.name) != "{sweep key}") continue;
      for (size_t k = 0; k < sweep_keys.size(); ++k) {
        std::vector<double> v;
        for (const Row& r : rows) v.push_back(r.sweep[k]);
        h5::WriteDataset(group, sweep_keys[k], v, {v.size()},
                         std::string(SweepKeyUnit(sweep_keys[k])));
      }
    }
  }
}

// Every attribute column of `columns`, of the one record `row`, under `group`.
template <class Row>
void WriteAttributeColumns(const h5::Object& group, std::span<const Column<Row>> columns,
                           const Row& row) {
  for (const Column<Row>& c : columns) {
    if (c.in_file && c.entry.kind == "attribute" && c.get) WriteCell(group, c.entry, c.get(row));
  }
}

// The value of one object of a group: an attribute (the C++ type says the HDF5 type) or a
// dataset.
using Value =
    std::variant<std::int64_t, std::uint64_t, double, std::string, Eigen::VectorXd, Eigen::MatrixXd,
                 std::vector<std::int64_t>, std::vector<double>, std::vector<std::string>>;

// An object of a group written from one record (a design, the evaluation/ group): its
// declaration, its value, and whether the record has it.
template <class Record>
struct Field {
  FormatEntry entry;
  // nullptr: objects the group's writer writes itself (`{truth key}`: one per key).
  Value (*get)(const Record&) = nullptr;
  bool (*present)(const Record&) = nullptr;  // nullptr: always
};

// Writes `value` as the object `entry` declares (its name and units) under `group`, in the
// subgroup its path names (created with its first object).
void WriteValue(const h5::Object& group, const FormatEntry& entry, const Value& value);

// Every object of `fields` that `record` has, under `group`.
template <class Record>
void WriteFields(const h5::Object& group, std::span<const Field<Record>> fields,
                 const Record& record) {
  for (const Field<Record>& f : fields) {
    if (f.get && (!f.present || f.present(record))) WriteValue(group, f.entry, f.get(record));
  }
}

// The attributes of a group as read, by name: a record's view of the objects its table declares.
using Values = std::map<std::string, Value, std::less<>>;
// Every attribute of `entries` (those of a concrete name) that `group` has, as its declared type.
Values ReadAttributes(const h5::Object& group, std::span<const FormatEntry> entries);
// The number `values` holds as `name` (an integer as a double); `absent` when it holds none.
double Number(const Values& values, std::string_view name, double absent = 0.0);

// A string literal as a template argument (`Evaluated<"min_z_u">`).
template <size_t n>
struct Literal {
  constexpr Literal(const char (&s)[n]) { std::copy_n(s, n, text); }
  constexpr std::string_view view() const { return {text, n - 1}; }
  char text[n];
};

// The evaluation's count of slots short of a precision target, which merge sums for its warning.
extern const FormatEntry kSlotsShortOfTarget;

// Objects of comparison/ that its writer and the JSON of `campaign compare` name.
extern const FormatEntry kEquivalenceRel, kJobsNotCompared, kComparisonTable, kComparisonCsv,
    kTruthFindingsGroup;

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
// Whether evaluation group `g`'s EEs over E's positions are exact (it records the worst
// position, eve_ee_worst_bits_per_j), not drawn as by older versions.
bool EveEesAreExact(const h5::Object& g);

// The tables as Markdown, one per table (docs/formats.md's tables).
std::string FormatsMarkdown();

}  // namespace uavsec::format

#endif  // UAVSEC_IO_FORMATS_H_
