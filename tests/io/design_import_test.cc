#include "uavsec/io/design_import.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "support/run_cli.h"
#include "uavsec/error.h"
#include "uavsec/model/scenario.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;
using testing::RunH5py;

// ---- CSV ----

const Eigen::RowVector2d kQ0(0.0, 0.0);

TEST(DesignCsv, ReadsRowsAsPointsAndSlotPowers) {
  const Design d = ParseDesignCsv(
      "# a comment, then the header\n"
      "x_m,y_m,p_s_w,p_u_w\n"
      "0,0,,\n"
      "\n"
      "3.5,-1,0.25,0.125\r\n"
      "  7 , 2e1 , 1 , 0 \n",
      2, "d.csv");
  ASSERT_EQ(d.NumSlots(), 2);
  EXPECT_EQ(d.q_m(1, 0), 3.5);
  EXPECT_EQ(d.q_m(1, 1), -1.0);
  EXPECT_EQ(d.q_m(2, 1), 20.0);
  EXPECT_EQ(d.p_s_w[0], 0.25);
  EXPECT_EQ(d.p_u_w[0], 0.125);
  EXPECT_EQ(d.p_s_w[1], 1.0);
  EXPECT_EQ(d.p_u_w[1], 0.0);
}

// Excel's "CSV UTF-8" starts the file with a byte order mark: the header is still the header.
TEST(DesignCsv, AByteOrderMarkBeforeTheHeaderIsIgnored) {
  const std::string csv = "x_m,y_m,p_s_w,p_u_w\n0,0,,\n3.5,-1,0.25,0.125\n";
  const Design plain = ParseDesignCsv(csv, 1, "d.csv");
  const Design marked = ParseDesignCsv("\xEF\xBB\xBF" + csv, 1, "d.csv");
  EXPECT_EQ(marked.q_m, plain.q_m);
  EXPECT_EQ(marked.p_s_w, plain.p_s_w);
  EXPECT_EQ(marked.p_u_w, plain.p_u_w);
  EXPECT_EQ(marked.q_m(1, 0), 3.5);
}

TEST(DesignCsv, ColumnsComeInAnyOrderAndPowersInDbm) {
  const Design d = ParseDesignCsv(
      "p_u_dbm,y_m,p_s_dbm,x_m\n"
      ",0,,0\n"
      "-inf,1,30,2\n"
      "10,3,0,4\n",
      2, "d.csv");
  EXPECT_EQ(d.q_m(1, 0), 2.0);
  EXPECT_EQ(d.q_m(1, 1), 1.0);
  EXPECT_EQ(d.p_s_w[0], 1.0);  // 30 dBm
  EXPECT_EQ(d.p_u_w[0], 0.0);  // -inf dBm
  EXPECT_DOUBLE_EQ(d.p_s_w[1], 1e-3);
  EXPECT_DOUBLE_EQ(d.p_u_w[1], 1e-2);
}

// Subnormal numbers are finite numbers (strtod flags them ERANGE); the literals are the
// compiler's reading of the same text.
TEST(DesignCsv, SubnormalNumbersAreNumbers) {
  const Design d =
      ParseDesignCsv("x_m,y_m,p_s_w,p_u_w\n0,0,,\n1e-310,4e-324,2.5e-320,0\n", 1, "d.csv");
  EXPECT_EQ(d.q_m(1, 0), 1e-310);
  EXPECT_EQ(d.q_m(1, 1), 4e-324);
  EXPECT_GT(d.q_m(1, 1), 0.0);
  EXPECT_EQ(d.p_s_w[0], 2.5e-320);
}

// The message of the `Error` that `call` throws, or "(no error)".
template <typename Error = InputError, typename Call>
std::string MessageOf(Call call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string CsvError(const std::string& text, int n_slots = 1) {
  return MessageOf([&] { ParseDesignCsv(text, n_slots, "d.csv"); });
}

TEST(DesignCsv, EachMalformedLineIsOneErrorNamingLineColumnAndValue) {
  const std::string header = "x_m,y_m,p_s_w,p_u_w\n";
  EXPECT_EQ(CsvError(header + "0,0,,\n1,abc,0.1,0.1\n"),
            "d.csv:3: column y_m = 'abc' is not a number");
  EXPECT_EQ(CsvError(header + "0,0,,\n1,2,0.1\n"),
            "d.csv:3: 3 cells, expected 4 (one per header column)");
  EXPECT_EQ(CsvError(header + "0,0,,\n1,2,nan,0.1\n"),
            "d.csv:3: column p_s_w = 'nan' is not a number");
  EXPECT_EQ(CsvError(header + "0,0,,\n1,2,1e999,0.1\n"),
            "d.csv:3: column p_s_w = '1e999' is not a number");
  // As on the command line and in INI files (ParseOptionNumber): no hexadecimal, no '+'.
  EXPECT_EQ(CsvError(header + "0,0,,\n0x32,2,0.1,0.1\n"),
            "d.csv:3: column x_m = '0x32' is not a number");
  EXPECT_EQ(CsvError(header + "0,0,,\n1,2,0.1,1e2000\n"),
            "d.csv:3: column p_u_w = '1e2000' is not a number");
  EXPECT_EQ(CsvError("x_m,y_m,p_s_dbm,p_u_w\n0,0,,\n1,2,4000,0\n"),
            "d.csv:3: column p_s_dbm: '4000' dBm is beyond the largest double in watts");
  EXPECT_EQ(CsvError(header + "0,0,,\n1,2,,0.1\n"),
            "d.csv:3: column p_s_w: '' is empty (only row 0's power cells may be)");
  EXPECT_EQ(CsvError(header + "0,0,0.1,\n1,2,0.1,0.1\n"),
            "d.csv:2: column p_s_w: row 0 is the start q[0] and has no slot, so its power cells "
            "must be empty");
  EXPECT_EQ(CsvError("x_m,y_m,p_s_w,speed\n"),
            "d.csv:1: unknown column 'speed' in the header; the columns x_m, y_m, p_s_w (or "
            "p_s_dbm), p_u_w (or p_u_dbm)");
  EXPECT_EQ(CsvError("x_m,y_m,p_s_w,p_s_dbm,p_u_w\n"),
            "d.csv:1: the header names 'p_s_dbm' or its other unit twice");
  EXPECT_EQ(CsvError("x_m,y_m,p_s_w\n"),
            "d.csv:1: the header must name the columns x_m, y_m, p_s_w (or p_s_dbm), p_u_w (or "
            "p_u_dbm)");
  EXPECT_EQ(CsvError("# nothing\n"), "d.csv: no header line (x_m,y_m,p_s_w,p_u_w)");
  EXPECT_EQ(CsvError(header + "0,0,,\n1,1,0.1,0.1\n", 3),
            "d.csv: 2 rows after the header, expected N + 1 = 4 (row 0 the start q[0], then one "
            "per slot; N = t_s / dt_s of the scenario)");
  EXPECT_EQ(CsvError("p_s_dbm,p_u_dbm,x_m,y_m\n,,0,0\n+inf,0,1,1\n"),
            "d.csv:3: column p_s_dbm = '+inf' is not a number");
}

// ---- arrays (MAT and HDF5 variables) ----

NumericArray Array(std::int64_t rows, std::int64_t cols, std::vector<double> values) {
  return {rows, cols, std::move(values)};
}

TEST(DesignArrays, EitherOrientationOfQGivesTheSameDesign) {
  // q[0] = (0, 0), q[1] = (1, 2), q[2] = (3, 4).
  const NumericArray rows = Array(3, 2, {0, 0, 1, 2, 3, 4});
  const NumericArray cols = Array(2, 3, {0, 1, 3, 0, 2, 4});
  const NumericArray p_s = Array(1, 2, {0.1, 0.2}), p_u = Array(2, 1, {0.3, 0.4});
  const Design a = DesignFromArrays(rows, p_s, p_u, 2, kQ0, "f");
  const Design b = DesignFromArrays(cols, p_s, p_u, 2, kQ0, "f");
  EXPECT_EQ(a.q_m, b.q_m);
  EXPECT_EQ(a.q_m(2, 0), 3.0);
  EXPECT_EQ(a.q_m(1, 1), 2.0);
  EXPECT_EQ(a.p_s_w[1], 0.2);
  EXPECT_EQ(a.p_u_w[0], 0.3);
}

TEST(DesignArrays, ATwoByTwoQIsOrientedByItsFirstPoint) {
  const NumericArray p = Array(1, 1, {0.1});
  // Points (5, 6) -> (7, 8) written as columns [5 7; 6 8]: rows would start at (5, 7).
  const Design d = DesignFromArrays(Array(2, 2, {5, 7, 6, 8}), p, p, 1, {5.0, 6.0}, "f");
  EXPECT_EQ(d.q_m(0, 1), 6.0);
  EXPECT_EQ(d.q_m(1, 0), 7.0);
}

std::string ArraysError(const NumericArray& q, const NumericArray& p_s, const NumericArray& p_u) {
  return MessageOf([&] { DesignFromArrays(q, p_s, p_u, 2, kQ0, "f.mat"); });
}

TEST(DesignArrays, WrongShapesAndValuesAreNamed) {
  const NumericArray q = Array(3, 2, {0, 0, 1, 2, 3, 4});
  const NumericArray p = Array(1, 2, {0.1, 0.2});
  EXPECT_EQ(ArraysError(Array(2, 2, {0, 0, 1, 1}), p, p),
            "f.mat: q is 2 x 2, expected 3 x 2 or 2 x 3 (q[0] .. q[N] in metres, N = t_s / dt_s "
            "of the scenario)");
  EXPECT_EQ(ArraysError(q, Array(1, 3, {1, 2, 3}), p),
            "f.mat: p_s is 1 x 3, expected 2 values (a vector, one per slot: N = t_s / dt_s of "
            "the scenario)");
  EXPECT_EQ(ArraysError(q, p, Array(2, 2, {1, 2, 3, 4})),
            "f.mat: p_u is 2 x 2, expected 2 values (a vector, one per slot: N = t_s / dt_s of "
            "the scenario)");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ArraysError(Array(3, 2, {0, 0, 1, nan, 3, 4}), p, p),
            "f.mat: q holds nan at element 4 (row by row): every value must be finite");
}

// ---- files: the format follows the content; real writers (h5py, Octave) ----

class DesignFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uavsec_import_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// The design the files below hold: q[0..2] = (0,0), (1,2), (3,4); p_S = (0.1, 0.2), p_U = (0.3, 0).
void ExpectTheDesign(const Design& d) {
  ASSERT_EQ(d.NumSlots(), 2);
  EXPECT_EQ(d.q_m(0, 0), 0.0);
  EXPECT_EQ(d.q_m(1, 0), 1.0);
  EXPECT_EQ(d.q_m(1, 1), 2.0);
  EXPECT_EQ(d.q_m(2, 0), 3.0);
  EXPECT_EQ(d.q_m(2, 1), 4.0);
  EXPECT_EQ(d.p_s_w[0], 0.1);
  EXPECT_EQ(d.p_s_w[1], 0.2);
  EXPECT_EQ(d.p_u_w[0], 0.3);
  EXPECT_EQ(d.p_u_w[1], 0.0);
}

TEST_F(DesignFiles, H5pyFilesOfEitherOrientationAreHdf5Designs) {
  // What a numpy user writes: q as (N+1) x 2, and as MATLAB's h5write does, 2 x (N+1).
  const auto r = RunH5py({
      "for name, q in (('rows.h5', [[0, 0], [1, 2], [3, 4]]), ('cols.dat', [[0, 1, 3], [0, 2, "
      "4]])):",
      "    with h5py.File('" + Path("") + "' + name, 'w') as f:",
      "        f['q'] = np.array(q, dtype=float)",
      "        f['p_s'] = np.array([0.1, 0.2])",
      "        f['p_u'] = np.array([[0.3], [0.0]])",
  });
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string name : {"rows.h5", "cols.dat"}) {
    const ExternalDesign e = ReadExternalDesign(Path(name), 2, kQ0);
    EXPECT_EQ(e.format, ExternalFormat::kHdf5) << name;
    ExpectTheDesign(e.design);
  }
}

TEST_F(DesignFiles, AMissingVariableOrAnotherFileIsOneError) {
  ASSERT_EQ(RunH5py({"with h5py.File('" + Path("d.mat") + "', 'w') as f:",
                     "    f['q'] = np.zeros((3, 2))", "    f['p_s'] = np.zeros(2)"})
                .exit_code,
            0);
  try {
    ReadExternalDesign(Path("d.mat"), 2, kQ0);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), Path("d.mat") +
                                         ": no dataset 'p_u' (an HDF5 file of an "
                                         "imported design holds q, p_s and p_u)");
  }
  std::ofstream(Path("binary.csv")) << std::string("x_m\0,y", 6);
  EXPECT_THROW(ReadExternalDesign(Path("binary.csv"), 2, kQ0), InputError);
  EXPECT_THROW(ReadExternalDesign(Path("absent.csv"), 2, kQ0), FileError);
}

TEST_F(DesignFiles, DevicesAndHugeFilesAreRefusedBeforeTheyAreRead) {
  // A link to /dev/zero would be read (and hashed) forever; a 1 GiB sparse file would be hashed.
  fs::create_symlink("/dev/zero", Path("zero.csv"));
  std::ofstream(Path("huge.h5")).close();
  fs::resize_file(Path("huge.h5"), std::uintmax_t{1} << 30);
  std::ofstream(Path("empty.csv")).close();
  const Scenario s = MakeScenario({});
  const auto message = [&](const std::string& name) {
    return MessageOf<std::exception>([&] { ImportDesign(Path(name), s, "X", false); });
  };
  EXPECT_EQ(message("zero.csv"), "design '" + Path("zero.csv") + "' is not a regular file");
  EXPECT_EQ(message("huge.h5"), "design '" + Path("huge.h5") +
                                    "' has 1073741824 bytes; a design file may have at most "
                                    "268435456 (256 MiB)");
  EXPECT_EQ(message("empty.csv"), Path("empty.csv") + ": no header line (x_m,y_m,p_s_w,p_u_w)");
}

// A MAT 7.3 file as MATLAB writes one: HDF5 behind a 512-byte user block with the MAT header,
// each variable a dataset of MATLAB_class 'double' whose HDF5 dimensions are MATLAB's reversed.
// MATLAB pads the class name with a NUL terminator (NULLTERM); h5py's np.bytes_ (hdf5storage)
// pads with NULs (NULLPAD), which libmatio does not take for a class: read through HDF5.
TEST_F(DesignFiles, Mat73FilesAreReadWhicheverWayTheClassIsPadded) {
  for (const std::string pad : {"STR_NULLTERM", "STR_NULLPAD"}) {
    const auto r = RunH5py({
        "path = '" + Path("d.mat") + "'",
        "with h5py.File(path, 'w', userblock_size=512) as f:",
        "    for name, v in (('q', [[0, 1, 3], [0, 2, 4]]), ('p_s', [[0.1, 0.2]]), ('p_u', [[0.3, "
        "0.0]])):",
        "        m = np.array(v, dtype=float)",
        "        f[name] = m.T",  // MATLAB's column-major m, as HDF5 (C order) sees it
        // A 6-byte string type, "double" filling it.
        "        t = h5py.h5t.C_S1.copy(); t.set_size(6); t.set_strpad(h5py.h5t." + pad + ")",
        "        a = h5py.h5a.create(f[name].id, b'MATLAB_class', t, "
        "h5py.h5s.create(h5py.h5s.SCALAR))",
        "        a.write(np.array(b'double', dtype='S6'), mtype=t)",
        "header = b'MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Dec 21 00:00:00 2026 "
        "HDF5 schema 1.00 .'",
        "block = header.ljust(116, b' ') + b'\\0' * 8 + b'\\x00\\x02' + b'IM'",
        "with open(path, 'r+b') as f:",
        "    f.write(block.ljust(512, b'\\0'))",
    });
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const ExternalDesign e = ReadExternalDesign(Path("d.mat"), 2, kQ0);
    EXPECT_EQ(e.format, ExternalFormat::kMat73) << pad;
    ExpectTheDesign(e.design);
  }
}

// GNU Octave's own `save -hdf5` stores each variable as a group ("type", "value"), its matrix
// transposed as MATLAB's: read by Octave itself, not by a copy of its layout.
TEST_F(DesignFiles, OctaveHdf5FilesAreRead) {
  if (RunCommand("command -v octave-cli").exit_code != 0) {
    GTEST_SKIP() << "GNU Octave is not installed (scripts/install-deps installs it)";
  }
  const auto r = RunCommand(
      "octave-cli --no-gui --norc --quiet --eval \"q = [0 1 3; 0 2 4]; p_s = [0.1 0.2]; "
      "p_u = [0.3; 0]; save('-hdf5', '" +
      Path("o.h5") + "', 'q', 'p_s', 'p_u')\"");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const ExternalDesign e = ReadExternalDesign(Path("o.h5"), 2, kQ0);
  EXPECT_EQ(e.format, ExternalFormat::kHdf5);
  ExpectTheDesign(e.design);
}

// An HDF5 input's faults in words that say them: a dangling soft link, a group that is no
// variable, a truncated file (without the file-locking hint, which is for NFS).
TEST_F(DesignFiles, Hdf5FaultsAreNamed) {
  ASSERT_EQ(RunH5py({"for name in ('soft.h5', 'group.h5', 'cut.h5'):",
                     "    with h5py.File('" + Path("") + "' + name, 'w') as f:",
                     "        f['p_s'] = np.zeros(2); f['p_u'] = np.zeros(2)",
                     "        f['pad'] = np.zeros(20000)",
                     "        if name == 'soft.h5': f['q'] = h5py.SoftLink('/nowhere')",
                     "        elif name == 'group.h5': f.create_group('q')",
                     "        else: f['q'] = np.zeros((3, 2))", "import os",
                     "os.truncate('" + Path("cut.h5") + "', 4096)"})
                .exit_code,
            0);
  const auto message = [&](const std::string& name) {
    return MessageOf<std::exception>([&] { ReadExternalDesign(Path(name), 2, kQ0); });
  };
  EXPECT_EQ(message("soft.h5"),
            Path("soft.h5") + ": 'q' is a soft link to an object the file does not hold");
  EXPECT_NE(message("group.h5").find(": 'q' is a group, not a dataset"), std::string::npos)
      << message("group.h5");
  const std::string cut = message("cut.h5");
  EXPECT_NE(cut.find("the file is truncated"), std::string::npos) << cut;
  EXPECT_EQ(cut.find("LOCKING"), std::string::npos) << cut;
}

TEST_F(DesignFiles, OctaveWritesMatAndCsvFilesThroughTheRepositorysWriter) {
  if (RunCommand("command -v octave-cli").exit_code != 0) {
    GTEST_SKIP() << "GNU Octave is not installed (scripts/install-deps installs it): the "
                    "MATLAB/Octave writer analysis/matlab/uavsec_write_design.m is not tested";
  }
  const std::string script = "addpath('" UAVSEC_SOURCE_DIR
                             "/analysis/matlab'); "
                             "q = [0 1 3; 0 2 4]; p_s = [0.1 0.2]; p_u = [0.3; 0]; "
                             "uavsec_write_design('" +
                             Path("d.mat") +
                             "', q, p_s, p_u); "
                             "uavsec_write_design('" +
                             Path("d.csv") + "', q.', p_s, p_u);";
  const auto r = RunCommand("octave-cli --no-gui --norc --quiet --eval \"" + script + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const ExternalDesign mat = ReadExternalDesign(Path("d.mat"), 2, kQ0);
  EXPECT_EQ(mat.format, ExternalFormat::kMat5);
  ExpectTheDesign(mat.design);
  const ExternalDesign csv = ReadExternalDesign(Path("d.csv"), 2, kQ0);
  EXPECT_EQ(csv.format, ExternalFormat::kCsv);
  ExpectTheDesign(csv.design);
}

TEST_F(DesignFiles, ThePythonWriterWritesWhatTheImporterReads) {
  const auto r = RunCommand("cd " UAVSEC_SOURCE_DIR
                            "/analysis && /usr/bin/python3 -c \""
                            "from uavsec_analysis.designs import write_design; "
                            "q = [[0, 0], [1, 2], [3, 4]]; "
                            "write_design('" +
                            Path("d.h5") +
                            "', q, [0.1, 0.2], [0.3, 0]); "
                            "write_design('" +
                            Path("d.csv") + "', q, [0.1, 0.2], [0.3, 0])\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectTheDesign(ReadExternalDesign(Path("d.h5"), 2, kQ0).design);
  ExpectTheDesign(ReadExternalDesign(Path("d.csv"), 2, kQ0).design);
}

// What the input is comes first, in words that say it: a directory, "-", a link to nothing.
TEST_F(DesignFiles, TheInputsKindIsNamed) {
  fs::create_directories(Path("imp"));
  fs::create_symlink(Path("gone.csv"), Path("dangling.csv"));
  const auto message = [&](const std::string& path) {
    return MessageOf<std::exception>([&] { CheckDesignSource(path); });
  };
  EXPECT_EQ(message(Path("imp")),
            "design '" + Path("imp") + "' is a directory; name a design file (CSV, MAT or HDF5)");
  EXPECT_EQ(message("-"), "design '-': standard input is not supported, name a file");
  EXPECT_EQ(message(Path("dangling.csv")), "cannot read design '" + Path("dangling.csv") +
                                               "': a symbolic link to '" + Path("gone.csv") +
                                               "', which does not exist");
  EXPECT_THROW(CheckDesignSource(Path("imp")), InputError);
  EXPECT_THROW(CheckDesignSource(Path("dangling.csv")), FileError);
  // The CLI checks the input before it compares --out with it.
  const auto r =
      testing::RunCli("design import " + Path("imp") + " --name Z --out " + Path("imp") + "/z.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
}

// A NUL among the first 64 KiB: binary, refused before the rest (here 200 MiB) is read.
TEST_F(DesignFiles, ABinaryFileIsNoCsvFromItsFirstBytes) {
  {
    std::ofstream out(Path("nul.csv"), std::ios::binary);
    out << "x_m,y_m,p_s_w,p_u_w\n" << std::string(1024, '\0');
  }
  fs::resize_file(Path("nul.csv"), std::uintmax_t{200} << 20);  // the rest sparse: NULs
  std::string message;
  try {
    ImportDesign(Path("nul.csv"), MakeScenario({}), "X", false);
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_EQ(message, Path("nul.csv") + ": neither a CSV text, a MAT file nor an HDF5 file");
}

// 1e150 m away, the step and the speed are finite but the propulsion power (8) grows with the
// speed's cube, which overflows a double: the energy would be recorded as inf and the EE as 0.
// Farther, the speed (1e300 m) or the step (1.7e308 m, -1.7e308 m) overflows. Refused even with
// --allow-infeasible.
TEST_F(DesignFiles, AValueBeyondTheLargestDoubleIsRefusedEvenWhenInfeasibleIsAllowed) {
  const Scenario s = MakeScenario({});
  for (const std::string x : {"1e150", "1e300", "1.7e308"}) {
    std::ofstream out(Path("far.csv"));
    out << "x_m,y_m,p_s_w,p_u_w\n" << s.q0_m[0] << "," << s.q0_m[1] << ",,\n";
    for (int n = 1; n <= s.num_slots; ++n) {
      out << (n == s.num_slots / 2 ? x : "0") << ",0,0,0\n";
    }
    out.close();
    std::string message;
    try {
      ImportDesign(Path("far.csv"), s, "X", /*allow_infeasible=*/true);
    } catch (const InputError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find("beyond the largest double, it cannot be recorded"), std::string::npos)
        << x << ": " << message;
    if (x == "1e150") {
      EXPECT_NE(message.find("the propulsion energy (8) is inf J"), std::string::npos) << message;
    }
  }
}

TEST(DesignLabel, ALabelNeedsAVisibleCharacter) {
  for (const std::string label : {"\u200B", "\u00A0", "\u2009\u200D", " "}) {
    EXPECT_THROW(CheckDesignLabel(label), InputError) << label;
  }
  for (const std::string label : {"CVX", "Zeng-CVX (2016)", "r=25m_v2.1"}) {
    EXPECT_NO_THROW(CheckDesignLabel(label)) << label;
  }
}

// A label is ASCII without the characters CSV, --summary and --where take as syntax: no label
// can look like an algorithm's name ("P&T" with a zero-width space, fullwidth or reversed
// letters) or shift a CSV row's columns.
TEST(DesignLabel, ALabelCannotLookLikeAnotherOrSplitACsvRow) {
  for (const std::string label : {"P&T\u200B", "\uFF30&T", "\u202ET&P", "A\u00A0B", "\u00E9",
                                  "a\"b,c\\", "x;y", "a,b", " lead", "trail "}) {
    EXPECT_THROW(CheckDesignLabel(label), InputError) << label;
  }
}

}  // namespace
}  // namespace uavsec
