#pragma once
// Driving the built omniloc CLI from a test: run a command line, read back what it printed.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "support/temp_path.hpp"

namespace omniloc::test {

struct CliResult {
  int status;          ///< exit status; -1 when the process did not exit (a signal, a crash)
  std::string output;  ///< stdout and stderr
};

/// Runs `omniloc ARGS` (OMNILOC_CLI is the built binary).
inline CliResult runCli(const std::string& args) {
  const std::string command = std::string(OMNILOC_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) {
    output += buffer.data();
  }
  const int raw = pclose(pipe);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, output};
}

/// An empty folder under the system's temporary directory, named for the test.
/// A fresh folder for one test, named by the process too (testing::tempPath).
inline std::filesystem::path scratchFolder(const std::string& name) {
  const std::filesystem::path dir = omniloc::testing::tempPath("cli_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace omniloc::test
