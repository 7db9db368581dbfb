#pragma once
// Scratch paths for tests, in a folder of the process's own: two suites running at once on one
// machine (a sanitizer build beside the release one, or two checkouts) must not share a file,
// and the folder goes when the process exits normally.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace omniloc::testing {

/// temp_directory_path() / "omniloc_tests_<pid>", created on first use and removed at exit.
inline const std::filesystem::path& processTempFolder() {
  struct Folder {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("omniloc_tests_" + std::to_string(::getpid()));
    Folder() { std::filesystem::create_directories(path); }
    ~Folder() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Folder folder;
  return folder.path;
}

/// A path of the process's own for `name` (a file or a folder the test makes).
inline std::filesystem::path tempPath(const std::string& name) {
  return processTempFolder() / ("omniloc_" + name);
}

/// tempPath(name) as an empty folder (emptied if an earlier test of the process left one).
inline std::filesystem::path freshTempFolder(const std::string& name) {
  const std::filesystem::path folder = tempPath(name);
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

/// `text` written byte for byte to tempPath(name); the file's path.
inline std::string writeTempFile(const std::string& name, const std::string& text) {
  const std::filesystem::path path = tempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

}  // namespace omniloc::testing
