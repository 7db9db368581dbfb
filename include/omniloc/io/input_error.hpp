#pragma once
// Errors in files and options given to omniloc, with where they are.
//
// Their messages show every part through printable() (printable_text.hpp): bytes a file holds
// that are no text (controls, binary, broken UTF-8) appear as \xNN, never raw. The accessors
// give the parts as they were.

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

/// A problem in configuration (YAML or --set): message "SOURCE:LINE: key 'a.b': WHAT", the
/// 1-based line of the key in SOURCE; without a line (0: a tree built in code, --set, files
/// merged) "SOURCE: key 'a.b': WHAT".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& source, const std::string& key, const std::string& what);
  ConfigError(const std::string& source, int line, std::string key, const std::string& what);

  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  int line_ = 0;
  std::string key_;
};

}  // namespace omniloc::io
