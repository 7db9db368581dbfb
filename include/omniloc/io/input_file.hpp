#pragma once
// Opening a file omniloc reads, with the error that names it.

#include <filesystem>
#include <fstream>
#include <string>

#include "omniloc/io/input_error.hpp"

namespace omniloc::io {

/// The file opened for reading; throws InputError naming it ("no such file" or "cannot be
/// read") otherwise.
inline std::ifstream openInput(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path, 0, 0, "",
                     std::filesystem::exists(path) ? "cannot be read" : "no such file");
  }
  return in;
}

}  // namespace omniloc::io
