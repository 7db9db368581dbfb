#include "omniloc/io/input_error.hpp"

#include "omniloc/io/printable_text.hpp"

namespace omniloc::io {

namespace {

/// A part of a message, whole and escaped.
std::string shown(const std::string& text) {
  return printable(text, std::string_view::npos);
}

std::string location(const std::string& file, int line, int column) {
  std::string where = shown(file);
  if (line > 0) {
    where.append(":").append(std::to_string(line));
    if (column > 0) {
      where.append(":").append(std::to_string(column));
    }
  }
  return where;
}

}  // namespace

InputError::InputError(std::string file, int line, int column, std::string field,
                       const std::string& what)
    : std::runtime_error(location(file, line, column) + ": " +
                         (field.empty() ? std::string() : "field '" + shown(field) + "': ") +
                         shown(what)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      field_(std::move(field)) {}

ConfigError::ConfigError(const std::string& source, const std::string& key, const std::string& what)
    : ConfigError(source, 0, key, what) {}

ConfigError::ConfigError(const std::string& source, int line, std::string key,
                         const std::string& what)
    : std::runtime_error(location(source, line, 0) + ": key '" + shown(key) + "': " + shown(what)),
      line_(line),
      key_(std::move(key)) {}

}  // namespace omniloc::io
