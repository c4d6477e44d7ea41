#ifndef UAVSEC_TESTS_SUPPORT_FILE_FIXTURE_H_
#define UAVSEC_TESTS_SUPPORT_FILE_FIXTURE_H_

#include <cstdlib>
#include <filesystem>
#include <functional>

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

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_SUPPORT_FILE_FIXTURE_H_
