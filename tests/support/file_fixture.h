#ifndef UAVSEC_TESTS_SUPPORT_FILE_FIXTURE_H_
#define UAVSEC_TESTS_SUPPORT_FILE_FIXTURE_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

namespace uavsec::testing {

// The directory of a suite's CTest file fixture (FILE_FIXTURE_SUITES in tests/CMakeLists.txt),
// or null when the test binary runs outside CTest.
inline const char* FixtureDir() { return std::getenv("UAVSEC_FIXTURE_DIR"); }

// Fills the empty directory `dir` with a suite's prepared files. Under CTest each test is its own
// process, so the suite's setup test (S_setup) has run `prepare` once into the fixture directory,
// and each test copies what it made: a test may change its copy. Outside CTest `prepare` runs
// here, into `dir`.
inline void PrepareFromFixture(const std::filesystem::path& dir,
                               const std::function<void(const std::filesystem::path&)>& prepare) {
  if (const char* fixture = FixtureDir()) {
    std::filesystem::copy(fixture, dir, std::filesystem::copy_options::recursive);
  } else {
    prepare(dir);
  }
}

// For a suite's setup test: the fixture directory, emptied, for the suite's files.
inline std::filesystem::path FreshFixtureDir() {
  const std::filesystem::path dir = FixtureDir();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A suite whose tests share the files `Prepare` makes (under CTest once per run, by the suite's
// setup test), each test process in a directory of its own, root_, removed at the end.
template <void (*Prepare)(const std::filesystem::path&)>
class PreparedFilesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* suite = ::testing::UnitTest::GetInstance()->current_test_suite()->name();
    root_ = new std::filesystem::path(
        std::filesystem::temp_directory_path() /
        ("uavsec_" + std::string(suite) + "_" + std::to_string(::getpid())));
    std::filesystem::remove_all(*root_);
    std::filesystem::create_directories(*root_);
    PrepareFromFixture(*root_, Prepare);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*root_);
    delete root_;
    root_ = nullptr;
  }
  inline static std::filesystem::path* root_ = nullptr;
};

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_SUPPORT_FILE_FIXTURE_H_
