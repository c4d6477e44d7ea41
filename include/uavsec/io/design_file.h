#ifndef UAVSEC_IO_DESIGN_FILE_H_
#define UAVSEC_IO_DESIGN_FILE_H_

#include <span>
#include <string>
#include <vector>

#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/io/design_import.h"
#include "uavsec/io/formats.h"
#include "uavsec/model/design.h"
#include "uavsec/model/scenario.h"
#include "uavsec/plan/planner.h"

namespace uavsec {

inline constexpr const char* kDesignFormat = "uavsec-design";
// Bumped on any change a reader of an older version would misread.
inline constexpr std::int64_t kDesignFormatVersion = 3;
// A campaign job file: a design file plus its evaluation and a job record (see campaign/).
inline constexpr const char* kJobFormat = "uavsec-job";

// The current time, UTC, ISO 8601 (for provenance attributes).
std::string UtcTimestamp();

// Provenance every uavsec file starts with: file type, format version, program version and git
// commit, creation time (UTC, ISO 8601) and host.
void WriteProvenance(const h5::Object& root, const std::string& format, std::int64_t version);

// The resolved scenario as root attributes, one per key, named with their units (file units:
// dB, dBm, ...).
void WriteScenarioAttributes(const h5::Object& obj, const Scenario& s);
// Reads every scenario key present as an attribute; absent keys take their defaults and are
// listed in `defaulted` (if given; not the off_at_default ones). Throws InputError for
// out-of-range values.
Scenario ReadScenarioAttributes(const h5::Object& obj,
                                std::vector<std::string>* defaulted = nullptr);

// What a design file holds beside its provenance (format::kDesignFields): the plan of
// `algorithm` for `scenario` and the design's metrics.
struct DesignRecord {
  const Scenario& scenario;
  const std::string& algorithm;
  const PlanResult& plan;
  DesignMetrics metrics;
};
namespace format {
// The objects of a design file (and of a job's design).
extern const std::span<const Field<DesignRecord>> kDesignFields;
}  // namespace format

// Writes the design's datasets and attributes (everything but provenance) under `root`: the
// scenario and the rows of format::kDesignFields, among them the plan's termination, block
// diagnostics and (group `starts/`) every start it ran with its bound and exact EE, iterations
// and termination, and which won (see docs/planner.md).
void WriteDesignContents(const h5::Object& root, const Scenario& s, const std::string& algorithm,
                         const PlanResult& plan);

// Writes the design file of `uavsec plan` atomically: a failed or killed run leaves no file at
// `path`. The schema is documented in docs/formats.md.
void WriteDesignFile(const std::string& path, const Scenario& s, const std::string& algorithm,
                     const PlanResult& plan);

// Writes the design file of `uavsec design import` atomically: an ordinary design file (metrics
// computed by uavsec, the label as its algorithm, termination `imported`) with the import's
// provenance: origin `imported`, the source file's name, format and SHA-256, the importer's version
// and, for a design imported with --allow-infeasible, its violations.
void WriteImportedDesignFile(const std::string& path, const Scenario& s, const DesignImport& d);
// The import's provenance attributes alone (a campaign job of an imported design).
void WriteImportProvenance(const h5::Object& root, const DesignImport& d);
// Whether the design under `root` was imported (its `origin` attribute); throws FileError if that
// attribute holds anything but `imported`.
bool IsImportedDesign(const h5::Object& root);
namespace format {
// Their declaration (io/formats.cc).
extern const std::span<const Field<DesignImport>> kImportFields;
}  // namespace format

// A design read back: any HDF5 file with q_m, p_s_w, p_u_w and scenario attributes.
struct DesignFile {
  Scenario scenario;
  Design design;
  std::string algorithm;               // empty for hand-made files
  std::vector<std::string> defaulted;  // scenario keys the file did not set
};

// Validates shapes (q_m N+1 x 2, powers N, N = t_s/dt_s) and finiteness; throws FileError (not
// HDF5 / missing dataset) or InputError (bad contents). Constraints (1)-(4), non-negative powers
// included, are CheckFeasibility's (model/feasibility.h), which every reader applies.
// `shown_as` names the file in messages (default: `path`).
DesignFile ReadDesignFile(const std::string& path, const std::string& shown_as = "");
// The same for a design already open and verified: a file's root or a merged file's job group
// (named in messages by its path).
DesignFile ReadDesign(const h5::Object& root);

}  // namespace uavsec

#endif  // UAVSEC_IO_DESIGN_FILE_H_
