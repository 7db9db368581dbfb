#include "omniloc/io/input_error.hpp"

namespace omniloc::io {

namespace {

std::string location(const std::string& file, int line, int column) {
  std::string where = file;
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
                         (field.empty() ? std::string() : "field '" + field + "': ") + what),
      file_(std::move(file)),
      line_(line),
      column_(column),
      field_(std::move(field)) {}

ConfigError::ConfigError(const std::string& source, const std::string& key,
                         const std::string& what)
    : std::runtime_error(source + ": key '" + key + "': " + what) {}

}  // namespace omniloc::io
