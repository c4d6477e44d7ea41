#ifndef UAVSEC_IO_DESIGN_IMPORT_H_
#define UAVSEC_IO_DESIGN_IMPORT_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "uavsec/model/design.h"
#include "uavsec/model/feasibility.h"
#include "uavsec/model/scenario.h"

// Designs made outside uavsec (MATLAB/CVX, Octave, Python): a trajectory q and the slot powers
// p_S, p_U in a CSV file, a MATLAB MAT file (versions 5/7 and 7.3, read by libmatio) or a plain
// HDF5 file (h5py, MATLAB's h5write). The layout is docs/formats.md's "Imported designs".
namespace uavsec {

// The file kinds an imported design may come in; the kind follows the file's first bytes, not its
// name.
enum class ExternalFormat { kCsv, kMat5, kMat73, kHdf5 };
std::string ExternalFormatName(ExternalFormat format);  // "CSV", "MAT 5/7", "MAT 7.3", "HDF5"
ExternalFormat DetectExternalFormat(const std::string& path);

// Throws unless `path` names a file a design can be read from: FileError for a missing file (a
// symbolic link to a missing file says so), InputError for "-" (standard input), a directory,
// another non-regular file or one above 256 MiB. Import checks this before anything else.
void CheckDesignSource(const std::string& path);

// A numeric array as its writer shaped it: `rows` x `cols` (a vector is 1 x n or n x 1; a
// one-dimensional HDF5 dataset is 1 x n), values row by row.
struct NumericArray {
  std::int64_t rows = 0, cols = 0;
  std::vector<double> values;
};

// The design of arrays q ((N+1) x 2 or 2 x (N+1), metres) and p_s, p_u (N values, watts) for a
// scenario of `n_slots` = N slots; either orientation of q, as MATLAB stores column major. When
// both orientations fit (N = 1), the one whose first point is `q0` is taken. Throws InputError
// naming the variable, its shape and the expected one, or the first value that is not finite.
Design DesignFromArrays(const NumericArray& q, const NumericArray& p_s, const NumericArray& p_u,
                        int n_slots, const Eigen::RowVector2d& q0, const std::string& shown_as);

// The design of a CSV text: a header naming the columns x_m, y_m, p_s_w (or p_s_dbm), p_u_w (or
// p_u_dbm) in any order, then row 0 (q[0], its power cells empty) and one row per slot n = 1..N
// (q[n] and slot n's powers). Blank lines and `#` comments are skipped; in dBm, -inf is 0 W.
// Throws InputError naming the line, the column and the value of the first malformed cell, or the
// row count against the scenario's N.
Design ParseDesignCsv(std::string_view text, int n_slots, const std::string& shown_as);

// A design read from `path` in any of the ExternalFormats, its shapes and values checked as above
// (constraints (1)-(4) are the caller's: CheckFeasibility).
struct ExternalDesign {
  ExternalFormat format = ExternalFormat::kCsv;
  Design design;
};
ExternalDesign ReadExternalDesign(const std::string& path, int n_slots,
                                  const Eigen::RowVector2d& q0);

// A design imported for a scenario: what `uavsec design import` writes and campaigns' [designs]
// evaluate, with where it came from.
struct DesignImport {
  std::string label;        // the design's name in every file (its `algorithm` attribute)
  std::string source_file;  // as given
  ExternalFormat format = ExternalFormat::kCsv;
  std::string source_sha256;  // of the bytes read
  Design design;
  FeasibilityReport feasibility;  // constraints (1)-(4); violations only with allow_infeasible
  DesignMetrics metrics;          // ComputeMetrics of `design`: every value finite
};

// Throws InputError unless `label` can name a design: 1 to 64 bytes of printable UTF-8 text,
// without leading or trailing blanks, and no algorithm's name (in any case): an imported design
// is compared with uavsec's algorithms by name. `shown_as` names the label in messages.
void CheckDesignLabel(const std::string& label, const std::string& shown_as = "--name");

// Reads `path` (ReadExternalDesign) for scenario `s` and checks it against constraints (1)-(4)
// (plus the acceleration limit when set): a violation throws InputError naming the constraint and
// the slot, unless `allow_infeasible`, which records them; a value the file would record that is
// not finite (UnrecordableReason) throws InputError even then. Throws FileError if a MAT or HDF5
// file changes while it is read (its SHA-256 before and after; a CSV is read once).
DesignImport ImportDesign(const std::string& path, const Scenario& s, const std::string& label,
                          bool allow_infeasible);

}  // namespace uavsec

#endif  // UAVSEC_IO_DESIGN_IMPORT_H_
