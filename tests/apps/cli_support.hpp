#pragma once
// Driving the built omniloc CLI from a test: run a command line, read back what it printed.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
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

/// A fresh folder for one test, of the process's own (testing::freshTempFolder).
inline std::filesystem::path scratchFolder(const std::string& name) {
  return omniloc::testing::freshTempFolder("cli_" + name);
}

/// The line of the output that holds the JSON object (warnings go to stderr, beside it).
inline std::string jsonLine(const std::string& output) {
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line.front() == '{') {
      return line;
    }
  }
  ADD_FAILURE() << "no JSON object in:\n" << output;
  return {};
}

}  // namespace omniloc::test
