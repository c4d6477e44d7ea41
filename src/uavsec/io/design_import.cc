#include "uavsec/io/design_import.h"

#include <matio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "uavsec/durable/files.h"
#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/h5/verify.h"
#include "uavsec/options.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/sha256.h"
#include "uavsec/text.h"

namespace uavsec {
namespace {

// The variables (MAT, HDF5) of an imported design.
constexpr std::array<const char*, 3> kVariables = {"q", "p_s", "p_u"};

std::string Quoted(const std::string& path) { return "'" + path + "'"; }

std::string AsciiLower(std::string t) {
  for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return t;
}

std::string ShapeText(const NumericArray& a) {
  return std::to_string(a.rows) + " x " + std::to_string(a.cols);
}

// ---- shapes and values ----

void RequireFinite(const NumericArray& a, const std::string& name, const std::string& shown_as) {
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    if (!std::isfinite(a.values[i])) {
      throw InputError(shown_as + ": " + name + " holds " + text::ShortNumber(a.values[i]) +
                       " at element " + std::to_string(i + 1) +
                       " (row by row): every value must "
                       "be finite");
    }
  }
}

Eigen::VectorXd SlotPowers(const NumericArray& p, const std::string& name, int n_slots,
                           const std::string& shown_as) {
  if (std::min(p.rows, p.cols) != 1 || std::max(p.rows, p.cols) != n_slots) {
    throw InputError(shown_as + ": " + name + " is " + ShapeText(p) + ", expected " +
                     std::to_string(n_slots) +
                     " values (a vector, one per slot: N = t_s / dt_s "
                     "of the scenario)");
  }
  RequireFinite(p, name, shown_as);
  return Eigen::Map<const Eigen::VectorXd>(p.values.data(), n_slots);
}

}  // namespace

Design DesignFromArrays(const NumericArray& q, const NumericArray& p_s, const NumericArray& p_u,
                        int n_slots, const Eigen::RowVector2d& q0, const std::string& shown_as) {
  const std::int64_t points = n_slots + 1;
  const bool rows_are_points = q.rows == points && q.cols == 2;
  const bool cols_are_points = q.rows == 2 && q.cols == points;
  if (!rows_are_points && !cols_are_points) {
    throw InputError(shown_as + ": q is " + ShapeText(q) + ", expected " + std::to_string(points) +
                     " x 2 or 2 x " + std::to_string(points) +
                     " (q[0] .. q[N] in metres, N = t_s / dt_s of the scenario)");
  }
  RequireFinite(q, "q", shown_as);
  Design d;
  d.q_m.resize(points, 2);
  for (std::int64_t n = 0; n < points; ++n) {
    for (std::int64_t k = 0; k < 2; ++k) {
      d.q_m(n, k) = rows_are_points ? q.values[n * 2 + k] : q.values[k * points + n];
    }
  }
  // N = 1: a 2 x 2 q fits both ways; its first point decides (they agree when it fits both).
  if (rows_are_points && cols_are_points && d.q_m.row(0) != q0) d.q_m.transposeInPlace();
  d.p_s_w = SlotPowers(p_s, "p_s", n_slots, shown_as);
  d.p_u_w = SlotPowers(p_u, "p_u", n_slots, shown_as);
  return d;
}

// ---- CSV ----

namespace {

// The columns of a design CSV: where each lives in a row, and the powers' unit.
struct CsvColumns {
  int x = -1, y = -1, p_s = -1, p_u = -1;
  bool p_s_dbm = false, p_u_dbm = false;
  std::size_t count = 0;
};

std::vector<std::string> SplitCells(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string cell(
        line.substr(start, comma == std::string_view::npos ? line.npos : comma - start));
    const auto first = cell.find_first_not_of(" \t\r");
    const auto last = cell.find_last_not_of(" \t\r");
    cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

CsvColumns ReadHeader(const std::vector<std::string>& names, const std::string& where) {
  static const std::map<std::string, int CsvColumns::*> kIndex = {
      {"x_m", &CsvColumns::x},       {"y_m", &CsvColumns::y},     {"p_s_w", &CsvColumns::p_s},
      {"p_s_dbm", &CsvColumns::p_s}, {"p_u_w", &CsvColumns::p_u}, {"p_u_dbm", &CsvColumns::p_u}};
  const std::string expected = "the columns x_m, y_m, p_s_w (or p_s_dbm), p_u_w (or p_u_dbm)";
  CsvColumns c;
  c.count = names.size();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto it = kIndex.find(names[i]);
    if (it == kIndex.end()) {
      throw InputError(where + ": unknown column " + Quoted(names[i]) + " in the header; " +
                       expected);
    }
    if (c.*(it->second) >= 0) {
      throw InputError(where + ": the header names " + Quoted(names[i]) +
                       (names[i].starts_with("p_") ? " or its other unit" : "") + " twice");
    }
    c.*(it->second) = static_cast<int>(i);
  }
  if (c.x < 0 || c.y < 0 || c.p_s < 0 || c.p_u < 0) {
    throw InputError(where + ": the header must name " + expected);
  }
  c.p_s_dbm = names[c.p_s] == "p_s_dbm";
  c.p_u_dbm = names[c.p_u] == "p_u_dbm";
  return c;
}

// Numbers as on the command line and in INI files (ParseOptionNumber: decimal, finite,
// subnormals included); in dBm, -inf is no power.
double ParseCell(const std::string& cell, const std::string& column, bool dbm,
                 const std::string& where) {
  if (cell.empty()) {
    throw InputError(where + ": column " + column +
                     ": '' is empty (only row 0's power cells may be)");
  }
  if (dbm && (AsciiLower(cell) == "-inf" || AsciiLower(cell) == "-infinity")) return 0.0;
  const double value = ParseOptionNumber(where + ": column " + column, cell);
  if (!dbm) return value;
  const double watts = std::pow(10.0, (value - 30.0) / 10.0);
  if (!std::isfinite(watts)) {
    throw InputError(where + ": column " + column + ": '" + cell +
                     "' dBm is beyond the largest double in watts");
  }
  return watts;
}

}  // namespace

Design ParseDesignCsv(std::string_view text, int n_slots, const std::string& shown_as) {
  text = uavsec::text::WithoutBom(text);
  std::optional<CsvColumns> columns;
  std::vector<std::array<double, 4>> rows;  // x, y, p_s, p_u
  int line_number = 0;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_number;
    const std::string where = shown_as + ":" + std::to_string(line_number);
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') continue;
    const std::vector<std::string> cells = SplitCells(line);
    if (!columns) {
      columns = ReadHeader(cells, where);
      continue;
    }
    if (cells.size() != columns->count) {
      throw InputError(where + ": " + std::to_string(cells.size()) + " cells, expected " +
                       std::to_string(columns->count) + " (one per header column)");
    }
    const bool start_row = rows.empty();
    std::array<double, 4> row{};
    row[0] = ParseCell(cells[columns->x], "x_m", false, where);
    row[1] = ParseCell(cells[columns->y], "y_m", false, where);
    for (const auto& [index, column, dbm, slot] :
         {std::tuple{columns->p_s, "p_s", columns->p_s_dbm, 2},
          std::tuple{columns->p_u, "p_u", columns->p_u_dbm, 3}}) {
      const std::string name = std::string(column) + (dbm ? "_dbm" : "_w");
      if (start_row) {
        if (!cells[index].empty()) {
          throw InputError(where + ": column " + name +
                           ": row 0 is the start q[0] and has no "
                           "slot, so its power cells must be empty");
        }
      } else {
        row[slot] = ParseCell(cells[index], name, dbm, where);
      }
    }
    rows.push_back(row);
  }
  if (!columns) throw InputError(shown_as + ": no header line (x_m,y_m,p_s_w,p_u_w)");
  if (rows.size() != static_cast<std::size_t>(n_slots) + 1) {
    throw InputError(shown_as + ": " + std::to_string(rows.size()) +
                     " rows after the header, "
                     "expected N + 1 = " +
                     std::to_string(n_slots + 1) +
                     " (row 0 the start q[0], then one per slot; N = t_s / dt_s of the scenario)");
  }
  Design d;
  d.q_m.resize(n_slots + 1, 2);
  d.p_s_w.resize(n_slots);
  d.p_u_w.resize(n_slots);
  for (int n = 0; n <= n_slots; ++n) {
    d.q_m.row(n) << rows[n][0], rows[n][1];
    if (n > 0) {
      d.p_s_w[n - 1] = rows[n][2];
      d.p_u_w[n - 1] = rows[n][3];
    }
  }
  return d;
}

// ---- MAT files (libmatio) ----

namespace {

// libmatio reports through a log function; its last message explains a failed open or read.
std::string& LastMatioMessage() {
  static std::string message;
  return message;
}
std::mutex& MatioMutex() {
  static std::mutex mutex;
  return mutex;
}

void KeepMatioMessage(int /*level*/, char* message) { LastMatioMessage() = message ? message : ""; }

struct MatCloser {
  void operator()(mat_t* mat) const { Mat_Close(mat); }
};
struct VarFreer {
  void operator()(matvar_t* var) const { Mat_VarFree(var); }
};

NumericArray ReadMatVariable(mat_t* mat, const char* name, const std::string& shown_as) {
  const std::unique_ptr<matvar_t, VarFreer> var(Mat_VarRead(mat, name));
  if (!var) {
    throw InputError(shown_as + ": no variable '" + name +
                     "' (a MAT file of an imported design "
                     "holds q, p_s and p_u)");
  }
  if (var->class_type != MAT_C_DOUBLE || var->isComplex || var->rank != 2 || !var->data) {
    throw InputError(shown_as + ": variable '" + name + "' must be a real double matrix (" +
                     (var->class_type == MAT_C_DOUBLE
                          ? "it is complex, empty or of rank " + std::to_string(var->rank)
                          : "save it with double(...)") +
                     ")");
  }
  NumericArray a;
  a.rows = static_cast<std::int64_t>(var->dims[0]);
  a.cols = static_cast<std::int64_t>(var->dims[1]);
  const double* data = static_cast<const double*>(var->data);
  a.values.resize(static_cast<std::size_t>(a.rows * a.cols));
  // MATLAB stores column major; NumericArray holds rows.
  for (std::int64_t r = 0; r < a.rows; ++r) {
    for (std::int64_t c = 0; c < a.cols; ++c) a.values[r * a.cols + c] = data[c * a.rows + r];
  }
  return a;
}

std::array<NumericArray, 3> ReadMatFile(const std::string& path, const std::string& shown_as) {
  const std::lock_guard lock(MatioMutex());
  static const bool logging = (Mat_LogInitFunc("uavsec", KeepMatioMessage), true);
  (void)logging;
  LastMatioMessage().clear();
  const std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) {
    throw FileError("cannot read MAT file " + Quoted(shown_as) +
                    (LastMatioMessage().empty() ? "" : ": " + LastMatioMessage()));
  }
  return {ReadMatVariable(mat.get(), kVariables[0], shown_as),
          ReadMatVariable(mat.get(), kVariables[1], shown_as),
          ReadMatVariable(mat.get(), kVariables[2], shown_as)};
}

// ---- plain HDF5 ----

// The dataset that holds variable `name`: itself, or in GNU Octave's `save -hdf5` layout the
// dataset "value" of its group (whose "type" is "matrix" or "scalar").
std::string VariableDataset(const h5::Object& file, const std::string& name,
                            const std::string& shown_as) {
  if (!h5::Exists(file, name)) {
    throw InputError(shown_as + ": no dataset '" + name +
                     "' (an HDF5 file of an imported design holds q, p_s and p_u)");
  }
  if (!h5::DescribeChild(file, name).is_group) return name;
  const h5::Object group = h5::OpenGroup(file, name);
  const std::vector<std::string> type = h5::Exists(group, "type") && h5::Exists(group, "value")
                                            ? h5::ReadStringDataset(group, "type")
                                            : std::vector<std::string>{};
  if (type.size() != 1 || (type[0] != "matrix" && type[0] != "scalar")) {
    throw InputError(shown_as + ": '" + name +
                     "' is a group, not a dataset (GNU Octave's -hdf5 layout holds a real "
                     "matrix as a group with 'type' 'matrix' and 'value'; save with "
                     "save('-v7', ...) or '-v7.3')");
  }
  return name + "/value";
}

std::array<NumericArray, 3> ReadHdf5File(const std::string& path, const std::string& shown_as) {
  const h5::Object file = h5::OpenFile(path, /*writable=*/false, shown_as);
  for (const char* name : kVariables) {  // before VerifyContents walks the file
    if (h5::Exists(file, name) && !h5::LinkResolves(file, name)) {
      throw InputError(shown_as + ": '" + name +
                       "' is a soft link to an object the file does not hold");
    }
  }
  h5::VerifyContents(file);
  std::array<NumericArray, 3> arrays;
  for (std::size_t i = 0; i < kVariables.size(); ++i) {
    const std::string name = kVariables[i];
    const h5::DoubleArray a = h5::ReadDoubleDataset(file, VariableDataset(file, name, shown_as));
    if (a.dims.size() > 2) {
      throw InputError(shown_as + ": dataset '" + name + "' has rank " +
                       std::to_string(a.dims.size()) + ", expected 0, 1 or 2");
    }
    // Rank 0 (a scalar: Octave's p_s of one slot) is 1 x 1; rank 1 is a row.
    arrays[i].rows = a.dims.size() == 2 ? static_cast<std::int64_t>(a.dims[0]) : 1;
    arrays[i].cols = a.dims.empty() ? 1 : static_cast<std::int64_t>(a.dims.back());
    arrays[i].values = a.data;
  }
  return arrays;
}

// A design is a regular file of at most kMaxDesignBytes (a CSV of a million slots is about
// 60 MB): a device, a FIFO or a huge file is refused before any byte is read or hashed.
constexpr std::uintmax_t kMaxDesignBytes = std::uintmax_t{1} << 28;

// The first kSniffBytes tell a file's kind; a NUL among them, a binary file that is no CSV.
constexpr std::size_t kSniffBytes = std::size_t{1} << 16;

std::string CannotRead(const std::string& path, const std::string& why) {
  return "cannot read design " + Quoted(text::Printable(path)) + ": " + why;
}

std::string ReadPrefix(const std::string& path, std::size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(CannotRead(path, durable::SystemReason(errno)));
  std::string prefix(bytes, '\0');
  in.read(prefix.data(), static_cast<std::streamsize>(bytes));
  if (in.bad()) throw FileError(CannotRead(path, durable::SystemReason(errno)));
  prefix.resize(static_cast<std::size_t>(in.gcount()));
  return prefix;
}

ExternalFormat FormatOfPrefix(std::string_view prefix) {
  // A MAT file opens with 116 bytes of text "MATLAB 5.0 MAT-file..." (7.3: "MATLAB 7.3", an HDF5
  // file behind a 512-byte user block); HDF5's signature is at offset 0 or a power of two >= 512.
  if (prefix.starts_with("MATLAB 7.3")) return ExternalFormat::kMat73;
  if (prefix.starts_with("MATLAB ")) return ExternalFormat::kMat5;
  static constexpr std::string_view kHdf5Signature("\x89HDF\r\n\x1a\n", 8);
  for (std::size_t offset : {0, 512, 1024, 2048, 4096}) {
    if (prefix.substr(std::min(offset, prefix.size()), 8) == kHdf5Signature) {
      return ExternalFormat::kHdf5;
    }
  }
  return ExternalFormat::kCsv;
}

void RequireCsvText(std::string_view bytes, const std::string& path) {
  if (bytes.find('\0') != std::string_view::npos) {
    throw InputError(text::Printable(path) + ": neither a CSV text, a MAT file nor an HDF5 file");
  }
}

// libmatio takes a MATLAB_class attribute padded with NULs (h5py's np.bytes_, NULLPAD) for no
// class; HDF5 reads it as "double", and such a variable is a plain HDF5 dataset.
bool Mat73ClassesAreDouble(const std::string& path, const std::string& shown_as) {
  const h5::Object file = h5::OpenFile(path, /*writable=*/false, shown_as);
  for (const char* name : kVariables) {
    if (!h5::Exists(file, name) || !h5::LinkResolves(file, name) ||
        h5::DescribeChild(file, name).is_group) {
      return false;
    }
    const h5::Object variable = h5::OpenObject(file, name);
    if (!h5::HasAttribute(variable, "MATLAB_class") ||
        h5::AttributeType(variable, "MATLAB_class") != h5::TypeClass::kString ||
        h5::ReadStringAttribute(variable, "MATLAB_class") != "double") {
      return false;
    }
  }
  return true;
}

// The arrays of a MAT or HDF5 design (ReadMatFile, ReadHdf5File) as a design.
Design DesignOfBinaryFile(const std::string& path, ExternalFormat format, int n_slots,
                          const Eigen::RowVector2d& q0) {
  const std::string shown_as = text::Printable(path);
  std::array<NumericArray, 3> arrays;
  if (format == ExternalFormat::kHdf5) {
    arrays = ReadHdf5File(path, shown_as);
  } else {
    try {
      arrays = ReadMatFile(path, shown_as);
    } catch (const InputError&) {
      if (format != ExternalFormat::kMat73 || !Mat73ClassesAreDouble(path, shown_as)) throw;
      arrays = ReadHdf5File(path, shown_as);
    }
  }
  return DesignFromArrays(arrays[0], arrays[1], arrays[2], n_slots, q0, shown_as);
}

}  // namespace

std::string ExternalFormatName(ExternalFormat format) {
  switch (format) {
    case ExternalFormat::kCsv:
      return "CSV";
    case ExternalFormat::kMat5:
      return "MAT 5/7";
    case ExternalFormat::kMat73:
      return "MAT 7.3";
    case ExternalFormat::kHdf5:
      return "HDF5";
  }
  return "?";
}

ExternalFormat DetectExternalFormat(const std::string& path) {
  return FormatOfPrefix(ReadPrefix(path, kSniffBytes));
}

void CheckDesignSource(const std::string& path) {
  if (path == "-") {
    throw InputError("design '-': standard input is not supported, name a file");
  }
  struct stat st = {};
  if (::stat(path.c_str(), &st) != 0) {
    const int error = errno;
    struct stat link = {};
    if (error == ENOENT && ::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
      std::error_code ignored;
      const std::string target = std::filesystem::read_symlink(path, ignored).string();
      throw FileError(CannotRead(path, "a symbolic link to " + Quoted(text::Printable(target)) +
                                           ", which does not exist"));
    }
    throw FileError(CannotRead(path, durable::SystemReason(error)));
  }
  if (S_ISDIR(st.st_mode)) {
    throw InputError("design " + Quoted(text::Printable(path)) +
                     " is a directory; name a design file (CSV, MAT or HDF5)");
  }
  if (!S_ISREG(st.st_mode)) {
    throw InputError("design " + Quoted(text::Printable(path)) + " is not a regular file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxDesignBytes) {
    throw InputError("design " + Quoted(text::Printable(path)) + " has " +
                     std::to_string(st.st_size) + " bytes; a design file may have at most " +
                     std::to_string(kMaxDesignBytes) + " (256 MiB)");
  }
}

namespace {

// ReadExternalDesign; with `sha256`, also the SHA-256 of the bytes read: a CSV is read once and
// hashed, a MAT or HDF5 file (read by its library) is hashed before and after, and a change
// between them throws FileError.
ExternalDesign ReadDesignSource(const std::string& path, int n_slots, const Eigen::RowVector2d& q0,
                                std::string* sha256) {
  CheckDesignSource(path);
  ExternalDesign out;
  const std::string prefix = ReadPrefix(path, kSniffBytes);
  out.format = FormatOfPrefix(prefix);
  if (out.format == ExternalFormat::kCsv) {
    RequireCsvText(prefix, path);  // before a large binary file is read whole
    const std::string text = durable::ReadTextFile(path, "design", kMaxDesignBytes);
    RequireCsvText(text, path);
    if (sha256) *sha256 = Sha256Hex(text);
    out.design = ParseDesignCsv(text, n_slots, text::Printable(path));
    return out;
  }
  if (sha256) *sha256 = FileSha256(path, "design");
  out.design = DesignOfBinaryFile(path, out.format, n_slots, q0);
  if (sha256 && FileSha256(path, "design") != *sha256) {
    throw FileError("design " + Quoted(text::Printable(path)) +
                    " changed while it was being imported");
  }
  return out;
}

}  // namespace

ExternalDesign ReadExternalDesign(const std::string& path, int n_slots,
                                  const Eigen::RowVector2d& q0) {
  return ReadDesignSource(path, n_slots, q0, nullptr);
}

void CheckDesignLabel(const std::string& label, const std::string& shown_as) {
  // ASCII only: a label must not look like another (U+200B, fullwidth or right-to-left letters
  // can make "P&T" of another name), and CSV, `--summary` and `--where` take , ; " \ as syntax.
  const std::string rule =
      "1 to 64 ASCII letters, digits, inner spaces and punctuation other than , ; \" \\, not an "
      "algorithm's name (" +
      AlgorithmNameList() + ")";
  const bool ascii = std::all_of(label.begin(), label.end(), [](char c) {
    return c >= ' ' && c <= '~' && c != ',' && c != ';' && c != '"' && c != '\\';
  });
  // Printable ASCII, not starting or ending with a space: a visible character.
  if (label.empty() || label.size() > 64 || !ascii || label.front() == ' ' || label.back() == ' ') {
    throw InputError(shown_as + " '" + label + "' cannot name a design: " + rule);
  }
  for (const AlgorithmInfo& a : Algorithms()) {
    if (AsciiLower(a.name) == AsciiLower(label)) {
      throw InputError(shown_as + " '" + label + "' is uavsec's algorithm " + a.name +
                       ": an imported design needs a name of its own (" + rule + ")");
    }
  }
}

DesignImport ImportDesign(const std::string& path, const Scenario& s, const std::string& label,
                          bool allow_infeasible) {
  CheckDesignLabel(label);
  DesignImport out;
  out.label = label;
  out.source_file = path;
  const ExternalDesign read =
      ReadDesignSource(path, s.num_slots, s.q0_m.transpose(), &out.source_sha256);
  out.format = read.format;
  out.design = read.design;
  out.feasibility = CheckFeasibility(s, out.design);
  if (!out.feasibility.Feasible() && !allow_infeasible) {
    throw InputError(text::Printable(path) +
                     ": the design is infeasible: " + out.feasibility.Summary() +
                     "; --allow-infeasible imports it anyway (recorded)");
  }
  out.metrics = ComputeMetrics(s, out.design);
  const std::string unrecordable = UnrecordableReason(out.feasibility, out.metrics);
  if (!unrecordable.empty()) {
    // Whatever allow_infeasible says (so no flag is named: campaigns import designs too).
    throw InputError(text::Printable(path) + ": " + unrecordable);
  }
  return out;
}

}  // namespace uavsec
