#pragma once
// Errors in files and options given to omniloc, with where they are.

#include <stdexcept>
#include <string>

namespace omniloc::io {

/// A problem in an input file: message "FILE:LINE:COLUMN: field 'NAME': WHAT".
/// line and column are 1-based; 0 when not applicable.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, int column, std::string field, const std::string& what);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string field_;
};

/// A problem in configuration (YAML or --set): message "SOURCE: key 'a.b': WHAT".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& source, const std::string& key, const std::string& what);
};

}  // namespace omniloc::io
