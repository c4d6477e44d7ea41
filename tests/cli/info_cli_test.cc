// `uavsec info` on every file kind the CLI writes: --check holds each against its declared format
// (src/uavsec/io/formats.cc), --json lists its objects, and the text listing covers merged files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "support/resealed_edit.h"
#include "support/run_cli.h"
#include "uavsec/error.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/io/formats.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;
using testing::SourcePath;

class InfoFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ =
        new fs::path(fs::temp_directory_path() / ("uavsec_info_cli_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    // A short hop (24 slots) keeps planning and evaluation well under a second.
    const std::string hop = " --t_s 12 --q0_x_m 50 --q0_y_m -200 --qf_x_m 50 --qf_y_m 200";
    auto r = RunCli("plan --algorithm NJ/T --quiet" + hop + " --out " + Path("design.h5"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    fs::copy_file(Path("design.h5"), Path("evaluated.h5"));
    r = RunCli("evaluate " + Path("evaluated.h5") + " --samples-per-slot 8192 --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The smoke campaign's points and algorithms with one replication and few samples: the tests
    // read the files' layout, not their numbers (8 jobs).
    std::ofstream(Path("info.ini"))
        << "[campaign]\nname = info\nscenario = " << SourcePath("data/scenarios/paper.ini")
        << "\nalgorithms = P&T NJ/T NP/T P/BET\nseed = 7\nsamples_per_slot = 8192\nflights = 10\n"
           "[scenario]\nq0_x_m = 50\nq0_y_m = -200\nqf_x_m = 50\nqf_y_m = 200\n[sweep]\n"
           "t_s = 12 20\n";
    r = RunCli("campaign run " + Path("info.ini") + " --out " + Path("smoke") +
               " --threads 2 --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = RunCli("campaign merge " + Path("smoke") + " --out " + Path("merged.h5") + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  static std::string Path(const std::string& name) { return (*root_ / name).string(); }
  static std::string Job() { return Path("smoke/jobs/job-000000.h5"); }

 private:
  static fs::path* root_;
};
fs::path* InfoFiles::root_ = nullptr;

TEST_F(InfoFiles, EveryFileKindConformsToItsDeclaredFormat) {
  const std::vector<std::pair<std::string, std::string>> files = {
      {Path("design.h5"), "uavsec-design"},
      {Path("evaluated.h5"), "uavsec-design"},
      {Job(), "uavsec-job"},
      {Path("merged.h5"), "uavsec-campaign"}};
  for (const auto& [file, format] : files) {
    const auto r = RunCli("info --check " + file);
    EXPECT_EQ(r.exit_code, 0) << file << "\n" << r.out << r.err;
    EXPECT_NE(r.out.find("conforms to " + format), std::string::npos) << r.out;
  }
}

// Edits made through the HDF5 library (checksums intact): an undeclared attribute and dataset, a
// missing dataset and one of the wrong type are each named, and --check exits 3.
TEST_F(InfoFiles, CheckNamesUndeclaredMissingAndMistypedObjects) {
  const std::string edited = Path("edited.h5");
  fs::copy_file(Path("evaluated.h5"), edited, fs::copy_options::overwrite_existing);
  {
    const testing::ResealedEdit f(edited);
    h5::WriteAttribute(f, "bogus", 1.0);
    h5::DeleteLink(f, "speed_mps");
    const std::vector<std::int64_t> n_slots_ints(24, 1);
    h5::DeleteLink(f, "p_u_w");
    h5::WriteDataset(f, "p_u_w", n_slots_ints, {24}, "W");
    h5::WriteDataset(h5::OpenGroup(f, "evaluation"), "extra", std::vector<double>{1.0}, {1}, "");
  }
  const auto r = RunCli("info --check " + edited);
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  for (const char* line :
       {"'bogus' is an attribute no table declares", "'speed_mps' is missing",
        "'p_u_w' is int64, declared double", "'evaluation/extra' is a dataset no table declares"}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  }
  EXPECT_NE(r.err.find("does not conform to its declared format (4 lines above)"),
            std::string::npos)
      << r.err;
}

// A design written by uavsec 0.3.0, before the acceleration limit existed: it has no a_max_mps2
// attribute, conforms (held as a file of this format version: older ones are read, not checked),
// reads as unlimited and evaluates.
TEST_F(InfoFiles, DesignsOlderThanAModelExtensionConformAndReadAsWithout) {
  const std::string old = Path("design_0.3.0.h5");
  fs::copy_file(SourcePath("tests/data/design_0.3.0.h5"), old,
                fs::copy_options::overwrite_existing);
  h5::WriteAttribute(testing::ResealedEdit(old), "format_version", format::kDeclaredFormatVersion);
  EXPECT_FALSE(h5::HasAttribute(h5::OpenFile(old, false), "a_max_mps2"));
  const auto check = RunCli("info --check " + old);
  EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
  const auto info = RunCli("info " + old);
  EXPECT_EQ(info.exit_code, 0) << info.err;
  const auto evaluate = RunCli("evaluate " + old + " --samples-per-slot 1000 --flights 10 --quiet");
  EXPECT_EQ(evaluate.exit_code, 0) << evaluate.err;
}

// The dimension scales of a merged file's tables: their attributes are declared (and typed) only
// on summary/ and comparison/ columns, and a scale refuses a column of another length.
TEST_F(InfoFiles, CheckKnowsTheDimensionScalesOfTheTablesOnly) {
  const std::string edited = Path("scales.h5");
  fs::copy_file(Path("merged.h5"), edited, fs::copy_options::overwrite_existing);
  {
    const testing::ResealedEdit f(edited);
    const h5::Object summary = h5::OpenGroup(f, "summary");
    EXPECT_EQ(h5::AttributeType(h5::OpenObject(summary, "algorithm"), "DIMENSION_LIST"),
              h5::TypeClass::kOther);
    EXPECT_EQ(h5::AttributeType(h5::OpenObject(summary, "job_id"), "CLASS"),
              h5::TypeClass::kString);
    EXPECT_EQ(h5::AttributeType(h5::OpenObject(h5::OpenGroup(f, "comparison"), "row"),
                                "REFERENCE_LIST", false),
              h5::TypeClass::kOther);
    h5::WriteAttribute(h5::OpenObject(summary, "status"), "DIMENSION_LIST", 1.0);
    h5::WriteAttribute(h5::OpenObject(f, "missing_jobs"), "DIMENSION_LIST", 1.0);
    h5::WriteDataset(summary, "short", std::vector<double>{1.0}, {1}, "");
    EXPECT_THROW(h5::AttachDimensionScale(summary, "job_id"), FileError);
  }
  const auto r = RunCli("info --check " + edited);
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  for (const char* line : {"'summary/status/DIMENSION_LIST' is double, declared other",
                           "'missing_jobs/DIMENSION_LIST' is a dataset attribute no table declares",
                           "'summary/short' is a dataset no table declares"}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  }
}

// The DIMENSION_LIST data lives in a global heap collection, which HDF5 1.10 neither checksums
// nor bounds: a first object grown past the collection made the library read out of bounds
// (SIGSEGV); now every command that reads the file refuses it with exit 3.
TEST_F(InfoFiles, CorruptedGlobalHeapIsRefusedNotACrash) {
  std::string bytes;
  {
    std::ifstream in(Path("merged.h5"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const size_t heap = bytes.find(std::string("GCOL\x01\0\0\0", 8));
  ASSERT_NE(heap, std::string::npos) << "no global heap: are the dimension scales written?";
  bytes[heap + 16 + 8 + 2] ^= 0x10;  // the first object's size (little endian) + 1 MiB
  const std::string edited = Path("heap.h5");
  std::ofstream(edited, std::ios::binary) << bytes;
  for (const char* command : {"info ", "info --check ", "campaign compare "}) {
    const auto r = RunCli(std::string(command) + edited);
    EXPECT_EQ(r.exit_code, 3) << command << r.err;
    EXPECT_NE(r.err.find("a global heap collection is corrupted"), std::string::npos) << r.err;
  }
}

// A file of another format version is not judged by this version's tables.
TEST_F(InfoFiles, CheckDoesNotJudgeOtherFormatVersions) {
  const auto r = RunCli("info --check " + SourcePath("tests/data/design_v1.h5"));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.out.find("is of format version 1; the declared tables are of version 3"),
            std::string::npos)
      << r.out;
}

// A format version outside 1 to 3 (uavsec 0.2 wrote version 1) is a file of a newer uavsec or an
// edit: refused (exit 3), the version found and those known named, by --check wherever it is,
// by every listing when it is the file's own, and by the readers of each kind (evaluate,
// compare).
TEST_F(InfoFiles, UnknownFormatVersionsAreRefused) {
  struct Case {
    std::string file, group, readers;  // readers: the commands besides info that read the file
    std::int64_t version;
  };
  const std::string design = Path("evaluated.h5"), merged = Path("merged.h5");
  const std::string evaluate = "evaluate --samples-per-slot 1000 --quiet ";
  const std::vector<Case> cases = {
      {design, ".", evaluate, -1},
      {design, ".", evaluate, 0},
      {design, ".", evaluate, 99},
      {design, "evaluation", "", 99},
      {merged, ".", "campaign compare ", 99},
      {merged, "jobs/job-000003", "campaign compare ", 0},
      {merged, "jobs/job-000003/evaluation", "campaign compare ", 99},
  };
  for (const Case& c : cases) {
    const std::string edited = Path("version.h5");
    fs::copy_file(c.file, edited, fs::copy_options::overwrite_existing);
    {
      const testing::ResealedEdit f(edited);
      h5::WriteAttribute(h5::OpenObject(f, c.group), "format_version", c.version);
    }
    const std::string at = c.group == "." ? edited : edited + "/" + c.group;
    const std::string says = "'" + at + "' has format version " + std::to_string(c.version) +
                             "; this uavsec reads versions 1 to 3";
    std::vector<std::string> commands = {"info --check "};
    if (c.group == ".") commands.insert(commands.end(), {"info ", "info --json "});
    if (!c.readers.empty()) commands.push_back(c.readers);
    for (const std::string& command : commands) {
      const auto r = RunCli(command + edited);
      EXPECT_EQ(r.exit_code, 3) << command << c.group << " " << c.version << ": " << r.err;
      EXPECT_NE(r.err.find(says), std::string::npos) << command << ": " << r.err;
    }
  }
}

// --json on a merged file: values and shapes as the HDF5 library reads them, declared units and
// descriptions, nested groups down to a job's evaluation.
TEST_F(InfoFiles, JsonListsAMergedFileWithShapesTypesAndUnits) {
  const auto r = RunCli("info --json " + Path("merged.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "uavsec-campaign");
  const h5::Object f = h5::OpenFile(Path("merged.h5"), false);
  EXPECT_EQ(j["attributes"]["n_jobs"], h5::ReadIntAttribute(f, "n_jobs"));
  EXPECT_EQ(j["datasets"]["sweep_keys"]["type"], "string");
  EXPECT_EQ(j["datasets"]["sweep_keys"]["shape"], nlohmann::json::array({1}));
  const h5::Object comparison = h5::OpenGroup(f, "comparison");
  const auto verdicts = h5::ReadStringDataset(comparison, "verdict");
  EXPECT_EQ(j["groups"]["comparison"]["datasets"]["verdict"]["shape"],
            nlohmann::json::array({verdicts.size()}));
  EXPECT_EQ(j["groups"]["comparison"]["attributes"]["table"],
            h5::ReadStringAttribute(comparison, "table"));
  const h5::Object job = h5::OpenGroup(h5::OpenGroup(f, "jobs"), "job-000000");
  const nlohmann::json& jj = j["groups"]["jobs"]["groups"]["job-000000"];
  const auto q = h5::ReadDoubleDataset(job, "q_m");
  EXPECT_EQ(jj["datasets"]["q_m"]["shape"], nlohmann::json(q.dims));
  EXPECT_EQ(jj["datasets"]["q_m"]["units"], "m");
  EXPECT_EQ(jj["datasets"]["q_m"]["type"], "double");
  EXPECT_EQ(jj["datasets"]["q_m"]["description"], "trajectory; row 0 is q0, row N is qF");
  // A 64-bit seed exactly, not through a double.
  EXPECT_EQ(jj["groups"]["evaluation"]["attributes"]["seed"].get<std::uint64_t>(),
            h5::ReadUint64Attribute(h5::OpenGroup(job, "evaluation"), "seed"));
}

TEST_F(InfoFiles, TextListingCoversMergedFiles) {
  const auto r = RunCli("info " + Path("merged.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"comparison/", "summary/", "jobs/", "sweep_keys", "[1 strings]"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  }
}

TEST(InfoFormats, FindExpandsPlaceholders) {
  using format::Find;
  const std::vector<std::string> sweep = {"t_s"};
  ASSERT_NE(Find("uavsec-design", "p_s_avg_dbm", {}), nullptr);  // a scenario key
  EXPECT_EQ(Find("uavsec-design", "p_s_avg_dbm", {})->name, "{scenario key}");
  EXPECT_EQ(Find("uavsec-design", "not_a_key_m", {}), nullptr);
  EXPECT_EQ(Find("uavsec-design", "evaluation/rate_u_mc", {})->units, "bit/s/Hz");
  EXPECT_EQ(Find("uavsec-design", "job_id", {}), nullptr);  // a job's, not a design's
  EXPECT_EQ(Find("uavsec-job", "job_id", {})->type, "int64");
  EXPECT_EQ(Find("uavsec-campaign", "jobs/job-000012/evaluation/seed", sweep)->type, "uint64");
  EXPECT_EQ(Find("uavsec-campaign", "jobs/job-12/q_m", sweep), nullptr);
  EXPECT_EQ(Find("uavsec-campaign", "summary/t_s", sweep)->name, "summary/{sweep key}");
  EXPECT_EQ(Find("uavsec-campaign", "summary/h_m", sweep), nullptr);  // not swept
  EXPECT_EQ(Find("uavsec-campaign", "comparison/verdict", sweep)->kind, "dataset");
  EXPECT_EQ(Find("uavsec-other", "format", {}), nullptr);
}

// A record reads a group's attributes by its table: each declared one as its declared type,
// nothing the table does not declare (an undeclared attribute, a dataset, a placeholder).
TEST(Formats, ReadAttributesTakesEveryDeclaredAttributeAsItsType) {
  const fs::path path = fs::temp_directory_path() / ("uavsec_values_" + std::to_string(::getpid()));
  {
    const h5::Object f = h5::CreateFile(path.string());
    h5::WriteAttribute(f, "min_z_u", 1.5);
    h5::WriteAttribute(f, "slots_violating", std::int64_t{3});
    h5::WriteAttribute(f, "seed", std::uint64_t{18446744073709551615u});
    h5::WriteAttribute(f, "truth_model", std::string("S-U Rician K = 10 dB"));
    h5::WriteAttribute(f, "not_declared", 2.5);
    h5::WriteAttribute(f, "{truth key}", 4.5);
    h5::WriteVector(f, "rate_u_mc", Eigen::VectorXd::Ones(2), "bit/s/Hz");
  }
  const h5::Object f = h5::OpenFile(path.string(), false);
  const format::Values v = format::ReadAttributes(f, format::kEvaluationFormat);
  EXPECT_EQ(v.size(), 4u);
  EXPECT_EQ(std::get<double>(v.at("min_z_u")), 1.5);
  EXPECT_EQ(std::get<std::int64_t>(v.at("slots_violating")), 3);
  EXPECT_EQ(std::get<std::uint64_t>(v.at("seed")), 18446744073709551615u);
  EXPECT_EQ(std::get<std::string>(v.at("truth_model")), "S-U Rician K = 10 dB");
  EXPECT_EQ(format::Number(v, "slots_violating"), 3.0);
  EXPECT_EQ(format::Number(v, "min_z_e", -1.0), -1.0);  // absent
  EXPECT_THROW(format::Number(v, "truth_model"), std::logic_error);
  fs::remove(path);
}

// An object declared below a subgroup (a design's `starts/name`) is written there, the subgroup
// made with its first object; a matrix keeps its shape.
TEST(Formats, WriteValuePlacesAnObjectInTheSubgroupItsPathNames) {
  const fs::path path = fs::temp_directory_path() / ("uavsec_place_" + std::to_string(::getpid()));
  {
    const h5::Object f = h5::CreateFile(path.string());
    const format::FormatEntry name{"starts/name", "dataset", "starts", "string", "", ""};
    const format::FormatEntry ee{"starts/ee", "dataset", "starts", "double", "bit/J", ""};
    const format::FormatEntry q{"q_m", "dataset", "N+1 x 2", "double", "m", ""};
    format::WriteValue(f, name, std::vector<std::string>{"a", "b"});
    format::WriteValue(f, ee, std::vector<double>{1.0, 2.0});
    format::WriteValue(f, q, Eigen::MatrixXd(Eigen::MatrixXd::Constant(3, 2, 4.0)));
  }
  const h5::Object f = h5::OpenFile(path.string(), false);
  EXPECT_EQ(h5::ListChildren(f), (std::vector<std::string>{"q_m", "starts"}));
  const h5::Object starts = h5::OpenGroup(f, "starts");
  EXPECT_EQ(h5::ReadStringDataset(starts, "name"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(h5::ReadDoubleDataset(starts, "ee").data, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(h5::ReadDoubleDataset(f, "q_m").dims, (std::vector<std::uint64_t>{3, 2}));
  fs::remove(path);
}

// The typed helpers: a matrix is stored row-major whatever Eigen's layout, and reads check the
// shape.
TEST(Hdf5Typed, VectorsAndMatricesKeepTheirShapeAndLayout) {
  const fs::path path = fs::temp_directory_path() / ("uavsec_typed_" + std::to_string(::getpid()));
  {
    const h5::Object f = h5::CreateFile(path.string());
    Eigen::MatrixXd m(3, 2);
    m << 1, 2, 3, 4, 5, 6;
    h5::WriteMatrix(f, "m", m, "m");
    h5::WriteVector(f, "v", Eigen::VectorXd::LinSpaced(4, 0.0, 3.0), "W");
    h5::WriteVector(f, "s", std::vector<double>{7.0}, "");
  }
  const h5::Object f = h5::OpenFile(path.string(), false);
  const h5::DoubleArray raw = h5::ReadDoubleDataset(f, "m");
  EXPECT_EQ(raw.dims, (std::vector<std::uint64_t>{3, 2}));
  EXPECT_EQ(raw.data, (std::vector<double>{1, 2, 3, 4, 5, 6}));  // row by row
  const Eigen::MatrixXd m = h5::ReadMatrix(f, "m", 3, 2);
  EXPECT_EQ(m(2, 0), 5.0);
  EXPECT_EQ(m(0, 1), 2.0);
  EXPECT_EQ(h5::ReadMatrix(f, "m", -1, 2).rows(), 3);
  EXPECT_EQ(h5::ReadVector(f, "v", 4)(3), 3.0);
  EXPECT_EQ(h5::ReadVector(f, "s")(0), 7.0);
  EXPECT_THROW(h5::ReadMatrix(f, "m", 2, 3), FileError);
  EXPECT_THROW(h5::ReadMatrix(f, "v", -1, 1), FileError);
  EXPECT_THROW(h5::ReadVector(f, "v", 5), FileError);
  EXPECT_THROW(h5::ReadVector(f, "m"), FileError);
  fs::remove(path);
}

}  // namespace
}  // namespace uavsec
