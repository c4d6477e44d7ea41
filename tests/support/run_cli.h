#ifndef UAVSEC_TESTS_SUPPORT_RUN_CLI_H_
#define UAVSEC_TESTS_SUPPORT_RUN_CLI_H_

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace uavsec::testing {

struct CliResult {
  int exit_code;
  std::string out;
  std::string err;
};

inline std::string ReadWhole(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs the shell command `command` and captures its streams.
inline CliResult RunCommand(const std::string& command) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(std::rand());
  const std::string out = (dir / ("uavsec_out_" + tag)).string();
  const std::string err = (dir / ("uavsec_err_" + tag)).string();
  const std::string redirected = command + " >" + out + " 2>" + err;
  const int status = std::system(redirected.c_str());
  CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadWhole(out), ReadWhole(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

// Runs the uavsec binary with `args` (a shell-quoted string) and captures its streams.
inline CliResult RunCli(const std::string& args) {
  std::string command = UAVSEC_CLI;  // appended in place, as SourcePath below
  command += " " + args;
  return RunCommand(command);
}

inline std::string SourcePath(const std::string& relative);

// Runs a Python program, one line per entry, with the system's python3 and h5py and numpy
// imported (scripts/install-deps): for edits uavsec's own HDF5 interface cannot make, as a
// user's h5py makes them (checksums intact). `seal` is analysis/uavsec_analysis/seal.py:
// `seal.seal(f)` reseals an edited file, so that a reader's own checks behind the seal see it.
inline CliResult RunH5py(const std::vector<std::string>& lines) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("uavsec_h5py_" + std::to_string(::getpid()) + ".py"))
                               .string();
  {
    std::ofstream script(path);
    script << "import sys\nimport h5py\nimport numpy as np\nsys.path.insert(0, '"
           << SourcePath("analysis") << "')\nfrom uavsec_analysis import seal\n";
    for (const std::string& line : lines) script << line << "\n";
  }
  const CliResult r = RunCommand("/usr/bin/python3 " + path);
  std::filesystem::remove(path);
  return r;
}

// Starts the uavsec binary with `args` in a child process and returns its pid (for tests that
// stop, race or kill it): stderr goes to `err_path`, stdout to `out_path` if given, and
// UAVSEC_FAULT_KILL_AT is set to `fault` if given.
inline pid_t StartCli(const std::vector<std::string>& args,
                      const std::string& err_path = "/dev/null", const std::string& out_path = "",
                      const char* fault = nullptr) {
  const pid_t child = ::fork();
  if (child == 0) {
    if (fault) ::setenv("UAVSEC_FAULT_KILL_AT", fault, 1);
    std::vector<char*> argv{const_cast<char*>(UAVSEC_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::dup2(::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
    if (!out_path.empty()) ::dup2(::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 1);
    ::execv(UAVSEC_CLI, argv.data());
    ::_exit(127);
  }
  return child;
}

// Appended in place: GCC 12 reports a false -Warray-bounds on operator+ of a literal's string
// here once inlined (at -O1).
inline std::string SourcePath(const std::string& relative) {
  std::string path = UAVSEC_SOURCE_DIR;
  path += '/';
  path += relative;
  return path;
}

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_SUPPORT_RUN_CLI_H_
