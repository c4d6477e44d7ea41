#ifndef UAVSEC_TESTS_SUPPORT_RUN_CLI_H_
#define UAVSEC_TESTS_SUPPORT_RUN_CLI_H_

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

// Runs the uavsec binary with `args` (a shell-quoted string) and captures its streams.
inline CliResult RunCli(const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(std::rand());
  const std::string out = (dir / ("uavsec_out_" + tag)).string();
  const std::string err = (dir / ("uavsec_err_" + tag)).string();
  const std::string command = std::string(UAVSEC_CLI) + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(command.c_str());
  CliResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadWhole(out), ReadWhole(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

inline std::string SourcePath(const std::string& relative) {
  return std::string(UAVSEC_SOURCE_DIR) + "/" + relative;
}

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_SUPPORT_RUN_CLI_H_
